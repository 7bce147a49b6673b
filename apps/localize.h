#pragma once
// `sppnet localize WS IMAGE…`: the camera pose of each query image by a trained model — SIFT extracted as
// `import` extracts it, the images checked against the workspace's camera, predicted in batches; poses printed,
// as JSON (--json) or written as CSV (--csv). Registered by the `sppnet` executable only (it needs OpenCV).
#include <CLI/CLI.hpp>

namespace sppnet::apps {

void add_localize_command(CLI::App& app);

}  // namespace sppnet::apps
