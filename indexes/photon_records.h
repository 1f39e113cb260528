// Photon record layouts for the cache study: each stores and loads one
// photon's payload (position, power, incoming direction) in its own bytes.
// JensenTree (jensen.h) uses them as its node records; a sweep keeps arrays
// of them as a photon map's payload (sweep_index.cpp).
//
//   record    bytes  stores                                  load error
//   Photon40  40     pos, power, dir as floats; axis, flags  none (bit-exact)
//   Photon28  28     pos, power floats; uint16 axis;         dir: < 0.0138 rad (0.79 deg)
//                    dir as theta/phi bytes (photonmap.cc)
//   Photon16  16     pos; power as Ward's rgbe; no dir,      power: each component below the
//                    no axis (kHasDirection = false)         input by < 2^-7 of the largest
//                                                            component (truncation); largest
//                                                            component < 1e-32 -> black,
//                                                            >= 2^127 -> 255 2^119 (saturates)
//   PositionsSoA  12 + 1/2  jensen's structure of arrays: x[], y[], z[] and the axes; no payload
//
// Positions are bit-exact in all three. Photon28's direction bytes are
// photonmap.cc's encoding (theta = acos(z) and phi = atan2(y, x) in 256
// steps of pi/256 and 2pi/256), binned with floor where photonmap.cc's int()
// truncates toward zero (so a negative phi lands one bin from its byte);
// they are decoded at the bins' centres
// (photonmap.cc's tables use the lower edges, twice the error), so theta is
// off by <= pi/512 and phi by <= pi/256: sqrt(5) pi/512 = 0.01372 rad at most
// (with float rounding, under 0.0138; the tests reach 0.01372).
// Rgbe's bound: with 2^e the power of two above the largest component m,
// every mantissa step is 2^(e-8) and m >= 2^(e-1), so a step is <= m/128.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "base/rgb.h"
#include "base/vec3.h"

namespace pmlab {

// One photon as the tracer knows it.
struct PhotonData {
  Vec3f position;
  Rgb power;
  Vec3f direction;  // unit
};

// Ward's rgbe (Graphics Gems II): three mantissas sharing the exponent of the
// largest component, truncated. Negative and NaN components count as 0.
inline void encode_rgbe(const Rgb& c, uint8_t rgbe[4]) {
  const float m = c.max_component();
  if (!(m >= 1e-32f)) {
    std::memset(rgbe, 0, 4);
    return;
  }
  int e;
  if (m < 0x1p127f)
    std::frexp(m, &e);  // m = f 2^e, f in [0.5, 1): mantissas m 2^(8-e) in [128, 256)
  else
    e = 127;  // e + 128 must fit a byte: saturate
  const float scale = std::ldexp(1.0f, 8 - e);
  auto mantissa = [&](float v) {
    const float s = v * scale;
    return uint8_t(s >= 255.0f ? 255.0f : s > 0.0f ? s : 0.0f);
  };
  rgbe[0] = mantissa(c.r), rgbe[1] = mantissa(c.g), rgbe[2] = mantissa(c.b);
  rgbe[3] = uint8_t(e + 128);
}
inline Rgb decode_rgbe(const uint8_t rgbe[4]) {
  if (rgbe[3] == 0) return {};
  const float f = std::ldexp(1.0f, int(rgbe[3]) - (128 + 8));
  return {float(rgbe[0]) * f, float(rgbe[1]) * f, float(rgbe[2]) * f};
}

// photonmap.cc's direction bytes, and the decoding tables (its idea) at the
// bins' centres.
namespace record_detail {
constexpr float kPi = 3.14159265358979323846f;

struct DirectionTables {
  std::array<float, 256> cos_theta, sin_theta, cos_phi, sin_phi;
  DirectionTables() {
    for (int i = 0; i < 256; ++i) {
      const double theta = (i + 0.5) * (3.14159265358979323846 / 256);
      const double phi = (i + 0.5) * (2 * 3.14159265358979323846 / 256);
      cos_theta[i] = float(std::cos(theta)), sin_theta[i] = float(std::sin(theta));
      cos_phi[i] = float(std::cos(phi)), sin_phi[i] = float(std::sin(phi));
    }
  }
};
inline const DirectionTables& direction_tables() {
  static const DirectionTables tables;
  return tables;
}

inline void encode_direction(const Vec3f& d, uint8_t& theta, uint8_t& phi) {
  const float z = d.z >= 1.0f ? 1.0f : d.z > -1.0f ? d.z : -1.0f;  // NaN -> -1
  const float t = std::floor(std::acos(z) * (256 / kPi));
  theta = uint8_t(t >= 255.0f ? 255.0f : t > 0.0f ? t : 0.0f);
  const float p = std::atan2(d.y, d.x) * (256 / (2 * kPi));  // [-128, 128]
  const float f = std::floor(p == p ? p : 0.0f);
  phi = uint8_t(int(f) & 255);  // -128 and 128 are both the bin at phi = pi
}
inline Vec3f decode_direction(uint8_t theta, uint8_t phi) {
  const DirectionTables& t = direction_tables();
  return {t.sin_theta[theta] * t.cos_phi[phi], t.sin_theta[theta] * t.sin_phi[phi],
          t.cos_theta[theta]};
}
}  // namespace record_detail

// The paper's 40-byte photon: position, power, direction and 4 bytes of
// split axis and flags.
struct Photon40 {
  static constexpr bool kAxisInRecord = true;
  static constexpr bool kHasDirection = true;
  float pos[3];
  float power[3];
  float dir[3];
  uint8_t axis;
  uint8_t flags[3];

  // The payload; axis and flags are left as they are.
  void store(const PhotonData& p) {
    pos[0] = p.position.x, pos[1] = p.position.y, pos[2] = p.position.z;
    power[0] = p.power.r, power[1] = p.power.g, power[2] = p.power.b;
    dir[0] = p.direction.x, dir[1] = p.direction.y, dir[2] = p.direction.z;
  }
  Vec3f position() const { return {pos[0], pos[1], pos[2]}; }
  Rgb load_power() const { return {power[0], power[1], power[2]}; }
  Vec3f load_direction() const { return {dir[0], dir[1], dir[2]}; }
  PhotonData load() const { return {position(), load_power(), load_direction()}; }
};

// photonmap.cc's photon (the book's text describes a 20-byte one with rgbe
// power and a 16-bit flag): position, `short plane`, direction as
// theta/phi bytes, power as floats.
struct Photon28 {
  static constexpr bool kAxisInRecord = true;
  static constexpr bool kHasDirection = true;
  float pos[3];
  uint16_t axis;  // Jensen's `plane`
  uint8_t theta, phi;
  float power[3];

  void store(const PhotonData& p) {
    pos[0] = p.position.x, pos[1] = p.position.y, pos[2] = p.position.z;
    power[0] = p.power.r, power[1] = p.power.g, power[2] = p.power.b;
    record_detail::encode_direction(p.direction, theta, phi);
  }
  Vec3f position() const { return {pos[0], pos[1], pos[2]}; }
  Rgb load_power() const { return {power[0], power[1], power[2]}; }
  Vec3f load_direction() const { return record_detail::decode_direction(theta, phi); }
  PhotonData load() const { return {position(), load_power(), load_direction()}; }
};

// Position and Ward's shared-exponent RGB power; no direction, no room for
// the axis.
struct Photon16 {
  static constexpr bool kAxisInRecord = false;
  static constexpr bool kHasDirection = false;  // a direction filter cannot apply
  float pos[3];
  uint8_t rgbe[4];

  void store(const PhotonData& p) {  // the direction is dropped
    pos[0] = p.position.x, pos[1] = p.position.y, pos[2] = p.position.z;
    encode_rgbe(p.power, rgbe);
  }
  Vec3f position() const { return {pos[0], pos[1], pos[2]}; }
  Rgb load_power() const { return decode_rgbe(rgbe); }
  PhotonData load() const { return {position(), load_power(), {}}; }
};

static_assert(sizeof(Photon40) == 40 && sizeof(Photon28) == 28 && sizeof(Photon16) == 16);

// Not a record: JensenTree<PositionsSoA> keeps positions as three float
// arrays x[], y[], z[] in heap order, the axes in a side array (12 bytes a
// point, plus half a byte of axis). It holds no payload.
struct PositionsSoA {
  static constexpr bool kAxisInRecord = false;
  static constexpr bool kHasDirection = false;
};

}  // namespace pmlab
