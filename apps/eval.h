#pragma once
// `sppnet eval WS …`: predicts every test (or training) view of a workspace with a trained model and reports
// median/mean errors, accuracy at the usual thresholds and throughput; writes a per-frame CSV and a CDF plot.
// Registered by the `sppnet` executable only (it reads workspaces, which sppnet-bench does not link).
#include <CLI/CLI.hpp>

namespace sppnet::apps {

void add_eval_command(CLI::App& app);

}  // namespace sppnet::apps
