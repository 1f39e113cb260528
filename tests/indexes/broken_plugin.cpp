// Index plugins broken on purpose, one per failure mode pmlab must report
// without crashing (tests/indexes/plugin_test.cpp, tests/cli/plugin_cli_test.cpp).
// Built as test-plugins/pmlab-plugin-broken-<mode>.so with PMLAB_BROKEN_<mode>
// defined; not part of the product.
#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

#include "indexes/plugin_abi.h"

namespace {

class Broken final : public pmlab::plugin::Index {
 public:
  explicit Broken(pmlab::plugin::Params& params) {
    (void)params.integer("level", 3, "a parameter, so that messages can list one");
#ifdef PMLAB_BROKEN_factory_throws
    throw std::runtime_error("the factory is broken on purpose");
#endif
  }
  void build(const pmlab::Vec3f*, size_t n) override {
    n_ = n;
  }
  void knn(const pmlab::Vec3f&, size_t, float, std::vector<pmlab::Neighbor>& out,
           pmlab::QueryStats&) const override {
    out.clear();
#ifdef PMLAB_BROKEN_search_throws
    throw std::runtime_error("knn is broken on purpose");
#endif
#ifdef PMLAB_BROKEN_serial
    // Not thread-safe (as ANN is not): a second search inside this one fails.
    if (inside_.fetch_add(1) != 0) {
      --inside_;
      throw std::runtime_error("two searches at once");
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));  // room for another
    --inside_;
#endif
  }
#ifdef PMLAB_BROKEN_serial
  bool concurrent() const override {
    return false;
  }
#endif
  void radius(const pmlab::Vec3f&, float, std::vector<pmlab::Neighbor>& out,
              pmlab::QueryStats&) const override {
    out.clear();
#ifdef PMLAB_BROKEN_search_throws
    throw 42;  // not a std::exception
#endif
  }
  size_t memory_bytes() const override {
    return n_;
  }
  std::string name() const override {
    return "broken";
  }

 private:
  size_t n_ = 0;
  // Process-wide, as the state of a library that is not thread-safe is (ANN's).
  static inline std::atomic<int> inside_{0};
};

}  // namespace

extern "C" {

uint32_t pmlab_index_abi_version(void) {
#ifdef PMLAB_BROKEN_abi
  return PMLAB_INDEX_ABI_VERSION + 41;
#else
  return PMLAB_INDEX_ABI_VERSION;
#endif
}

int pmlab_index_create(const pmlab_index_params* params, pmlab::plugin::Index** out, char* error,
                       size_t error_size) {
#ifdef PMLAB_BROKEN_factory_null
  (void)params, (void)error, (void)error_size;
  *out = nullptr;
  return PMLAB_INDEX_OK;
#else
  return pmlab::plugin::create<Broken>(params, out, error, error_size);
#endif
}

#ifndef PMLAB_BROKEN_no_destroy
void pmlab_index_destroy(pmlab::plugin::Index* index) {
  delete index;
}
#endif

}  // extern "C"
