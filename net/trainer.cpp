#include "net/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>

#include "net/checkpoint.h"
#include "net/grid_encoder.h"

namespace sppnet::net {

namespace {

// SplitMix64 of a distinct start per purpose, so shuffles and encoder choices never share a stream.
uint64_t mix(uint64_t seed, uint64_t purpose, uint64_t a, uint64_t b) {
  SplitMix64 g{seed};
  g.state ^= SplitMix64{purpose * 0xD1B54A32D192ED03ull + a}.next();
  g.state ^= SplitMix64{b ^ 0x8CB92BA72F3D8DD7ull}.next();
  return g.next();
}

}  // namespace

uint64_t shuffle_seed(uint64_t seed, uint32_t epoch) { return mix(seed, 1, epoch, 0); }
uint64_t encoder_seed(uint64_t seed, uint32_t epoch, uint32_t view) { return mix(seed, 2, epoch, view); }

float lr_of(const TrainOptions& o, uint32_t epoch) {
  const uint32_t drops = o.lr_step_epochs == 0 ? 0 : epoch / o.lr_step_epochs;
  return static_cast<float>(double(o.lr) * std::pow(double(o.lr_factor), double(drops)));
}

DivergedError::DivergedError(uint32_t epoch_, uint32_t step_, float loss)
    : std::runtime_error("training diverged: loss " + std::to_string(loss) + " at epoch " + std::to_string(epoch_) +
                         ", step " + std::to_string(step_) + " (the last checkpoint is kept as it was)"),
      epoch(epoch_),
      step(step_) {}

Trainer::Trainer(rt::Context& ctx, const TrainOptions& options, const std::vector<synth::View>& views)
    : ctx_(ctx), opt_(options), views_(views) {
  opt_.config.validate();
  if (opt_.batch == 0) throw std::invalid_argument("train: batch must be at least 1 view");
  if (views_.size() < opt_.batch) {
    throw std::invalid_argument("train: " + std::to_string(views_.size()) + " training views are fewer than one batch of " +
                                std::to_string(opt_.batch));
  }
  if (opt_.resume && opt_.checkpoint.empty()) throw std::invalid_argument("train: resume needs a checkpoint path");
  batches_ = static_cast<uint32_t>(views_.size() / opt_.batch);

  Checkpoint resumed;
  if (opt_.resume) {
    resumed = read_checkpoint(opt_.checkpoint);
    require_config(resumed, opt_.config, opt_.checkpoint);
    opt_.seed = resumed.seed;  // shuffles, encoder choices and dropout masks continue the same streams
    start_epoch_ = resumed.epoch;
    step_count_ = resumed.step;
  }

  for (const synth::View& v : views_) {
    t_gt_.insert(t_gt_.end(), {float(v.pose.c.x()), float(v.pose.c.y()), float(v.pose.c.z())});
    Eigen::Quaterniond q = v.pose.q.normalized();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    q_gt_.insert(q_gt_.end(), {float(q.w()), float(q.x()), float(q.y()), float(q.z())});
  }

  NetworkOptions no;
  no.config = opt_.config;
  no.batch = opt_.batch;
  no.seed = opt_.seed;
  no.dropout = opt_.dropout;
  net_ = std::make_unique<Network>(ctx_, no);
  if (opt_.resume) net_->upload_state(resumed.state);

  const uint32_t grid = static_cast<uint32_t>(opt_.config.grid);
  cells_.resize(size_t(opt_.batch) * grid * grid * Network::kInputStride);
  batch_t_.resize(size_t(opt_.batch) * 3);
  batch_q_.resize(size_t(opt_.batch) * 4);
}

Trainer::~Trainer() = default;

std::vector<EpochLog> Trainer::run(const EpochFn& on_epoch, const BatchFn& on_batch) {
  if (!opt_.log_csv.empty() && !opt_.resume) std::filesystem::remove(opt_.log_csv);  // a fresh run, a fresh log
  std::vector<EpochLog> logs;
  for (uint32_t epoch = start_epoch_; epoch < opt_.epochs; ++epoch) {
    EpochLog e = run_epoch(epoch, on_batch);
    // Checkpoint first: a log line never names an epoch whose checkpoint was not written.
    save(epoch + 1);
    append_csv(e);
    logs.push_back(e);
    if (on_epoch) on_epoch(e);
  }
  return logs;
}

EpochLog Trainer::run_epoch(uint32_t epoch, const BatchFn& on_batch) {
  const auto t0 = std::chrono::steady_clock::now();
  const uint32_t grid = static_cast<uint32_t>(opt_.config.grid);
  // Fisher–Yates with the encoder's exact integer generator: the same order on every machine.
  std::vector<uint32_t> order(views_.size());
  std::iota(order.begin(), order.end(), 0u);
  SplitMix64 rng{shuffle_seed(opt_.seed, epoch)};
  for (uint32_t i = static_cast<uint32_t>(order.size()); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);

  EpochLog e;
  e.epoch = epoch + 1;
  e.lr = lr_of(opt_, epoch);
  std::vector<const synth::View*> batch_views(opt_.batch);
  std::vector<uint64_t> seeds(opt_.batch);
  for (uint32_t b = 0; b < batches_; ++b) {
    for (uint32_t i = 0; i < opt_.batch; ++i) {
      const uint32_t v = order[size_t(b) * opt_.batch + i];
      batch_views[i] = &views_[v];
      seeds[i] = encoder_seed(opt_.seed, epoch, v);
      std::copy_n(&t_gt_[size_t(v) * 3], 3, &batch_t_[size_t(i) * 3]);
      std::copy_n(&q_gt_[size_t(v) * 4], 4, &batch_q_[size_t(i) * 4]);
    }
    encode_batch(std::span<const synth::View* const>(batch_views), grid, seeds, cells_.data(), nullptr);
    net_->upload_batch(cells_.data(), batch_t_.data(), batch_q_.data());
    net_->set_step(++step_count_, e.lr);
    net_->recording(Network::Pass::TrainStep).run();  // recorded once per row plan, then replayed
    const LossValues l = net_->download_loss();
    if (!std::isfinite(l.loss) || !std::isfinite(l.t_term) || !std::isfinite(l.q_term)) {
      throw DivergedError(epoch + 1, step_count_, l.loss);
    }
    e.loss += l.loss;
    e.t_term += l.t_term;
    e.q_term += l.q_term;
    if (on_batch) on_batch(b + 1, batches_);
  }
  e.loss /= batches_;
  e.t_term /= batches_;
  e.q_term /= batches_;
  e.step = step_count_;
  e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return e;
}

void Trainer::save(uint32_t epochs_done) const {
  if (opt_.checkpoint.empty()) return;
  Checkpoint c;
  c.config = opt_.config;
  c.epoch = epochs_done;
  c.step = step_count_;
  c.seed = opt_.seed;
  c.lr = opt_.lr;
  c.state = net_->download_state();
  write_checkpoint(opt_.checkpoint, c);
}

void Trainer::append_csv(const EpochLog& e) const {
  if (opt_.log_csv.empty()) return;
  const bool fresh = !std::filesystem::exists(opt_.log_csv) || std::filesystem::file_size(opt_.log_csv) == 0;
  std::ofstream out(opt_.log_csv, std::ios::app);
  if (fresh) out << "epoch,step,loss,t_term,q_term,lr,seconds\n";
  char line[256];
  std::snprintf(line, sizeof line, "%u,%u,%.9g,%.9g,%.9g,%.9g,%.3f\n", e.epoch, e.step, e.loss, e.t_term, e.q_term,
                double(e.lr), e.seconds);
  out << line;
  if (!out.flush()) throw std::runtime_error(opt_.log_csv + ": expected a writable training log, found a write error");
}

}  // namespace sppnet::net
