// `sppnet bench train --workspace WS [--synthetic]`: the training loop timed on a workspace's own views, as a user
// measures where a step's time goes: one JSON document with the step's wall time, its device work, the host work
// the device waited for and the batch's preparation beside it, the dispatches per step and the view counts; the
// synthetic views join only when asked and present; bad input is refused naming what was wrong.
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_workspace.h"

namespace sppnet::test {
namespace {

class CliBenchWorkspace : public CliWorkspace {
 protected:
  void SetUp() override { import_colmap(); }
  static constexpr const char* kSmall = " --grid 16 --width 0.0625 --batch 2 --steps 2 --no-peer --json";
};

TEST_F(CliBenchWorkspace, TimesTheTrainingLoopOnTheWorkspacesViews) {
  RunResult r = sppnet("bench train --workspace " + ws() + kSmall);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("validation:"), std::string::npos) << "the Vulkan validation layer is on: " << r.output;
  nlohmann::json j = document(r);
  ASSERT_TRUE(j.is_object()) << r.output;
  EXPECT_EQ(j["real_views"], 3);
  EXPECT_EQ(j["synthetic_views"], 0);
  EXPECT_EQ(j["batch"], 2);
  for (const char* key : {"step_ms", "device_ms", "samples_per_s", "gflops", "eigen_gflops"})
    EXPECT_GT(j[key].get<double>(), 0.0) << key << " in " << r.output;
  for (const char* key : {"prepare_ms", "host_wait_ms"}) EXPECT_GE(j[key].get<double>(), 0.0) << key;
  EXPECT_LE(j["device_ms"].get<double>(), j["step_ms"].get<double>() * 1.5) << "the device's part of a step";
  EXPECT_GT(j["dispatches_per_step"].get<int>(), 50);
  EXPECT_EQ(j["submits_per_step"], 1);
  EXPECT_GT(j["rows_computed"].get<int>(), 0);
  EXPECT_LE(j["rows_computed"].get<int>(), j["cells"].get<int>() + 32) << "at most the cells and the shared row";

  // Synthetic views: refused until `sppnet synth` made them, then counted as train counts them.
  r = sppnet("bench train --workspace " + ws() + " --synthetic" + kSmall);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("synth.views"), std::string::npos) << r.output;
  r = sppnet("synth " + ws() + " --per-pose 40 --seed 4 --threads 2");
  ASSERT_EQ(r.status, 0) << r.output;
  r = sppnet("bench train --workspace " + ws() + " --synthetic" + kSmall);
  ASSERT_EQ(r.status, 0) << r.output;
  j = document(r);
  ASSERT_TRUE(j.is_object()) << r.output;
  EXPECT_GT(j["synthetic_views"].get<int>(), 0) << r.output;
}

TEST_F(CliBenchWorkspace, BadInputIsRefusedNamingIt) {
  RunResult r = sppnet("bench train --workspace " + ws() + " --grid 16 --width 0.0625 --batch 50 --steps 1 --no-peer");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("expected at least one batch of 50 training views, found 3"), std::string::npos) << r.output;
  r = sppnet("bench train --workspace " + q("nowhere") + kSmall);
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("nowhere"), std::string::npos) << r.output;
  r = sppnet("bench train --synthetic" + std::string(kSmall));
  EXPECT_NE(r.status, 0) << "--synthetic needs --workspace: " << r.output;
  r = sppnet("bench train --workspace " + ws() + " --fill 0.5" + kSmall);
  EXPECT_NE(r.status, 0) << "a workspace's views have their own fill: " << r.output;
}

}  // namespace
}  // namespace sppnet::test
