#include "photon/query_routing.h"

#include <stdexcept>

#include "photon/query_answer.h"

namespace pmlab {

std::vector<Estimate> answer_distributed(Comm& comm, const PhotonMapSet& maps,
                                         const std::vector<int>& owner,
                                         const IrradianceEstimator& estimator,
                                         const PrecomputedIrradiance* precomputed,
                                         const std::vector<SurfaceQuery>& queries,
                                         QueryStats& stats, const char* label) {
  const size_t ranks = size_t(comm.size());
  if (owner.size() != maps.maps())
    throw std::invalid_argument("answer_distributed: an owner per map");
  std::vector<size_t> to(queries.size());
  std::vector<std::vector<SurfaceQuery>> out(ranks);
  for (size_t i = 0; i < queries.size(); ++i) {
    const uint32_t poly = queries[i].polygon;
    const int m = poly < maps.map_of_polygon().size() ? maps.map_of(poly) : -1;
    to[i] = m < 0 ? size_t(comm.rank()) : size_t(owner[size_t(m)]);
    out[to[i]].push_back(queries[i]);
  }
  std::vector<std::vector<SurfaceQuery>> in = all_to_all(comm, out);
  out.clear();

  // Everything asked of this rank, answered in one parallel loop.
  std::vector<SurfaceQuery> asked;
  for (const auto& from : in) asked.insert(asked.end(), from.begin(), from.end());
  const std::vector<Estimate> answers = answer_queries(estimator, precomputed, asked, stats, label);
  std::vector<std::vector<Estimate>> back(ranks);
  for (size_t r = 0, k = 0; r < ranks; ++r) {
    back[r].assign(answers.begin() + long(k), answers.begin() + long(k + in[r].size()));
    k += in[r].size();
  }
  std::vector<std::vector<Estimate>> got = all_to_all(comm, back);

  // Each owner answered in the order it was asked: this rank's order per owner.
  std::vector<Estimate> result(queries.size());
  std::vector<size_t> next(ranks, 0);
  for (size_t i = 0; i < queries.size(); ++i) result[i] = got[to[i]].at(next[to[i]]++);
  return result;
}

}  // namespace pmlab
