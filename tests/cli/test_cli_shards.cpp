// Sharded synthesis as a user runs it: `synth --shard I/N` twice and `synth --merge` write the very synth.views of
// one `synth` run, and so does `mpirun -np 2 sppnet synth` (skipped, saying why, where MPI was not built or mpirun
// is missing). Bad shards are bad input.
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "apps/mpi_launch.h"
#include "tests/cli/synth_workspace.h"

namespace sppnet::test {
namespace {

namespace fs = std::filesystem;

class CliShards : public SynthWorkspace {};

TEST_F(CliShards, ShardsAndAMergeWriteTheOneProcessViews) {
  for (const char* shard : {"1/2", "0/2"}) {
    const RunResult r = sppnet("synth " + q("sharded") + kSynth + " --shard " + shard);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("written: " + dir.file(std::string("sharded/synth-shard-") + shard[0] + "-of-2.views")),
              std::string::npos)
        << r.output;
  }
  EXPECT_FALSE(fs::exists(dir.file("sharded/synth.views")));
  const RunResult m = sppnet("synth " + q("sharded") + " --merge");
  ASSERT_EQ(m.status, 0) << m.output;
  EXPECT_NE(m.output.find("merged 2 shards"), std::string::npos) << m.output;
  EXPECT_EQ(views("sharded"), views("ws"));
  EXPECT_FALSE(fs::exists(dir.file("sharded/synth-shard-0-of-2.views")));
}

TEST_F(CliShards, AMissingShardOrABadOneIsBadInput) {
  ASSERT_EQ(sppnet("synth " + q("sharded") + kSynth + " --shard 0/3").status, 0);
  expect_bad_input(sppnet("synth " + q("sharded") + " --merge"), dir.file("sharded") + ": expected all 3 shards");
  expect_bad_input(sppnet("synth " + q("sharded") + " --shard 2/2"), "synth: expected --shard I/N with 0 <= I < N");
  expect_bad_input(sppnet("synth " + q("sharded") + " --shard x"), "synth: expected --shard I/N");
}

TEST_F(CliShards, MpirunRanksMakeTheOneProcessViews) {
  if (std::string(SPPNET_MPIRUN).empty()) GTEST_SKIP() << "MPI not built (SPPNET_MPI=OFF, or no MPI found by CMake)";
  if (!fs::exists(SPPNET_MPIRUN)) GTEST_SKIP() << "mpirun not found at " << SPPNET_MPIRUN;
  const RunResult r =
      run_shell(apps::mpirun_command(SPPNET_MPIRUN, 2) + " " + SPPNET_BINARY + " synth " + q("sharded") + kSynth);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("one per MPI rank"), std::string::npos) << r.output;
  EXPECT_EQ(count(r.output, "merged 2 shards"), 1u) << "rank 0 alone merges and reports:\n" << r.output;
  EXPECT_EQ(views("sharded"), views("ws"));
}

// `--merge` under mpirun is one writer's work: rank 0 merges, the other waits, and the run succeeds.
TEST_F(CliShards, AMergeUnderMpirunIsRankZerosAlone) {
  if (std::string(SPPNET_MPIRUN).empty()) GTEST_SKIP() << "MPI not built (SPPNET_MPI=OFF, or no MPI found by CMake)";
  if (!fs::exists(SPPNET_MPIRUN)) GTEST_SKIP() << "mpirun not found at " << SPPNET_MPIRUN;
  for (const char* shard : {"0/2", "1/2"})
    ASSERT_EQ(sppnet("synth " + q("sharded") + kSynth + " --shard " + shard).status, 0);
  const RunResult r = run_shell(apps::mpirun_command(SPPNET_MPIRUN, 2) + " " + SPPNET_BINARY + " synth " +
                                q("sharded") + " --merge");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(count(r.output, "merged 2 shards"), 1u) << r.output;
  EXPECT_EQ(views("sharded"), views("ws"));
  for (const auto& e : fs::directory_iterator(dir.file("sharded")))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

// A whole synthesis supersedes the shards of an earlier sharded run (a killed mpirun leaves its shard behind): it
// removes them, so that a later --merge cannot bring an older run's views back.
TEST_F(CliShards, AWholeSynthesisRemovesAnEarlierRunsShards) {
  ASSERT_EQ(sppnet("synth " + q("sharded") + kSynth + " --shard 0/2").status, 0);
  const RunResult r = sppnet("synth " + q("sharded") + kSynth);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("removed an earlier sharded run's synth-shard-0-of-2.views"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir.file("sharded/synth-shard-0-of-2.views")));
  EXPECT_EQ(views("sharded"), views("ws"));
}

}  // namespace
}  // namespace sppnet::test
