#include "apps/evaluation/query_images.h"

#include <filesystem>
#include <optional>

#include <unistd.h>

#include "apps/evaluation/model_file.h"
#include "synth/core/atomic_write.h"
#include "synth/io/view_lookup.h"

namespace sppnet::apps {

namespace fs = std::filesystem;

synth::SiftOptions query_sift_options(const synth::Workspace& ws, synth::SiftOptions sift, bool max_features_given,
                                      FILE* notes) {
  if (!max_features_given && ws.scene.features == synth::kFeaturesSift) sift.max_features = ws.scene.max_features;
  if (ws.scene.features == synth::kFeaturesColmapDatabase)
    std::fprintf(notes,
                 "note: the workspace's keypoints are COLMAP's (its database.db); query images get OpenCV SIFT, whose "
                 "keypoints and descriptors differ a little\n");
  return sift;
}

std::vector<Query> read_queries(const synth::Workspace& ws, const std::vector<std::string>& images,
                                const synth::SiftOptions& sift) {
  std::vector<std::vector<synth::Keypoint>> keypoints =
      synth::extract_sift_for_images(images, ws.scene.intrinsics, sift);
  const synth::ViewLookup lookup(ws);
  std::vector<Query> out(images.size());
  for (std::size_t i = 0; i < images.size(); ++i) {
    const std::optional<std::string> name = lookup.find(images[i]);
    out[i].workspace_view = name.has_value();
    out[i].view.name = name ? *name : fs::path(images[i]).filename().string();
    out[i].view.intrinsics = ws.scene.intrinsics;
    out[i].view.keypoints = std::move(keypoints[i]);
  }
  return out;
}

void check_output_file(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec))
    throw synth::FormatError::whole_file(path, "a file name to write", "a folder of that name");
  synth::require_regular_or_new(path);  // a FIFO or a device is never replaced by a report
  // The nearest existing folder above it is where the missing folders (or the file) get created.
  fs::path dir = fs::path(path).parent_path();
  while (!dir.empty() && !fs::exists(dir, ec)) dir = dir.parent_path();
  if (dir.empty()) dir = ".";
  if (!fs::is_directory(dir, ec))
    throw synth::FormatError::whole_file(path, "a path through folders", dir.string() + " being a file");
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    throw synth::FormatError::whole_file(path, "a folder this user may write in", dir.string() + " read-only");
}

QueryVerbInputs open_query_verb(QueryVerbArgs& a) {
  QueryVerbInputs in{synth::read_workspace(a.workspace), load_model(a.workspace, a.model), a.json ? stderr : stdout};
  print_model(in.notes, a.model, in.model, in.ws.scene.grid);
  a.sift = query_sift_options(in.ws, a.sift, a.max_features_given, in.notes);
  std::fflush(in.notes);
  return in;
}

}  // namespace sppnet::apps
