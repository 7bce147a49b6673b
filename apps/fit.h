#pragma once
// `sppnet fit WS [--recipe R] [--minutes M] [--compare]`: the whole job on a workspace a user imported, from one
// recipe (apps/recipe/recipe.h) — synthesise the views (unless WS/synth.views was made with the recipe's settings),
// train the real+synthetic model (with --compare, the real-only one too), evaluate on the workspace's test views
// beside PnP (when it has any), and write WS/reports/: the table (table.md) and its CSVs, the CDF plot, the
// realism report, the loss curves and fit.json (the recipe as used, counts, timings, the evaluation). `--minutes M` times a few steps first and sets
// the step budgets so that the whole schedule (warm-up, drop) runs inside M minutes. A second `fit` continues
// what a killed one left: a model whose file records the same recipe resumes, any other is trained anew.
// `sppnet demo` runs exactly this after rendering the place and building its map.
//
// Models: WS/models/real+synthetic.sppc and real-only.sppc (further training seeds: NAME-seed-S.sppc).
#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

namespace sppnet::apps {

struct FitRequest {
  std::string workspace;
  std::string recipe;            // a built-in name or a file; empty: the device's (default_recipe_for_device)
  double minutes = 0;            // > 0: the step budgets fitted to this wall clock (the recipe's steps otherwise)
  bool compare = false;          // also the real-only model, and the report of where each one's error comes from
  uint64_t seed = 0;             // > 0: the synthesis and (first) training seed, over the recipe's
  uint32_t training_seeds = 1;   // model pairs from training seed `seed` up (--compare), reported as their mean
  uint64_t steps = 0;            // > 0: the real-only model's steps (the schedule scaled alike)
  uint64_t synthetic_steps = 0;  // > 0: the real+synthetic model's steps
  std::string reports;           // empty: WS/reports
  int first_stage = 1, stages = 0;  // stage numbering of the progress lines ("[3/6]"); 0: fit's own
};

// Runs the job and returns fit.json's document:
//   {"recipe" (as used: rerunning `fit --recipe reports/fit.json` repeats it), "recipe_choice", "workspace",
//    "device", "counts": {"train_views", "test_views", "map_points", "synthetic_views"}, "synthesis": {…, "ran"},
//    "models": {"real+synthetic": {"path", "steps", "seconds", …}, "real-only": …}, "evaluation" (eval's
//    document, or null without test views), "single_encoding", "diagnosis", "training_seeds" (with --compare),
//    "seconds": {"synth", "train_real", "train_synthetic", "evaluate", "total"}}
nlohmann::json run_fit(const FitRequest& request);

void add_fit_command(CLI::App& app);

}  // namespace sppnet::apps
