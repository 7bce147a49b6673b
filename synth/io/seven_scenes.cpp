#include "synth/io/seven_scenes.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <unordered_map>
#include <unordered_set>

#include "synth/core/format_error.h"
#include "synth/io/text_lines.h"

namespace sppnet::synth::io {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kSequencePrefix = "sequence";
constexpr std::string_view kPoseSuffix = ".pose.txt", kColourSuffix = ".color.png";

bool ends_with(std::string_view s, std::string_view suffix) {
  return s.size() > suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Whether the sequence folder is there; a path there that is not a folder is bad input.
bool sequence_folder_exists(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return false;
  if (!fs::is_directory(dir, ec)) throw FormatError::whole_file(dir.string(), "a sequence folder", "not a folder");
  return true;
}

// The colour frames of a sequence folder that have a pose file, sorted: "seq-02/frame-000000.color.png", ….
std::vector<std::string> frames_with_pose_files(const fs::path& scene_dir, const std::string& folder) {
  std::vector<std::string> out;
  std::error_code ec;
  for (fs::directory_iterator it(scene_dir / folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string file = it->path().filename().string();
    if (file.rfind("frame-", 0) != 0 || !ends_with(file, kPoseSuffix)) continue;
    out.push_back(folder + "/" + file.substr(0, file.size() - kPoseSuffix.size()) + std::string(kColourSuffix));
  }
  if (ec) throw FormatError::whole_file((scene_dir / folder).string(), "a readable sequence folder", ec.message());
  std::sort(out.begin(), out.end());
  return out;
}

double median(std::vector<double> v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

std::string two_digits(int64_t n) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%02d", static_cast<int>(n));
  return buf;
}

}  // namespace

std::vector<SequenceEntry> read_seven_scenes_split(const std::string& path) {
  TextLines in(path);
  std::vector<SequenceEntry> out;
  std::unordered_map<std::string, std::size_t> seen;
  std::string_view line;
  while (in.next_content(line)) {
    Tokens tok(in, line);
    const std::string_view word = tok.word("a sequence (sequence1, sequence2, …)");
    int64_t n = 0;
    if (word.size() <= kSequencePrefix.size() || word.substr(0, kSequencePrefix.size()) != kSequencePrefix ||
        !parse_int64(word.substr(kSequencePrefix.size()), n) || n < 1 || n > 99 ||
        word.find_first_of("+-", kSequencePrefix.size()) != std::string_view::npos) {
      in.fail("a sequence sequenceN with N from 1 to 99", quote_found(word));
    }
    tok.expect_end("the sequence");
    SequenceEntry e{"seq-" + two_digits(n), in.line_number()};
    const auto [it, fresh] = seen.try_emplace(e.folder, e.line);
    if (!fresh) {
      in.fail("each sequence once", quote_found(word) + " again (first on line " + std::to_string(it->second) + ")");
    }
    out.push_back(std::move(e));
  }
  return out;
}

Eigen::Matrix4d read_seven_scenes_pose_matrix(const std::string& path) {
  TextLines in(path);
  Eigen::Matrix4d T;
  std::string_view line;
  for (int r = 0; r < 4; ++r) {
    line = in.require_content("row " + std::to_string(r + 1) + " of the 4×4 camera→world matrix");
    Tokens tok(in, line);
    const auto row = tok.numbers<4>("row " + std::to_string(r + 1) + " of the 4×4 camera→world matrix");
    tok.expect_end("the matrix row");
    for (int c = 0; c < 4; ++c) T(r, c) = row[c];
  }
  if (in.next_content(line)) in.fail("end of file after the 4 matrix rows", quote_found(line));

  // Rows of the rotation: row i must be unit and orthogonal to the rows before it; the first row that is not
  // names the line.
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const double tol = kSevenScenesRigidTolerance;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j <= i; ++j) {
      const double dot = R.row(i).dot(R.row(j));
      const double gap = std::abs(dot - (i == j ? 1.0 : 0.0));
      if (!(gap <= tol)) {
        const std::string what = i == j ? "|row " + std::to_string(i + 1) + "|² = " + std::to_string(dot)
                                        : "row " + std::to_string(i + 1) + " · row " + std::to_string(j + 1) + " = " +
                                              std::to_string(dot);
        throw FormatError::at_line(path, static_cast<std::size_t>(i + 1), "an orthonormal rotation (rows 1-3)", what);
      }
    }
  }
  if (!(R.determinant() > 0)) {
    throw FormatError::at_line(path, 3, "a rotation (determinant +1)",
                               "a reflection (determinant " + std::to_string(R.determinant()) + ")");
  }
  const Eigen::RowVector4d last = T.row(3);
  if (!((last - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() <= tol)) {
    throw FormatError::at_line(path, 4, "the last row 0 0 0 1",
                               std::to_string(last[0]) + " " + std::to_string(last[1]) + " " +
                                   std::to_string(last[2]) + " " + std::to_string(last[3]));
  }
  return T;
}

Pose read_seven_scenes_pose(const std::string& path) {
  return Pose::from_camera_to_world(read_seven_scenes_pose_matrix(path));
}

std::string seven_scenes_pose_file(const std::string& view_name) {
  const std::size_t slash = view_name.find('/');
  if (slash == std::string::npos || view_name.find('/', slash + 1) != std::string::npos) return {};
  if (view_name.size() <= kColourSuffix.size() + slash + 1 || !ends_with(view_name, kColourSuffix)) return {};
  return view_name.substr(0, view_name.size() - kColourSuffix.size()) + std::string(kPoseSuffix);
}

SevenScenesReport apply_seven_scenes(Map& map, const std::string& scene_dir, const std::string& model_where) {
  const std::string train_path = (fs::path(scene_dir) / "TrainSplit.txt").string();
  const std::string test_path = (fs::path(scene_dir) / "TestSplit.txt").string();
  const auto train = read_seven_scenes_split(train_path);
  const auto test = read_seven_scenes_split(test_path);

  std::unordered_map<std::string, bool> is_train;  // sequence folder → train (true) or test (false)
  for (const SequenceEntry& e : train) is_train.emplace(e.folder, true);
  for (const SequenceEntry& e : test) {
    if (is_train.count(e.folder)) {
      throw FormatError::at_line(test_path, e.line, "test sequences that are not training sequences",
                                 e.folder + ", also in " + train_path);
    }
    is_train.emplace(e.folder, false);
  }

  SevenScenesReport report;
  report.test_sequences = test.size();
  std::unordered_set<std::string> in_model;
  std::vector<double> position_gaps, rotation_gaps;  // the model's pose against the pose file's
  for (View& v : map.views) {
    in_model.insert(v.name);
    v.train = v.test = false;
    const std::string folder = v.name.substr(0, v.name.find('/'));
    const auto it = is_train.find(folder);
    if (it == is_train.end()) {
      ++report.unused;
      continue;
    }
    const std::string pose_file = seven_scenes_pose_file(v.name);
    if (pose_file.empty()) {
      throw FormatError::whole_file(model_where, "image names seq-XX/frame-XXXXXX.color.png", quote_found(v.name));
    }
    const Pose from_file = read_seven_scenes_pose((fs::path(scene_dir) / pose_file).string());
    position_gaps.push_back(position_error(v.pose, from_file));
    rotation_gaps.push_back(rotation_error_deg(v.pose, from_file));
    v.pose = from_file;
    (it->second ? v.train : v.test) = true;
    ++(it->second ? report.train : report.test);
  }

  // The pose files win, so the model's points must already be in their frame. A model in a frame of its own is
  // refused, not aligned here: fitting a similarity would also hide a model that is simply wrong.
  if (!position_gaps.empty()) {
    report.median_position_gap = median(position_gaps);
    report.median_rotation_gap_deg = median(rotation_gaps);
    if (!(report.median_position_gap <= kSevenScenesFrameGapM &&
          report.median_rotation_gap_deg <= kSevenScenesFrameGapDeg)) {
      throw FormatError::whole_file(
          model_where,
          "poses in the pose files' frame (median gaps within " + short_number(kSevenScenesFrameGapM) + " m and " +
              short_number(kSevenScenesFrameGapDeg) + "°)",
          "median gaps of " + short_number(report.median_position_gap) + " m and " +
              short_number(report.median_rotation_gap_deg) + "° over " + std::to_string(position_gaps.size()) +
              " frames (triangulate the model with the pose files' poses, or align it to them)");
    }
  }

  // Frames the model lacks: a test sequence's are tested with their pose files' poses, a training sequence's counted.
  for (const SequenceEntry& e : test) {
    if (!sequence_folder_exists(fs::path(scene_dir) / e.folder)) {
      report.test_folders_missing.push_back(e.folder);
      continue;
    }
    for (const std::string& name : frames_with_pose_files(scene_dir, e.folder)) {
      if (in_model.count(name)) continue;
      const std::string pose_file = (fs::path(scene_dir) / seven_scenes_pose_file(name)).string();
      report.held_out_test.push_back({name, pose_file, read_seven_scenes_pose(pose_file)});
    }
  }
  for (const SequenceEntry& e : train) {
    if (!sequence_folder_exists(fs::path(scene_dir) / e.folder)) continue;
    for (const std::string& name : frames_with_pose_files(scene_dir, e.folder)) {
      report.training_frames_outside += in_model.count(name) ? 0 : 1;
    }
  }
  return report;
}

}  // namespace sppnet::synth::io
