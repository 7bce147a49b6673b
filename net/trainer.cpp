#include "net/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <functional>
#include <fstream>
#include <limits>
#include <numeric>
#include <span>
#include <sstream>
#include <thread>
#include <utility>

#include "net/checkpoint.h"
#include "net/grid_encoder.h"
#include "synth/core/atomic_write.h"
#include "synth/core/clock.h"

namespace sppnet::net {

namespace {

using synth::Clock;
using synth::seconds_since;

// SplitMix64 of a distinct start per purpose, so shuffles and encoder choices never share a stream.
uint64_t mix(uint64_t seed, uint64_t purpose, uint64_t a, uint64_t b) {
  SplitMix64 g{seed};
  g.state ^= SplitMix64{purpose * 0xD1B54A32D192ED03ull + a}.next();
  g.state ^= SplitMix64{b ^ 0x8CB92BA72F3D8DD7ull}.next();
  return g.next();
}

// Work on a thread of its own: start() runs it, wait() joins and rethrows what it threw. The destructor joins work
// nobody waited for (a budget ended, a step threw) and drops its error: its result is not used.
class BackgroundWork {
 public:
  BackgroundWork() = default;
  BackgroundWork(const BackgroundWork&) = delete;
  BackgroundWork& operator=(const BackgroundWork&) = delete;
  ~BackgroundWork() {
    if (thread_.joinable()) thread_.join();
  }
  void start(std::function<void()> work) {
    wait_quietly();
    failed_ = nullptr;
    thread_ = std::thread([this, work = std::move(work)] {
      try {
        work();
      } catch (...) {
        failed_ = std::current_exception();
      }
    });
  }
  void wait() {
    wait_quietly();
    if (failed_) std::rethrow_exception(std::exchange(failed_, nullptr));
  }

 private:
  void wait_quietly() {
    if (thread_.joinable()) thread_.join();
  }
  std::thread thread_;
  std::exception_ptr failed_;
};

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

void require(bool ok, const std::string& what, double value) {
  if (!ok) throw std::invalid_argument("train: expected " + what + ", found " + num(value));
}

std::string log_line(const TrainLog& e) {
  char line[256];
  std::snprintf(line, sizeof line, "%u,%.6g,%.9g,%.9g,%.9g,%.9g,%.3f", e.step, e.epoch, e.loss, e.t_term, e.q_term,
                double(e.lr), e.seconds);
  return line;
}

// The lines of an existing log that a checkpoint of `steps` steps covers: its header names the step column (a
// log of the first format led with the epoch, then the step), and a line past the checkpoint is dropped.
std::vector<std::string> log_lines_up_to(const std::string& path, uint32_t steps) {
  std::ifstream in(path);
  std::string header, line;
  if (!in || !std::getline(in, header)) return {};
  std::vector<std::string> columns;
  std::stringstream hs(header);
  for (std::string c; std::getline(hs, c, ',');) columns.push_back(c);
  const auto at = std::find(columns.begin(), columns.end(), "step");
  if (at == columns.end()) return {};
  const size_t step_column = size_t(at - columns.begin());
  std::vector<std::string> kept;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string field;
    for (size_t i = 0; i <= step_column && std::getline(ls, field, ','); ++i) {}
    char* end = nullptr;
    const unsigned long step = std::strtoul(field.c_str(), &end, 10);
    if (end == field.c_str() || step > steps) break;  // lines are in step order: the rest is past the checkpoint
    kept.push_back(line);
  }
  // A log of the first format (epoch before step) is started anew: its lines do not fit the header written now.
  if (header != kTrainLogHeader) kept.clear();
  return kept;
}

}  // namespace

uint64_t shuffle_seed(uint64_t seed, uint32_t epoch) { return mix(seed, 1, epoch, 0); }
uint64_t encoder_seed(uint64_t seed, uint32_t epoch, uint32_t view) { return mix(seed, 2, epoch, view); }

float lr_of(const TrainOptions& o, uint32_t epoch, uint32_t step) {
  const uint32_t drops = o.lr_step_steps ? (std::max(step, 1u) - 1) / o.lr_step_steps
                         : o.lr_step_epochs == 0 ? 0
                                                 : epoch / o.lr_step_epochs;
  const double ramp = o.warmup_steps == 0 ? 1.0 : std::min(1.0, double(step) / double(o.warmup_steps));
  return static_cast<float>(double(o.lr) * std::pow(double(o.lr_factor), double(drops)) * ramp);
}

void validate(const TrainOptions& o) {
  o.config.validate();
  require(o.batch >= 1, "a batch of at least 1 view", o.batch);
  require(std::isfinite(o.lr) && o.lr > 0 && o.lr <= 1, "a learning rate in (0, 1]", o.lr);
  require(std::isfinite(o.lr_factor) && o.lr_factor > 0 && o.lr_factor <= 1, "an lr factor in (0, 1]", o.lr_factor);
  require(std::isfinite(o.dropout) && o.dropout >= 0 && o.dropout < 1, "a dropout in [0, 1)", o.dropout);
  require(std::isfinite(o.weight_decay) && o.weight_decay >= 0 && o.weight_decay < 1, "a weight decay in [0, 1)",
          o.weight_decay);
  require(std::isfinite(o.max_seconds) && o.max_seconds >= 0, "a time budget of 0 (none) or more seconds",
          o.max_seconds);
  require(std::isfinite(o.checkpoint_seconds) && o.checkpoint_seconds >= 0,
          "a checkpoint interval of 0 or more seconds", o.checkpoint_seconds);
  if (o.epochs == 0 && o.max_steps == 0 && o.max_seconds == 0) {
    throw std::invalid_argument("train: expected a budget (epochs, steps or time), found none");
  }
  if (o.frame && (!o.frame->centre.allFinite() || !std::isfinite(o.frame->scale) || o.frame->scale <= 0)) {
    throw std::invalid_argument("train: expected a regression frame of finite centre and positive scale, found " +
                                describe_frame(*o.frame));
  }
  require(std::isfinite(o.position_weight) && o.position_weight >= 1e-3f && o.position_weight <= 1e3f,
          "a position weight in [0.001, 1000]", o.position_weight);
  o.descriptors.validate();
  if (o.resume && o.checkpoint.empty()) throw std::invalid_argument("train: resume needs a checkpoint path");
}

TrainingSettings training_settings(const TrainOptions& o, uint64_t views) {
  TrainingSettings t;
  t.lr = o.lr;
  t.lr_step_epochs = o.lr_step_epochs;
  t.lr_step_steps = o.lr_step_steps;
  t.lr_factor = o.lr_factor;
  t.warmup_steps = o.warmup_steps;
  t.batch = o.batch;
  t.dropout = o.dropout;
  t.weight_decay = o.weight_decay;
  t.normalised_targets = !o.raw_targets;
  t.views = views;
  return t;
}

DivergedError::DivergedError(uint32_t epoch_, uint32_t step_, const std::string& what)
    : std::runtime_error("training diverged: " + what + " at epoch " + std::to_string(epoch_) + ", step " +
                         std::to_string(step_) + " (the last checkpoint is kept as it was)"),
      epoch(epoch_),
      step(step_) {}

Trainer::Trainer(rt::Context& ctx, const TrainOptions& options, const ViewSource& views)
    : ctx_(ctx), opt_(options), views_(views) {
  validate(opt_);
  if (views_.size() < opt_.batch) {
    throw std::invalid_argument("train: " + std::to_string(views_.size()) + " training views are fewer than one batch of " +
                                std::to_string(opt_.batch));
  }
  if (views_.size() > std::numeric_limits<uint32_t>::max()) {
    throw std::invalid_argument("train: expected at most 2^32 - 1 training views, found " +
                                std::to_string(views_.size()));
  }
  batches_ = static_cast<uint32_t>(views_.size() / opt_.batch);
  const int rank = opt_.ranks ? opt_.ranks->rank() : 0, ranks = opt_.ranks ? opt_.ranks->size() : 1;
  share_ = distributed::share_of(opt_.batch, rank, ranks);
  if (share_.count == 0) {
    throw std::invalid_argument("train: a batch of " + std::to_string(opt_.batch) + " views cannot be shared by " +
                                std::to_string(ranks) + " ranks (at least one view each)");
  }
  writes_ = rank == 0;
  log_epochs_ = opt_.log_epochs ? opt_.log_epochs : std::max(1u, (10 + batches_ - 1) / batches_);

  Checkpoint resumed;
  if (opt_.resume) {
    resumed = read_checkpoint(opt_.checkpoint);
    require_config(resumed, opt_.config, opt_.checkpoint);
    const TrainingSettings wanted = training_settings(opt_, views_.size());
    if (resumed.training.normalised_targets != wanted.normalised_targets) {
      // Not a setting to change mid-run: the network's outputs would suddenly mean other coordinates.
      throw CheckpointError(opt_.checkpoint,
                            std::string("the targets it was trained on (") +
                                (resumed.training.normalised_targets ? "normalised" : "raw, --raw-targets") + ")",
                            wanted.normalised_targets ? "normalised targets" : "raw targets");
    }
    if (resumed.descriptors.enabled() != opt_.descriptors.enabled()) {
      // Not a setting to change mid-run either: the first layer's weights were learnt on the other encoding.
      throw CheckpointError(opt_.checkpoint,
                            std::string("the descriptor encoding it was trained on (") +
                                (resumed.descriptors.enabled() ? "standardised, --standardise-descriptors" : "d/255") +
                                ")",
                            opt_.descriptors.enabled() ? "standardised descriptors" : "the d/255 encoding");
    }
    opt_.descriptors = resumed.descriptors;
    const std::vector<std::string> changes = training_changes(resumed, wanted);
    if (!changes.empty() && !opt_.allow_changes) {
      std::string list;
      for (const std::string& c : changes) list += (list.empty() ? "" : ", ") + c;
      throw CheckpointError(opt_.checkpoint, "the training settings it was trained with",
                            list + " (continue with changed settings only when asked: train --override)");
    }
    opt_.seed = resumed.seed;  // shuffles, encoder choices and dropout masks continue the same streams
    start_step_ = resumed.step;
    frame_ = resumed.frame;
    // A checkpoint inside a row's window carries the row's sums: its lines end at the last full row, and the row
    // this run writes next is the one an uninterrupted run would have written.
    carried_ = resumed.partial_log;
    kept_log_ = opt_.log_csv.empty() ? std::vector<std::string>{}
                                     : log_lines_up_to(opt_.log_csv, start_step_ - carried_.steps);
  } else if (!opt_.raw_targets) {
    frame_ = opt_.frame ? *opt_.frame : fit_pose_frame(views_);
  }
  opt_.frame = frame_;

  NetworkOptions no;
  no.config = opt_.config;
  no.batch = uint32_t(share_.count);
  if (ranks > 1) no.ranks = opt_.ranks, no.global_batch = opt_.batch, no.first_view = uint32_t(share_.first);
  no.seed = opt_.seed;
  no.dropout = opt_.dropout;
  no.adam.weight_decay = opt_.weight_decay;
  net_ = std::make_unique<Network>(ctx_, no);
  if (opt_.resume) {
    net_->upload_state(resumed.state);
  } else if (!frame_.is_identity() || opt_.position_weight != 1.f) {
    // The paper's initial s_T for errors measured in world units, then the asked-for weight of the position term.
    std::vector<float> w = net_->download_parameters();
    const uint32_t s_t = net_->layout().log_vars;
    w[s_t] = position_log_variance_in_frame(w[s_t], frame_) - std::log(opt_.position_weight);
    net_->upload_parameters(w);
  }

  const uint32_t grid = static_cast<uint32_t>(opt_.config.grid);
  for (HostBatch& b : host_) {
    b.cells.resize(share_.count * grid * grid * Network::kInputStride);
    b.t.resize(share_.count * 3);
    b.q.resize(share_.count * 4);
  }
  scratch_.resize(share_.count);
}

Trainer::~Trainer() = default;

TrainResult Trainer::run(const Callbacks& cb) {
  TrainResult r;
  r.first_step = r.last_step = start_step_;
  const auto t0 = Clock::now();
  auto last_save = t0;
  // The step budget: epochs and steps both count from the start of training.
  uint64_t total = opt_.epochs ? uint64_t(opt_.epochs) * batches_ : std::numeric_limits<uint32_t>::max();
  if (opt_.max_steps) total = std::min<uint64_t>(total, opt_.max_steps);
  total = std::min<uint64_t>(total, std::numeric_limits<uint32_t>::max());
  if (start_step_ >= total) return r;

  const uint32_t window = log_epochs_ * batches_;
  BackgroundWork next_batch;  // joined however run() ends
  uint32_t current = 0;       // host_[current] holds the batch of step s + 1
  prepare(start_step_ + 1, host_[current]);
  double waited = host_[current].prepare_seconds;  // host work the next step's device waits for
  TrainLog line;
  line.steps = carried_.steps;
  line.loss = carried_.loss;
  line.t_term = carried_.t_term;
  line.q_term = carried_.q_term;
  double line_carried_seconds = carried_.seconds;
  auto line_t0 = t0;
  for (uint32_t s = start_step_; s < total;) {
    const uint32_t epoch = s / batches_;
    if (s > start_step_) {  // this step's batch was prepared beside the last one; a batch never used is not waited for
      const auto wait_start = Clock::now();
      next_batch.wait();  // rethrows what preparing it threw
      waited = seconds_since(wait_start);
      current ^= 1;
    }
    if (s + 1 < total) {  // the next batch, prepared while the device runs this one
      HostBatch& other = host_[current ^ 1];
      const uint32_t next_step = s + 2;
      next_batch.start([this, next_step, &other] { prepare(next_step, other); });
    }
    LossValues l;
    last_step_ = {host_[current].prepare_seconds, waited, 0};
    device_step(s + 1, host_[current], l);
    host_seconds_ += last_step_.host;
    device_seconds_ += last_step_.device;
    prepare_seconds_ += last_step_.prepare;
    ++s;
    line.loss += l.loss;
    line.t_term += l.t_term;
    line.q_term += l.q_term;
    ++line.steps;
    line.lr = lr_of(opt_, epoch, s);
    if (cb.on_step) cb.on_step(s, l);

    bool out_of_time = opt_.max_seconds > 0 && seconds_since(t0) >= opt_.max_seconds;
    if (opt_.max_seconds > 0 && opt_.ranks && opt_.ranks->size() > 1) {  // every rank stops where rank 0 does
      std::byte stop{uint8_t(out_of_time)};
      opt_.ranks->broadcast(std::span<std::byte>(&stop, 1), 0);
      out_of_time = stop != std::byte{0};
    }
    const bool done = s >= total || out_of_time;
    const double line_seconds = line_carried_seconds + seconds_since(line_t0);
    // What a checkpoint of this step carries of the row it falls inside (nothing at a row's end).
    partial_ = s % window == 0 ? PartialLogRow{}
                               : PartialLogRow{line.steps, line.loss, line.t_term, line.q_term, line_seconds};
    if (s % window == 0 || done) {
      line.loss /= line.steps;
      line.t_term /= line.steps;
      line.q_term /= line.steps;
      line.step = s;
      line.epoch = double(s) / batches_;
      line.seconds = line_seconds;
      pending_log_.push_back(line);
      r.logs.push_back(line);
      if (cb.on_log) cb.on_log(line);
      line = {};
      line_carried_seconds = 0;
      line_t0 = Clock::now();
    }
    const bool save_now = !opt_.checkpoint.empty() &&
                          (done || seconds_since(last_save) >= opt_.checkpoint_seconds);
    if (save_now) {
      save(s);
      ++r.checkpoints;
      last_save = Clock::now();
    }
    if (save_now || opt_.checkpoint.empty()) {
      flush_log();  // after its checkpoint: a log line never names a step the checkpoint does not hold
      if (save_now && cb.on_saved) cb.on_saved(s);
    }
    r.last_step = s;
    if (done) {
      r.reason = out_of_time && s < total ? StopReason::Time
                 : opt_.max_steps && s == opt_.max_steps && (!opt_.epochs || s < uint64_t(opt_.epochs) * batches_)
                     ? StopReason::Steps
                     : StopReason::Epochs;
      break;
    }
  }
  r.seconds = seconds_since(t0);
  r.host_seconds = host_seconds_;
  r.device_seconds = device_seconds_;
  r.prepare_seconds = prepare_seconds_;
  return r;
}

void Trainer::fetch_and_encode(uint32_t epoch, const std::vector<uint32_t>& order, uint32_t first, uint32_t begin,
                               uint32_t end, HostBatch& batch) {
  if (begin >= end) return;
  const uint32_t grid = static_cast<uint32_t>(opt_.config.grid), cells = grid * grid;
  // Each view's rows are its own encoding, so halves encode independently. The keypoints are chosen from their
  // positions first, so a synthetic view makes descriptors for those only (≤ grid² of its ~2 000).
  std::vector<int32_t> chosen(cells);
  std::vector<uint32_t> seen;
  for (uint32_t i = begin; i < end; ++i) {
    const uint32_t v = order[first + i];
    const synth::View& view = views_.view_geometry(v, scratch_[i]);
    const int width = view.intrinsics.width, height = view.intrinsics.height;
    choose_cells(view.keypoints, width, height, grid, encoder_seed(opt_.seed, epoch, v), chosen.data(), seen);
    views_.complete_descriptors(v, scratch_[i], chosen);
    float* rows = batch.cells.data() + size_t(i) * cells * Network::kInputStride;
    write_cells(view.keypoints, width, height, grid, chosen.data(), rows);
    opt_.descriptors.apply(rows, chosen.data(), cells);
  }
}

const std::vector<uint32_t>& Trainer::order_of(uint32_t epoch) {
  if (epoch != order_epoch_) {
    // Fisher–Yates with the encoder's exact integer generator: the same order on every machine.
    order_.resize(views_.size());
    std::iota(order_.begin(), order_.end(), 0u);
    SplitMix64 rng{shuffle_seed(opt_.seed, epoch)};
    for (uint32_t i = static_cast<uint32_t>(order_.size()); i > 1; --i) std::swap(order_[i - 1], order_[rng.below(i)]);
    order_epoch_ = epoch;
  }
  return order_;
}

void Trainer::prepare(uint32_t global_step, HostBatch& batch) {
  const Clock::time_point start = Clock::now();
  const uint32_t epoch = (global_step - 1) / batches_, b = (global_step - 1) % batches_;
  const std::vector<uint32_t>& order = order_of(epoch);
  const uint32_t first = b * opt_.batch + uint32_t(share_.first), count = uint32_t(share_.count);  // this rank's views
  for (uint32_t i = 0; i < count; ++i) {
    const synth::Pose pose = views_.pose(order[first + i]);
    const Eigen::Vector3d t = opt_.raw_targets ? pose.c : frame_.to_frame(pose.c);
    float* bt = &batch.t[size_t(i) * 3];
    for (int k = 0; k < 3; ++k) bt[k] = float(t[k]);
    Eigen::Quaterniond q = pose.q.normalized();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    float* bq = &batch.q[size_t(i) * 4];
    bq[0] = float(q.w()), bq[1] = float(q.x()), bq[2] = float(q.y()), bq[3] = float(q.z());
  }
  // Views are fetched (a synthetic source builds them) and encoded on two threads, half the batch each.
  const uint32_t half = count / 2;
  BackgroundWork second_half;  // joined, its error dropped, if the first half throws
  if (half > 0) second_half.start([&] { fetch_and_encode(epoch, order, first, half, count, batch); });
  fetch_and_encode(epoch, order, first, 0, half > 0 ? half : count, batch);
  second_half.wait();
  batch.prepare_seconds = seconds_since(start);
}

void Trainer::device_step(uint32_t global_step, const HostBatch& batch, LossValues& l) {
  const uint32_t epoch = (global_step - 1) / batches_;
  const Clock::time_point upload_start = Clock::now();
  net_->upload_batch(batch.cells.data(), batch.t.data(), batch.q.data());
  net_->set_step(global_step, lr_of(opt_, epoch, global_step));
  const Clock::time_point device_start = Clock::now();
  last_step_.host += std::chrono::duration<double>(device_start - upload_start).count();
  net_->recording(Network::Pass::TrainStep).run();  // recorded once per row plan, then replayed
  l = net_->download_loss();
  last_step_.device = seconds_since(device_start);
  if (!std::isfinite(l.loss) || !std::isfinite(l.t_term) || !std::isfinite(l.q_term)) {
    throw DivergedError(epoch + 1, global_step, "loss " + num(l.loss));
  }
}

void Trainer::save(uint32_t steps_done) {
  Checkpoint c;
  c.config = opt_.config;
  c.epoch = steps_done / batches_;
  c.step = steps_done;
  c.seed = opt_.seed;
  c.training = training_settings(opt_, views_.size());
  c.frame = frame_;
  c.descriptors = opt_.descriptors;
  c.partial_log = partial_;
  c.recipe = opt_.recipe;
  c.state = net_->download_state();
  // A step whose loss was finite can still leave non-finite parameters (a huge update): never write those.
  const auto finite = [](const std::vector<float>& v) {
    return std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x); });
  };
  if (!has_finite_weights(c.state) || !finite(c.state.adam_m) || !finite(c.state.adam_v)) {
    pending_log_.clear();
    throw DivergedError((steps_done - 1) / batches_ + 1, steps_done, "non-finite parameters");
  }
  if (writes_) write_checkpoint(opt_.checkpoint, c);
}

void Trainer::flush_log() {
  if (!writes_ || opt_.log_csv.empty() || pending_log_.empty()) return;
  if (!log_started_) {
    // The first lines of this run replace the log: a fresh run's log starts anew, a resumed run's keeps only the
    // lines its checkpoint covers. Until now the log on disk was left as it was.
    std::string text = std::string(kTrainLogHeader) + "\n";
    for (const std::string& l : kept_log_) text += l + "\n";
    for (const TrainLog& e : pending_log_) text += log_line(e) + "\n";
    synth::write_file_atomically(opt_.log_csv, text);  // a kill leaves the old log or the new one
    log_started_ = true;
  } else {
    std::ofstream out(opt_.log_csv, std::ios::app);
    for (const TrainLog& e : pending_log_) out << log_line(e) << '\n';
    if (!out.flush()) throw std::runtime_error(opt_.log_csv + ": expected a writable training log, found a write error");
  }
  pending_log_.clear();
}

}  // namespace sppnet::net
