#pragma once
// The training loop: the training step recorded once (per row plan: Network skips empty cells) and replayed for
// every batch (DESIGN.md, kernel style).
// Per epoch the views of the source are shuffled (seeded); each batch is fetched (a synthetic source rebuilds its
// views into per-slot scratch views) and grid-encoded on two threads with a new encoder seed per (epoch, view),
// uploaded and stepped; the last partial batch is dropped because the recording has a fixed batch. Batch k+1 is
// prepared on a worker thread while the device runs batch k: a batch depends only on its step, so the losses are
// those of preparing each in turn.
//
// Budgets: training stops at the first of `epochs`, `max_steps` (both counted from the start, so a resumed run
// stops there too) and `max_seconds` (this run's wall clock), possibly mid-epoch. A checkpoint is written
// (atomically) at most every `checkpoint_seconds` and always at the end, after the parameters are checked to be
// finite. Log lines (means over a window of whole epochs) are kept back until the checkpoint covering them is
// written, so the log never names a step the checkpoint does not hold; a resumed run truncates the log to the
// checkpoint's step.
//
// Targets: t = the camera centre in the regression frame (net/pose_frame.h: (c − centre) / scale, or raw world
// coordinates), q = the world→camera rotation with w ≥ 0 (q and −q are one rotation; one hemisphere keeps the
// regression target continuous). In a normalised frame the position term's initial log-variance is shifted by
// −ln(scale) (net/pose_frame.h), so the loss balances position and rotation as the paper's world-unit loss does.
//
// Repeatability: the same views, options and device give the same losses bit for bit, and a run resumed from
// any checkpoint gives exactly the per-step losses an uninterrupted run has.
//
// Data parallel (TrainOptions::ranks of several ranks, e.g. under mpirun): every rank draws the same global
// batches of `batch` views (same shuffles, encoder seeds) and fetches, encodes and computes only its share
// (distributed::share_of); the Network sums what crosses ranks, so the losses are one process's within float
// summation order. Only rank 0 writes the checkpoint and the log; a checkpoint holds the global state, so it
// resumes on any number of ranks. Every rank stops at the same step (rank 0's clock decides a time budget).
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "net/checkpoint.h"
#include "net/descriptor_standardisation.h"
#include "net/distributed/communicator.h"
#include "net/model_config.h"
#include "net/network.h"
#include "net/pose_frame.h"
#include "net/view_source.h"
#include "runtime/context.h"
#include "synth/core/scene.h"

namespace sppnet::net {

struct TrainOptions {
  ModelConfig config;
  uint32_t epochs = 100;          // total epochs, counted from the start; 0: no epoch limit
  uint64_t max_steps = 0;         // total optimizer steps, counted from the start; 0: no step limit
  double max_seconds = 0;         // wall-clock budget of this run; 0: none
  uint32_t batch = 300;
  float lr = 1e-3f;               // learning rate of the first lr_step_epochs epochs
  uint32_t lr_step_epochs = 100;  // every this many epochs the learning rate is multiplied by lr_factor
  // When > 0, the drops come every this many steps instead (lr_step_epochs unused): a schedule that means the same
  // on 100 views and on 5 000, where an epoch is 2 steps or 100.
  uint32_t lr_step_steps = 0;
  float lr_factor = 0.1f;
  // The learning rate rises linearly over the first this many steps (0: none). Adam's first steps move every weight
  // by about lr in a coordinated direction; fc6 sums ~10³ max-pooled features of ~+3, so a full-rate start can push
  // every unit of a 40-D head below zero for every input, and its ReLUs never recover (a constant output).
  uint32_t warmup_steps = 0;
  uint64_t seed = 1;              // parameters, dropout, shuffling, encoder choices; a resumed run uses its checkpoint's
  float dropout = 0.5f;
  float weight_decay = 1e-5f;     // Adam's L2 weight decay λ, added to the gradient (net/adam.h)
  bool raw_targets = false;       // the paper's world coordinates instead of the normalised frame
  // The position term's starting weight against the paper's: s_T starts ln(position_weight) lower. Kendall's
  // weights are learnt, but Adam moves s_T and s_q by about lr a step, so a budget of a few hundred steps keeps them
  // near where they start (the demo's 600 move each by ~0.6); the paper's hundreds of epochs reach the balance
  // e^(s_T) ≈ mean position error, e^(s_q) ≈ mean rotation term from any start. Unused when resuming.
  float position_weight = 1.f;
  // The normalised frame; unset: fitted to every view of the source. A resumed run uses its checkpoint's.
  std::optional<PoseFrame> frame;
  // Standardised descriptor channels (net/descriptor_standardisation.h); off: the paper's encoding. A resumed run
  // must ask for the same as its checkpoint, and then uses the checkpoint's statistics.
  DescriptorStandardisation descriptors;
  std::string checkpoint;          // empty: none
  double checkpoint_seconds = 60;  // at most one checkpoint per this many seconds (0: after every step), and at the end
  bool resume = false;             // continue from `checkpoint` (its model configuration must be `config`)
  bool allow_changes = false;      // resume even where the training settings differ from the checkpoint's
  std::string log_csv;             // one line per log window; empty: none
  std::string recipe;              // recorded in every checkpoint as is (Checkpoint::recipe); empty: none
  uint32_t log_epochs = 0;         // epochs per log line; 0: enough whole epochs for at least 10 steps
  distributed::Communicator* ranks = nullptr;  // data-parallel ranks (null or one rank: a process of its own)
};

// Learning rate of the 1-based global `step` in 0-based `epoch`:
// lr · lr_factor^drops · min(1, step / warmup_steps), drops = ⌊epoch / lr_step_epochs⌋, or with lr_step_steps
// ⌊(step − 1) / lr_step_steps⌋ (steps 1 … lr_step_steps run at the full rate).
float lr_of(const TrainOptions& o, uint32_t epoch, uint32_t step);

// Refuses (std::invalid_argument naming the option) what cannot train: non-finite or absurd rates (lr outside
// (0, 1], lr_factor outside (0, 1]), dropout outside [0, 1), weight decay outside [0, 1), a negative or non-finite
// budget or checkpoint interval, a zero batch, no budget at all.
void validate(const TrainOptions& o);

// The settings a checkpoint of a run with these options records (`views`: the size of its view source).
TrainingSettings training_settings(const TrainOptions& o, uint64_t views);

// One line of the log: the means of a window of steps (whole epochs, or what the budget left of one).
struct TrainLog {
  uint32_t step = 0;        // optimizer steps completed so far
  double epoch = 0;         // epochs completed so far (fractional when a budget ended mid-epoch)
  uint32_t steps = 0;       // steps this line averages
  double loss = 0, t_term = 0, q_term = 0;  // means over the window's steps (t in the regression frame's units)
  float lr = 0;             // learning rate of the window's last step
  double seconds = 0;       // wall clock of the window
};

// Why run() returned.
enum class StopReason { Epochs, Steps, Time, AlreadyDone };

struct TrainResult {
  std::vector<TrainLog> logs;  // the lines this run logged
  uint32_t first_step = 0;     // steps completed before run() (non-zero when resumed)
  uint32_t last_step = 0;      // steps completed when it returned
  double seconds = 0;
  // Of `seconds`: the host's part of the steps that the device waited for (the first batch prepared, the wait for
  // each next one, the upload) and the device's (the recorded step replayed, the loss read back); the rest is
  // logging and checkpoints. prepare_seconds: the time spent preparing batches (views fetched and encoded,
  // targets), most of it while the device ran the step before.
  double host_seconds = 0, device_seconds = 0, prepare_seconds = 0;
  uint32_t checkpoints = 0;    // checkpoints written
  StopReason reason = StopReason::AlreadyDone;
};

// A non-finite loss or parameter: training stopped, the last checkpoint written is left as it was.
class DivergedError : public std::runtime_error {
 public:
  DivergedError(uint32_t epoch, uint32_t step, const std::string& what);
  uint32_t epoch, step;  // 1-based epoch of the step; the step that diverged
};

class Trainer {
 public:
  // `views` must outlive the trainer. Throws std::invalid_argument for bad options or fewer views than one batch,
  // CheckpointError for a bad or mismatching checkpoint to resume from.
  Trainer(rt::Context& ctx, const TrainOptions& options, const ViewSource& views);
  ~Trainer();

  uint32_t start_step() const { return start_step_; }     // completed steps before run() (non-zero when resumed)
  uint32_t start_epoch() const { return start_step_ / batches_; }
  uint32_t batches_per_epoch() const { return batches_; }
  uint32_t log_epochs() const { return log_epochs_; }     // epochs per log line
  const PoseFrame& frame() const { return frame_; }       // identity for raw targets
  const TrainOptions& options() const { return opt_; }    // as used: a resumed run's seed and frame are its checkpoint's
  const Network& network() const { return *net_; }
  Network& network() { return *net_; }  // its recordings: dispatch counts, a profiled step's timestamps

  // The times of one step: the device's replay, the host work it waited for just before (its batch awaited, the
  // upload), and the preparation of its batch (mostly beside the step before).
  struct StepSeconds {
    double prepare = 0, host = 0, device = 0;
  };
  StepSeconds last_step_seconds() const { return last_step_; }  // of the step just done (read it in on_step)
  distributed::Share share() const { return share_; }      // this rank's views of every batch (all of them alone)

  struct Callbacks {
    std::function<void(uint32_t step, const LossValues&)> on_step;  // after every step (1-based global step)
    std::function<void(const TrainLog&)> on_log;                    // a log line, when it is computed
    std::function<void(uint32_t step)> on_saved;                    // a checkpoint and the log lines it covers written
  };
  // Trains until a budget ends. Throws DivergedError on a non-finite loss or parameters.
  TrainResult run(const Callbacks& callbacks = {});

 private:
  // One batch on the host, ready to upload: its encoded cells and targets.
  struct HostBatch {
    std::vector<float> cells, t, q;
    double prepare_seconds = 0;  // how long preparing it took
  };
  const std::vector<uint32_t>& order_of(uint32_t epoch);  // the epoch's shuffled view order
  void prepare(uint32_t global_step, HostBatch& batch);   // the targets, the views fetched and encoded
  void fetch_and_encode(uint32_t epoch, const std::vector<uint32_t>& order, uint32_t first, uint32_t begin,
                        uint32_t end, HostBatch& batch);
  void device_step(uint32_t global_step, const HostBatch& batch, LossValues& loss);
  void save(uint32_t steps_done);
  void flush_log();

  rt::Context& ctx_;
  TrainOptions opt_;
  const ViewSource& views_;
  PoseFrame frame_;
  std::unique_ptr<Network> net_;
  uint32_t batches_ = 0, start_step_ = 0, log_epochs_ = 1;
  distributed::Share share_;  // the views of each batch this rank computes
  bool writes_ = true;        // rank 0 (or a process of its own): writes the checkpoint and the log
  HostBatch host_[2];                 // the batch the device steps and the one prepared beside it
  std::vector<uint32_t> order_;       // order_of's last epoch
  uint32_t order_epoch_ = ~0u;
  std::vector<synth::View> scratch_;  // one per batch slot, used by whichever thread prepares
  std::vector<std::string> kept_log_;  // a resumed run's log lines up to its checkpoint, rewritten on first flush
  std::vector<TrainLog> pending_log_;  // lines not yet covered by a checkpoint
  bool log_started_ = false;
  PartialLogRow carried_;  // a resumed run's row that its checkpoint fell inside: this run continues its sums
  PartialLogRow partial_;  // the same of the step just done, for the next checkpoint
  double host_seconds_ = 0, device_seconds_ = 0, prepare_seconds_ = 0;  // of this run's steps (TrainResult)
  StepSeconds last_step_;
};

// The seeds the trainer derives from its one seed (public so tests and tools can reproduce an epoch).
uint64_t shuffle_seed(uint64_t seed, uint32_t epoch);
uint64_t encoder_seed(uint64_t seed, uint32_t epoch, uint32_t view);

// The training log's header line.
inline constexpr const char* kTrainLogHeader = "step,epoch,loss,t_term,q_term,lr,seconds";

}  // namespace sppnet::net
