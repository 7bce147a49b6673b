// 7-Scenes: split files, pose files and the import of a tiny scene (2 sequences of 3 frames, a COLMAP text
// model), test frames the model lacks, a model in a frame of its own, and every bad pose or split file ending in a
// FormatError that names the file and line.
#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "tests/support/colmap_writer.h"
#include "synth/io/colmap_model.h"
#include "synth/io/seven_scenes.h"
#include "tests/support/temp_dir.h"

namespace sppnet::test {
namespace {

namespace fs = std::filesystem;

std::string frame(int seq, int i, const std::string& suffix) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "seq-%02d/frame-%06d.%s", seq, i, suffix.c_str());
  return buf;
}

// The camera→world pose of frame i of sequence seq: a turn about y and a centre that differ per frame.
synth::Pose true_pose(int seq, int i) {
  const double angle = 0.1 * (seq * 3 + i);
  synth::Pose p;
  p.q = Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()));
  p.c = Eigen::Vector3d(0.5 * seq, 0.1 * i, -1.0 + 0.01 * i);
  return p;
}

std::string pose_text(const Eigen::Matrix4d& T) {
  std::string s;
  char buf[64];
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      std::snprintf(buf, sizeof buf, "%.9e%s", T(r, c), c < 3 ? "\t" : "\t\n");  // as 7-Scenes writes them
      s += buf;
    }
  }
  return s;
}

void expect_at(const synth::FormatError& e, const std::string& file, const std::string& line) {
  EXPECT_EQ(e.file(), file);
  EXPECT_EQ(e.location(), line) << e.what();
}

class SevenScenes : public ::testing::Test {
 protected:
  TempDir dir;

  // TrainSplit: sequence1; TestSplit: sequence2; frames 0..2 of each, pose files, a COLMAP text model under
  // model/ of every frame (of sequence 1 only unless `with_test_frames`) whose poses are the pose files' moved by
  // 1 cm and turned by 0.5° (the pose files must win), or all identity when `own_frame` (a frame of its own).
  void write_scene(bool with_test_frames = true, bool own_frame = false) {
    dir.write("TrainSplit.txt", "sequence1\n");
    dir.write("TestSplit.txt", "sequence2\n");
    synth::io::ColmapModel m;
    m.cameras.push_back({1, "PINHOLE", 640, 480, {585, 585, 320, 240}, ""});
    uint32_t id = 1;
    for (int seq = 1; seq <= 2; ++seq) {
      fs::create_directories(dir.file(frame(seq, 0, "").substr(0, 6)));
      for (int i = 0; i < 3; ++i) {
        dir.write(frame(seq, i, "pose.txt"), pose_text(true_pose(seq, i).camera_to_world()));
        if (seq == 2 && !with_test_frames) continue;
        synth::io::ColmapImage im;
        im.id = id++;
        im.camera_id = 1;
        if (!own_frame) {
          const synth::Pose p = true_pose(seq, i);
          const synth::Pose moved = synth::Pose::from_qc(
              p.q * Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * EIGEN_PI / 180, Eigen::Vector3d::UnitX())),
              p.c + Eigen::Vector3d(0.01, 0, 0));
          im.q = moved.q;
          im.t = moved.translation();
        }
        im.name = frame(seq, i, "color.png");
        im.points2d = {{100, 100, 1}, {200, 150, 2}};
        m.images.push_back(im);
      }
    }
    for (uint64_t p = 1; p <= 2; ++p) {
      synth::io::ColmapPoint3D pt;
      pt.id = p;
      pt.xyz = Eigen::Vector3d(0.1 * p, 0, 3);
      for (uint32_t i = 1; i < id; ++i) pt.track.push_back({i, static_cast<uint32_t>(p - 1)});
      m.points.push_back(pt);
    }
    fs::create_directories(dir.file("model"));
    write_colmap_text(m, dir.file("model"));
  }

  std::string pose_file(const std::string& content) const { return dir.write("frame-000000.pose.txt", content); }
};

TEST_F(SevenScenes, ImportsSplitAndPoses) {
  write_scene();
  synth::Map map = synth::io::read_colmap(dir.file("model"));
  const synth::io::SevenScenesReport report = synth::io::apply_seven_scenes(map, dir.path(), dir.file("model"));
  EXPECT_EQ(report.train, 3u);
  EXPECT_EQ(report.test, 3u);
  EXPECT_EQ(report.unused, 0u);
  ASSERT_EQ(map.views.size(), 6u);
  EXPECT_EQ(map.points.size(), 2u);
  for (const synth::View& v : map.views) {
    EXPECT_EQ(v.train, v.name.rfind("seq-01/", 0) == 0) << v.name;
    EXPECT_EQ(v.test, v.name.rfind("seq-02/", 0) == 0) << v.name;
    EXPECT_EQ(v.intrinsics.fx, 585);
  }
  const synth::View& v = map.views[4];  // ordered by image id: seq-02, frame 1
  ASSERT_EQ(v.name, "seq-02/frame-000001.color.png");
  EXPECT_LT(synth::position_error(v.pose, true_pose(2, 1)), 1e-8);
  EXPECT_LT(synth::rotation_error_deg(v.pose, true_pose(2, 1)), 1e-6);
}

TEST_F(SevenScenes, ReportsHowFarTheModelIsFromThePoseFiles) {
  write_scene();
  synth::Map map = synth::io::read_colmap(dir.file("model"));
  const synth::io::SevenScenesReport report = synth::io::apply_seven_scenes(map, dir.path(), dir.file("model"));
  EXPECT_NEAR(report.median_position_gap, 0.01, 1e-9);
  EXPECT_NEAR(report.median_rotation_gap_deg, 0.5, 1e-6);
  EXPECT_TRUE(report.held_out_test.empty());
  EXPECT_EQ(report.training_frames_outside, 0u);
}

// A map of the training frames only: the test sequence's frames come from their pose files, in name order.
TEST_F(SevenScenes, TestFramesTheModelLacksComeFromThePoseFiles) {
  write_scene(/*with_test_frames=*/false);
  synth::Map map = synth::io::read_colmap(dir.file("model"));
  const synth::io::SevenScenesReport report = synth::io::apply_seven_scenes(map, dir.path(), dir.file("model"));
  EXPECT_EQ(report.train, 3u);
  EXPECT_EQ(report.test, 0u);
  ASSERT_EQ(report.held_out_test.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const synth::io::SevenScenesFrame& f = report.held_out_test[i];
    EXPECT_EQ(f.name, frame(2, i, "color.png"));
    EXPECT_EQ(f.pose_file, dir.file(frame(2, i, "pose.txt")));
    EXPECT_LT(synth::position_error(f.pose, true_pose(2, i)), 1e-8);
    EXPECT_LT(synth::rotation_error_deg(f.pose, true_pose(2, i)), 1e-6);
  }
  EXPECT_TRUE(report.test_folders_missing.empty());

  // A training frame the model lacks is counted; a test sequence without its folder is reported, not an error.
  dir.write(frame(1, 7, "pose.txt"), pose_text(true_pose(1, 7).camera_to_world()));
  fs::remove_all(dir.file("seq-02"));
  synth::Map again = synth::io::read_colmap(dir.file("model"));
  const synth::io::SevenScenesReport r2 = synth::io::apply_seven_scenes(again, dir.path(), dir.file("model"));
  EXPECT_EQ(r2.training_frames_outside, 1u);
  EXPECT_TRUE(r2.held_out_test.empty());
  EXPECT_EQ(r2.test_folders_missing, std::vector<std::string>{"seq-02"});
  EXPECT_EQ(r2.test_sequences, 1u);
}

// A model in its own frame (here every camera at the origin) would put its points where the pose files' cameras
// do not look: refused, naming the model and the gaps.
TEST_F(SevenScenes, ModelInAFrameOfItsOwnIsRefused) {
  write_scene(/*with_test_frames=*/true, /*own_frame=*/true);
  synth::Map map = synth::io::read_colmap(dir.file("model"));
  const auto e = expect_format_error([&] { synth::io::apply_seven_scenes(map, dir.path(), dir.file("model")); });
  EXPECT_EQ(e.file(), dir.file("model"));
  EXPECT_NE(std::string(e.what()).find("median gaps of"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("over 6 frames"), std::string::npos) << e.what();
}

// A bad pose file of a test frame the model lacks names that file and line.
TEST_F(SevenScenes, BadPoseFileOfAHeldOutTestFrame) {
  write_scene(/*with_test_frames=*/false);
  dir.write(frame(2, 1, "pose.txt"), "1 0 0 0\n0 1 0 0\n0 0 1 zero\n0 0 0 1\n");
  synth::Map map = synth::io::read_colmap(dir.file("model"));
  const auto e = expect_format_error([&] { synth::io::apply_seven_scenes(map, dir.path(), dir.file("model")); });
  expect_at(e, dir.file(frame(2, 1, "pose.txt")), "3");
}

TEST_F(SevenScenes, PoseFileIsCameraToWorld) {
  // A camera at (1, 2, 3) looking along world +x: its optical axis (camera +z) is world +x.
  const std::string path = pose_file("0 0 1 1\n0 1 0 2\n-1 0 0 3\n0 0 0 1\n");
  const synth::Pose p = synth::io::read_seven_scenes_pose(path);
  EXPECT_EQ(p.c, Eigen::Vector3d(1, 2, 3));
  EXPECT_LT((p.to_camera(Eigen::Vector3d(2, 2, 3)) - Eigen::Vector3d(0, 0, 1)).norm(), 1e-12);
}

TEST_F(SevenScenes, SplitNamesSequenceFolders) {
  const auto list = synth::io::read_seven_scenes_split(dir.write("s.txt", "sequence1\n\nsequence12\r\n"));
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0].folder, "seq-01");
  EXPECT_EQ(list[1].folder, "seq-12");
  EXPECT_EQ(list[1].line, 3u);
  EXPECT_EQ(synth::io::seven_scenes_pose_file("seq-01/frame-000007.color.png"), "seq-01/frame-000007.pose.txt");
  EXPECT_EQ(synth::io::seven_scenes_pose_file("frame-000007.color.png"), "");
}

TEST_F(SevenScenes, BadPoseFiles) {
  const std::string id = "1 0 0 0\n0 1 0 0\n0 0 1 0\n";
  auto read = [](const std::string& p) { return [p] { synth::io::read_seven_scenes_pose(p); }; };
  std::string p = pose_file("1 0 0 0\n0 1 x 0\n0 0 1 0\n0 0 0 1\n");
  expect_at(expect_format_error(read(p)), p, "2");
  p = pose_file(id);  // 3 rows
  expect_at(expect_format_error(read(p)), p, "4");
  p = pose_file("1 0 0 0\n0 1 0 0\n0 0 1 0 5\n0 0 0 1\n");  // 5 numbers
  expect_at(expect_format_error(read(p)), p, "3");
  p = pose_file(id + "0 0 0 1\n1 2 3 4\n");  // 5 rows
  expect_at(expect_format_error(read(p)), p, "5");
  p = pose_file("1 0 0 0\n0 1.01 0 0\n0 0 1 0\n0 0 0 1\n");  // row 2 not unit
  expect_at(expect_format_error(read(p)), p, "2");
  p = pose_file("1 0 0 0\n0 1 0 0\n0.1 0 0.995 0\n0 0 0 1\n");  // row 3 not orthogonal to row 1
  expect_at(expect_format_error(read(p)), p, "3");
  p = pose_file("1 0 0 0\n0 1 0 0\n0 0 -1 0\n0 0 0 1\n");  // a reflection
  expect_at(expect_format_error(read(p)), p, "3");
  p = pose_file(id + "0 0 1 1\n");  // not a rigid transform
  expect_at(expect_format_error(read(p)), p, "4");
  p = pose_file("1 0 0 0\n0 1 0 0\n0 0 1 nan\n0 0 0 1\n");
  expect_at(expect_format_error(read(p)), p, "3");
  p = dir.file("missing.pose.txt");
  EXPECT_EQ(expect_format_error(read(p)).file(), p);
  // Rounding far below the tolerance is accepted.
  EXPECT_NO_THROW(synth::io::read_seven_scenes_pose(pose_file("1.0000001 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n")));
}

TEST_F(SevenScenes, MissingPoseFileOfAView) {
  write_scene();
  fs::remove(dir.file(frame(2, 2, "pose.txt")));
  synth::Map map = synth::io::read_colmap(dir.file("model"));
  const auto e = expect_format_error([&] { synth::io::apply_seven_scenes(map, dir.path(), dir.file("model")); });
  EXPECT_NE(std::string(e.what()).find("seq-02/frame-000002.pose.txt"), std::string::npos) << e.what();
}

TEST_F(SevenScenes, BadSplitFiles) {
  auto read = [](const std::string& p) { return [p] { synth::io::read_seven_scenes_split(p); }; };
  for (const char* bad : {"sequence1\nseq2\n", "sequence1\nsequence0\n", "sequence1\nsequence100\n",
                                 "sequence1\nsequence2 extra\n", "sequence1\nsequence-2\n", "sequence1\nsequence1\n",
                                 "sequence1\nsequence\n"}) {
    const std::string p = dir.write("split.txt", bad);
    expect_at(expect_format_error(read(p)), p, "2");
  }
  const std::string missing = dir.file("TrainSplit.txt");
  EXPECT_EQ(expect_format_error(read(missing)).file(), missing);

  write_scene();
  dir.write("TestSplit.txt", "sequence2\nsequence1\n");  // in both splits
  synth::Map map = synth::io::read_colmap(dir.file("model"));
  const auto e = expect_format_error([&] { synth::io::apply_seven_scenes(map, dir.path(), dir.file("model")); });
  expect_at(e, dir.file("TestSplit.txt"), "2");
}

}  // namespace
}  // namespace sppnet::test
