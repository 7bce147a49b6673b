#pragma once
// `sppnet synth WS`: the paper's synthetic views (§4) into WS/synth.views, with the summary in scene.json.
// Sharded (synth/synthesis/synthesis_shard.h): `--shard I/N` writes WS/synth-shard-I-of-N.views only, and
// `--merge` makes synth.views from all N of them (then removes them); under `mpirun -np N` every rank makes its
// shard and rank 0 merges (the workspace must be on a file system every rank sees).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>

#include "synth/synthesis/synthesis_options.h"
#include "synth/synthesis/synthesizer.h"
#include "synth/io/workspace.h"

namespace sppnet::apps {

struct SynthRequest {
  std::string workspace;
  synth::SynthesisOptions options;  // augmentation.outdoor and metres_per_unit are taken from scene.json
  double shift_m = -1;              // < 0: the scene kind's default (outdoor 2.5 m, indoor 0.25 m)
  std::string scale_window = "paper";  // "paper" ([1.25, 120] px) or "detector" (synth/synthesis/scale_window.h)
  // An indoor scene's candidates drawn as an outdoor scene's are: along the plane fitted to the training cameras
  // and turned about its normal (no roll or pitch), with the indoor shift range (`synth --indoor-turns ground`;
  // not in the paper, which turns indoor views about any axis).
  bool indoor_ground_turns = false;
  // An indoor scene's views without the paper's outliers (no random pixels with map descriptors, no homography
  // keypoints; `synth --indoor-outliers none`, not in the paper): outdoors they stay.
  bool indoor_no_outliers = false;
  bool quiet = false;               // no progress bar or summary lines
  std::string shard;                // "I/N": make shard I of N only (empty: all, or the MPI rank's under mpirun)
  bool merge = false;               // merge the workspace's shard files into synth.views
  nlohmann::json recipe;            // the recipe as used (apps/recipe/recipe.h), recorded in scene.json; null: none
  // The synth options as used, by their long names (a recipe's "synth" section, or the flags given): scene.json
  // records them, so that views made later at other poses (eval --views synthetic-test) are made alike.
  nlohmann::json options_used = nlohmann::json::object();
};

// Reads the workspace, synthesises, writes WS/synth.views atomically and records the summary in scene.json.
synth::SynthesisSummary run_synth(SynthRequest request);

// The options a synthesis of `workspace` runs with: the request's, with the scene's kind, shift range and units.
// scene.json records their synth::synthesis_settings_text as "synthesis"."settings".
synth::SynthesisOptions effective_synthesis_options(const SynthRequest& request, const synth::Workspace& workspace);

// The options the workspace's synthetic views were made with, as scene.json records them (options_used), for
// views made at other poses; synth's defaults for the scene when it records none. `how` says which, in words.
synth::SynthesisOptions recorded_synthesis_options(const synth::Workspace& workspace, std::string* how);

// Declares synth's recipe fields on `cmd`, bound to `r` (a recipe's "synth" section is applied through them).
void bind_synth_options(CLI::App& cmd, SynthRequest& r);

void add_synth_command(CLI::App& app);

}  // namespace sppnet::apps
