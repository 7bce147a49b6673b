#include "apps/evaluation/held_out_views.h"

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <unordered_map>

#include "synth/core/format_error.h"
#include "synth/io/cambridge.h"
#include "synth/io/colmap_model.h"

namespace sppnet::apps {

namespace fs = std::filesystem;

std::vector<TestPose> read_test_poses(const std::string& path) {
  std::vector<TestPose> out;
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    const synth::Map model = synth::io::read_colmap(path);
    for (std::size_t i = 0; i < model.views.size(); ++i) {
      const synth::View& v = model.views[i];
      out.push_back({v.name, v.pose, v.intrinsics, path + ": image " + std::to_string(i + 1) + " (" + v.name + ")"});
    }
    return out;
  }
  for (const synth::io::PoseEntry& e : synth::io::read_cambridge_list(path)) {
    out.push_back({e.name, e.pose, std::nullopt, path + ":" + std::to_string(e.line)});
  }
  return out;
}

synth::Intrinsics scene_camera(const synth::Map& map, const std::string& source) {
  for (const synth::View& v : map.views) {
    if (v.train) return v.intrinsics;
  }
  throw std::invalid_argument(source + ": no training views (every view is a test view or unused)");
}

std::vector<TestPose> split_by_test_poses(synth::Map& map, const std::vector<TestPose>& poses,
                                          const std::string& path) {
  std::unordered_map<std::string, std::size_t> exact, stem;
  for (std::size_t i = 0; i < map.views.size(); ++i) {
    exact.emplace(map.views[i].name, i);
    stem.emplace(synth::io::name_without_extension(map.views[i].name), i);
  }
  for (synth::View& v : map.views) {
    v.train = true;
    v.test = false;
  }
  std::unordered_map<std::string, std::string> first_named;  // image key → where
  std::vector<TestPose> outside;
  for (const TestPose& p : poses) {
    const std::string key = synth::io::name_without_extension(p.name);
    const auto [first, fresh] = first_named.try_emplace(key, p.where);
    if (!fresh) {
      throw synth::FormatError::whole_file(path, "each test image once",
                                           synth::quote_found(p.name) + " at " + p.where + " and at " + first->second);
    }
    std::optional<std::size_t> view;
    if (const auto e = exact.find(p.name); e != exact.end()) {
      view = e->second;
    } else if (const auto s = stem.find(key); s != stem.end()) {
      view = s->second;
    }
    if (!view) {
      outside.push_back(p);
      continue;
    }
    synth::View& v = map.views[*view];
    v.train = false;
    v.test = true;
  }
  return outside;
}

std::vector<synth::View> held_out_views(const std::vector<TestPose>& poses, const synth::Intrinsics& camera) {
  std::vector<synth::View> out;
  out.reserve(poses.size());
  for (const TestPose& p : poses) {
    synth::View v;
    v.name = p.name;
    v.intrinsics = p.intrinsics.value_or(camera);
    v.pose = p.pose;
    v.test = true;
    out.push_back(std::move(v));
  }
  return out;
}

}  // namespace sppnet::apps
