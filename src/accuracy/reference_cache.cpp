#include "accuracy/reference_cache.h"

#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <sstream>

#include "accuracy/reference_file.h"
#include "base/atomic_file.h"
#include "base/cache_dir.h"
#include "base/enum_names.h"
#include "base/error.h"
#include "base/fnv1a.h"
#include "photon/photon_file.h"
#include "scene/embree_scene.h"
#include "scene/scene.h"

namespace pmlab {

namespace {

constexpr const char* kMagicLine = "# pmlab-reference ";
constexpr size_t kFloatsPerValue = 6;  // value r, g, b, then se r, g, b

std::string hex(uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, v);
  return buf;
}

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

uint64_t payload_hash(const std::string& bytes) {
  Fnv1a h;
  h.add(bytes.data(), bytes.size());
  return h.value();
}

// "name=value" fields of a line after "# ".
std::map<std::string, std::string> fields(const std::string& line) {
  std::map<std::string, std::string> out;
  std::istringstream s(line.substr(line.rfind('#', 0) == 0 ? 1 : 0));
  std::string word;
  while (s >> word) {
    size_t eq = word.find('=');
    if (eq != std::string::npos) out[word.substr(0, eq)] = word.substr(eq + 1);
  }
  return out;
}

bool parse_u64(const std::string& text, uint64_t& v) {
  if (text.empty() || text[0] == '-') return false;
  char* end = nullptr;
  errno = 0;
  v = std::strtoull(text.c_str(), &end, 10);
  return errno == 0 && *end == 0;
}

// The entry parsed from the file's bytes, or the reason it is not valid.
std::optional<ReferenceResult> parse(const std::string& data, const ReferenceKey& key,
                                     std::string& why) {
  const size_t eol1 = data.find('\n');
  if (eol1 == std::string::npos || data.compare(0, eol1, kMagicLine + key.summary) != 0) {
    why = eol1 == std::string::npos || data.rfind(kMagicLine, 0) != 0 ? "not a reference cache file"
                                                                      : "its key line differs";
    return std::nullopt;
  }
  const size_t eol2 = data.find('\n', eol1 + 1);
  if (eol2 == std::string::npos) {
    why = "truncated header";
    return std::nullopt;
  }
  auto f = fields(data.substr(eol1 + 1, eol2 - eol1 - 1));
  ReferenceResult r;
  uint64_t count = 0, bytes = 0;
  char* end = nullptr;
  const double seconds = f.count("seconds") ? std::strtod(f["seconds"].c_str(), &end) : -1;
  if (!parse_u64(f["count"], count) || !parse_u64(f["rays"], r.stats.rays) ||
      !parse_u64(f["depth_capped"], r.stats.depth_capped) ||
      !parse_u64(f["payload_bytes"], bytes) || !(seconds >= 0) || !end || *end != 0) {
    why = "unparsable figures line";
    return std::nullopt;
  }
  r.stats.seconds = seconds;
  const std::string body = data.substr(eol2 + 1);
  if (count != key.count) {
    why =
        "it holds " + std::to_string(count) + " values, " + std::to_string(key.count) + " expected";
    return std::nullopt;
  }
  if (bytes != count * kFloatsPerValue * 4 || body.size() != bytes) {
    why = "truncated or oversized: " + std::to_string(body.size()) + " payload bytes, " +
          std::to_string(count * kFloatsPerValue * 4) + " expected";
    return std::nullopt;
  }
  if (f["payload_fnv"] != hex(payload_hash(body))) {
    why = "the payload's hash differs (tampered with?)";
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
  // A directory opens as a stream, and reading it throws libstdc++'s
  // "basic_filebuf::underflow" message: say what is at the path instead.
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(file, ec);
  if (std::filesystem::exists(st) && !std::filesystem::is_regular_file(st))
    throw InputError(file + ": the reference cache entry is " +
                     (std::filesystem::is_directory(st) ? "a directory" : "not a regular file") +
                     ", not a file (remove it, or run with --no-cache or another --cache-dir)");
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    status = CacheStatus::miss;
    return std::nullopt;
  }
  std::string data;
  std::string why = "read error";
  try {
    data.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  } catch (const std::exception&) {
    in.setstate(std::ios::badbit);  // as a failed read
  }
  std::optional<ReferenceResult> r;
  if (!in.bad()) r = parse(data, key, why);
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
    std::error_code ec;
    std::filesystem::create_directories(dir_, ec);  // AtomicFile reports a failure
    const std::string body = payload(result);
    AtomicFile file(path(key));
    file.stream() << kMagicLine << key.summary << "\n# count=" << result.value.size()
                  << " rays=" << result.stats.rays << " depth_capped=" << result.stats.depth_capped
                  << " seconds=" << exact(result.stats.seconds) << " payload_bytes=" << body.size()
                  << " payload_fnv=" << hex(payload_hash(body)) << "\n";
    file.stream().write(body.data(), std::streamsize(body.size()));
    file.commit();
  } catch (const std::exception& e) {
    std::cerr << "reference cache: not stored (" << e.what() << ")\n";
  }
}

}  // namespace pmlab
