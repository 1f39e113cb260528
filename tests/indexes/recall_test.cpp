// indexes/recall.h: the share of the true neighbours found, ties at the
// k-th distance counted whichever point a back end returns, the tolerance
// for distances computed another way, the cap at 1, an empty truth, and the
// mean over queries.
#include "indexes/recall.h"

#include <gtest/gtest.h>

namespace pmlab {
namespace {

std::vector<Neighbor> answer(std::vector<float> dist2) {
  std::vector<Neighbor> a;
  for (size_t i = 0; i < dist2.size(); ++i) a.push_back({uint32_t(i), dist2[i]});
  return a;
}

TEST(Recall, ShareOfTheTrueNeighboursFound) {
  const std::vector<Neighbor> truth = answer({1, 2, 3, 4});
  EXPECT_EQ(recall(truth, truth), 1);
  EXPECT_EQ(recall(answer({1, 2, 5, 6}), truth), 0.5);
  EXPECT_EQ(recall(answer({}), truth), 0);
  EXPECT_EQ(recall(answer({9, 9, 9, 9}), truth), 0);
  EXPECT_EQ(recall(answer({4, 1}), truth), 0.5);  // in any order
}

TEST(Recall, TiesAtTheKthDistanceCount) {
  const std::vector<Neighbor> truth = {{0, 1}, {1, 2}, {2, 3}};
  // Another point at the k-th distance: as good an answer.
  EXPECT_EQ(recall({{0, 1}, {1, 2}, {7, 3}}, truth), 1);
  // Within the tolerance of the k-th distance (another code path's rounding).
  const float near = 3 * (1 + 0.5f * kTieTolerance), far = 3 * (1 + 4 * kTieTolerance);
  ASSERT_GT(near, 3.0f);
  EXPECT_EQ(recall({{0, 1}, {1, 2}, {7, near}}, truth), 1);
  EXPECT_NEAR(recall({{0, 1}, {1, 2}, {7, far}}, truth), 2.0 / 3, 1e-15);
  // More answers within the bound than true neighbours: capped at 1.
  EXPECT_EQ(recall(answer({1, 1, 1, 1, 1}), truth), 1);
}

TEST(Recall, NoTrueNeighbourScoresOne) {
  EXPECT_EQ(recall(answer({}), answer({})), 1);
  EXPECT_EQ(recall(answer({1}), answer({})), 1);
}

TEST(Recall, MeanOverTheQueries) {
  const std::vector<std::vector<Neighbor>> truth = {answer({1, 2}), answer({}), answer({1, 2})};
  const std::vector<std::vector<Neighbor>> found = {answer({1, 2}), answer({}), answer({1, 7})};
  EXPECT_EQ(mean_recall(found, truth), (1 + 1 + 0.5) / 3);
}

}  // namespace
}  // namespace pmlab
