#pragma once
// `sppnet demo [-o DIR] [--full]`: the whole system on the built-in courtyard, as the paper's Table 2 and Fig. 3
// do it — render the place (a training path and a test path that leaves it), build the map from the training
// images, synthesise views from the map, train a real-only and a real+synthetic model (each for the steps its fit
// needs), evaluate both next to the PnP baseline (each test pose averaged over several random keypoint draws per
// cell, the paper's single draw reported beside), print the table and write DIR/reports/demo.json. Both models are
// also evaluated on their real training images and on synthetic views at the test poses, so that the report says
// where the test error comes from: the fit, the synthetic domain, or the real images' difference from it.
//
// The default settings fit a 2-core machine with lavapipe in under ten minutes (grid 16, width 0.0625, 600 steps
// for the real-only model and 2 400 for the real+synthetic one); `--full` uses the paper's (grid 32, width 1,
// batch 300, dropout 0.5, more steps), and `--tiny` a few frames and steps (what the CI test runs). One pair of
// models is one draw of the comparison (seed to seed a median moves by ±0.3–0.5 m on the courtyard):
// `--training-seeds N` trains N pairs on the same views and reports the mean of each model's medians beside the
// first pair's table.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

namespace sppnet::apps {

struct DemoOptions {
  std::string output = "demo";   // -o DIR
  std::string preset = "courtyard";
  bool full = false, tiny = false;
  uint64_t steps = 0;            // both models' steps; 0: the setting's
  uint64_t synthetic_steps = 0;  // the real+synthetic model's steps; 0: `steps`, or the setting's
  uint64_t seed = 1;
  uint32_t training_seeds = 1;   // model pairs trained, from training seed `seed` up; each one draw of the comparison
};

// Returns the process status (0). Bad options are std::invalid_argument.
int run_demo(const DemoOptions& options);

void add_demo_command(CLI::App& app);

}  // namespace sppnet::apps
