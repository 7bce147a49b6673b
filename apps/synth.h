#pragma once
// `sppnet synth WS`: the paper's synthetic views (§4) into WS/synth.views, with the summary in scene.json.
// Sharded (synth/synthesis/synthesis_shard.h): `--shard I/N` writes WS/synth-shard-I-of-N.views only, and
// `--merge` makes synth.views from all N of them (then removes them); under `mpirun -np N` every rank makes its
// shard and rank 0 merges (the workspace must be on a file system every rank sees).
#include <CLI/CLI.hpp>
#include <string>

#include "synth/synthesis/synthesis_options.h"
#include "synth/synthesis/synthesizer.h"

namespace sppnet::apps {

struct SynthRequest {
  std::string workspace;
  synth::SynthesisOptions options;  // augmentation.outdoor and metres_per_unit are taken from scene.json
  double shift_m = -1;              // < 0: the scene kind's default (outdoor 2.5 m, indoor 0.25 m)
  bool quiet = false;               // no progress bar or summary lines
  std::string shard;                // "I/N": make shard I of N only (empty: all, or the MPI rank's under mpirun)
  bool merge = false;               // merge the workspace's shard files into synth.views
};

// Reads the workspace, synthesises, writes WS/synth.views atomically and records the summary in scene.json.
synth::SynthesisSummary run_synth(SynthRequest request);

void add_synth_command(CLI::App& app);

}  // namespace sppnet::apps
