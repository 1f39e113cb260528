#include "base/comm.h"

#include <gtest/gtest.h>

#include <map>

namespace pmlab {
namespace {

GetEnv env_of(std::map<std::string, std::string> vars) {
  return [vars = std::move(vars)](const char* name) -> const char* {
    auto it = vars.find(name);
    return it == vars.end() ? nullptr : it->second.c_str();
  };
}

TEST(Comm, LauncherFoundByItsVariables) {
  EXPECT_EQ(mpi_launcher_variable(env_of({})), "");
  EXPECT_EQ(mpi_launcher_variable(env_of({{"OMPI_COMM_WORLD_SIZE", "2"}})), "OMPI_COMM_WORLD_SIZE");
  EXPECT_EQ(mpi_launcher_variable(env_of({{"PMIX_RANK", "0"}})), "PMIX_RANK");
  EXPECT_EQ(mpi_launcher_variable(env_of({{"SLURM_PROCID", "3"}})), "SLURM_PROCID");
  // Set but empty is not a launcher's (a shell's `export VAR=`).
  EXPECT_FALSE(launched_by_mpi(env_of({{"SLURM_PROCID", ""}})));
  EXPECT_FALSE(launched_by_mpi(env_of({{"OMPI_MCA_btl", "self"}})));
}

TEST(Comm, OneProcessCollectivesReturnTheirInput) {
  SelfComm c;
  EXPECT_EQ(c.rank(), 0);
  EXPECT_EQ(c.size(), 1);
  EXPECT_FALSE(c.host().empty());
  const Bytes b = {1, 2, 3};
  EXPECT_EQ(c.all_to_all({b}), std::vector<Bytes>{b});
  EXPECT_EQ(c.all_gather(b), std::vector<Bytes>{b});
  EXPECT_EQ(c.broadcast(b, 0), b);
  EXPECT_EQ(c.gather(b, 0), std::vector<Bytes>{b});
  EXPECT_EQ(all_sum(c, std::vector<double>{0.5, 2}), (std::vector<double>{0.5, 2}));
  EXPECT_EQ(all_gather_value(c, 42), std::vector<int>{42});
  EXPECT_THROW(c.all_to_all({b, b}), std::logic_error);
  EXPECT_EQ(c.bytes_sent(), 0u);
}

TEST(Comm, OneProcessMessagesByTagInOrder) {
  SelfComm c;
  c.send(0, 1, {10});
  c.send(0, 2, {20});
  c.send(0, 1, {11});
  EXPECT_FALSE(c.poll(3));
  EXPECT_EQ(c.poll(1)->data, Bytes{10});
  EXPECT_EQ(c.wait(2).data, Bytes{20});
  EXPECT_EQ(c.poll(1)->data, Bytes{11});
  EXPECT_FALSE(c.poll(1));
  EXPECT_THROW(c.send(1, 1, {}), std::logic_error);
}

TEST(Comm, BytesRoundTrip) {
  struct P {
    float x;
    int id;
  };
  const std::vector<P> v = {{1.5f, 3}, {-2, 7}};
  const std::vector<P> back = from_bytes<P>(to_bytes(v));
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].x, -2);
  EXPECT_EQ(back[1].id, 7);
  EXPECT_TRUE(from_bytes<P>(Bytes{}).empty());
}

}  // namespace
}  // namespace pmlab
