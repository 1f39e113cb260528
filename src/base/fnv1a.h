// FNV-1a 64 (Fowler, Noll, Vo): a small, stable hash for file keys (photon
// file scene hashes, reference cache keys). Not cryptographic: it tells
// inputs apart, it does not resist forgery.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace pmlab {

class Fnv1a {
 public:
  void add(const void* data, size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) hash_ = (hash_ ^ p[i]) * 0x100000001b3ull;
  }
  template <typename T>
  void add(const T& v) {
    add(&v, sizeof v);
  }
  // The length first, so that ("ab", "c") and ("a", "bc") differ.
  void add_string(const std::string& s) {
    add(uint64_t(s.size()));
    add(s.data(), s.size());
  }
  uint64_t value() const { return hash_; }

 private:
  uint64_t hash_ = 0xcbf29ce484222325ull;
};

}  // namespace pmlab
