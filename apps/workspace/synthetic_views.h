#pragma once
// The workspace's synthetic views (WS/synth.views, written by `sppnet synth`) as a trainer's view source: each
// view is rebuilt from its compact record (map references, geometry, noise seed) when a batch asks for it.
#include <memory>
#include <string>

#include "net/view_source.h"
#include "synth/io/workspace.h"

namespace sppnet::apps {

// `ws` is the workspace read from `workspace_dir` and must outlive the source. FormatError naming WS/synth.views
// when it is missing ("run sppnet synth WS first"), damaged or made from another map.
std::unique_ptr<net::ViewSource> open_synthetic_views(const std::string& workspace_dir, const synth::Workspace& ws);

}  // namespace sppnet::apps
