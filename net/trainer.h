#pragma once
// The training loop: the training step recorded once (per row plan: Network skips empty cells) and replayed for
// every batch (DESIGN.md, kernel style).
// Per epoch the views are shuffled (seeded), each batch is grid-encoded with a new encoder seed per (epoch, view),
// uploaded and stepped; the last partial batch is dropped because the recording has a fixed batch. After each
// epoch a checkpoint is written (atomically), a CSV line appended and the caller told.
//
// Targets: t = the camera centre c (world coordinates), q = the world→camera rotation with w ≥ 0 (q and −q are
// one rotation; one hemisphere keeps the regression target continuous).
//
// Repeatability: the same views, options and device give the same losses bit for bit, and a run resumed from
// the checkpoint of epoch k gives exactly the losses an uninterrupted run has after epoch k.
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "net/model_config.h"
#include "net/network.h"
#include "runtime/context.h"
#include "synth/scene.h"

namespace sppnet::net {

struct TrainOptions {
  ModelConfig config;
  uint32_t epochs = 100;          // total epochs, counted from the start (a resumed run stops there too)
  uint32_t batch = 300;
  float lr = 1e-3f;               // learning rate of the first lr_step_epochs epochs
  uint32_t lr_step_epochs = 100;  // every this many epochs the learning rate is multiplied by lr_factor
  float lr_factor = 0.1f;
  uint64_t seed = 1;              // parameters, dropout, shuffling, encoder choices; a resumed run uses its checkpoint's
  float dropout = 0.5f;
  std::string checkpoint;         // written after every epoch; empty: none
  bool resume = false;            // continue from `checkpoint` (its configuration must be `config`)
  std::string log_csv;            // epoch lines; a fresh run starts it anew, a resumed one appends; empty: none
};

// Learning rate of 0-based `epoch`: lr · lr_factor^⌊epoch / lr_step_epochs⌋.
float lr_of(const TrainOptions& o, uint32_t epoch);

struct EpochLog {
  uint32_t epoch = 0;         // 1-based: the epoch just completed
  uint32_t step = 0;          // optimizer steps completed so far
  double loss = 0, t_term = 0, q_term = 0;  // means over the epoch's batches
  float lr = 0;
  double seconds = 0;
};

// A non-finite loss: training stopped, the last checkpoint (of the previous epoch) is left as it was.
class DivergedError : public std::runtime_error {
 public:
  DivergedError(uint32_t epoch, uint32_t step, float loss);
  uint32_t epoch, step;
};

class Trainer {
 public:
  // `views` must outlive the trainer. Throws std::invalid_argument when there are fewer views than one batch,
  // CheckpointError for a bad or mismatching checkpoint to resume from.
  Trainer(rt::Context& ctx, const TrainOptions& options, const std::vector<synth::View>& views);
  ~Trainer();

  uint32_t start_epoch() const { return start_epoch_; }  // completed epochs before run() (non-zero when resumed)
  uint32_t batches_per_epoch() const { return batches_; }
  const Network& network() const { return *net_; }

  using EpochFn = std::function<void(const EpochLog&)>;
  using BatchFn = std::function<void(uint32_t done, uint32_t batches)>;  // progress within an epoch
  // Trains up to options.epochs; returns the logs of the epochs run. Throws DivergedError on a NaN/Inf loss.
  std::vector<EpochLog> run(const EpochFn& on_epoch = {}, const BatchFn& on_batch = {});

 private:
  EpochLog run_epoch(uint32_t epoch, const BatchFn& on_batch);  // 0-based epoch
  void save(uint32_t epochs_done) const;
  void append_csv(const EpochLog& e) const;

  rt::Context& ctx_;
  TrainOptions opt_;
  const std::vector<synth::View>& views_;
  std::vector<float> t_gt_, q_gt_;  // per view, in the network's layout
  std::unique_ptr<Network> net_;
  uint32_t batches_ = 0, start_epoch_ = 0, step_count_ = 0;
  std::vector<float> cells_, batch_t_, batch_q_;
};

// The seeds the trainer derives from its one seed (public so tests and tools can reproduce an epoch).
uint64_t shuffle_seed(uint64_t seed, uint32_t epoch);
uint64_t encoder_seed(uint64_t seed, uint32_t epoch, uint32_t view);

}  // namespace sppnet::net
