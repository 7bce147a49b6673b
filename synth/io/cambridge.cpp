#include "synth/io/cambridge.h"

#include <algorithm>
#include <unordered_map>

#include "synth/core/conventions.h"
#include "synth/core/format_error.h"
#include "synth/io/text_lines.h"

namespace sppnet::synth::io {

std::vector<PoseEntry> read_cambridge_list(const std::string& path) {
  TextLines in(path);
  std::string_view line;
  for (int i = 0; i < 3; ++i) {
    if (!in.next(line)) {
      throw FormatError::at_line(path, in.line_number() + 1, "3 header lines", "end of file");
    }
  }
  std::vector<PoseEntry> out;
  std::unordered_map<std::string, std::size_t> seen;
  while (in.next_content(line)) {
    Tokens tok(in, line);
    PoseEntry e;
    e.line = in.line_number();
    e.name = std::string(tok.image_name("an image name"));
    const auto c = tok.numbers<3>("the camera position (X Y Z)");
    const auto q = tok.numbers<4>("the quaternion (W P Q R)");
    tok.expect_end("the pose");
    const Eigen::Quaterniond quat = quaternion_wxyz(q[0], q[1], q[2], q[3]);
    if (!is_unit_quaternion(quat)) in.fail("a unit quaternion", "norm " + std::to_string(quat.norm()));
    e.pose = pose_from_cambridge(quat, Eigen::Vector3d(c[0], c[1], c[2]));
    const auto [it, fresh] = seen.try_emplace(name_without_extension(e.name), e.line);
    if (!fresh) {
      in.fail("each image once", quote_found(e.name) + " again (first on line " + std::to_string(it->second) + ")");
    }
    out.push_back(std::move(e));
  }
  return out;
}

std::string name_without_extension(std::string_view name) {
  const std::size_t slash = name.find_last_of('/');
  const std::size_t dot = name.find_last_of('.');
  if (dot == std::string_view::npos || (slash != std::string_view::npos && dot < slash)) return std::string(name);
  return std::string(name.substr(0, dot));
}

SplitReport apply_cambridge_split(Map& map, const std::vector<PoseEntry>& train, const std::vector<PoseEntry>& test,
                                  const std::string& test_list_path) {
  std::unordered_map<std::string, std::size_t> by_name;
  for (std::size_t i = 0; i < map.views.size(); ++i) by_name.emplace(name_without_extension(map.views[i].name), i);

  SplitReport report;
  auto mark = [&](const std::vector<PoseEntry>& list, bool is_train) {
    for (const PoseEntry& e : list) {
      const auto it = by_name.find(name_without_extension(e.name));
      if (it == by_name.end()) {
        (is_train ? report.missing_train : report.missing_test).push_back(e.name);
        continue;
      }
      View& v = map.views[it->second];
      if (!is_train && v.train) {
        throw FormatError::at_line(test_list_path, e.line, "test images that are not training images",
                                   quote_found(e.name) + ", also in the training list");
      }
      (is_train ? v.train : v.test) = true;
      ++(is_train ? report.train : report.test);
      report.max_position_gap = std::max(report.max_position_gap, position_error(v.pose, e.pose));
      report.max_rotation_gap_deg = std::max(report.max_rotation_gap_deg, rotation_error_deg(v.pose, e.pose));
    }
  };
  mark(train, true);
  mark(test, false);
  return report;
}

}  // namespace sppnet::synth::io
