#include "study/ground_truth.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <limits>
#include <optional>
#include <stdexcept>

#include "base/cache_dir.h"
#include "base/cache_file.h"
#include "base/error.h"
#include "base/fnv1a.h"
#include "base/points_csv.h"

namespace pmlab {

namespace {

constexpr const char* kKind = "ground-truth";  // the first line's "# pmlab-ground-truth"
static_assert(sizeof(Vec3f) == 12, "points are hashed as packed float triples");

// (dist2, id) order: ties at equal distance go to the lower id.
bool before(const Neighbor& a, const Neighbor& b) {
  return a.dist2 < b.dist2 || (a.dist2 == b.dist2 && a.id < b.id);
}

size_t map_index(const TruthRequest& r, size_t q) {
  return r.map_of.empty() ? 0 : r.map_of[q];
}

// The k nearest by (dist2, id) within r2max, ascending. Points are scanned in
// id order, so a candidate at the heap's top distance never displaces it (the
// top's id is lower): a strict < suffices.
void nearest(const PointSpan& points, const Vec3f& q, size_t k, float r2max,
             std::vector<Neighbor>& heap) {
  heap.clear();
  k = std::min(k, points.size);
  if (k == 0) return;
  heap.reserve(k);
  for (size_t i = 0; i < points.size; ++i) {
    const float d2 = length_squared(points.data[i] - q);  // as brute computes it
    if (!(d2 <= r2max)) continue;                         // NaN never counts
    if (heap.size() < k) {
      heap.push_back({uint32_t(i), d2});
      std::push_heap(heap.begin(), heap.end(), before);
    } else if (d2 < heap.front().dist2) {
      std::pop_heap(heap.begin(), heap.end(), before);
      heap.back() = {uint32_t(i), d2};
      std::push_heap(heap.begin(), heap.end(), before);
    }
  }
  std::sort_heap(heap.begin(), heap.end(), before);
}

void check_request(const TruthRequest& r) {
  if (r.maps.empty() || !r.queries || r.k == 0 ||
      (!r.map_of.empty() && r.map_of.size() != r.queries->size()))
    throw std::logic_error("ground_truth: malformed request");
  for (uint32_t m : r.map_of)
    if (m >= r.maps.size()) throw std::logic_error("ground_truth: a query's map is out of range");
}

// What this build computes on a fixed small problem (duplicates and ties
// included), so that a change of the code that changes the truth changes
// every key, whether or not the version is bumped.
std::string code_part() {
  static const std::string part = [] {
    std::vector<Vec3f> points = random_points(61, 5);
    for (int i = 0; i < 3; ++i) points.push_back(points[size_t(i)]);  // duplicates: ties
    const std::vector<Vec3f> queries = random_points(7, 6);
    TruthRequest r;
    r.maps = {{points.data(), points.size()}};
    r.queries = &queries;
    r.k = 9;
    r.r2max = 0.2f;
    Fnv1a h;
    for (const auto& answer : compute_ground_truth(r))
      for (const Neighbor& n : answer) h.add(n.id), h.add(n.dist2);
    return "code=" + hex(h.value());
  }();
  return part;
}

struct Key {
  std::string hex, summary;
};

Key make_key(const TruthRequest& r) {
  Fnv1a points;
  size_t n = 0;
  points.add(uint64_t(r.maps.size()));
  for (const PointSpan& m : r.maps) {
    points.add(uint64_t(m.size));
    points.add(m.data, m.size * sizeof(Vec3f));
    n += m.size;
  }
  Fnv1a queries;
  queries.add(uint64_t(r.queries->size()));
  queries.add(r.queries->data(), r.queries->size() * sizeof(Vec3f));
  Fnv1a assign;
  assign.add(uint64_t(r.map_of.size()));
  assign.add(r.map_of.data(), r.map_of.size() * sizeof(uint32_t));
  char radius[48];
  std::snprintf(radius, sizeof radius, "%a", double(r.r2max));
  const std::string material = "version=" + std::to_string(kGroundTruthCacheVersion) + " " +
                               code_part() + " maps=" + std::to_string(r.maps.size()) +
                               " points=" + hex(points.value()) + " n=" + std::to_string(n) +
                               " queries=" + hex(queries.value()) +
                               " q=" + std::to_string(r.queries->size()) +
                               " map_of=" + hex(assign.value()) + " r2max=" + radius;
  Fnv1a h;
  h.add_string(material);
  return {hex(h.value()), "key=" + hex(h.value()) + " " + material};
}

template <class T>
void put(std::string& bytes, T v) {
  bytes.append(reinterpret_cast<const char*>(&v),
               sizeof v);  // little-endian host (photon_file.cpp)
}

template <class T>
T get(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// Per query: u32 count, then count x (u32 id, f32 dist2).
std::string payload(const std::vector<std::vector<Neighbor>>& answers) {
  std::string bytes;
  for (const auto& a : answers) {
    put(bytes, uint32_t(a.size()));
    for (const Neighbor& n : a) put(bytes, n.id), put(bytes, n.dist2);
  }
  return bytes;
}

struct Entry {
  size_t k = 0;
  std::vector<std::vector<Neighbor>> answers;
};

// The entry's figures and answers, or why they are not a valid truth for
// this request (the container, its size and hash, are checked by
// read_cache_file).
std::optional<Entry> decode(CacheEntry& c, const TruthRequest& r, std::string& why) {
  auto& f = c.figures;
  uint64_t k = 0, queries = 0;
  if (!parse_u64(f["k"], k) || k == 0 || !parse_u64(f["queries"], queries)) {
    why = "unparsable figures line";
    return std::nullopt;
  }
  const std::string& body = c.payload;
  if (queries != r.queries->size()) {
    why = "it holds " + std::to_string(queries) + " queries, " + std::to_string(r.queries->size()) +
          " expected";
    return std::nullopt;
  }
  // The hash matched; the structure is checked all the same, so that an
  // entry written by a faulty build cannot index out of range.
  Entry e;
  e.k = size_t(k);
  e.answers.resize(queries);
  size_t at = 0;
  for (size_t q = 0; q < queries; ++q) {
    const PointSpan& map = r.maps[map_index(r, q)];
    if (body.size() - at < 4) {
      why = "truncated payload";
      return std::nullopt;
    }
    const uint32_t count = get<uint32_t>(body.data() + at);
    at += 4;
    if (count > std::min(e.k, map.size) || (body.size() - at) / 8 < count) {
      why = "query " + std::to_string(q) + " holds " + std::to_string(count) + " neighbours";
      return std::nullopt;
    }
    std::vector<Neighbor>& a = e.answers[q];
    a.resize(count);
    for (uint32_t i = 0; i < count; ++i, at += 8) {
      a[i] = {get<uint32_t>(body.data() + at), get<float>(body.data() + at + 4)};
      if (a[i].id >= map.size || !(a[i].dist2 <= r.r2max) || (i > 0 && !before(a[i - 1], a[i]))) {
        why = "query " + std::to_string(q) + ": neighbour " + std::to_string(i) +
              " is out of range or order";
        return std::nullopt;
      }
    }
  }
  if (at != body.size()) {
    why = "trailing payload bytes";
    return std::nullopt;
  }
  return e;
}

void store(const std::string& path, const Key& key, size_t k,
           const std::vector<std::vector<Neighbor>>& answers) {
  try {
    write_cache_file(path, kKind, key.summary,
                     {{"k", std::to_string(k)}, {"queries", std::to_string(answers.size())}},
                     payload(answers));
  } catch (const std::exception& e) {
    std::cerr << "ground-truth cache: not stored (" << e.what() << ")\n";
  }
}

}  // namespace

std::string default_ground_truth_cache_dir() {
  return user_cache_dir("ground-truth");
}

std::vector<std::vector<Neighbor>> compute_ground_truth(const TruthRequest& r) {
  check_request(r);
  std::vector<std::vector<Neighbor>> answers(r.queries->size());
  tbb::parallel_for(size_t(0), answers.size(), [&](size_t q) {
    nearest(r.maps[map_index(r, q)], (*r.queries)[q], r.k, r.r2max, answers[q]);
  });
  return answers;
}

GroundTruth ground_truth(const TruthRequest& r, const std::string& cache_dir) {
  check_request(r);
  GroundTruth t;
  if (cache_dir.empty()) {
    t.answers = compute_ground_truth(r);
    t.cached_k = r.k;
    return t;
  }
  const Key key = make_key(r);
  t.path = (std::filesystem::path(cache_dir) / (key.hex + ".gt")).string();
  CacheFileState state;
  std::string why;
  std::optional<CacheEntry> entry = read_cache_file(t.path, kKind, key.summary, state, why);
  if (state == CacheFileState::not_a_file) throw InputError(t.path + ": " + why);
  t.status = CacheStatus::miss;
  if (state != CacheFileState::missing) {
    std::optional<Entry> e;
    if (entry) e = decode(*entry, r, why);
    if (e && e->k >= r.k) {
      t.status = CacheStatus::hit;
      t.cached_k = e->k;
      t.answers = std::move(e->answers);
      for (auto& a : t.answers)
        if (a.size() > r.k) a.resize(r.k);  // the prefix: (dist2, id) order
      return t;
    }
    if (e) {
      std::cerr << "ground-truth cache " << t.path << " holds k = " << e->k
                << ": computing k = " << r.k << "\n";
    } else {
      t.status = CacheStatus::stale;
      std::cerr << "ground-truth cache " << t.path << " does not match: recomputing (" << why
                << ")\n";
    }
  }
  t.answers = compute_ground_truth(r);
  t.cached_k = r.k;
  store(t.path, key, r.k, t.answers);
  return t;
}

}  // namespace pmlab
