#pragma once
// `sppnet info WS`: what a workspace holds, one count per line.
#include <CLI/CLI.hpp>

namespace sppnet::apps {

void add_info_command(CLI::App& app);

}  // namespace sppnet::apps
