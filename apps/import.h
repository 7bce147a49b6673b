#pragma once
// `sppnet import nvm|colmap|cambridge|7scenes …`: a workspace built from a dataset.
// Only the `sppnet` executable registers these: they need OpenCV, which sppnet-bench stays free of.
#include <CLI/CLI.hpp>

namespace sppnet::apps {

void add_import_commands(CLI::App& app);

}  // namespace sppnet::apps
