#include "synth/io/seven_scenes.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <unordered_map>

#include "synth/core/format_error.h"
#include "synth/io/text_lines.h"

namespace sppnet::synth::io {

namespace {

constexpr std::string_view kSequencePrefix = "sequence";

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
  constexpr std::string_view suffix = ".color.png";
  const std::size_t slash = view_name.find('/');
  if (slash == std::string::npos || view_name.find('/', slash + 1) != std::string::npos) return {};
  if (view_name.size() <= suffix.size() + slash + 1 ||
      view_name.compare(view_name.size() - suffix.size(), suffix.size(), suffix) != 0) {
    return {};
  }
  return view_name.substr(0, view_name.size() - suffix.size()) + ".pose.txt";
}

SevenScenesReport apply_seven_scenes(Map& map, const std::string& scene_dir, const std::string& model_where) {
  namespace fs = std::filesystem;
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
  for (View& v : map.views) {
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
    v.pose = read_seven_scenes_pose((fs::path(scene_dir) / pose_file).string());
    (it->second ? v.train : v.test) = true;
    ++(it->second ? report.train : report.test);
  }
  return report;
}

}  // namespace sppnet::synth::io
