#include "apps/synthetic_views.h"

#include <filesystem>

#include "synth/format_error.h"

namespace sppnet::apps {

std::unique_ptr<net::ViewSource> open_synthetic_views(const std::string& workspace_dir, const synth::Workspace&) {
  const std::string path = (std::filesystem::path(workspace_dir) / synth::kSynthViewsFile).string();
  throw synth::FormatError::whole_file(path, "synthetic views (run `sppnet synth WS` first)", "none");
}

}  // namespace sppnet::apps
