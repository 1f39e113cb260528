// The photon record layouts round-trip their payload within the bounds
// photon_records.h states: positions bit-exact, Photon40 exact, Photon28's
// direction within sqrt(5) pi/512 rad, Photon16's rgbe power within 2^-7 of
// the largest component (and never above the input).
#include "indexes/photon_records.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>
#include <random>
#include <vector>

namespace pmlab {
namespace {

// photon_records.h's bound: sqrt(5) pi / 512 = 0.013720 rad, with float rounding.
constexpr double kTheory = 2.2360679775 * 3.14159265358979 / 512, kMaxAngle = 0.0138;

bool bit_equal(float a, float b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

double angle(const Vec3f& a, const Vec3f& b) {  // robust for small angles
  const Vec3<double> x(a.x, a.y, a.z), y(b.x, b.y, b.z);
  return 2 * std::atan2(length(x - y), length(x + y));
}

std::vector<PhotonData> random_photons(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1), pos(-1e3f, 1e3f);
  std::normal_distribution<float> g(0, 1);
  std::vector<PhotonData> out;
  for (size_t i = 0; i < n; ++i) {
    Vec3f d;
    do d = Vec3f(g(rng), g(rng), g(rng));
    while (length(d) < 1e-3f);
    // Powers over many decades, sometimes one channel far below the others.
    const float scale = std::ldexp(1.0f, int(rng() % 120) - 60);
    Rgb c(u(rng) * scale, u(rng) * scale, (i % 5 == 0 ? 1e-6f : 1.0f) * u(rng) * scale);
    out.push_back({Vec3f(pos(rng), pos(rng), pos(rng)), c, normalize(d)});
  }
  // Edge values: zero power, below rgbe's range, directions along the axes
  // and the phi seam, large powers, a negative zero.
  const float tiny = 1e-33f, big = 1e30f;
  out.push_back({{0, 0, 0}, Rgb(0.0f), {0, 0, 1}});
  out.push_back({{-0.0f, 1e-30f, -1e30f}, Rgb(tiny, 0, tiny), {0, 0, -1}});
  out.push_back({{1, 2, 3}, Rgb(big, 1, 0), {1, 0, 0}});
  out.push_back({{1, 2, 3}, Rgb(3e38f, 2e38f, 1), {-1, 0, 0}});
  out.push_back({{1, 2, 3}, Rgb(1, 1, 1), {-1, -0.0f, 0}});  // atan2 gives -pi
  out.push_back({{1, 2, 3}, Rgb(0.5f, 0.25f, 0.125f), {0, -1, 0}});
  out.push_back({{1, 2, 3}, Rgb(1, 0.99999f, 0.5f), normalize(Vec3f(1, 1, 1e-7f))});
  return out;
}

void expect_position(const Vec3f& got, const Vec3f& want) {
  EXPECT_TRUE(bit_equal(got.x, want.x) && bit_equal(got.y, want.y) && bit_equal(got.z, want.z));
}

TEST(PhotonRecords, Photon40IsExact) {
  for (const PhotonData& p : random_photons(20000, 1)) {
    Photon40 r{};
    r.axis = 2;
    r.store(p);
    EXPECT_EQ(r.axis, 2);  // store leaves the axis alone
    const PhotonData got = r.load();
    expect_position(got.position, p.position);
    EXPECT_EQ(got.power, p.power);
    EXPECT_EQ(got.direction, p.direction);
  }
  EXPECT_TRUE(Photon40::kHasDirection);
}

TEST(PhotonRecords, Photon28QuantisesTheDirectionOnly) {
  double worst = 0;
  for (const PhotonData& p : random_photons(200000, 2)) {
    Photon28 r{};
    r.axis = 1;
    r.store(p);
    EXPECT_EQ(r.axis, 1);
    const PhotonData got = r.load();
    expect_position(got.position, p.position);
    EXPECT_EQ(got.power, p.power);
    const double a = angle(got.direction, p.direction);
    worst = std::max(worst, a);
    ASSERT_LE(a, kMaxAngle) << p.direction.x << " " << p.direction.y << " " << p.direction.z;
    EXPECT_NEAR(length(got.direction), 1.0f, 1e-6f);
  }
  // The bound is nearly reached: it is the bound, not a loose one.
  EXPECT_GT(worst, 0.99 * kTheory);
  std::cout << "[ photon28 ] worst direction error " << worst << " rad (bound " << kMaxAngle
            << ")\n";
}

TEST(PhotonRecords, Photon16KeepsRgbeAccuracyAndNoDirection) {
  static_assert(!Photon16::kHasDirection && !PositionsSoA::kHasDirection);
  for (const PhotonData& p : random_photons(200000, 3)) {
    Photon16 r;
    r.store(p);
    const PhotonData got = r.load();
    expect_position(got.position, p.position);
    const float m = p.power.max_component();
    if (m < 1e-32f) {
      EXPECT_TRUE(got.power.is_black());
      continue;
    }
    const float bound = m >= 0x1p127f ? std::numeric_limits<float>::infinity() : m / 128;
    const float want[3] = {p.power.r, p.power.g, p.power.b},
                have[3] = {got.power.r, got.power.g, got.power.b};
    for (int c = 0; c < 3; ++c) {
      ASSERT_LE(have[c], want[c]) << c << " of " << want[0] << " " << want[1] << " " << want[2];
      ASSERT_LT(want[c] - have[c], bound) << c;
    }
  }
}

TEST(PhotonRecords, RgbeEdgeValues) {
  uint8_t e[4];
  encode_rgbe(Rgb(0.0f), e);
  EXPECT_TRUE(decode_rgbe(e).is_black());
  encode_rgbe(Rgb(1e-33f, 5e-33f, 0), e);  // below the range: black
  EXPECT_TRUE(decode_rgbe(e).is_black());
  encode_rgbe(Rgb(1, 0.5f, 0.25f), e);  // powers of two are exact
  EXPECT_EQ(decode_rgbe(e), Rgb(1, 0.5f, 0.25f));
  encode_rgbe(Rgb(-1, 2, 0), e);  // negatives count as 0
  EXPECT_EQ(decode_rgbe(e), Rgb(0, 2, 0));
  // Largest components at and above 2^127 saturate at 255 2^119 rather than
  // wrap to black; just below, they keep their accuracy.
  encode_rgbe(Rgb(std::numeric_limits<float>::max(), 0x1p126f, 1), e);
  const Rgb big = decode_rgbe(e);
  EXPECT_EQ(big.r, 255 * 0x1p119f);
  EXPECT_EQ(big.g, 0x1p126f);
  encode_rgbe(Rgb(std::numeric_limits<float>::infinity(), 0, 0), e);
  EXPECT_EQ(decode_rgbe(e).r, 255 * 0x1p119f);
  encode_rgbe(Rgb(0x1.fep126f, 0, 0), e);
  EXPECT_EQ(decode_rgbe(e).r, 0x1.fep126f);
}

TEST(PhotonRecords, DirectionBytesAlongTheAxes) {
  uint8_t theta, phi;
  record_detail::encode_direction({0, 0, 1}, theta, phi);
  EXPECT_EQ(theta, 0);
  record_detail::encode_direction({0, 0, -1}, theta, phi);
  EXPECT_EQ(theta, 255);
  // The axes and both sides of the phi seam (atan2 gives pi and -pi).
  for (Vec3f d : {Vec3f(1, 0, 0), Vec3f(-1, 0, 0), Vec3f(-1, -0.0f, 0), Vec3f(0, 1, 0),
                  Vec3f(0, -1, 0), Vec3f(0, 0, 1), Vec3f(0, 0, -1), Vec3f(-0.0f, -0.0f, -1)}) {
    record_detail::encode_direction(d, theta, phi);
    EXPECT_LE(angle(record_detail::decode_direction(theta, phi), d), kMaxAngle)
        << d.x << " " << d.y << " " << d.z;
  }
  // Not unit by a rounding, or not a number: still a valid byte pair.
  record_detail::encode_direction({0, 0, 1.0000001f}, theta, phi);
  EXPECT_EQ(theta, 0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  record_detail::encode_direction({nan, nan, nan}, theta, phi);
  EXPECT_EQ(theta, 255);
}

}  // namespace
}  // namespace pmlab
