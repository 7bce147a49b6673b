#pragma once
// SIFT's command-line options, the same wherever images are read (`import`, `localize`): the defaults are
// synth::SiftOptions', so a query image is extracted exactly as the workspace's images were.
#include <CLI/CLI.hpp>

#include "synth/sfm/sift.h"

namespace sppnet::apps {

// Returns the --max-features option (its count() says whether it was given).
inline CLI::Option* add_sift_options(CLI::App* cmd, synth::SiftOptions& sift, const std::string& max_features_help) {
  CLI::Option* max_features =
      cmd->add_option("--max-features", sift.max_features, max_features_help)->check(CLI::Range(0, 1 << 20));
  cmd->add_option("--threads", sift.threads, "images extracted at once (0: one per core)")->check(CLI::Range(0, 1024));
  return max_features;
}

}  // namespace sppnet::apps
