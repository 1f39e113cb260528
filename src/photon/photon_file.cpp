#include "photon/photon_file.h"

#include <cmath>
#include <cstddef>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "base/atomic_file.h"
#include "base/error.h"
#include "base/fnv1a.h"

namespace pmlab {

// Records are written as the Photon struct is in memory.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "photon files assume a little-endian host");
static_assert(sizeof(Photon) == 40 && offsetof(Photon, power) == 12 &&
                  offsetof(Photon, direction) == 24 && offsetof(Photon, polygon) == 36,
              "record layout 1");

namespace {

constexpr char kMagic[4] = {'P', 'M', 'P', 'H'};

// The header, field by field at fixed offsets (little-endian host).
class Header {
 public:
  unsigned char bytes[kPhotonFileHeaderBytes] = {};

  template <typename T>
  void put(size_t offset, T v) {
    std::memcpy(bytes + offset, &v, sizeof v);
  }
  template <typename T>
  T get(size_t offset) const {
    T v;
    std::memcpy(&v, bytes + offset, sizeof v);
    return v;
  }
};

// Field offsets, as documented in photon_file.h.
enum Offset : size_t {
  kVersion = 4,
  kSceneHash = 8,
  kSeed = 16,
  kMap = 24,
  kMaxDepth = 28,
  kBatch = 32,
  kRequested = 40,
  kStored = 48,
  kEmitted = 56,
  kRays = 64,
  kDepthCapped = 72,
  kEscaped = 80,
  kEmittedPower = 88,
  kSeconds = 104,
  kRecordSize = 112,
  kLayout = 116,
};

bool finite(const Vec3f& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

bool finite_non_negative(const Rgb& c) {
  for (float v : {c.r, c.g, c.b})
    if (!(std::isfinite(v) && v >= 0)) return false;
  return true;
}

// A record's numbers, for messages.
std::string fields(const Photon& p) {
  std::ostringstream s;
  s << "position " << p.position.x << "," << p.position.y << "," << p.position.z << ", power "
    << p.power.r << "," << p.power.g << "," << p.power.b << ", direction " << p.direction.x << ","
    << p.direction.y << "," << p.direction.z;
  return s.str();
}

}  // namespace

uint64_t scene_hash(const Mesh& mesh) {
  Fnv1a h;
  h.add(mesh.positions.data(), mesh.positions.size() * sizeof(Vec3f));
  h.add(mesh.indices.data(), mesh.indices.size() * sizeof(uint32_t));
  for (const Polygon& p : mesh.polygons) {
    h.add(p.first), h.add(p.count), h.add(p.material), h.add(p.group);
  }
  for (const Material& m : mesh.materials) {
    for (float v : {m.albedo.r, m.albedo.g, m.albedo.b}) h.add(v);
    for (float v : {m.emission.r, m.emission.g, m.emission.b}) h.add(v);
  }
  return h.value();
}

void write_photon_file(std::ostream& out, const Mesh& mesh, const TraceParams& params,
                       const TraceResult& result) {
  const TraceStats& s = result.stats;
  Header h;
  std::memcpy(h.bytes, kMagic, 4);
  h.put<uint32_t>(kVersion, kPhotonFileVersion);
  h.put<uint64_t>(kSceneHash, scene_hash(mesh));
  h.put<uint64_t>(kSeed, params.seed);
  h.put<uint32_t>(kMap, params.map == MapKind::global ? 1 : 0);
  h.put<int32_t>(kMaxDepth, params.max_depth);
  h.put<uint32_t>(kBatch, params.batch);
  h.put<uint64_t>(kRequested, params.photons);
  h.put<uint64_t>(kStored, result.photons.size());
  h.put<uint64_t>(kEmitted, s.emitted);
  h.put<uint64_t>(kRays, s.rays);
  h.put<uint64_t>(kDepthCapped, s.depth_capped);
  h.put<uint64_t>(kEscaped, s.escaped);
  h.put<float>(kEmittedPower, s.emitted_power.r);
  h.put<float>(kEmittedPower + 4, s.emitted_power.g);
  h.put<float>(kEmittedPower + 8, s.emitted_power.b);
  h.put<double>(kSeconds, s.seconds);
  h.put<uint32_t>(kRecordSize, uint32_t(sizeof(Photon)));
  h.put<uint32_t>(kLayout, kPhotonRecordLayout);

  out.write(reinterpret_cast<const char*>(h.bytes), sizeof h.bytes);
  out.write(reinterpret_cast<const char*>(result.photons.data()),
            std::streamsize(result.photons.size() * sizeof(Photon)));
}

void write_photon_file(const std::string& path, const Mesh& mesh, const TraceParams& params,
                       const TraceResult& result) {
  AtomicFile file(path);
  write_photon_file(file.stream(), mesh, params, result);
  file.commit();
}

TraceResult read_photon_file(const std::string& path, const Mesh& mesh, TraceParams* params_out) {
  auto fail = [&](const std::string& what) { return InputError(path + ": " + what); };
  std::ifstream in(path, std::ios::binary);
  if (!in) throw fail("cannot open the photon file");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0);
  Header h;
  if (size < 4 || !in.read(reinterpret_cast<char*>(h.bytes), 4) ||
      std::memcmp(h.bytes, kMagic, 4) != 0)
    throw fail("not a photon file (no PMPH magic)");
  if (size < std::streamoff(kPhotonFileHeaderBytes) ||
      !in.read(reinterpret_cast<char*>(h.bytes) + 4, kPhotonFileHeaderBytes - 4))
    throw fail("truncated photon file header (" + std::to_string(size) + " bytes)");

  const uint32_t version = h.get<uint32_t>(kVersion);
  if (version != kPhotonFileVersion)
    throw fail("photon file format version " + std::to_string(version) + ", this pmlab reads " +
               std::to_string(kPhotonFileVersion));
  if (h.get<uint64_t>(kSceneHash) != scene_hash(mesh))
    throw fail(
        "photon file of another scene (the scene hash differs: another scene, or other "
        "--weld, --emitter or --albedo-scale options)");
  const uint32_t record_size = h.get<uint32_t>(kRecordSize), layout = h.get<uint32_t>(kLayout);
  if (record_size != sizeof(Photon) || layout != kPhotonRecordLayout)
    throw fail("unknown photon record layout " + std::to_string(layout) + " of " +
               std::to_string(record_size) + " bytes (this pmlab reads layout " +
               std::to_string(kPhotonRecordLayout) + " of " + std::to_string(sizeof(Photon)) +
               " bytes)");

  TraceParams params;
  params.seed = h.get<uint64_t>(kSeed);
  const uint32_t map = h.get<uint32_t>(kMap);
  params.max_depth = h.get<int32_t>(kMaxDepth);
  params.batch = h.get<uint32_t>(kBatch);
  params.photons = size_t(h.get<uint64_t>(kRequested));
  if (map > 1 || params.max_depth < 0 || params.batch == 0 || params.photons == 0)
    throw fail("corrupt photon file header (map " + std::to_string(map) + ", max_depth " +
               std::to_string(params.max_depth) + ", batch " + std::to_string(params.batch) +
               ", photons " + std::to_string(params.photons) + ")");
  params.map = map == 1 ? MapKind::global : MapKind::indirect;

  TraceResult result;
  TraceStats& s = result.stats;
  s.stored = h.get<uint64_t>(kStored);
  s.emitted = h.get<uint64_t>(kEmitted);
  s.rays = h.get<uint64_t>(kRays);
  s.depth_capped = h.get<uint64_t>(kDepthCapped);
  s.escaped = h.get<uint64_t>(kEscaped);
  s.emitted_power = Rgb(h.get<float>(kEmittedPower), h.get<float>(kEmittedPower + 4),
                        h.get<float>(kEmittedPower + 8));
  s.seconds = h.get<double>(kSeconds);

  const uint64_t body = uint64_t(size) - kPhotonFileHeaderBytes;
  if (body / sizeof(Photon) != s.stored || body % sizeof(Photon) != 0)
    throw fail(std::string(body / sizeof(Photon) < s.stored ? "truncated" : "oversized") +
               " photon file: the header says " + std::to_string(s.stored) +
               " photons, the file holds " + std::to_string(body / sizeof(Photon)) + " (" +
               std::to_string(size) + " bytes)");
  if (s.stored > 0 && s.emitted == 0) throw fail("corrupt photon file header (emitted 0)");
  if (!finite_non_negative(s.emitted_power) || !(std::isfinite(s.seconds) && s.seconds >= 0)) {
    std::ostringstream m;
    m << "corrupt photon file header (emitted power " << s.emitted_power.r << ","
      << s.emitted_power.g << "," << s.emitted_power.b << ", tracing time " << s.seconds << " s)";
    throw fail(m.str());
  }

  result.photons.resize(size_t(s.stored));
  if (!in.read(reinterpret_cast<char*>(result.photons.data()), std::streamsize(body)))
    throw fail("read error");
  double sum[3] = {0, 0, 0};
  for (size_t i = 0; i < result.photons.size(); ++i) {
    const Photon& p = result.photons[i];
    if (p.polygon >= mesh.polygon_count())
      throw fail("photon " + std::to_string(i) + ": polygon id " + std::to_string(p.polygon) +
                 " out of range (the scene has " + std::to_string(mesh.polygon_count()) +
                 " polygons)");
    // A NaN would poison every estimate near it, silently: the tracer writes none.
    const char* bad = !finite(p.position)             ? "position is not finite"
                      : !finite(p.direction)          ? "direction is not finite"
                      : !finite_non_negative(p.power) ? "power is not a finite value >= 0"
                                                      : nullptr;
    if (bad)
      throw fail("photon " + std::to_string(i) + ": " + bad + " (" + fields(p) +
                 "): a corrupt photon file");
    sum[0] += p.power.r, sum[1] += p.power.g, sum[2] += p.power.b;
  }
  s.stored_power = Rgb(float(sum[0]), float(sum[1]), float(sum[2]));
  if (params_out) *params_out = params;
  return result;
}

}  // namespace pmlab
