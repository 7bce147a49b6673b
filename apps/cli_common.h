#pragma once
// What every sppnet binary shares: the global options and the error → exit-status policy.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace sppnet::apps {

void add_global_options(CLI::App& app);  // --device N, --profile

// Adds to every option of `app` and its subcommands the checks every value gets, whatever the verb: not empty;
// for a number, all of it a number; for a floating-point one, finite (no nan or inf standing for "the default");
// for an unsigned one, no sign and within 64 bits (no -1 wrapped round to 2^64 - 1). run_cli calls it.
void check_every_option_value(CLI::App& app);

// Parses argv and runs the chosen verb. Bad input (flags, files): "error: …" and status 2; missing Vulkan: the
// install advice and status 2; internal faults: "internal error: …" and status 1.
int run_cli(CLI::App& app, int argc, char** argv);

// The --help heading of the options a user seldom needs: the research knobs, each a field of a recipe
// (apps/recipe/recipe.h). What a user needs stands above it.
inline constexpr const char* kAdvancedOptions = "Advanced (recipe fields: sppnet recipe show cpu)";

// `old_name` as a refused spelling of the option now called `new_name` (hidden from --help): a script that still
// uses it gets one error saying the new name and `why` it changed, rather than "not an option".
void add_renamed_option(CLI::App& cmd, const std::string& old_name, const std::string& new_name, const std::string& why);

// Verbs set this to their exit status.
extern int verb_status;

}  // namespace sppnet::apps
