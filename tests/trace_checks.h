// Checks the tracer's tests share: two traces' photons bit for bit, and
// their counts.
#pragma once

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "photon/photon_tracer.h"

namespace pmlab::test {

inline bool same_photons(const std::vector<Photon>& a, const std::vector<Photon>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Photon)) == 0;
}

// Every count and power but the seconds.
inline void expect_same_trace_stats(const TraceStats& a, const TraceStats& b) {
  EXPECT_EQ(a.emitted, b.emitted);
  EXPECT_EQ(a.stored, b.stored);
  EXPECT_EQ(a.rays, b.rays);
  EXPECT_EQ(a.depth_capped, b.depth_capped);
  EXPECT_EQ(a.escaped, b.escaped);
  EXPECT_EQ(a.stored_power, b.stored_power);
  EXPECT_EQ(a.emitted_power, b.emitted_power);
}

}  // namespace pmlab::test
