// The demo places as the rest of the project sees them: the presets parse and their paths keep clear of the
// geometry; the test path is off the training path by what the description promises; a courtyard frame gives
// SIFT plenty of keypoints that match the next frame's; the written folder reads back through the project's
// COLMAP and Cambridge readers with exactly the poses rendered; bad output folders are refused.
#include <filesystem>
#include <fstream>
#include <limits>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "synth/sfm/sift.h"
#include "synth/core/format_error.h"
#include "synth/io/cambridge.h"
#include "synth/io/colmap_model.h"
#include "synth/render/image_renderer.h"
#include "synth/render/presets.h"
#include "synth/render/render_scene.h"
#include "synth/render/trajectory.h"
#include "tests/support/temp_dir.h"

namespace sppnet::test {
namespace {

namespace fs = std::filesystem;
using namespace synth::render;

TEST(RenderPresets, ParseAndKeepClear) {
  ASSERT_EQ(preset_names(), (std::vector<std::string>{"courtyard", "room"}));
  for (const std::string& name : preset_names()) {
    const SceneDescription d = load_preset(name);
    EXPECT_EQ(d.name, name);
    EXPECT_EQ(d.outdoor, name == "courtyard");
    EXPECT_GT(d.surfaces.size(), 10u) << name;
    EXPECT_NO_THROW(check_clearance(d, train_poses(d, d.train_path.frames, 1), "train_path")) << name;
    EXPECT_NO_THROW(check_clearance(d, test_poses(d, d.test_path.frames, 1), "test_path")) << name;
  }
  EXPECT_THROW(load_preset("castle"), std::invalid_argument);
  try {
    load_preset("castle");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("known: courtyard, room"), std::string::npos) << e.what();
  }
}

TEST(RenderPresets, TestPathLeavesTheTrainingPath) {
  // What a test path off the training path must be for the demo's comparison: metres outdoors, decimetres indoors,
  // and tens of degrees.
  for (const auto& [name, least_m] : {std::pair<std::string, double>{"courtyard", 2.0}, {"room", 0.2}}) {
    const SceneDescription d = load_preset(name);
    const double promised = d.test_path.offset - 2 * d.train_path.jitter;
    EXPECT_GE(promised, least_m) << name;
    EXPECT_GE(d.test_path.turn_deg, 15) << name;
    const std::vector<synth::Pose> train = train_poses(d, d.train_path.frames, 1);
    const std::vector<synth::Pose> test = test_poses(d, d.test_path.frames, 1);
    ASSERT_EQ(train.size(), std::size_t(d.train_path.frames));
    ASSERT_EQ(test.size(), std::size_t(d.test_path.frames));
    double nearest_overall = std::numeric_limits<double>::infinity(), least_turn = 180;
    for (const synth::Pose& t : test) {
      double nearest = std::numeric_limits<double>::infinity();
      std::size_t which = 0;
      for (std::size_t i = 0; i < train.size(); ++i) {
        const double dist = synth::position_error(t, train[i]);
        if (dist < nearest) nearest = dist, which = i;
      }
      nearest_overall = std::min(nearest_overall, nearest);
      least_turn = std::min(least_turn, synth::rotation_error_deg(t, train[which]));
    }
    EXPECT_GE(nearest_overall, promised) << name;
    EXPECT_GE(least_turn, d.test_path.turn_deg - 2 * d.train_path.sway_deg - 3) << name;
    EXPECT_GE(least_turn, 10) << name;
    // The paths are not flat: jitter moves the cameras up and down.
    double lo = 1e9, hi = -1e9;
    for (const synth::Pose& p : train) lo = std::min(lo, p.c.z()), hi = std::max(hi, p.c.z());
    EXPECT_GT(hi - lo, 0.2 * d.train_path.jitter) << name;
  }
}

TEST(RenderPresets, CourtyardFrameHasKeypointsThatMatchTheNext) {
  const SceneDescription d = load_preset("courtyard");
  const ImageRenderer renderer(d, 1);
  const synth::Intrinsics K = demo_intrinsics(640, 480);
  const std::vector<synth::Pose> train = train_poses(d, d.train_path.frames, 1);
  cv::Mat gray[2];
  for (int i = 0; i < 2; ++i) {
    const RenderedImage im = renderer.render(K, train[std::size_t(i)]);
    EXPECT_LT(im.sky_fraction, 0.5);
    cv::cvtColor(im.bgr, gray[i], cv::COLOR_BGR2GRAY);
  }
  const std::vector<synth::Keypoint> a = synth::extract_sift(gray[0], {0, 1});
  const std::vector<synth::Keypoint> b = synth::extract_sift(gray[1], {0, 1});
  EXPECT_GE(a.size(), 500u);
  EXPECT_GE(b.size(), 500u);
  // Consecutive frames overlap: Lowe's ratio test keeps many matches.
  cv::Mat da(int(a.size()), 128, CV_32F), db(int(b.size()), 128, CV_32F);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (int k = 0; k < 128; ++k) da.at<float>(int(i), k) = a[i].descriptor[std::size_t(k)];
  for (std::size_t i = 0; i < b.size(); ++i)
    for (int k = 0; k < 128; ++k) db.at<float>(int(i), k) = b[i].descriptor[std::size_t(k)];
  std::vector<std::vector<cv::DMatch>> knn;
  cv::BFMatcher(cv::NORM_L2).knnMatch(da, db, knn, 2);
  int good = 0;
  for (const auto& m : knn) good += m.size() == 2 && m[0].distance < 0.8f * m[1].distance;
  EXPECT_GE(good, 200);
}

// A rendered folder's poses in the order the renderer made them.
struct Rendered {
  std::vector<synth::Pose> train, test;
};

Rendered tiny_render(const SceneDescription& d, const std::string& out, uint64_t seed = 3) {
  RenderSettings s;
  s.preset = d.name;
  s.train_frames = 4;
  s.test_frames = 2;
  s.width = 160;
  s.height = 120;
  s.seed = seed;
  s.threads = 2;
  int calls = 0;
  const RenderReport r = render_dataset(d, s, out, [&](const std::string&, int, int) { ++calls; });
  EXPECT_EQ(calls, 6);
  EXPECT_EQ(r.train, 4);
  EXPECT_EQ(r.test, 2);
  EXPECT_TRUE(fs::equivalent(r.output, out)) << r.output;
  return {train_poses(d, 4, seed), test_poses(d, 2, seed)};
}

TEST(RenderDataset, ReadsBackThroughTheImporters) {
  TempDir dir;
  const SceneDescription d = load_preset("room");
  const std::string out = dir.file("room");
  const Rendered poses = tiny_render(d, out);

  const synth::Map map = synth::io::read_colmap(out + "/sparse");
  ASSERT_EQ(map.views.size(), 6u);
  EXPECT_TRUE(map.points.empty());
  const synth::Intrinsics K = demo_intrinsics(160, 120);
  for (std::size_t i = 0; i < 6; ++i) {
    const synth::View& v = map.views[i];
    const bool train = i < 4;
    const synth::Pose& p = train ? poses.train[i] : poses.test[i - 4];
    EXPECT_EQ(v.name, frame_name(train ? "train" : "test", int(train ? i : i - 4)));
    EXPECT_EQ(v.intrinsics, K);
    EXPECT_TRUE(v.keypoints.empty());
    // COLMAP stores (q, t): exactly what the pose gives, read back to the last bit.
    EXPECT_EQ(v.pose, synth::Pose::from_qt(p.q, p.translation())) << v.name;
    EXPECT_LT(synth::position_error(v.pose, p), 1e-12);
    const cv::Mat img = cv::imread(out + "/images/" + v.name, cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(img.empty()) << v.name;
    EXPECT_EQ(img.cols, 160);
    EXPECT_EQ(img.rows, 120);
    EXPECT_EQ(img.channels(), 3);
  }
  for (const auto& [list, expected] : {std::pair<std::string, const std::vector<synth::Pose>*>{"dataset_train.txt", &poses.train},
                                       {"dataset_test.txt", &poses.test}}) {
    const std::vector<synth::io::PoseEntry> entries = synth::io::read_cambridge_list(out + "/" + list);
    ASSERT_EQ(entries.size(), expected->size()) << list;
    for (std::size_t i = 0; i < entries.size(); ++i) {
      EXPECT_EQ(entries[i].name, "images/" + frame_name(list == "dataset_train.txt" ? "train" : "test", int(i)));
      EXPECT_EQ(entries[i].pose, synth::Pose::from_qc((*expected)[i].q, (*expected)[i].c)) << list << " " << i;
      EXPECT_TRUE(fs::exists(out + "/" + entries[i].name));
    }
  }
  std::ifstream in(out + "/render.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["preset"], "room");
  EXPECT_EQ(j["kind"], "indoor");
  EXPECT_EQ(j["seed"], 3);
  EXPECT_EQ(j["metres_per_unit"], 1);
  EXPECT_EQ(j["train"], 4);
  EXPECT_EQ(j["test"], 2);
  EXPECT_EQ(j["intrinsics"]["fx"], K.fx);
  EXPECT_EQ(j["intrinsics"]["model"], "PINHOLE");
  // Nothing but the folder itself is left beside it.
  for (const auto& e : fs::directory_iterator(dir.path())) EXPECT_EQ(e.path().filename(), "room");
}

TEST(RenderDataset, SameSeedSameImagesOtherSeedOthers) {
  TempDir dir;
  const SceneDescription d = load_preset("room");
  tiny_render(d, dir.file("a"), 5);
  tiny_render(d, dir.file("b"), 5);
  tiny_render(d, dir.file("c"), 6);
  const std::string f = "/images/test/frame-00001.png";
  const cv::Mat a = cv::imread(dir.file("a") + f), b = cv::imread(dir.file("b") + f), c = cv::imread(dir.file("c") + f);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1), 0);
}

TEST(RenderDataset, OutputFoldersThatAreNotOursAreRefused) {
  TempDir dir;
  const SceneDescription d = load_preset("room");
  // A file in the way.
  const std::string file = dir.write("taken", "x");
  const synth::FormatError e1 = expect_format_error([&] { tiny_render(d, file); });
  EXPECT_EQ(e1.file(), file);
  // A folder holding something else: refused and left as it was.
  fs::create_directories(dir.file("other"));
  dir.write("other/notes.txt", "mine");
  const synth::FormatError e2 = expect_format_error([&] { tiny_render(d, dir.file("other")); });
  EXPECT_NE(std::string(e2.what()).find("refusing"), std::string::npos) << e2.what();
  EXPECT_TRUE(fs::exists(dir.file("other/notes.txt")));
  EXPECT_FALSE(fs::exists(dir.file("other/render.json")));
  // An empty folder, and then a previous render, are replaced.
  fs::create_directories(dir.file("empty"));
  tiny_render(d, dir.file("empty"));
  EXPECT_TRUE(fs::exists(dir.file("empty/render.json")));
  tiny_render(d, dir.file("empty"), 9);
  std::ifstream in(dir.file("empty/render.json"));
  EXPECT_EQ(nlohmann::json::parse(in)["seed"], 9);
  // A folder given with a trailing slash is the same folder; nested parents are created.
  tiny_render(d, dir.file("deep/er/out") + "/");
  EXPECT_TRUE(fs::exists(dir.file("deep/er/out/sparse/images.txt")));
  for (const auto& e : fs::directory_iterator(dir.path())) {
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
    EXPECT_EQ(e.path().filename().string().find(".old-"), std::string::npos) << e.path();
  }
  EXPECT_THROW(tiny_render(d, ""), std::invalid_argument);
}

}  // namespace
}  // namespace sppnet::test
