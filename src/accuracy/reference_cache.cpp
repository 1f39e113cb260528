#include "accuracy/reference_cache.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>

#include "accuracy/reference_file.h"
#include "base/cache_dir.h"
#include "base/cache_file.h"
#include "base/enum_names.h"
#include "base/error.h"
#include "base/fnv1a.h"
#include "photon/photon_file.h"
#include "scene/embree_scene.h"
#include "scene/scene.h"

namespace pmlab {

namespace {

constexpr const char* kKind = "reference";  // the first line's "# pmlab-reference"
constexpr size_t kFloatsPerValue = 6;       // value r, g, b, then se r, g, b

std::string exact(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// The loaded mesh and where it sits in the world (queries and cameras are in
// world coordinates).
std::string scene_part(const Mesh& mesh) {
  return "scene=" + scene_id(mesh);
}

std::string params_part(const ReferenceParams& params) {
  return "paths=" + std::to_string(params.paths) + " seed=" + std::to_string(params.seed) +
         " max_depth=" + std::to_string(params.max_depth) +
         " strategy=" + strategy_name(params.strategy);
}

// The key is the hash of the rest of the summary, which holds all the key
// material (or its hashes).
ReferenceKey make_key(const std::string& material, size_t count) {
  Fnv1a h;
  h.add_string(material);
  ReferenceKey key;
  key.hex = hex(h.value());
  key.summary = "key=" + key.hex + " " + material;
  key.count = count;
  return key;
}

// What this build's estimator computes for a fixed small problem (the
// furnace: three points and a 2 x 2 image, 16 paths each), so that a change
// to the code that changes the numbers changes every key, without relying on
// kReferenceCacheVersion being bumped; builds that agree share entries.
std::string estimator_part() {
  static const std::string part = [] {
    const Scene scene = load_scene("furnace:le=1,rho=0.5");
    const EmbreeScene embree(scene.mesh);
    const std::vector<SurfaceQuery> points = {{{-0.5f, 0.1f, 0.2f}, {1, 0, 0}, 0},
                                              {{0.2f, -0.5f, 0.3f}, {0, 1, 0}, 2},
                                              {{0.4f, 0.1f, 0.5f}, {0, 0, -1}, 5}};
    ReferenceParams params;
    params.paths = 16;
    Fnv1a h;
    for (const ReferenceResult& r :
         {reference_irradiance(scene.mesh, embree, points, params),
          reference_image(scene.mesh, embree, default_camera(scene), 2, 2, params)})
      for (size_t i = 0; i < r.value.size(); ++i)
        for (const Rgb& c : {r.value[i], r.se[i]})
          for (float v : {c.r, c.g, c.b}) h.add(double(v));
    return "estimator=" + hex(h.value());
  }();
  return part;
}

std::string version_part(const char* kind) {
  return "version=" + std::to_string(kReferenceCacheVersion) + " " + estimator_part() +
         " kind=" + kind;
}

std::string payload(const ReferenceResult& r) {
  std::string bytes;
  bytes.reserve(r.value.size() * kFloatsPerValue * 4);
  for (size_t i = 0; i < r.value.size(); ++i)
    for (float f : {r.value[i].r, r.value[i].g, r.value[i].b, r.se[i].r, r.se[i].g, r.se[i].b})
      bytes.append(reinterpret_cast<const char*>(&f), 4);  // little-endian host (photon_file.cpp)
  return bytes;
}

// The entry's figures and values, or why they are not what the key asks for
// (the container, its size and hash, are checked by read_cache_file).
std::optional<ReferenceResult> decode(CacheEntry& e, const ReferenceKey& key, std::string& why) {
  auto& f = e.figures;
  ReferenceResult r;
  uint64_t count = 0;
  char* end = nullptr;
  const double seconds = f.count("seconds") ? std::strtod(f["seconds"].c_str(), &end) : -1;
  if (!parse_u64(f["count"], count) || !parse_u64(f["rays"], r.stats.rays) ||
      !parse_u64(f["depth_capped"], r.stats.depth_capped) || !(seconds >= 0) || !end || *end != 0) {
    why = "unparsable figures line";
    return std::nullopt;
  }
  r.stats.seconds = seconds;
  const std::string& body = e.payload;
  if (count != key.count) {
    why =
        "it holds " + std::to_string(count) + " values, " + std::to_string(key.count) + " expected";
    return std::nullopt;
  }
  if (body.size() != count * kFloatsPerValue * 4) {
    why = "truncated or oversized: " + std::to_string(body.size()) + " payload bytes, " +
          std::to_string(count * kFloatsPerValue * 4) + " expected";
    return std::nullopt;
  }
  r.value.resize(count);
  r.se.resize(count);
  const char* p = body.data();
  for (size_t i = 0; i < count; ++i) {
    float v[kFloatsPerValue];
    std::memcpy(v, p + i * sizeof v, sizeof v);
    r.value[i] = Rgb(v[0], v[1], v[2]);
    r.se[i] = Rgb(v[3], v[4], v[5]);
  }
  return r;
}

}  // namespace

std::string default_reference_cache_dir() {
  return user_cache_dir("references");
}

ReferenceKey points_key(const Mesh& mesh, const std::vector<SurfaceQuery>& queries,
                        const std::vector<std::vector<std::string>>& rows,
                        const ReferenceParams& params) {
  Fnv1a q;
  q.add(uint64_t(queries.size()));
  for (const SurfaceQuery& s : queries) {
    for (float v : {s.position.x, s.position.y, s.position.z, s.normal.x, s.normal.y, s.normal.z})
      q.add(v);
    q.add(s.polygon);
  }
  q.add(uint64_t(rows.size()));
  for (const auto& row : rows) {
    q.add(uint64_t(row.size()));
    for (const std::string& field : row) q.add_string(field);
  }
  return make_key(version_part("points") + " " + scene_part(mesh) + " queries=" + hex(q.value()) +
                      " points=" + std::to_string(queries.size()) + " " + params_part(params),
                  queries.size());
}

ReferenceKey image_key(const Mesh& mesh, const Camera& camera, int width, int height,
                       const ReferenceParams& params) {
  auto vec = [](const Vec3d& v) { return exact(v.x) + "," + exact(v.y) + "," + exact(v.z); };
  const std::string cam = "eye=" + vec(camera.eye) + ";look=" + vec(camera.look) +
                          ";up=" + vec(camera.up) + ";fov=" + exact(camera.fov_deg);
  return make_key(version_part("image") + " " + scene_part(mesh) + " camera=" + cam +
                      " width=" + std::to_string(width) + " height=" + std::to_string(height) +
                      " " + params_part(params),
                  size_t(width) * size_t(height));
}

const char* cache_status_name(CacheStatus status) {
  static const EnumName<CacheStatus> names[] = {{CacheStatus::off, "off"},
                                                {CacheStatus::hit, "hit"},
                                                {CacheStatus::miss, "miss"},
                                                {CacheStatus::stale, "stale"}};
  return enum_name(names, status);
}

std::string ReferenceCache::path(const ReferenceKey& key) const {
  if (!enabled()) return "";
  return (std::filesystem::path(dir_) / (key.hex + ".ref")).string();
}

std::optional<ReferenceResult> ReferenceCache::load(const ReferenceKey& key,
                                                    CacheStatus& status) const {
  status = CacheStatus::off;
  if (!enabled()) return std::nullopt;
  const std::string file = path(key);
  CacheFileState state;
  std::string why;
  std::optional<CacheEntry> entry = read_cache_file(file, kKind, key.summary, state, why);
  if (state == CacheFileState::not_a_file) throw InputError(file + ": " + why);
  if (state == CacheFileState::missing) {
    status = CacheStatus::miss;
    return std::nullopt;
  }
  std::optional<ReferenceResult> r;
  if (entry) r = decode(*entry, key, why);
  if (r) {
    status = CacheStatus::hit;
    return r;
  }
  status = CacheStatus::stale;
  std::cerr << "reference cache " << file << " is for another scene/parameters: recomputing ("
            << why << ")\n";
  return std::nullopt;
}

void ReferenceCache::store(const ReferenceKey& key, const ReferenceResult& result) const {
  if (!enabled()) return;
  try {
    write_cache_file(path(key), kKind, key.summary,
                     {{"count", std::to_string(result.value.size())},
                      {"rays", std::to_string(result.stats.rays)},
                      {"depth_capped", std::to_string(result.stats.depth_capped)},
                      {"seconds", exact(result.stats.seconds)}},
                     payload(result));
  } catch (const std::exception& e) {
    std::cerr << "reference cache: not stored (" << e.what() << ")\n";
  }
}

}  // namespace pmlab
