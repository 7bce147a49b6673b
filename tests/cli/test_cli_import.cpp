// `sppnet import` and `sppnet info` run as a user runs them, on a tiny dataset written here: summaries, the
// workspace they leave, and bad input of each kind ending in one `error:` line, status 2 and no workspace.
#include <array>
#include <cstdio>
#include <filesystem>
#include <iterator>
#include <fstream>
#include <regex>

#include <gtest/gtest.h>

#include "tests/support/colmap_db_writer.h"
#include "tests/support/colmap_writer.h"
#include "tests/support/temp_dir.h"
#include "synth/io/workspace.h"
#include "run_sppnet.h"
#include "tiny_dataset.h"

namespace sppnet::test {
namespace {

namespace fs = std::filesystem;

// Bad input: status 2 and one error line naming `where`.
void expect_bad_input_at(const RunResult& r, const std::string& where) {
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: " + where), std::string::npos) << r.output;
}

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// Nothing named after the workspace exists beside it: no workspace, no temporary folder.
void expect_no_workspace(const TempDir& dir) {
  for (const auto& e : fs::directory_iterator(dir.path())) {
    EXPECT_EQ(e.path().filename().string().rfind("ws", 0), std::string::npos) << e.path().filename();
  }
}

// A COLMAP database of the tiny dataset's frames under `names` (frame i as names[i]): each frame's keypoints are
// the model's measurements, with their SIFT descriptors.
std::vector<DbImage> database_of(const TinyDataset& data, const std::vector<std::string>& names) {
  std::vector<DbImage> db;
  for (int i = 0; i < static_cast<int>(names.size()); ++i) {
    DbImage im{i + 1, names[i], 4, {}, {}};
    for (int j = 0; j < TinyDataset::kPoints; ++j) {
      const synth::Keypoint& k = data.measurement(i, j);
      for (double v : {k.x, k.y, k.scale, k.orientation}) im.keypoints.push_back(static_cast<float>(v));
      im.descriptors.insert(im.descriptors.end(), k.descriptor.begin(), k.descriptor.end());
    }
    db.push_back(im);
  }
  return db;
}

class CliImport : public ::testing::Test {
 protected:
  TempDir dir;
  TinyDataset data{dir.path()};
  // A path quoted for the shell.
  std::string q(const std::string& name) const {
    std::string quoted(1, '\'');
    quoted.append(dir.file(name)).push_back('\'');
    return quoted;
  }
};

// An image name that leaves the dataset's folder is refused at its line, nothing is written; with
// --allow-outside-names the same file imports (the image it names is the dataset's own, reached from outside).
TEST_F(CliImport, NamesThatLeaveTheDatasetFolderAreRefusedUnlessAllowed) {
  data.write_nvm(dir.file("scene.nvm"));
  std::ifstream in(dir.file("scene.nvm"));
  std::string text{std::istreambuf_iterator<char>(in), {}};
  const std::string first = data.names.front();
  text.replace(text.find(first), first.size(), "../" + fs::path(dir.path()).filename().string() + "/" + first);
  dir.write("outside.nvm", text);
  const RunResult r = sppnet("import nvm " + q("outside.nvm") + " --images " + q("") + " -o " + q("ws") + " --threads 2");
  expect_bad_input_at(r, dir.file("outside.nvm") + ":4: expected an image name inside the dataset's folder");
  EXPECT_NE(r.output.find("a '..' component"), std::string::npos) << r.output;
  expect_no_workspace(dir);
  const RunResult allowed = sppnet("import nvm " + q("outside.nvm") + " --images " + q("") + " -o " + q("ws") +
                                   " --threads 2 --allow-outside-names");
  EXPECT_EQ(allowed.status, 0) << allowed.output;
}

TEST_F(CliImport, ColmapWithTestList) {
  data.write_colmap_text(dir.file("model"));
  dir.write("test.txt", "# the held-out frame\nseq1/frame00003.png\n");
  const RunResult r = sppnet("import colmap " + q("model") + " --images " + q("") + " --test-list " + q("test.txt") +
                       " -o " + q("ws") + " --threads 2");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has_line(r.output, "train views: 2")) << r.output;
  EXPECT_TRUE(has_line(r.output, "test views: 1")) << r.output;
  EXPECT_TRUE(has_line(r.output, "cameras: 1")) << r.output;
  EXPECT_TRUE(has_line(r.output, "points: 12")) << r.output;
  EXPECT_TRUE(has_line(r.output, "observations: 24")) << r.output;
  EXPECT_TRUE(has_line(r.output, "observations matched to a keypoint: 36 of 36 (within 2 px)")) << r.output;
  EXPECT_TRUE(has_line(r.output, "test observations removed: 12")) << r.output;
  EXPECT_TRUE(has_line(r.output, "views with descriptors: 3")) << r.output;

  const synth::Workspace ws = synth::read_workspace(dir.file("ws"));
  EXPECT_EQ(ws.scene.kind, synth::SceneKind::outdoor);
  EXPECT_EQ(ws.scene.grid, 32);
  EXPECT_EQ(ws.scene.intrinsics.width, TinyDataset::kWidth);
  ASSERT_EQ(ws.test.size(), 1u);
  EXPECT_EQ(ws.test[0].name, "seq1/frame00003.png");
  EXPECT_EQ(ws.test[0].keypoints, data.keypoints[2]);  // the CLI's SIFT is the library's, whatever the threads
  for (const synth::MapPoint& p : ws.map.points) {
    for (const synth::Observation& o : p.track) EXPECT_TRUE(ws.map.views[o.view].train);
  }

  const RunResult info = sppnet("info " + q("ws"));
  ASSERT_EQ(info.status, 0) << info.output;
  EXPECT_TRUE(has_line(info.output, "train views: 2")) << info.output;
  EXPECT_TRUE(has_line(info.output, "points: 12")) << info.output;
}

TEST_F(CliImport, ColmapWithDatabaseNeedsNoExtraction) {
  data.write_colmap_text(dir.file("model"));
  const std::vector<DbImage> db = database_of(data, data.names);
  write_colmap_database(dir.file("database.db"), db);
  fs::remove_all(dir.file("seq1"));  // the images are not read
  const RunResult r = sppnet("import colmap " + q("model") + " --images " + q("") + " --database " +
                             q("database.db") + " -o " + q("ws"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has_line(r.output, "observations matched to a keypoint: all (keypoints from the model's database)"))
      << r.output;
  EXPECT_TRUE(has_line(r.output, "observations: 36")) << r.output;
  EXPECT_NE(r.output.find("note: no test views: neither --test-list nor --test-poses given"), std::string::npos)
      << r.output;
  const synth::Workspace ws = synth::read_workspace(dir.file("ws"));
  EXPECT_EQ(ws.map.views[1].keypoints[2].descriptor, data.measurement(1, 2).descriptor);

  write_colmap_database(dir.file("short.db"), {db[0]});  // images 2 and 3 missing
  expect_bad_input_at(sppnet("import colmap " + q("model") + " --images " + q("") + " --database " +
                             q("short.db") + " -o " + q("ws2")),
                      dir.file("short.db") + ": image seq1/frame00002.png");
}

TEST_F(CliImport, NvmWithoutTestListTrainsOnEverything) {
  data.write_nvm(dir.file("scene.nvm"));
  const RunResult r = sppnet("import nvm " + q("scene.nvm") + " --images " + q("") + " --kind indoor -o " + q("ws"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has_line(r.output, "train views: 3")) << r.output;
  EXPECT_TRUE(has_line(r.output, "test views: 0")) << r.output;
  EXPECT_EQ(count_of(r.output, "note: no test views: no --test-list given, so every image trains\n"), 1u) << r.output;
  EXPECT_TRUE(has_line(r.output, "grid: 16")) << r.output;
  EXPECT_TRUE(has_line(r.output, "observations matched to a keypoint: 36 of 36 (within 2 px)")) << r.output;
  // Importing again replaces the workspace.
  const RunResult again = sppnet("import nvm " + q("scene.nvm") + " --images " + q("") + " -o " + q("ws"));
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_EQ(synth::read_workspace(dir.file("ws")).scene.grid, 32);
  EXPECT_EQ(synth::read_workspace(dir.file("ws")).scene.metres_per_unit, 1.0);
}

TEST_F(CliImport, MetresPerUnitIsRecordedForSynthesis) {
  data.write_nvm(dir.file("scene.nvm"));
  const RunResult r =
      sppnet("import nvm " + q("scene.nvm") + " --images " + q("") + " --metres-per-unit 0.25 -o " + q("ws"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(synth::read_workspace(dir.file("ws")).scene.metres_per_unit, 0.25);
  const RunResult bad = sppnet("import nvm " + q("scene.nvm") + " --images " + q("") + " --metres-per-unit 0 -o " + q("ws2"));
  EXPECT_NE(bad.status, 0);
}

TEST_F(CliImport, CambridgeScene) {
  data.write_cambridge(dir.path());
  const RunResult r = sppnet("import cambridge " + q("") + " -o " + q("ws") + " --max-features 500");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has_line(r.output, "train views: 2")) << r.output;
  EXPECT_TRUE(has_line(r.output, "test views: 1")) << r.output;
  // What SIFT kept is recorded, so that `localize` extracts query images the same way.
  const synth::Workspace ws = synth::read_workspace(dir.file("ws"));
  EXPECT_EQ(ws.scene.features, synth::kFeaturesSift);
  EXPECT_EQ(ws.scene.max_features, 500);
  EXPECT_EQ(r.output.find("no test views"), std::string::npos) << r.output;

  // A test list of no image: the import says why it has no test views.
  dir.write("dataset_test.txt", "Visual Landmark Dataset V1\nImageFile, Camera Position [X Y Z W P Q R]\n\n");
  const RunResult none = sppnet("import cambridge " + q("") + " -o " + q("ws2"));
  ASSERT_EQ(none.status, 0) << none.output;
  EXPECT_NE(none.output.find("note: no test views: " + dir.file("dataset_test.txt") + " lists no image\n"),
            std::string::npos)
      << none.output;
}

TEST_F(CliImport, SevenScenesScene) {
  data.write_seven_scenes(dir.file("model"));
  const RunResult r = sppnet("import 7scenes " + q("") + " --model " + q("model") + " -o " + q("ws") + " --threads 2");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has_line(r.output, "train views: 2")) << r.output;
  EXPECT_TRUE(has_line(r.output, "test views: 1")) << r.output;
  EXPECT_TRUE(has_line(r.output, "points: 12")) << r.output;
  const synth::Workspace ws = synth::read_workspace(dir.file("ws"));
  EXPECT_EQ(ws.scene.kind, synth::SceneKind::indoor);
  EXPECT_EQ(ws.scene.grid, 16);
  ASSERT_EQ(ws.test.size(), 1u);
  EXPECT_EQ(ws.test[0].name, "seq-02/frame-000000.color.png");
  EXPECT_LT(synth::position_error(ws.test[0].pose, data.poses[2]), 1e-9);
  EXPECT_LT(synth::rotation_error_deg(ws.test[0].pose, data.poses[2]), 1e-6);
  EXPECT_TRUE(has_line(r.output, "model against the pose files: median gaps 0.000 m and 0.00° over 3 frames")) << r.output;
  EXPECT_EQ(r.output.find("note:"), std::string::npos) << r.output;
}

// The honest map holds the training frames only: the test frame comes from its pose file, with the scene camera,
// and its SIFT keypoints are extracted like the map's.
TEST_F(CliImport, SevenScenesTrainingOnlyModelTakesTestFramesFromThePoseFiles) {
  data.write_seven_scenes(dir.file("model"), /*training_frames_only=*/true);
  const RunResult r = sppnet("import 7scenes " + q("") + " --model " + q("model") + " -o " + q("ws") + " --threads 2");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has_line(r.output, "train views: 2")) << r.output;
  EXPECT_TRUE(has_line(r.output, "test views: 1")) << r.output;
  EXPECT_TRUE(has_line(r.output, "test views not in the map (poses from the pose files of " + dir.file("TestSplit.txt") +
                                     "'s sequences): 1"))
      << r.output;
  const synth::Workspace ws = synth::read_workspace(dir.file("ws"));
  ASSERT_EQ(ws.test.size(), 1u);
  EXPECT_EQ(ws.test[0].name, TinyDataset::seven_scenes_name(2));
  EXPECT_LT(synth::position_error(ws.test[0].pose, data.poses[2]), 1e-9);
  EXPECT_LT(synth::rotation_error_deg(ws.test[0].pose, data.poses[2]), 1e-6);
  EXPECT_EQ(ws.test[0].intrinsics, ws.map.views[0].intrinsics);
  EXPECT_EQ(ws.test[0].keypoints, data.keypoints[2]);
}

// With --database the model's own keypoints are kept, so is every observation and point of the model; the test
// frame the model lacks takes its keypoints from the database too, and no image is read.
TEST_F(CliImport, SevenScenesTrainingOnlyModelWithDatabaseKeepsEveryObservation) {
  data.write_seven_scenes(dir.file("model"), /*training_frames_only=*/true);
  const std::vector<std::string> names{TinyDataset::seven_scenes_name(0), TinyDataset::seven_scenes_name(1),
                                       TinyDataset::seven_scenes_name(2)};
  const std::vector<DbImage> db = database_of(data, names);
  write_colmap_database(dir.file("database.db"), db);
  for (const std::string& name : names) fs::remove(dir.file(name));
  const std::string base = "import 7scenes " + q("") + " --model " + q("model") + " --database ";
  const RunResult r = sppnet(base + q("database.db") + " -o " + q("ws"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has_line(r.output, "observations matched to a keypoint: all (keypoints from the model's database)"))
      << r.output;
  EXPECT_TRUE(has_line(r.output, "points: 12")) << r.output;
  EXPECT_TRUE(has_line(r.output, "observations: 24")) << r.output;  // 12 points in each of the 2 training frames
  EXPECT_TRUE(has_line(r.output, "points removed (seen in fewer than 2 training views): 0")) << r.output;
  const synth::Workspace ws = synth::read_workspace(dir.file("ws"));
  ASSERT_EQ(ws.test.size(), 1u);
  ASSERT_EQ(ws.test[0].keypoints.size(), std::size_t(TinyDataset::kPoints));
  EXPECT_EQ(ws.test[0].keypoints[5].descriptor, data.measurement(2, 5).descriptor);
  EXPECT_EQ(ws.scene.features, synth::kFeaturesColmapDatabase);

  // A database without the test frame: refused, naming the database and the frame, and nothing is written.
  write_colmap_database(dir.file("training.db"), {db[0], db[1]});
  expect_bad_input_at(sppnet(base + q("training.db") + " -o " + q("ws2")), dir.file("training.db") + ": ");
  EXPECT_FALSE(fs::exists(dir.file("ws2")));
}

// No test frame anywhere: the import says so, and why, in one line.
TEST_F(CliImport, SevenScenesWithoutTestFramesSaysWhy) {
  data.write_seven_scenes(dir.file("model"), /*training_frames_only=*/true);
  fs::remove_all(dir.file("seq-02"));
  const RunResult r = sppnet("import 7scenes " + q("") + " --model " + q("model") + " -o " + q("ws") + " --threads 2");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has_line(r.output, "test views: 0")) << r.output;
  EXPECT_EQ(count_of(r.output, "note: no test views: "), 1u) << r.output;
  EXPECT_NE(r.output.find("note: no test views: the model holds none of " + dir.file("TestSplit.txt") +
                          "'s frames and no pose files were found (no folder seq-02 under "),
            std::string::npos)
      << r.output;
}

// A model in a frame of its own (COLMAP's mapper chooses one) is refused, naming the model.
TEST_F(CliImport, SevenScenesModelInAnotherFrameIsRefused) {
  data.write_seven_scenes(dir.file("model"));
  for (int i = 0; i < TinyDataset::kImages; ++i) {  // every pose file 3 m along x of the model's camera
    Eigen::Matrix4d T = data.poses[i].camera_to_world();
    T(0, 3) += 3;
    std::string text;
    for (int row = 0; row < 4; ++row) {
      for (int col = 0; col < 4; ++col) text += exact_text(T(row, col)) + (col < 3 ? " " : "\n");
    }
    dir.write(TinyDataset::seven_scenes_name(i).substr(0, 19) + ".pose.txt", text);
  }
  const RunResult r = sppnet("import 7scenes " + q("") + " --model " + q("model") + " -o " + q("ws"));
  expect_bad_input_at(r, dir.file("model") + ": expected poses in the pose files' frame");
  EXPECT_NE(r.output.find("median gaps of 3 m"), std::string::npos) << r.output;
  expect_no_workspace(dir);
}

TEST_F(CliImport, SevenScenesBadPoseFile) {
  data.write_seven_scenes(dir.file("model"));
  dir.write("seq-01/frame-000001.pose.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n");
  const RunResult r = sppnet("import 7scenes " + q("") + " --model " + q("model") + " -o " + q("ws"));
  expect_bad_input_at(r, dir.file("seq-01/frame-000001.pose.txt") + ":4: ");
  expect_no_workspace(dir);
}

TEST_F(CliImport, SevenScenesBadSplitFile) {
  data.write_seven_scenes(dir.file("model"));
  dir.write("TestSplit.txt", "sequence2\nseq3\n");
  const RunResult r = sppnet("import 7scenes " + q("") + " --model " + q("model") + " -o " + q("ws"));
  expect_bad_input_at(r, dir.file("TestSplit.txt") + ":2: ");
  expect_no_workspace(dir);
}

TEST_F(CliImport, EveryVerbHasHelp) {
  for (const char* verb : {"import nvm", "import colmap", "import cambridge", "import 7scenes", "info"}) {
    const RunResult r = sppnet(std::string(verb) + " --help");
    EXPECT_EQ(r.status, 0) << verb;
    EXPECT_NE(r.output.find("Usage"), std::string::npos) << verb;
  }
}

// One `error: FILE:LINE: …` line (or `error: FILE: …`), status 2, no workspace.
void expect_bad_input(const RunResult& r, const TempDir& dir, const std::string& where) {
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: " + where), std::string::npos) << r.output;
  expect_no_workspace(dir);
}

TEST_F(CliImport, ColmapNaNNamesFileAndLine) {
  data.write_colmap_text(dir.file("model"));
  std::ifstream in(dir.file("model/images.txt"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t line5 = text.find('\n', text.find("\n1 ") + 1) + 1;  // the second image line
  text.replace(line5, text.find(' ', line5) - line5, "nan");  // first POINTS2D x of image 1 … on line 6
  dir.write("model/images.txt", text);
  const RunResult r = sppnet("import colmap " + q("model") + " --images " + q("") + " -o " + q("ws"));
  expect_bad_input(r, dir, dir.file("model/images.txt") + ":");
  EXPECT_TRUE(std::regex_search(r.output, std::regex("images\\.txt:[0-9]+: expected"))) << r.output;
}

TEST_F(CliImport, UnknownCameraModel) {
  data.write_colmap_text(dir.file("model"));
  dir.write("model/cameras.txt", "1 FISHEYE_9000 320 240 300 160 120\n");
  expect_bad_input(sppnet("import colmap " + q("model") + " --images " + q("") + " -o " + q("ws")), dir,
                   dir.file("model/cameras.txt"));
}

TEST_F(CliImport, TruncatedNvm) {
  data.write_nvm(dir.file("scene.nvm"));
  const auto size = fs::file_size(dir.file("scene.nvm"));
  fs::resize_file(dir.file("scene.nvm"), size / 2);
  expect_bad_input(sppnet("import nvm " + q("scene.nvm") + " --images " + q("") + " -o " + q("ws")), dir,
                   dir.file("scene.nvm") + ":");
}

TEST_F(CliImport, MissingImage) {
  data.write_colmap_text(dir.file("model"));
  fs::remove(dir.file("seq1/frame00002.png"));
  expect_bad_input(sppnet("import colmap " + q("model") + " --images " + q("") + " -o " + q("ws")), dir,
                   dir.file("seq1/frame00002.png"));
  data.write_nvm(dir.file("scene.nvm"));
  expect_bad_input(sppnet("import nvm " + q("scene.nvm") + " --images " + q("") + " -o " + q("ws")), dir,
                   dir.file("seq1/frame00002.png"));
}

TEST_F(CliImport, TestListNamingNoImage) {
  data.write_colmap_text(dir.file("model"));
  dir.write("test.txt", "seq1/frame00003.png\nseq9/nothing.png\n");
  expect_bad_input(sppnet("import colmap " + q("model") + " --images " + q("") + " --test-list " + q("test.txt") +
                          " -o " + q("ws")),
                   dir, dir.file("test.txt") + ":2: expected the name of an image in the model");
}

TEST_F(CliImport, InfoOnDamagedWorkspace) {
  data.write_nvm(dir.file("scene.nvm"));
  ASSERT_EQ(sppnet("import nvm " + q("scene.nvm") + " --images " + q("") + " -o " + q("ws")).status, 0);
  fs::resize_file(dir.file("ws/train.views"), fs::file_size(dir.file("ws/train.views")) - 3);
  const RunResult r = sppnet("info " + q("ws"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: " + dir.file("ws/train.views") + ": expected"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace sppnet::test
