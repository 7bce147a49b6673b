// `sppnet map DIR -o WS` on a small rendered scene of known poses: the workspace holds points triangulated from
// the training images only, each observation reprojecting within 2 px, the points on the scene's surfaces, and
// the test views with their own keypoints and the lists' poses, referenced by no point. Bad input is one clear
// error naming the file, with nothing written.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/temp_dir.h"
#include "known_pose_scene.h"
#include "run_sppnet.h"
#include "synth/io/workspace.h"

namespace sppnet::test {
namespace {

namespace fs = std::filesystem;

// Exit status 2 and one error line that contains every piece of `message`.
void expect_bad_input(const RunResult& r, const std::vector<std::string>& pieces) {
  EXPECT_EQ(r.status, 2) << r.output;
  const std::size_t at = r.output.find("error: ");
  ASSERT_NE(at, std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("error: ", at + 1), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
  const std::string line = r.output.substr(at, r.output.find('\n', at) - at);
  for (const std::string& p : pieces) EXPECT_NE(line.find(p), std::string::npos) << "missing " << p << " in " << line;
}

// `sppnet` run with another PATH (what it finds of colmap).
RunResult sppnet_with_path(const std::string& path, const std::string& args) {
  const std::string cmd = "PATH='" + path + "' " + std::string(SPPNET_BINARY) + " " + args + " 2>&1";
  RunResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  for (std::size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) r.output.append(buf, n);
  const int raw = pclose(p);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

class CliMap : public ::testing::Test {
 protected:
  TempDir dir;
  std::string q(const std::string& name) const { return "'" + dir.file(name) + "'"; }
};

TEST_F(CliMap, TriangulatesTheTrainingImagesAndKeepsTheTestViewsOut) {
  const KnownPoseScene scene(dir.file("scene"), 6, 2);
  const RunResult r = sppnet("map " + q("scene") + " -o " + q("ws") + " --threads 2");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has_line(r.output, "train views: 6")) << r.output;
  EXPECT_TRUE(has_line(r.output, "test views: 2")) << r.output;
  EXPECT_NE(r.output.find("median reprojection error: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("mean track length: "), std::string::npos) << r.output;

  const synth::Workspace ws = synth::read_workspace(dir.file("ws"));
  // render.json's kind and unit, the scene camera, where it came from.
  EXPECT_EQ(ws.scene.kind, synth::SceneKind::indoor);
  EXPECT_EQ(ws.scene.grid, 16);
  EXPECT_DOUBLE_EQ(ws.scene.metres_per_unit, 0.5);
  EXPECT_EQ(ws.scene.intrinsics, scene.camera);
  EXPECT_EQ(ws.scene.source, "map " + dir.file("scene"));
  EXPECT_EQ(ws.scene.features, synth::kFeaturesSift);

  ASSERT_EQ(ws.map.views.size(), 6u);
  for (std::size_t i = 0; i < ws.map.views.size(); ++i) {
    const synth::View& v = ws.map.views[i];
    EXPECT_EQ(v.name, KnownPoseScene::train_name(static_cast<int>(i)));
    EXPECT_TRUE(v.train);
    EXPECT_LT(synth::position_error(v.pose, scene.train_poses[i]), 1e-9);
    EXPECT_LT(synth::rotation_error_deg(v.pose, scene.train_poses[i]), 1e-6);
    EXPECT_GT(v.keypoints.size(), 100u) << v.name;
  }
  ASSERT_EQ(ws.test.size(), 2u);
  for (std::size_t i = 0; i < ws.test.size(); ++i) {
    const synth::View& v = ws.test[i];
    EXPECT_EQ(v.name, KnownPoseScene::test_name(static_cast<int>(i)));
    EXPECT_TRUE(v.test);
    EXPECT_FALSE(v.train);
    EXPECT_EQ(v.intrinsics, scene.camera);
    EXPECT_LT(synth::position_error(v.pose, scene.test_poses[i]), 1e-9);
    EXPECT_GT(v.keypoints.size(), 100u) << v.name;
    EXPECT_NE(v.keypoints.front().descriptor, (std::array<uint8_t, 128>{}));
  }

  ASSERT_GT(ws.map.points.size(), 300u) << r.output;
  std::vector<double> distances;
  std::size_t coloured = 0;
  for (const synth::MapPoint& p : ws.map.points) {
    std::set<uint32_t> views;
    for (const synth::Observation& o : p.track) {
      ASSERT_LT(o.view, ws.map.views.size());  // training views only: the test views are not in the map
      const synth::View& v = ws.map.views[o.view];
      ASSERT_LT(o.keypoint, v.keypoints.size());
      const auto px = synth::project(v.intrinsics, v.pose, p.xyz);
      ASSERT_TRUE(px.has_value());
      const synth::Keypoint& k = v.keypoints[o.keypoint];
      EXPECT_LT(std::hypot(px->x() - k.x, px->y() - k.y), 2.0) << v.name;
      views.insert(o.view);
    }
    EXPECT_EQ(views.size(), p.track.size()) << "a track holds two keypoints of one view";
    EXPECT_GE(views.size(), 2u);
    distances.push_back(scene.distance_to_scene(p.xyz));
    if (p.rgb != std::array<uint8_t, 3>{}) ++coloured;
  }
  // Triangulated with the true poses, the points lie on the planes the images show (depths of 5–10 units).
  std::sort(distances.begin(), distances.end());
  EXPECT_LT(distances[distances.size() / 2], 0.03);
  EXPECT_LT(distances[distances.size() * 9 / 10], 0.15);
  EXPECT_GT(coloured, ws.map.points.size() * 9 / 10);
}

TEST_F(CliMap, KindFlagOverridesRenderJsonAndForceReplacesWork) {
  const KnownPoseScene scene(dir.file("scene"), 3, 1);
  const RunResult outdoor_flag = sppnet("map " + q("scene") + " -o " + q("ws") + " --kind outdoor --max-features 500");
  ASSERT_EQ(outdoor_flag.status, 0) << outdoor_flag.output;
  synth::Workspace ws = synth::read_workspace(dir.file("ws"));
  EXPECT_EQ(ws.scene.kind, synth::SceneKind::outdoor);
  EXPECT_EQ(ws.scene.max_features, 500);
  for (const synth::View& v : ws.map.views) EXPECT_LE(v.keypoints.size(), 500u + 10);  // OpenCV keeps ties

  // A workspace with work in it is replaced only with --force, as `import` does.
  fs::create_directories(dir.file("ws/models"));
  expect_bad_input(sppnet("map " + q("scene") + " -o " + q("ws") + " --max-features 500"), {"models/", "--force"});
  EXPECT_TRUE(fs::exists(dir.file("ws/models")));
  const RunResult forced = sppnet("map " + q("scene") + " -o " + q("ws") + " --max-features 500 --force");
  ASSERT_EQ(forced.status, 0) << forced.output;
  EXPECT_FALSE(fs::exists(dir.file("ws/models")));

  // No render.json: outdoor. A list may name its images as the model does (relative to images/): the views are
  // named relative to the scene folder all the same.
  fs::remove(dir.file("scene/render.json"));
  {
    std::ifstream in(dir.file("scene/dataset_train.txt"));
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(dir.file("scene/dataset_train.txt")) << std::regex_replace(text, std::regex("images/train/"), "train/");
  }
  const RunResult plain = sppnet("map " + q("scene") + " -o " + q("ws2") + " --max-features 500");
  ASSERT_EQ(plain.status, 0) << plain.output;
  ws = synth::read_workspace(dir.file("ws2"));
  ASSERT_EQ(ws.map.views.size(), 3u);
  EXPECT_EQ(ws.map.views[2].name, KnownPoseScene::train_name(2));
  EXPECT_EQ(ws.scene.kind, synth::SceneKind::outdoor);
  EXPECT_EQ(ws.scene.grid, 32);
  EXPECT_DOUBLE_EQ(ws.scene.metres_per_unit, 1.0);
}

TEST_F(CliMap, BadInputIsOneErrorNamingTheFileAndWritesNothing) {
  const KnownPoseScene scene(dir.file("scene"), 3, 1);
  const std::string run = "map " + q("scene") + " -o " + q("ws") + " --max-features 300";

  fs::rename(dir.file("scene/dataset_test.txt"), dir.file("test.txt"));
  expect_bad_input(sppnet(run), {"dataset_test.txt"});
  fs::rename(dir.file("test.txt"), dir.file("scene/dataset_test.txt"));

  fs::rename(dir.file("scene/images/train/frame-00001.png"), dir.file("frame.png"));
  expect_bad_input(sppnet(run), {"images/train/frame-00001.png", "missing"});
  fs::rename(dir.file("frame.png"), dir.file("scene/images/train/frame-00001.png"));

  {  // a training list naming an image the model does not hold: the list, its line and the name
    std::ofstream out(dir.file("scene/dataset_train.txt"), std::ios::app);
    out << "images/train/frame-00099.png 0 0 0 1 0 0 0\n";
  }
  expect_bad_input(sppnet(run), {"dataset_train.txt:7", "frame-00099.png", "sparse"});

  {  // the same image in both lists
    std::ofstream out(dir.file("scene/dataset_train.txt"));
    out << "Visual Landmark Dataset V1\nImageFile, Camera Position [X Y Z W P Q R]\n\n"
        << KnownPoseScene::train_name(0) << " 0 0 0 1 0 0 0\n"
        << KnownPoseScene::test_name(0) << " 0 0 0 1 0 0 0\n";
  }
  expect_bad_input(sppnet(run), {"dataset_test.txt:4", "frame-00000.png"});

  std::ofstream(dir.file("scene/render.json")) << "{\"kind\": \"attic\"}";
  expect_bad_input(sppnet(run), {"render.json", "attic"});
  std::ofstream(dir.file("scene/render.json")) << "{\"kind\": \"indoor\", \"metres_per_unit\": -2}";
  expect_bad_input(sppnet(run), {"render.json", "metres_per_unit", "-2"});
  std::ofstream(dir.file("scene/render.json")) << "{\"kind\": ";
  expect_bad_input(sppnet(run), {"render.json", "JSON"});

  EXPECT_FALSE(fs::exists(dir.file("ws")));
  expect_bad_input(sppnet("map " + q("nowhere") + " -o " + q("ws")), {"nowhere"});
}

bool colmap_on_path() { return std::system("command -v colmap >/dev/null 2>&1") == 0; }

TEST_F(CliMap, ColmapBuildsTheSameKindOfMapWithTheKnownPoses) {
  const KnownPoseScene scene(dir.file("scene"), 4, 1);
  // Without colmap on PATH: one clear error, nothing written.
  const RunResult missing = sppnet_with_path("/nonexistent", "map " + q("scene") + " -o " + q("ws") + " --colmap");
  expect_bad_input(missing, {"--colmap", "colmap is not on PATH"});
  EXPECT_FALSE(fs::exists(dir.file("ws")));
  if (!colmap_on_path()) GTEST_SKIP() << "colmap is not on PATH: apt-get install colmap (scripts/install-deps.sh does)";

  const RunResult r = sppnet("map " + q("scene") + " -o " + q("ws") + " --colmap --threads 2");
  ASSERT_EQ(r.status, 0) << r.output;
  const synth::Workspace ws = synth::read_workspace(dir.file("ws"));
  EXPECT_EQ(ws.scene.features, synth::kFeaturesColmapDatabase);
  ASSERT_EQ(ws.map.views.size(), 4u);
  ASSERT_EQ(ws.test.size(), 1u);
  EXPECT_EQ(ws.test[0].name, KnownPoseScene::test_name(0));
  EXPECT_GT(ws.test[0].keypoints.size(), 100u);
  for (std::size_t i = 0; i < ws.map.views.size(); ++i) {
    EXPECT_EQ(ws.map.views[i].name, KnownPoseScene::train_name(static_cast<int>(i)));
    EXPECT_LT(synth::position_error(ws.map.views[i].pose, scene.train_poses[i]), 1e-9);
  }
  ASSERT_GT(ws.map.points.size(), 200u) << r.output;
  std::vector<double> distances;
  for (const synth::MapPoint& p : ws.map.points) {
    EXPECT_GE(p.track.size(), 2u);
    for (const synth::Observation& o : p.track) {
      ASSERT_LT(o.view, ws.map.views.size());
      const synth::View& v = ws.map.views[o.view];
      const auto px = synth::project(v.intrinsics, v.pose, p.xyz);
      ASSERT_TRUE(px.has_value());
      // COLMAP's own limit (Mapper.filter_max_reproj_error, 4 px).
      EXPECT_LT(std::hypot(px->x() - v.keypoints[o.keypoint].x, px->y() - v.keypoints[o.keypoint].y), 4.0);
    }
    distances.push_back(scene.distance_to_scene(p.xyz));
  }
  std::sort(distances.begin(), distances.end());
  EXPECT_LT(distances[distances.size() / 2], 0.03);
}

}  // namespace
}  // namespace sppnet::test
