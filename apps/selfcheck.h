#pragma once
#include <CLI/CLI.hpp>

namespace sppnet::apps {
// `sppnet selfcheck`: runs every GEMM layout on the chosen device against its Eigen twin and reports the errors.
void add_selfcheck_command(CLI::App& app);
}  // namespace sppnet::apps
