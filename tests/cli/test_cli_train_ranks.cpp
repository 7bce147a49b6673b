// `mpirun -np 2 sppnet train` as a user runs it: the two ranks log the losses one process logs on the same global
// batches (within float summation order), only rank 0 prints and writes, and a checkpoint of one process resumes
// on two ranks (and back). Skipped, saying why, where MPI was not built or mpirun is missing.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "tests/support/temp_dir.h"
#include "apps/mpi_launch.h"
#include "cli_workspace.h"
#include "run_sppnet.h"
#include "tiny_dataset.h"

namespace sppnet::test {
namespace {

namespace fs = std::filesystem;

// The log's loss columns (loss, t_term, q_term) of its last line.
std::vector<double> last_losses(const std::string& csv) {
  const Table rows = read_csv(csv);
  std::vector<double> v;
  if (rows.size() < 2) return v;
  for (int c = 2; c <= 4; ++c) v.push_back(std::stod(rows.back().at(size_t(c))));
  return v;
}

class CliTrainRanks : public CliWorkspace {
 protected:
  // Three views, batches of 3 (shares of 2 and 1), dropout on: every part of a step is shared.
  static constexpr const char* kTiny = " --grid 16 --width 0.0625 --batch 3 --dropout 0.3 --lr 3e-3 --seed 4";
  void SetUp() override { import_colmap(); }
  RunResult ranks(const std::string& args) const {
    return run_shell(apps::mpirun_command(SPPNET_MPIRUN, 2) + " " + SPPNET_BINARY + " " + args);
  }
};

TEST_F(CliTrainRanks, TwoRanksLogOneProcesssLossesAndResumeEitherWay) {
  if (std::string(SPPNET_MPIRUN).empty()) GTEST_SKIP() << "MPI not built (SPPNET_MPI=OFF, or no MPI found by CMake)";
  if (!fs::exists(SPPNET_MPIRUN)) GTEST_SKIP() << "mpirun not found at " << SPPNET_MPIRUN;
  // The first step's losses (one log line): one process's within float summation order.
  const RunResult one = sppnet("train " + q("ws") + kTiny + " --epochs 1 -o " + q("ws/models/one.sppc"));
  ASSERT_EQ(one.status, 0) << one.output;
  const RunResult two = ranks("train " + q("ws") + kTiny + " --epochs 1 -o " + q("ws/models/two.sppc"));
  ASSERT_EQ(two.status, 0) << two.output;
  EXPECT_NE(two.output.find("data parallel: 2 ranks"), std::string::npos) << two.output;
  EXPECT_EQ(count(two.output, "epoch 1/1  step 1  loss "), 1u) << "rank 0 alone prints:\n" << two.output;
  const auto a = last_losses(dir.file("ws/models/one.train.csv")), b = last_losses(dir.file("ws/models/two.train.csv"));
  ASSERT_EQ(a.size(), 3u);
  ASSERT_EQ(b.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(b[i], a[i], 1e-5 * std::max(1.0, std::fabs(a[i]))) << "column " << i;
  EXPECT_TRUE(fs::exists(dir.file("ws/models/two.train.svg")));

  // A checkpoint holds the global state: one process's continues on two ranks, two ranks' on one process.
  const RunResult more = ranks("train " + q("ws") + kTiny + " --epochs 3 --resume -o " + q("ws/models/one.sppc"));
  ASSERT_EQ(more.status, 0) << more.output;
  EXPECT_NE(more.output.find("from step 1 (resumed)"), std::string::npos) << more.output;
  const RunResult back = sppnet("train " + q("ws") + kTiny + " --epochs 3 --resume -o " + q("ws/models/two.sppc"));
  ASSERT_EQ(back.status, 0) << back.output;
  const auto c = last_losses(dir.file("ws/models/one.train.csv")), d = last_losses(dir.file("ws/models/two.train.csv"));
  ASSERT_EQ(c.size(), 3u);
  ASSERT_EQ(d.size(), 3u);
  // Adam steps by about lr·sign(g) where a gradient is near zero, so summation-order noise there has moved
  // parameters by now: a looser bound than the first step's.
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(d[i], c[i], 1e-2 * std::max(1.0, std::fabs(c[i]))) << "column " << i;
}

// Ranks started with other settings (mpirun's `A : B`) would wait for each other for ever: they compare their
// settings first, and rank 0 alone says they differ (status 2, one error line), for train and for synth.
TEST_F(CliTrainRanks, RanksWithOtherSettingsAreRefusedNotLeftWaiting) {
  if (std::string(SPPNET_MPIRUN).empty()) GTEST_SKIP() << "MPI not built (SPPNET_MPI=OFF, or no MPI found by CMake)";
  if (!fs::exists(SPPNET_MPIRUN)) GTEST_SKIP() << "mpirun not found at " << SPPNET_MPIRUN;
  const std::string bin = std::string(" ") + SPPNET_BINARY + " ";
  const std::string train = "train " + q("ws") + kTiny + " -o " + q("ws/models/m.sppc");
  RunResult r = run_shell("timeout 120 " + apps::mpirun_command(SPPNET_MPIRUN, 1) + bin + train + " --steps 4 : -np 1" +
                          bin + train + " --steps 2");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_EQ(count(r.output, "error: "), 1u) << r.output;
  EXPECT_NE(r.output.find("error: train: expected the same settings on every MPI rank, found 1 of 2 ranks"),
            std::string::npos)
      << r.output;
  const std::string synth = "synth " + q("ws") + " --per-pose 4 --threads 1";
  r = run_shell("timeout 120 " + apps::mpirun_command(SPPNET_MPIRUN, 1) + bin + synth + " : -np 1" + bin + synth +
                " --no-outliers");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: synth: expected the same settings on every MPI rank"), std::string::npos)
      << r.output;
}

}  // namespace
}  // namespace sppnet::test
