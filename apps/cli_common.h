#pragma once
// What every sppnet binary shares: the global options and the error → exit-status policy.
#include <CLI/CLI.hpp>
#include <functional>

namespace sppnet::apps {

void add_global_options(CLI::App& app);  // --device N, --profile

// Parses argv and runs the chosen verb. Bad input (flags, files): "error: …" and status 2; missing Vulkan: the
// install advice and status 2; internal faults: "internal error: …" and status 1.
int run_cli(CLI::App& app, int argc, char** argv);

// Verbs set this to their exit status.
extern int verb_status;

}  // namespace sppnet::apps
