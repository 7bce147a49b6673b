// Train/test split of a map (no test information left in it) and whole workspaces: round trip, atomic
// replacement, and refusal of damaged or foreign folders.
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include <functional>

#include <nlohmann/json.hpp>

#include "synth/io/map_split.h"
#include "synth/io/workspace.h"
#include "tests/support/temp_dir.h"
#include "workspace_fixture.h"

namespace sppnet::synth {
namespace {

namespace fs = std::filesystem;
using test::expect_format_error;
using test::TempDir;

// Views: 0 train, 1 test, 2 train, 3 neither, 4 train. Points:
//   A: 0, 2, 1      → kept with (0,·) (2,·); the test observation goes
//   B: 0, 1         → one training view: dropped
//   C: 2, 2, 3      → two observations but one training view: dropped
//   D: 4, 0, 2, 3   → kept, three training observations, reindexed 4→2, 2→1
Map split_fixture() {
  std::mt19937 rng(3);
  Map m;
  for (int i = 0; i < 5; ++i) m.views.push_back(test::random_view(rng, "v" + std::to_string(i), 4));
  m.views[0].train = m.views[2].train = m.views[4].train = true;
  m.views[1].test = true;
  auto point = [](double x, std::vector<Observation> track) {
    MapPoint p;
    p.xyz = {x, 0, 1};
    p.track = std::move(track);
    return p;
  };
  m.points = {point(1, {{0, 0}, {2, 1}, {1, 2}}), point(2, {{0, 1}, {1, 0}}), point(3, {{2, 2}, {2, 3}, {3, 0}}),
              point(4, {{4, 3}, {0, 2}, {2, 0}, {3, 1}})};
  return m;
}

TEST(MapSplit, TestObservationsAndWeakPointsLeaveTheMap) {
  const Map m = split_fixture();
  SplitCounts n;
  const TrainTestSplit s = split_train_test(m, &n);
  ASSERT_EQ(s.train.views.size(), 3u);
  EXPECT_EQ(s.train.views[0], m.views[0]);
  EXPECT_EQ(s.train.views[1], m.views[2]);
  EXPECT_EQ(s.train.views[2], m.views[4]);
  ASSERT_EQ(s.test.size(), 1u);
  EXPECT_EQ(s.test[0], m.views[1]);

  ASSERT_EQ(s.train.points.size(), 2u);
  EXPECT_EQ(s.train.points[0].xyz.x(), 1);
  EXPECT_EQ(s.train.points[0].track, (std::vector<Observation>{{0, 0}, {1, 1}}));
  EXPECT_EQ(s.train.points[1].xyz.x(), 4);
  EXPECT_EQ(s.train.points[1].track, (std::vector<Observation>{{2, 3}, {0, 2}, {1, 0}}));

  EXPECT_EQ(n.test_observations_dropped, 2u);
  EXPECT_EQ(n.unused_observations_dropped, 2u);
  EXPECT_EQ(n.unused_views, 1u);
  EXPECT_EQ(n.points_dropped, 2u);
  EXPECT_EQ(n.points_kept, 2u);
}

TEST(MapSplit, NoTrainingObservationNamesATestView) {
  const TrainTestSplit s = split_train_test(split_fixture());
  for (const MapPoint& p : s.train.points) {
    for (const Observation& o : p.track) {
      ASSERT_LT(o.view, s.train.views.size());
      EXPECT_TRUE(s.train.views[o.view].train);
      EXPECT_LT(o.keypoint, s.train.views[o.view].keypoints.size());
    }
  }
}

TEST(MapSplit, ViewInBothListsIsRefused) {
  Map m = split_fixture();
  m.views[0].test = true;
  EXPECT_THROW(split_train_test(m), std::invalid_argument);
}

Workspace some_workspace() {
  TrainTestSplit s = split_train_test(split_fixture());
  Workspace ws;
  ws.scene.name = "fixture";
  ws.scene.kind = SceneKind::indoor;
  ws.scene.grid = default_grid(ws.scene.kind);
  ws.scene.intrinsics = s.train.views[0].intrinsics;
  ws.scene.source = "test";
  ws.scene.features = kFeaturesColmapDatabase;  // not the default, so the round trip shows it is kept
  ws.scene.max_features = 0;
  ws.map = std::move(s.train);
  ws.test = std::move(s.test);
  return ws;
}

void expect_same(const Workspace& a, const Workspace& b) {
  EXPECT_EQ(a.scene.name, b.scene.name);
  EXPECT_EQ(a.scene.kind, b.scene.kind);
  EXPECT_EQ(a.scene.grid, b.scene.grid);
  EXPECT_EQ(a.scene.intrinsics, b.scene.intrinsics);
  EXPECT_EQ(a.scene.source, b.scene.source);
  EXPECT_EQ(a.scene.features, b.scene.features);
  EXPECT_EQ(a.scene.max_features, b.scene.max_features);
  EXPECT_EQ(a.map, b.map);
  EXPECT_EQ(a.test, b.test);
}

TEST(Workspace, RoundTrip) {
  TempDir dir;
  const std::string ws_dir = dir.file("ws");
  write_workspace(ws_dir, some_workspace());
  for (const char* f : {kSceneFile, kMapFile, kTrainViewsFile, kTestViewsFile}) {
    EXPECT_TRUE(fs::exists(fs::path(ws_dir) / f)) << f;
  }
  expect_same(read_workspace(ws_dir), some_workspace());
  // Nothing but the workspace is left beside it.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

TEST(Workspace, ReplacesAnOldWorkspaceButNoOtherFolder) {
  TempDir dir;
  const std::string ws_dir = dir.file("ws");
  Workspace ws = some_workspace();
  write_workspace(ws_dir, ws);
  ws.scene.name = "second";
  write_workspace(ws_dir, ws);
  EXPECT_EQ(read_workspace(ws_dir).scene.name, "second");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);

  fs::create_directories(dir.file("photos"));
  dir.write("photos/keep.jpg", "x");
  expect_format_error([&] { write_workspace(dir.file("photos"), ws); });
  EXPECT_TRUE(fs::exists(dir.file("photos/keep.jpg")));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 2);
}

TEST(Workspace, CountsAndDescription) {
  const Workspace ws = some_workspace();
  const WorkspaceCounts n = count_workspace(ws);
  EXPECT_EQ(n.points, 2u);
  EXPECT_EQ(n.observations, 5u);
  EXPECT_EQ(n.train_views, 3u);
  EXPECT_EQ(n.test_views, 1u);
  EXPECT_EQ(n.train_keypoints, 12u);
  EXPECT_EQ(n.cameras, 4u);  // random intrinsics per view
  const auto lines = describe_workspace(ws);
  EXPECT_NE(std::find(lines.begin(), lines.end(), "train views: 3"), lines.end());
  EXPECT_NE(std::find(lines.begin(), lines.end(), "keypoints per train view: 4.0"), lines.end());
}

TEST(Workspace, DamagedFilesAreNamed) {
  TempDir dir;
  const std::string ws_dir = dir.file("ws");
  write_workspace(ws_dir, some_workspace());
  const std::string test_views = (fs::path(ws_dir) / kTestViewsFile).string();
  fs::resize_file(test_views, fs::file_size(test_views) - 1);
  EXPECT_EQ(expect_format_error([&] { read_workspace(ws_dir); }).file(), test_views);

  write_workspace(ws_dir, some_workspace());
  const std::string scene = (fs::path(ws_dir) / kSceneFile).string();
  dir.write("ws/scene.json", "{\"format\": \"sppnet-scene\", \"version\": 1, \"name\": 3}");
  EXPECT_EQ(expect_format_error([&] { read_workspace(ws_dir); }).file(), scene);
  dir.write("ws/scene.json", "{ not json");
  EXPECT_EQ(expect_format_error([&] { read_workspace(ws_dir); }).file(), scene);
  expect_format_error([&] { read_workspace(dir.file("nothing")); });
}

// some_workspace() with SIFT features of at most 2 000 a view recorded, written as WS in `dir`.
std::string write_sift_workspace(const TempDir& dir) {
  Workspace ws = some_workspace();
  ws.scene.features = kFeaturesSift;
  ws.scene.max_features = 2000;
  write_workspace(dir.file("ws"), ws);
  return dir.file("ws");
}

// scene.json's numbers are checked as what they stand for: a negative width or a count past int is a damaged
// file named with the key and the value found, never a camera of -320 pixels or a wrapped count.
TEST(Workspace, SceneNumbersOutOfTheirRangeAreDamage) {
  TempDir dir;
  const std::string ws_dir = write_sift_workspace(dir);
  const std::string scene = (fs::path(ws_dir) / kSceneFile).string();
  std::ifstream in(scene);
  const nlohmann::json good = nlohmann::json::parse(in);
  auto refused_with = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = good;
    edit(j);
    dir.write("ws/scene.json", j.dump(2));
    const FormatError e = expect_format_error([&] { read_workspace(ws_dir); });
    EXPECT_EQ(e.file(), scene);
    return std::string(e.what());
  };
  EXPECT_NE(refused_with([](nlohmann::json& j) { j["intrinsics"]["width"] = -320; })
                .find("width a whole number in [1, 65536], found -320"),
            std::string::npos);
  EXPECT_NE(refused_with([](nlohmann::json& j) { j["features"]["max_features"] = 1000000000000ll; })
                .find("found 1000000000000"),
            std::string::npos);
  EXPECT_NE(refused_with([](nlohmann::json& j) { j["intrinsics"]["fx"] = -1; }).find("fx a positive number"),
            std::string::npos);
  EXPECT_NE(refused_with([](nlohmann::json& j) { j["intrinsics"]["cx"] = "middle"; }).find("cx a finite number"),
            std::string::npos);
}

// scene.json records where the keypoints came from; a workspace written before it did reads as default SIFT.
TEST(Workspace, FeatureSourceIsRecordedAndDefaultsForOlderScenes) {
  TempDir dir;
  const std::string ws_dir = write_sift_workspace(dir);
  EXPECT_EQ(read_workspace(ws_dir).scene.max_features, 2000);

  const std::string scene = (fs::path(ws_dir) / kSceneFile).string();
  std::ifstream in(scene);
  nlohmann::json j = nlohmann::json::parse(in);
  in.close();
  j.erase("features");
  dir.write("ws/scene.json", j.dump(2));
  const SceneInfo older = read_workspace(ws_dir).scene;
  EXPECT_EQ(older.features, kFeaturesSift);
  EXPECT_EQ(older.max_features, 8192);

  j["features"] = {{"extractor", "orb"}, {"max_features", 100}};
  dir.write("ws/scene.json", j.dump(2));
  const FormatError e = expect_format_error([&] { read_workspace(ws_dir); });
  EXPECT_EQ(e.file(), scene);
  EXPECT_NE(std::string(e.what()).find("orb"), std::string::npos) << e.what();
}

}  // namespace
}  // namespace sppnet::synth
