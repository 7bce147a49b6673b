#include "synth/io/view_lookup.h"

#include <filesystem>
#include <tuple>

namespace sppnet::synth {

namespace fs = std::filesystem;

namespace {

// "a/./b/c.png" → {"a", "b", "c.png"}; no root, no empty or "." parts.
std::vector<std::string> components(const fs::path& p) {
  std::vector<std::string> out;
  for (const fs::path& part : p.lexically_normal().relative_path()) {
    if (!part.empty() && part != ".") out.push_back(part.string());
  }
  return out;
}

}  // namespace

ViewLookup::ViewLookup(const Workspace& ws) {
  for (const std::vector<View>* views : {&ws.map.views, &ws.test}) {
    for (const View& v : *views) {
      std::vector<std::string> parts = components(v.name);
      if (parts.empty()) continue;
      Entry e{{}, parts.back(), v.name};
      parts.pop_back();
      e.folders = std::move(parts);
      by_stem_[fs::path(e.file).stem().string()].push_back(std::move(e));
    }
  }
}

std::optional<std::string> ViewLookup::find(const std::string& image_path) const {
  std::error_code ec;
  fs::path absolute = fs::absolute(image_path, ec);
  if (ec) absolute = image_path;
  const std::vector<std::string> parts = components(absolute);
  if (parts.empty()) return std::nullopt;
  const std::string& file = parts.back();

  const Entry* best = nullptr;
  std::tuple<std::size_t, bool> best_score{0, false};  // (components matched, exact extension)
  const auto found = by_stem_.find(fs::path(file).stem().string());
  if (found == by_stem_.end()) return std::nullopt;
  for (const Entry& e : found->second) {
    if (e.folders.size() + 1 > parts.size()) continue;
    bool folders_match = true;
    for (std::size_t k = 0; k < e.folders.size() && folders_match; ++k) {
      folders_match = e.folders[e.folders.size() - 1 - k] == parts[parts.size() - 2 - k];
    }
    if (!folders_match) continue;
    const std::tuple<std::size_t, bool> score{e.folders.size() + 1, e.file == file};
    // Equal scores keep the earlier view.
    if (!best || score > best_score) {
      best = &e;
      best_score = score;
    }
  }
  if (!best) return std::nullopt;
  return best->name;
}

}  // namespace sppnet::synth
