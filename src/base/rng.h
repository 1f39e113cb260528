// Small, fast, reproducible random streams. A stream is named by (seed,
// index): splitmix64 hashes the pair into the state of a PCG32 generator, so
// stream i gives the same numbers whichever thread draws it and in whatever
// order the streams are drawn (per-path streams of the photon tracer).
#pragma once

#include <cstdint>

namespace pmlab {

// One step of splitmix64 (Steele, Lea, Flood 2014): a strong 64-bit mixer.
inline uint64_t splitmix64(uint64_t& state) {
  uint64_t z = (state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// PCG32 (O'Neill 2014, XSH RR output): 64-bit state, 32-bit outputs.
class Rng {
 public:
  // A seed's own share of the hashing, done once for all its streams.
  struct Seed {
    uint64_t hashed;
    explicit Seed(uint64_t seed) : hashed(splitmix64(seed)) {}
  };

  // Stream `index` of generator `seed`: well mixed even for consecutive
  // indices and small seeds.
  Rng(uint64_t seed, uint64_t index) : Rng(Seed(seed), index) {}
  // The same stream, one splitmix64 step cheaper: for code that draws a
  // stream per item (the photon tracer's per path).
  Rng(Seed seed, uint64_t index) {
    uint64_t s = seed.hashed ^ index;
    state_ = splitmix64(s);
    inc_ = splitmix64(s) | 1u;  // the stream selector must be odd
  }

  uint32_t next_u32() {
    const uint64_t old = state_;
    state_ = old * 6364136223846793005ull + inc_;
    const uint32_t xorshifted = uint32_t(((old >> 18u) ^ old) >> 27u);
    const uint32_t rot = uint32_t(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
  }

  // Uniform in [0, 1): the top 24 bits, so every value is exact in float and
  // 1 is never returned.
  float uniform() { return float(next_u32() >> 8) * 0x1p-24f; }

 private:
  uint64_t state_ = 0, inc_ = 1;
};

}  // namespace pmlab
