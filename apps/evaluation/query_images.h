#pragma once
// Query images as the verbs that read them (`localize`, `viz`) turn them into views the predictor takes: SIFT
// extracted as the workspace's import extracted it, the images checked against the workspace's camera, each view
// named (and so seeded) as below.
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "apps/bad_input.h"
#include "apps/sift_options.h"
#include "net/checkpoint.h"
#include "synth/sfm/sift.h"
#include "synth/core/format_error.h"
#include "synth/core/scene.h"
#include "synth/io/workspace.h"

namespace sppnet::apps {

// One query image as the predictor takes it: the workspace's camera and the image's SIFT. Its name seeds the grid
// encoder: the workspace's name for the image when it is one of its views (synth/io/view_lookup.h), so the pose is
// the one `sppnet eval` predicts for that view; else its file name, so an image gives the same pose wherever it
// lies. `workspace_view` says which.
struct Query {
  synth::View view;
  bool workspace_view = false;
};

// The SIFT options for the workspace's query images: `sift` with the max-features the workspace's import kept
// (scene.json records it) unless `max_features_given`. Writes a note to `notes` when the workspace's keypoints are
// COLMAP's, which OpenCV's SIFT matches only roughly.
synth::SiftOptions query_sift_options(const synth::Workspace& ws, synth::SiftOptions sift, bool max_features_given,
                                      FILE* notes);

// Reads and extracts every image (a bad one is a synth::FormatError naming it and, for a wrong size, both sizes).
std::vector<Query> read_queries(const synth::Workspace& ws, const std::vector<std::string>& images,
                                const synth::SiftOptions& sift);

// --encodings K of the verbs that predict poses (eval, localize).
inline constexpr const char* kEncodingsHelp =
    "random keypoint choices per cell to average each pose over (1: the paper's single choice; the first of K is "
    "it, so K = 1 and K > 1 share a seed's first encoding)";

// What every verb that predicts query images takes: the workspace, --model, --seed, --json and SIFT's options.
struct QueryVerbArgs {
  std::string workspace, model;
  uint64_t seed = 0;
  bool json = false;
  synth::SiftOptions sift;          // import's defaults
  bool max_features_given = false;  // else the workspace's (scene.json records what import kept)
};

// Adds those options (the workspace positional first) and the callback: `run()`, with bad workspaces, models,
// images and output paths ending as "error: …" with status 2.
template <typename Run>
void add_query_verb_options(CLI::App* cmd, QueryVerbArgs& a, const std::string& camera_help,
                            const std::string& max_features_help, Run run) {
  cmd->add_option("workspace", a.workspace, "the workspace folder (its camera: " + camera_help + ")")->required();
  cmd->add_option("--model", a.model, "model file (default: WS/models/model.sppc)");
  // A negative seed is refused, not wrapped round (apps/cli_common.h checks every unsigned value).
  cmd->add_option("--seed", a.seed, "seed of the grid encoder's keypoint choice per cell (as eval's)");
  cmd->add_flag("--json", a.json, "print one JSON document");
  CLI::Option* max_features = add_sift_options(cmd, a.sift, max_features_help);
  cmd->callback(as_bad_input<synth::FormatError, net::CheckpointError>([&a, max_features, run]() mutable {
    a.max_features_given = max_features->count() > 0;
    run();
  }));
}

// Checks an output file's path before any work: not a folder, in a folder that exists or can be created, which
// this user may write in. A synth::FormatError names the path and what is wrong.
void check_output_file(const std::string& path);

// The workspace and model a query verb reads, the model line printed (to stderr with --json, which keeps stdout
// one JSON document, else stdout: `notes`) and `a.sift` set for the workspace (query_sift_options).
struct QueryVerbInputs {
  synth::Workspace ws;
  net::Checkpoint model;
  FILE* notes = stdout;
};
QueryVerbInputs open_query_verb(QueryVerbArgs& a);

}  // namespace sppnet::apps
