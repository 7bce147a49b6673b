// `sppnet synth` as a user runs it: what its options do to the views it writes (the outliers per projected point
// and what they copy, the uncovered cells' fill), and clear errors for a workspace it cannot use. Its shards are
// tests/cli/test_cli_shards.cpp.
#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "synth/io/workspace.h"
#include "synth/synthesis/synthetic_store.h"
#include "tests/cli/known_pose_scene.h"
#include "tests/cli/synth_workspace.h"
#include "tests/support/held_lock.h"

namespace sppnet::test {
namespace {

namespace fs = std::filesystem;

class CliSynth : public SynthWorkspace {};

// --outlier-fraction sets the random outliers per projected point,
// --outlier-descriptors what they copy.
TEST_F(CliSynth, TheOutlierFractionSetsTheOutliersPerProjectedPoint) {
  auto counts = [&](const std::string& fraction) {
    const RunResult r = sppnet("synth " + q("sharded") + kSynth + " --outlier-fraction " + fraction);
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("(" + fraction + " per projected point, descriptors of map points)"), std::string::npos)
        << r.output;
    double projected = -1, outliers = -1, homography = -1;
    const size_t at = r.output.find("(projected ");
    EXPECT_NE(at, std::string::npos) << r.output;
    if (at != std::string::npos)
      std::sscanf(r.output.c_str() + at, "(projected %lf, outliers %lf, homography %lf)", &projected, &outliers,
                  &homography);
    return std::array<double, 3>{projected, outliers, homography};
  };
  const auto none = counts("0"), one = counts("1");
  EXPECT_GT(none[0], 0);
  EXPECT_EQ(none[1], 0);
  EXPECT_EQ(none[2], 0);
  EXPECT_EQ(one[0], none[0]);                // the projected points do not depend on it
  EXPECT_NEAR(one[1], one[0], 0.5 + 1e-9);   // one per projected point, rounded per view
  expect_bad_input(sppnet("synth " + q("sharded") + " --outlier-fraction -1"), "--outlier-fraction");
  expect_bad_input(sppnet("synth " + q("sharded") + " --outlier-fraction 1x"),
                   "--outlier-fraction: expected a number in [0, 10] or auto, found '1x'");
  // auto: the training images' share of keypoints in no map point, said, and used.
  const RunResult a = sppnet("synth " + q("sharded") + kSynth + " --outlier-fraction auto");
  ASSERT_EQ(a.status, 0) << a.output;
  double share = -1, fraction = -1;
  const size_t at_share = a.output.find("outlier fraction from the training images: ");
  ASSERT_NE(at_share, std::string::npos) << a.output;
  ASSERT_EQ(std::sscanf(a.output.c_str() + at_share, "outlier fraction from the training images: %lf", &share), 1);
  const size_t at_fraction = a.output.find("outliers on (");
  ASSERT_NE(at_fraction, std::string::npos) << a.output;
  ASSERT_EQ(std::sscanf(a.output.c_str() + at_fraction, "outliers on (%lf", &fraction), 1);
  EXPECT_GT(share, 0);
  EXPECT_LT(share, 100);
  EXPECT_NEAR(200 * fraction / (1 + 2 * fraction), share, 0.06);  // the printed share is rounded to 0.1 %
  const auto automatic = [&] {
    double projected = -1, outliers = -1;
    const size_t at = a.output.find("(projected ");
    EXPECT_NE(at, std::string::npos) << a.output;
    if (at != std::string::npos) std::sscanf(a.output.c_str() + at, "(projected %lf, outliers %lf", &projected, &outliers);
    return std::array<double, 2>{projected, outliers};
  }();
  EXPECT_EQ(automatic[0], none[0]);
  EXPECT_NEAR(automatic[1], fraction * automatic[0], 0.5 + 1e-6);
  // scene.json records the fraction the views were made with.
  std::ifstream scene(dir.file("sharded") + "/scene.json");
  const nlohmann::json recorded = nlohmann::json::parse(scene)["synthesis"]["outlier_fraction"];
  ASSERT_TRUE(recorded.is_number()) << recorded.dump();
  EXPECT_NEAR(recorded.get<double>(), fraction, 1e-5);
  const RunResult u = sppnet("synth " + q("sharded") + kSynth + " --outlier-descriptors unmatched");
  EXPECT_EQ(u.status, 0) << u.output;
  EXPECT_NE(u.output.find("descriptors of unmatched keypoints"), std::string::npos) << u.output;
  expect_bad_input(sppnet("synth " + q("sharded") + " --outlier-descriptors any"), "--outlier-descriptors");
}

// --descriptor-from random: the projected points' observations are drawn, not the nearest; scene.json says so.
TEST_F(CliSynth, DescriptorsFromARandomObservationAreRecordedAndChangeTheObservationsOnly) {
  const auto observations = [&](const std::string& extra) {
    const RunResult r = sppnet("synth " + q("sharded") + kSynth + extra);
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find(extra.empty() ? "projected points' descriptors: from the nearest observing camera"
                                          : "projected points' descriptors: from a random observation"),
              std::string::npos)
        << r.output;
    const synth::Workspace ws = synth::read_workspace(dir.file("sharded"));
    std::vector<std::pair<uint32_t, uint32_t>> obs;
    for (const synth::SyntheticView& v : synth::read_synthetic_views(dir.file("sharded/synth.views"), ws.map))
      for (const synth::SynthKeypoint& k : v.keypoints)
        if (k.kind == synth::SynthKeypointKind::projected) obs.push_back({k.observation().point, k.observation().track_index});
    std::ifstream scene(dir.file("sharded") + "/scene.json");
    const nlohmann::json record = nlohmann::json::parse(scene)["synthesis"];
    return std::make_pair(obs, record);
  };
  const auto [nearest, nearest_record] = observations("");
  const auto [random, random_record] = observations(" --descriptor-from random");
  ASSERT_EQ(random.size(), nearest.size()) << "the same points are projected";
  size_t moved = 0;
  for (size_t i = 0; i < random.size(); ++i) {
    EXPECT_EQ(random[i].first, nearest[i].first);
    moved += random[i].second != nearest[i].second;
  }
  EXPECT_GT(moved, random.size() / 10) << "other observations give the descriptors";
  EXPECT_EQ(random_record["options"].value("descriptor-from", ""), "random") << random_record.dump();
  EXPECT_NE(random_record["settings"].get<std::string>().find("descriptors from a random observation"),
            std::string::npos);
  EXPECT_EQ(nearest_record["settings"].get<std::string>().find("random observation"), std::string::npos);
  expect_bad_input(sppnet("synth " + q("sharded") + " --descriptor-from any"), "--descriptor-from");
}

// An indoor scene mapped into WS, the synth command line for it, and its synthetic views as read back.
class CliSynthIndoor : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(sppnet("map '" + dir.file("scene") + "' -o '" + dir.file("ws") + "' --max-features 600").status, 0);
  }
  synth::Workspace workspace() const { return synth::read_workspace(dir.file("ws")); }
  std::vector<synth::SyntheticView> views(const synth::Workspace& ws) const {
    return synth::read_synthetic_views(dir.file("ws/synth.views"), ws.map);
  }
  TempDir dir;
  const KnownPoseScene scene{dir.file("scene"), 6, 2};
  const std::string synth = "synth '" + dir.file("ws") + "' --per-pose 10 --seed 3 --threads 1";
};

// --indoor-turns ground draws an indoor scene's candidates as outdoor ones: each turned about one axis (the
// normal of the plane fitted to the training cameras), where the paper's indoor turns take a random axis each.
TEST_F(CliSynthIndoor, TurnsAboutTheGroundNormalOnlyWithTheOption) {
  // The largest angle between two views' turn axes (q_source⁻¹ q_view is the turn about a world axis).
  const auto axis_spread_deg = [&] {
    const synth::Workspace ws = workspace();
    std::vector<Eigen::Vector3d> axes;
    for (const synth::SyntheticView& v : views(ws)) {
      const Eigen::AngleAxisd turn(ws.map.views[v.source].pose.q.conjugate() * v.pose.q);
      if (turn.angle() > 1e-3) axes.push_back(turn.axis());
    }
    EXPECT_GT(axes.size(), 10u);
    double spread = 0;
    for (const Eigen::Vector3d& a : axes)
      spread = std::max(spread, std::acos(std::min(1.0, std::abs(a.dot(axes.front())))) * 180 / M_PI);
    return spread;
  };
  const RunResult paper = sppnet(synth);
  ASSERT_EQ(paper.status, 0) << paper.output;
  EXPECT_NE(paper.output.find("indoor ranges"), std::string::npos) << paper.output;
  EXPECT_GT(axis_spread_deg(), 45);
  const RunResult ground = sppnet(synth + " --indoor-turns ground");
  ASSERT_EQ(ground.status, 0) << ground.output;
  EXPECT_NE(ground.output.find("ground-plane (indoors) ranges (±0.25 m, ±30°)"), std::string::npos) << ground.output;
  EXPECT_LT(axis_spread_deg(), 1e-3);
  const RunResult bad = sppnet(synth + " --indoor-turns up");
  EXPECT_NE(bad.status, 0) << bad.output;
  EXPECT_NE(bad.output.find("--indoor-turns"), std::string::npos) << bad.output;
}

// --indoor-outliers none: an indoor scene's views hold only projected points; an outdoor scene's keep the paper's
// outliers (CliSynth's workspace is outdoor).
TEST_F(CliSynthIndoor, LeavesOutTheOutliersIndoorsOnlyWithTheOption) {
  const auto non_projected = [&] {
    const synth::Workspace ws = workspace();
    size_t n = 0, all = 0;
    for (const synth::SyntheticView& v : views(ws))
      for (const synth::SynthKeypoint& k : v.keypoints) n += k.kind != synth::SynthKeypointKind::projected, ++all;
    EXPECT_GT(all, 0u);
    return n;
  };
  const RunResult paper = sppnet(synth);
  ASSERT_EQ(paper.status, 0) << paper.output;
  EXPECT_NE(paper.output.find("outliers on"), std::string::npos) << paper.output;
  EXPECT_GT(non_projected(), 0u);
  const RunResult none = sppnet(synth + " --indoor-outliers none");
  ASSERT_EQ(none.status, 0) << none.output;
  EXPECT_NE(none.output.find("outliers off"), std::string::npos) << none.output;
  EXPECT_EQ(non_projected(), 0u);
  std::ifstream scene_json(dir.file("ws") + "/scene.json");
  EXPECT_EQ(nlohmann::json::parse(scene_json)["synthesis"]["options"].value("indoor-outliers", ""), "none");
  expect_bad_input(sppnet(synth + " --indoor-outliers some"), "--indoor-outliers");
}

// A recipe's "indoor" and "outdoor" objects replace its section's fields on a workspace of that kind only; what
// scene.json records is the recipe resolved for the workspace, without kind objects, and a flag still wins.
TEST_F(CliSynthIndoor, ARecipesFieldsByKindOfSceneActOnThatKindOnly) {
  dir.write("kinds.json", R"({"name": "kinds", "when": "a test",
    "synth": {"per-pose": 10, "seed": 3, "indoor": {"per-pose": 4}, "outdoor": {"per-pose": 7, "seed": 5}}})");
  const std::string ws = dir.file("ws");
  const auto recorded = [&] {
    std::ifstream in(ws + "/scene.json");
    return nlohmann::json::parse(in)["synthesis"];
  };
  const std::string run = "synth '" + ws + "' --recipe '" + dir.file("kinds.json") + "' --threads 1";
  const RunResult indoor = sppnet(run);
  ASSERT_EQ(indoor.status, 0) << indoor.output;
  nlohmann::json record = recorded();
  EXPECT_EQ(record["options"]["per-pose"], 4) << record.dump();
  EXPECT_EQ(record["options"]["seed"], 3) << record.dump();
  EXPECT_EQ(record["recipe"]["synth"], record["options"]) << record.dump();  // resolved: no kind objects left
  const RunResult flag = sppnet(run + " --per-pose 6");
  ASSERT_EQ(flag.status, 0) << flag.output;
  EXPECT_EQ(recorded()["options"]["per-pose"], 6);

  // The same workspace said to be outdoor takes the outdoor fields.
  nlohmann::json scene;
  {
    std::ifstream in(ws + "/scene.json");
    scene = nlohmann::json::parse(in);
  }
  scene["kind"] = "outdoor";
  std::ofstream(ws + "/scene.json") << scene.dump(2);
  const RunResult outdoor = sppnet(run);
  ASSERT_EQ(outdoor.status, 0) << outdoor.output;
  record = recorded();
  EXPECT_EQ(record["options"]["per-pose"], 7) << record.dump();
  EXPECT_EQ(record["options"]["seed"], 5) << record.dump();

  // A recipe with kind objects needs the workspace's kind: a missing workspace is named.
  expect_bad_input(sppnet("synth '" + dir.file("none") + "' --recipe '" + dir.file("kinds.json") + "'"),
                   dir.file("none") + ": expected a workspace folder");
}

TEST_F(CliSynth, AnOutdoorSceneKeepsItsOutliersUnderTheIndoorOption) {
  const RunResult r = sppnet("synth " + q("sharded") + kSynth + " --indoor-outliers none");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("outliers on"), std::string::npos) << r.output;
}

TEST_F(CliSynth, UncoveredCellsAreFilledCountedAndShardedLikeOneProcess) {
  auto line_of = [](const std::string& out, const std::string& start) {
    const size_t at = out.find(start);
    return at == std::string::npos ? std::string() : out.substr(at, out.find('\n', at) - at);
  };
  const RunResult one = sppnet("synth " + q("ws") + kSynth + " --fill-uncovered 8");
  ASSERT_EQ(one.status, 0) << one.output;
  EXPECT_NE(one.output.find("uncovered cells: each cell of a 8x8 grid"), std::string::npos) << one.output;
  EXPECT_NE(one.output.find("keypoints of the view's source image"), std::string::npos) << one.output;
  double uncovered = -1;
  const std::string kp = line_of(one.output, "keypoints per view: ");
  const size_t u = kp.find("uncovered ");
  ASSERT_NE(u, std::string::npos) << one.output;
  ASSERT_EQ(std::sscanf(kp.c_str() + u, "uncovered %lf", &uncovered), 1);
  EXPECT_GT(uncovered, 0);
  for (const char* shard : {"0/2", "1/2"})
    ASSERT_EQ(sppnet("synth " + q("sharded") + kSynth + " --fill-uncovered 8 --shard " + shard).status, 0);
  const RunResult m = sppnet("synth " + q("sharded") + " --merge");
  ASSERT_EQ(m.status, 0) << m.output;
  EXPECT_EQ(line_of(m.output, "keypoints per view: "), kp) << m.output;  // the count survives the shard files
  EXPECT_EQ(views("sharded"), views("ws"));
  expect_bad_input(sppnet("synth " + q("sharded") + " --fill-uncovered 300"), "--fill-uncovered");
  // --fill-from any: the views differ, the fill's count does not.
  const RunResult any = sppnet("synth " + q("sharded") + kSynth + " --fill-uncovered 8 --fill-from any");
  ASSERT_EQ(any.status, 0) << any.output;
  EXPECT_NE(any.output.find("keypoints of any training image"), std::string::npos) << any.output;
  EXPECT_EQ(line_of(any.output, "keypoints per view: "), kp) << any.output;
  EXPECT_NE(views("sharded"), views("ws"));
  expect_bad_input(sppnet("synth " + q("sharded") + " --fill-from all"), "--fill-from");
}

// A run that keeps no view must not replace a good store with an empty one: it is refused, saying why, and the
// store stays as it was; and a store without views is not trained on as if it were real+synthetic data.
TEST_F(CliSynth, ARunThatKeepsNoViewKeepsTheOldStoreAndAnEmptyStoreIsNotTrainedOn) {
  const std::string before = views("ws");
  const RunResult r = sppnet("synth " + q("ws") + " --per-pose 2 --shift 0 --turn 0");
  expect_bad_input(r, dir.file("ws") + ": expected at least one synthetic view, found none of ");
  EXPECT_NE(r.output.find(dir.file("ws/synth.views") + " is kept as it was"), std::string::npos) << r.output;
  EXPECT_EQ(views("ws"), before);

  const synth::Workspace ws = synth::read_workspace(dir.file("ws"));
  synth::write_synthetic_views(dir.file("ws/synth.views"), ws.map, {});
  expect_bad_input(sppnet("train " + q("ws") + " --synthetic --width 0.0625 --batch 2 --steps 1"),
                   dir.file("ws/synth.views") + ": expected at least one synthetic view");
}

// A workspace file replaced by a folder is bad input naming it, in every verb that reads it (not the C++ library's
// "basic_filebuf::underflow").
TEST_F(CliSynth, AWorkspaceFileThatIsAFolderIsBadInputInEveryVerb) {
  const std::string train = " --synthetic --width 0.0625 --batch 2 --steps 1";
  for (const char* file : {"map.bin", "train.views", "test.views", "scene.json", "synth.views"}) {
    SCOPED_TRACE(file);
    const std::string path = dir.file(std::string("ws/") + file);
    fs::rename(path, path + ".aside");
    fs::create_directory(path);
    const std::string read = path + ": expected a readable ";
    expect_bad_input(sppnet("train " + q("ws") + train), read);
    if (std::string(file) == "synth.views") {
      // Only training reads it; synthesis would replace it, and a folder is never replaced by a file.
      expect_bad_input(sppnet("synth " + q("ws") + kSynth), path + ": expected a regular file to write");
    } else {
      expect_bad_input(sppnet("info " + q("ws")), read);
      expect_bad_input(sppnet("synth " + q("ws") + kSynth), read);
      expect_bad_input(sppnet("eval " + q("ws")), read);
    }
    EXPECT_TRUE(fs::is_directory(path));
    fs::remove(path);
    fs::rename(path + ".aside", path);
  }
}

// info counts synth.views itself: none when it is missing, and a damaged one is bad input naming it (scene.json's
// record of the last synthesis would say otherwise).
TEST_F(CliSynth, InfoCountsTheStoreItselfAndRefusesADamagedOne) {
  RunResult r = sppnet("info " + q("ws"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("synthetic views: 0"), std::string::npos) << r.output;
  const std::string store = dir.file("ws/synth.views");
  fs::resize_file(store, fs::file_size(store) - 3);
  expect_bad_input(sppnet("info " + q("ws")), store + ": expected ");
  fs::remove(store);
  r = sppnet("info " + q("ws"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has_line(r.output, "synthetic views: 0 (no synth.views)")) << r.output;
}

// Two syntheses into one workspace would rewrite synth.views and scene.json over each other: the second is
// refused naming the first's PID (this process holds the lock here, as a running `synth` would).
TEST_F(CliSynth, ASecondSynthesisIntoTheSameWorkspaceIsRefused) {
  HeldLock held(dir.file("ws/synth.lock"));
  const std::string pid = HeldLock::pid();
  const std::string before = views("ws");
  expect_bad_input(sppnet("synth " + q("ws") + kSynth),
                   dir.file("ws") + ": expected no other synthesis into this workspace, found one running (PID " + pid);
  EXPECT_EQ(views("ws"), before);
  held.release();
  EXPECT_EQ(sppnet("synth " + q("ws") + kSynth).status, 0);
}

// A killed synthesis leaves synth.views.tmp-PID behind (tens of megabytes at the paper's 50 views a pose): the
// next synthesis removes it, as eval removes its reports' leftovers.
TEST_F(CliSynth, TheNextRunRemovesAKilledRunsLeftovers) {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);  // its id now names no process
  const std::string pid = std::to_string(child);
  dir.write("ws/synth.views.tmp-" + pid, "half a store");
  dir.write("ws/scene.json.tmp-" + pid, "{");
  RunResult r = sppnet("synth " + q("ws") + kSynth);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("removed a killed run's leftover: " + dir.file("ws/synth.views.tmp-" + pid)),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir.file("ws/synth.views.tmp-" + pid)));
  EXPECT_FALSE(fs::exists(dir.file("ws/scene.json.tmp-" + pid)));
  ASSERT_EQ(sppnet("train " + q("ws") + " --width 0.0625 --batch 2 --steps 1").status, 0);
  fs::create_directories(dir.file("ws/reports"));
  dir.write("ws/reports/eval_train.csv.tmp-" + pid, "half a report");
  r = sppnet("eval " + q("ws") + " --views train");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(fs::exists(dir.file("ws/reports/eval_train.csv.tmp-" + pid))) << r.output;
}

TEST(CliSynthBadInput, AMissingWorkspaceIsAClearError) {
  TempDir dir;
  const RunResult r = sppnet("synth " + dir.file("nope"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error:"), std::string::npos) << r.output;
  const RunResult t = sppnet("train " + dir.file("nope") + " --synthetic");
  EXPECT_EQ(t.status, 2) << t.output;
}

}  // namespace
}  // namespace sppnet::test
