// The neighbours CSV that pmlab knn writes: rows sorted by distance, then id,
// distances in the shortest form that reads back exactly.
#include <gtest/gtest.h>

#include <sstream>

#include "base/csv.h"
#include "indexes/neighbours_csv.h"
#include "test_util.h"

namespace pmlab {
namespace {

using test::write_file;

TEST(NeighboursCsv, SortedByDistanceThenId) {
  std::vector<std::vector<Neighbor>> answers = {
      {{7, 0.5f}, {3, 0.25f}, {9, 0.25f}, {1, 2.0f}},
      {},
      {{0, 1e-10f}},
  };
  std::ostringstream os;
  write_neighbours_csv(os, answers);
  EXPECT_EQ(os.str(),
            "query,rank,id,dist2\n"
            "0,0,3,0.25\n"
            "0,1,9,0.25\n"
            "0,2,7,0.5\n"
            "0,3,1,2\n"
            "2,0,0,1e-10\n");
  // Distances read back to the same float.
  std::ostringstream precise;
  write_neighbours_csv(precise, {{{0, 0.1f}, {1, 1.0f / 3}}});
  std::string path = write_file("points/neighbours.csv", precise.str());
  CsvReader csv(path);
  ASSERT_TRUE(csv.next());
  EXPECT_EQ(float(csv.number(csv.column("dist2"))), 0.1f);
  ASSERT_TRUE(csv.next());
  EXPECT_EQ(float(csv.number(csv.column("dist2"))), 1.0f / 3);
}

}  // namespace
}  // namespace pmlab
