// Test images that the reconstruction does not hold (a map of the training images only, as honest protocols
// build it) are imported all the same, with the poses the dataset gives and the scene camera, SIFT extracted:
// `import cambridge` takes them from dataset_test.txt, `import colmap --test-poses` from a Cambridge-style list
// or a second COLMAP model. The map is the training images' map of a rendered scene of known poses
// (`sppnet map`), written as an NVM and as a COLMAP model.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/support/colmap_writer.h"
#include "tests/support/temp_dir.h"
#include "known_pose_scene.h"
#include "run_sppnet.h"
#include "synth/io/workspace.h"

namespace sppnet::test {
namespace {

namespace fs = std::filesystem;

constexpr int kTrain = 4, kTest = 2;

class CliImportHeldOut : public ::testing::Test {
 protected:
  TempDir dir;
  KnownPoseScene scene{dir.file("scene"), kTrain, kTest};
  synth::Workspace mapped;

  std::string q(const std::string& name) const { return "'" + dir.file(name) + "'"; }

  void SetUp() override {
    const RunResult r = sppnet("map " + q("scene") + " -o " + q("mapped") + " --max-features 800");
    ASSERT_EQ(r.status, 0) << r.output;
    mapped = synth::read_workspace(dir.file("mapped"));
    ASSERT_GT(mapped.map.points.size(), 100u);
  }

  // The training images' map as VisualSFM writes it: names relative to the scene, measurements from the centre.
  void write_nvm(const std::string& path) const {
    std::ofstream out(path);
    out << "NVM_V3\n\n" << mapped.map.views.size() << "\n";
    for (const synth::View& v : mapped.map.views) {
      out << v.name << " " << exact_text(v.intrinsics.fx) << " " << exact_text(v.pose.q.w()) << " "
          << exact_text(v.pose.q.x()) << " " << exact_text(v.pose.q.y()) << " " << exact_text(v.pose.q.z()) << " "
          << exact_text(v.pose.c.x()) << " " << exact_text(v.pose.c.y()) << " " << exact_text(v.pose.c.z()) << " 0 0\n";
    }
    out << mapped.map.points.size() << "\n";
    for (const synth::MapPoint& p : mapped.map.points) {
      out << exact_text(p.xyz.x()) << " " << exact_text(p.xyz.y()) << " " << exact_text(p.xyz.z()) << " 128 128 128 "
          << p.track.size();
      for (const synth::Observation& o : p.track) {
        const synth::Keypoint& k = mapped.map.views[o.view].keypoints[o.keypoint];
        out << " " << o.view << " " << o.keypoint << " " << exact_text(k.x - KnownPoseScene::kWidth / 2.0) << " "
            << exact_text(k.y - KnownPoseScene::kHeight / 2.0);
      }
      out << "\n";
    }
    out << "\n0\n";
  }

  void write_colmap(const std::string& model_dir, const std::vector<synth::View>& views, bool with_points) const {
    write_colmap_model(scene, mapped, model_dir, views, with_points);
  }

  // The test views as the dataset gives them: names and poses of the list, the scene camera, SIFT keypoints.
  void expect_held_out_test_views(const synth::Workspace& ws, const std::string& prefix) const {
    ASSERT_EQ(ws.test.size(), std::size_t(kTest));
    for (int i = 0; i < kTest; ++i) {
      const synth::View& v = ws.test[i];
      EXPECT_EQ(prefix + KnownPoseScene::test_name(i).substr(std::string("images/").size()), v.name);
      EXPECT_TRUE(v.test);
      EXPECT_FALSE(v.train);
      EXPECT_LT(synth::position_error(v.pose, scene.test_poses[i]), 1e-9) << v.name;
      EXPECT_LT(synth::rotation_error_deg(v.pose, scene.test_poses[i]), 1e-6) << v.name;
      EXPECT_EQ(v.intrinsics, scene.camera);
      EXPECT_GT(v.keypoints.size(), 100u) << v.name;
      EXPECT_NE(v.keypoints.front().descriptor, (std::array<uint8_t, 128>{})) << v.name;
    }
    EXPECT_EQ(ws.map.views.size(), std::size_t(kTrain));
    EXPECT_GT(ws.map.points.size(), mapped.map.points.size() / 2);
    for (const synth::MapPoint& p : ws.map.points) {
      for (const synth::Observation& o : p.track) ASSERT_LT(o.view, ws.map.views.size());
    }
  }
};

TEST_F(CliImportHeldOut, CambridgeTestsTheListsImagesTheReconstructionLacks) {
  write_nvm(dir.file("scene/reconstruction.nvm"));
  const RunResult r = sppnet("import cambridge " + q("scene") + " -o " + q("ws"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has_line(r.output, "test views: 2")) << r.output;
  EXPECT_NE(r.output.find("test views not in the map (poses from " + dir.file("scene/dataset_test.txt") + "): 2"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("note:"), std::string::npos) << r.output;
  expect_held_out_test_views(synth::read_workspace(dir.file("ws")), "images/");
}

TEST_F(CliImportHeldOut, ColmapTakesTestPosesFromAListOrASecondModel) {
  write_colmap(dir.file("train_model"), mapped.map.views, true);
  const std::string base = "import colmap " + q("train_model") + " --images " + q("scene/images");

  // The Cambridge-style list names images relative to its own folder (images/test/…): they are found under --images.
  const RunResult list = sppnet(base + " --test-poses " + q("scene/dataset_test.txt") + " -o " + q("ws_list"));
  ASSERT_EQ(list.status, 0) << list.output;
  EXPECT_TRUE(has_line(list.output, "test views: 2")) << list.output;
  expect_held_out_test_views(synth::read_workspace(dir.file("ws_list")), "");

  // A second COLMAP model of the test images.
  write_colmap(dir.file("test_model"), mapped.test, false);
  const RunResult model = sppnet(base + " --test-poses " + q("test_model") + " -o " + q("ws_model"));
  ASSERT_EQ(model.status, 0) << model.output;
  expect_held_out_test_views(synth::read_workspace(dir.file("ws_model")), "");

  // A test pose the model holds makes that image a test view of the model (its observations leave the map).
  {
    std::ofstream out(dir.file("mixed.txt"));
    out << "header\nheader\n\ntrain/frame-00001.png 0 0 0 1 0 0 0\n"
        << "test/frame-00000.png " << exact_text(scene.test_poses[0].c.x()) << " "
        << exact_text(scene.test_poses[0].c.y()) << " " << exact_text(scene.test_poses[0].c.z()) << " "
        << exact_text(scene.test_poses[0].q.w()) << " " << exact_text(scene.test_poses[0].q.x()) << " "
        << exact_text(scene.test_poses[0].q.y()) << " " << exact_text(scene.test_poses[0].q.z()) << "\n";
  }
  const RunResult mixed = sppnet(base + " --test-poses " + q("mixed.txt") + " -o " + q("ws_mixed"));
  ASSERT_EQ(mixed.status, 0) << mixed.output;
  const synth::Workspace ws = synth::read_workspace(dir.file("ws_mixed"));
  ASSERT_EQ(ws.test.size(), 2u);
  EXPECT_EQ(ws.map.views.size(), std::size_t(kTrain - 1));
  EXPECT_EQ(ws.test[0].name, "train/frame-00001.png");
  EXPECT_LT(synth::position_error(ws.test[0].pose, scene.train_poses[1]), 1e-9);  // the model's pose
  EXPECT_EQ(ws.test[1].name, "test/frame-00000.png");
  EXPECT_LT(synth::position_error(ws.test[1].pose, scene.test_poses[0]), 1e-9);
}

TEST_F(CliImportHeldOut, BadTestPosesAreOneErrorNamingTheFile) {
  write_colmap(dir.file("train_model"), mapped.map.views, true);
  const std::string base = "import colmap " + q("train_model") + " --images " + q("scene/images") + " -o " + q("ws");
  auto expect_error = [](const RunResult& r, const std::string& piece) {
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("error: "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(piece), std::string::npos) << r.output;
  };
  expect_error(sppnet(base + " --test-poses " + q("scene/dataset_test.txt") + " --test-list " + q("x.txt")),
               "--test-list or --test-poses");
  expect_error(sppnet(base + " --test-poses " + q("nothing.txt")), "nothing.txt");
  {
    std::ofstream out(dir.file("twice.txt"));
    out << "h\nh\n\ntest/frame-00000.png 0 0 0 1 0 0 0\ntest/frame-00000.png 0 0 0 1 0 0 0\n";
  }
  expect_error(sppnet(base + " --test-poses " + q("twice.txt")), "twice.txt");
  {
    std::ofstream out(dir.file("absent.txt"));
    out << "h\nh\n\ntest/frame-00042.png 0 0 0 1 0 0 0\n";
  }
  expect_error(sppnet(base + " --test-poses " + q("absent.txt")), "frame-00042.png");
  EXPECT_FALSE(fs::exists(dir.file("ws")));
}

}  // namespace
}  // namespace sppnet::test
