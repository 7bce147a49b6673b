#pragma once
// `sppnet train WS …`: trains SPP-Net on a workspace's training views, a checkpoint after every epoch.
// Registered by the `sppnet` executable only (it reads workspaces, which sppnet-bench does not link).
#include <CLI/CLI.hpp>

namespace sppnet::apps {

void add_train_command(CLI::App& app);

}  // namespace sppnet::apps
