#pragma once
// `sppnet devices`: the Vulkan devices found, the one used marked (lavapipe shows as a CPU device).
#include <CLI/CLI.hpp>

namespace sppnet::apps {

void add_devices_command(CLI::App& app);

}  // namespace sppnet::apps
