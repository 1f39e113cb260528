#include "indexes/registry.h"

#include <algorithm>

#include "base/error.h"

namespace pmlab {

// Each defined in indexes/<name>.cpp.
std::unique_ptr<PointIndex> make_brute(SpecReader& params);
std::unique_ptr<PointIndex> make_jensen(SpecReader& params);
std::unique_ptr<PointIndex> make_bucketkd(SpecReader& params);
std::unique_ptr<PointIndex> make_nanoflann(SpecReader& params);
std::unique_ptr<PointIndex> make_flann_single(SpecReader& params);
std::unique_ptr<PointIndex> make_flann_kdtree(SpecReader& params);
std::unique_ptr<PointIndex> make_embree_points(SpecReader& params);
std::unique_ptr<PointIndex> make_ann(SpecReader& params);
std::unique_ptr<PointIndex> make_cgal(SpecReader& params);
std::unique_ptr<PointIndex> make_rtree(SpecReader& params);
std::unique_ptr<PointIndex> make_grid(SpecReader& params);
std::unique_ptr<PointIndex> make_plugin(SpecReader& params);

const std::vector<IndexBackend>& index_backends() {
  static const std::vector<IndexBackend> backends = {
      {"brute", "every distance: the oracle", make_brute},
      {"jensen", "Jensen's left-balanced kd-tree as an implicit heap (exact)", make_jensen},
      {"bucketkd", "kd-tree of leaf buckets, SIMD distances, selection without a heap (exact)",
       make_bucketkd},
      {"nanoflann", "nanoflann KDTreeSingleIndexAdaptor, no copy of the points (exact)",
       make_nanoflann},
      {"flann-single", "FLANN KDTreeSingleIndex (exact)", make_flann_single},
      {"flann-kdtree", "FLANN randomized kd-trees (approximate, not deterministic)",
       make_flann_kdtree},
#ifndef PMLAB_NO_EMBREE  // pmlab-cache-kernel: built without Embree for valgrind
      {"embree", "Embree 3 BVH over the points, rtcPointQuery (exact)", make_embree_points},
#endif
      {"ann", "ANN kd- or bd-tree; eps > 0 approximate; searches serialized (global state)",
       make_ann},
      {"cgal", "CGAL Kd_tree, Orthogonal_k_neighbor_search; eps > 0 approximate", make_cgal},
      {"rtree", "Boost.Geometry R-tree, packed or inserted (exact)", make_rtree},
      {"grid", "uniform grid, k-NN by rings of cells with an exact stop (exact)", make_grid},
      {"plugin", "a back end you build as a shared library: plugin:path=/abs/x.so[,key=value...]",
       make_plugin, /*needs_params=*/true},
  };
  return backends;
}

namespace {

const IndexBackend& find_backend(const std::string& name, const std::string& text) {
  std::string names;
  for (const IndexBackend& b : index_backends()) {
    if (b.name == name) return b;
    names += (names.empty() ? "" : ", ") + b.name;
  }
  throw UsageError("index '" + text + "': unknown back end '" + name + "' (known: " + names + ")");
}

}  // namespace

std::unique_ptr<PointIndex> make_index(const std::string& text) {
  Spec spec = parse_spec(text);
  const IndexBackend& backend = find_backend(spec.name, text);
  SpecReader reader(spec);
  std::unique_ptr<PointIndex> index = backend.make(reader);
  index->set_query_params(reader);
  reader.finish();
  return index;
}

BackendDescription describe_backend(const std::string& text) {
  Spec spec = parse_spec(text);
  const IndexBackend& backend = find_backend(spec.name, text);
  SpecReader given(spec);
  std::unique_ptr<PointIndex> index = backend.make(given);
  const std::vector<SpecParam> build = given.asked();
  index->set_query_params(given);
  given.finish();  // the spec is checked as make_index checks it
  SpecReader query(parse_spec(spec.name));
  index->set_query_params(query);
  return {backend.name,        backend.summary, index->library(), index->exact(),
          index->concurrent(), build,           query.asked()};
}

std::string index_libraries() {
  std::vector<std::string> seen;
  for (const IndexBackend& b : index_backends()) {
    if (b.needs_params) continue;  // a plugin's library is its own spec's
    const std::string library = make_index(b.name)->library();
    if (library != "pmlab" && std::find(seen.begin(), seen.end(), library) == seen.end())
      seen.push_back(library);
  }
  std::string all;
  for (const std::string& l : seen) all += (all.empty() ? "" : "; ") + l;
  return all;
}

void set_query_params(PointIndex& index, const std::string& text) {
  Spec spec = parse_spec(text);
  if (spec.name != index.name())
    throw UsageError("query parameters '" + text + "' are for " + spec.name + ", not " +
                     index.name());
  SpecReader reader(spec);
  index.set_query_params(reader);
  reader.finish();
}

}  // namespace pmlab
