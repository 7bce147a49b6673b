#pragma once
// `sppnet viz WS IMAGE -o OUT.png`: the feature-contribution map of one query image (paper §5): the image read,
// checked and extracted as `localize` does, predicted with contributions, each keypoint the network used drawn by
// the max-pool units it won (apps/report/contribution_plot.h), written atomically; a summary (or --json) is printed.
// Registered by the `sppnet` executable only (it needs OpenCV).
#include <CLI/CLI.hpp>

namespace sppnet::apps {

void add_viz_command(CLI::App& app);

}  // namespace sppnet::apps
