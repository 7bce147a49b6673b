#pragma once
// `sppnet import nvm|colmap|cambridge …` (build a workspace) and `sppnet info WS` (what a workspace holds).
// Only the `sppnet` executable registers these: they need OpenCV, which sppnet-bench stays free of.
#include <CLI/CLI.hpp>

namespace sppnet::apps {

void add_import_commands(CLI::App& app);
void add_info_command(CLI::App& app);

}  // namespace sppnet::apps
