#pragma once
// `sppnet train WS …`: trains SPP-Net on a workspace's training views (and, with --synthetic, its synthetic views,
// as the paper does), within a budget of epochs, steps or minutes (whichever ends first). The model file
// (default WS/models/model.sppc) is locked while training; its log MODEL.train.csv and loss curve MODEL.train.svg
// lie beside it. run_train is the verb as a function (for `sppnet demo`); add_train_command is the CLI on top.
// Registered by the `sppnet` executable only (it reads workspaces, which sppnet-bench does not link).
#include <cstdint>
#include <cstdio>
#include <functional>
#include <set>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "net/trainer.h"

namespace sppnet::apps {

struct TrainRequest {
  std::string workspace;
  std::string model;             // empty: WS/models/model.sppc
  int grid = 0;                  // 0: the workspace's
  double width = 1.0;
  std::string pooling = "spp";
  std::string bin_pooling = "max";  // --bin-pooling: max (the paper's) or mean
  int finest_level = 2;              // --finest-level: branch 2's pyramid level, 2 (the paper's) or 3
  // Budget, whichever ends first; all 0: 100 epochs. Epochs and steps count from the start of training.
  uint32_t epochs = 0;
  uint64_t steps = 0;
  double minutes = 0;            // this run's wall clock
  uint32_t batch = 300;          // lowered to the number of views when there are fewer
  float lr = 1e-3f;
  uint32_t lr_step_epochs = 100;
  uint32_t lr_step_steps = 0;    // > 0: drops every this many steps instead of lr_step_epochs epochs
  float lr_factor = 0.1f;
  uint32_t warmup_steps = 0;     // linear learning-rate ramp over the first steps
  float dropout = 0.5f;
  float weight_decay = 1e-5f;
  uint64_t seed = 1;
  bool synthetic = false;        // real + the workspace's synthetic views (run `sppnet synth` first)
  // With `synthetic`: the real views repeated so that they make about this share of each epoch (net::RepeatedViews;
  // not in the paper). 0: each once, the paper's natural share.
  double real_share = 0;
  bool raw_targets = false;      // the paper's world-coordinate targets instead of the normalised frame
  bool standardise_descriptors = false;  // net/descriptor_standardisation.h (not in the paper)
  float position_weight = 1.f;   // the position term's starting weight against the paper's (net/trainer.h)
  bool resume = false;
  bool allow_changes = false;    // resume although training settings differ from the checkpoint's
  // With `resume`: the settings not named here are taken from the checkpoint (the command line names those it
  // gave: "--lr", "--batch", …), so a resumed run continues the run it was. Off for callers that set every field.
  bool settings_from_checkpoint = false;
  std::set<std::string> given;
  double checkpoint_seconds = 60;
  nlohmann::json recipe;         // the recipe as used (apps/recipe/recipe.h), recorded in the checkpoint; null: none
  std::FILE* out = stdout;       // progress and summary lines; nullptr: quiet
  std::function<void(const net::TrainLog&)> on_log;  // every log line, as it is computed
};

struct TrainSummary {
  std::string model, log_csv, loss_svg;
  std::size_t real_views = 0, synthetic_views = 0;
  double synthetic_nearest_m = 0;  // synthetic views to the nearest training camera, mean (world units)
  uint32_t batches_per_epoch = 0;
  uint32_t first_step = 0, last_step = 0;  // steps done before and after this run
  double epochs = 0;                       // epochs done after it (fractional when a budget ended mid-epoch)
  double seconds = 0;                      // this run's training time
  double host_seconds = 0, device_seconds = 0;  // of it: the host work the device waited for, the device's
  double prepare_seconds = 0;                   // batches prepared, mostly beside the device (net::TrainResult)
  double loss = 0, t_term = 0, q_term = 0;  // the last log line (t in the regression frame's units)
  double t_world = 0;                      // its position term in world units (t_term × the frame's scale)
  net::StopReason reason = net::StopReason::AlreadyDone;
};

// Trains as the request says. Bad input (workspace, options, checkpoint, a held lock, a diverging run) is
// std::invalid_argument, synth::FormatError, net::CheckpointError or net::DivergedError, each naming what was wrong.
TrainSummary run_train(const TrainRequest& request);

// Declares train's recipe fields (every training setting) on `cmd`, bound to `r`; add_train_command adds the
// workspace, the model file and --resume. A recipe's "train" section is applied through these declarations.
void bind_train_options(CLI::App& cmd, TrainRequest& r);

void add_train_command(CLI::App& app);

}  // namespace sppnet::apps
