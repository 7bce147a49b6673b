#include "apps/train.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/bad_input.h"
#include "apps/cli_common.h"
#include "apps/report/loss_curve.h"
#include "apps/workspace/stale_files.h"
#include "apps/evaluation/model_file.h"
#include "apps/workspace/run_lock.h"
#include "apps/workspace/synthetic_views.h"
#include "apps/recipe/recipe.h"
#include "apps/report/text_report.h"
#include "net/checkpoint.h"
#include "net/distributed/communicator.h"
#include "net/distributed/rank_agreement.h"
#include "net/model_config.h"
#include "net/pose_frame.h"
#include "net/view_source.h"
#include "runtime/context.h"
#include "synth/core/atomic_write.h"
#include "synth/core/format_error.h"
#include "synth/io/workspace.h"

namespace sppnet::apps {

namespace fs = std::filesystem;

namespace {

// The mean distance from each view of `views` to the nearest camera of `cameras` (world units): the position error
// of a guess that returns the nearest training camera. A model whose position term on the synthetic views stays
// above it places them no better than that guess.
double mean_distance_to_nearest(const net::ViewSource& views, const net::ViewSource& cameras) {
  if (views.size() == 0 || cameras.size() == 0) return 0;
  std::vector<Eigen::Vector3d> centres(cameras.size());
  for (std::size_t j = 0; j < cameras.size(); ++j) centres[j] = cameras.pose(j).c;
  double sum = 0;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const Eigen::Vector3d c = views.pose(i).c;
    double best = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& t : centres) best = std::min(best, (c - t).squaredNorm());
    sum += std::sqrt(best);
  }
  return sum / double(views.size());
}

std::string with_commas(int64_t n) {
  std::string s = std::to_string(n);
  for (int i = int(s.size()) - 3; i > 0; i -= 3) s.insert(size_t(i), ",");
  return s;
}

void print(std::FILE* out, const char* format, auto... args) {
  if (!out) return;
  std::fprintf(out, format, args...);
  std::fflush(out);
}

// With --resume, each training setting the command line did not give is the checkpoint's; returns "name value" of
// each taken, for the first line. A seed other than the checkpoint's is refused: a resumed run continues its
// shuffles, keypoint choices and dropout masks, so another seed could not be honoured.
std::vector<std::string> take_checkpoint_settings(TrainRequest& r, const net::Checkpoint& c, const std::string& path) {
  std::vector<std::string> taken;
  auto given = [&](const char* option) { return r.given.count(option) > 0; };
  auto take = [&](const char* option, auto& field, auto value, const std::string& text) {
    if (given(option) || field == value) return;
    field = value;
    taken.push_back(text);
  };
  auto num = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return std::string(b);
  };
  if (given("--seed") && r.seed != c.seed) {
    throw net::CheckpointError(path, "--seed " + std::to_string(c.seed) + " or none (a resumed run continues the "
                               "checkpoint's random streams)", "--seed " + std::to_string(r.seed));
  }
  r.seed = c.seed;
  take("--grid", r.grid, int(c.config.grid), "grid " + std::to_string(c.config.grid));
  take("--width", r.width, c.config.parameter_multiplier, "width " + num(c.config.parameter_multiplier));
  take("--pooling", r.pooling, std::string(net::pooling_name(c.config.pooling)),
       std::string("pooling ") + net::pooling_name(c.config.pooling));
  take("--bin-pooling", r.bin_pooling, std::string(net::bin_pooling_name(c.config.bin_pooling)),
       std::string("bin pooling ") + net::bin_pooling_name(c.config.bin_pooling));
  take("--finest-level", r.finest_level, c.config.finest_level,
       "finest level " + std::to_string(c.config.finest_level));
  if (c.version == 1) return taken;  // a version 1 file knows only its learning rate of the settings below
  const net::TrainingSettings& t = c.training;
  take("--batch", r.batch, t.batch, "batch " + std::to_string(t.batch));
  take("--lr", r.lr, t.lr, "lr " + num(t.lr));
  if (!given("--lr-step") && !given("--lr-step-steps")) {
    take("--lr-step-steps", r.lr_step_steps, t.lr_step_steps,
         t.lr_step_steps ? "lr step " + std::to_string(t.lr_step_steps) + " steps" : "lr step in epochs");
    if (!t.lr_step_steps) take("--lr-step", r.lr_step_epochs, t.lr_step_epochs, "lr step " + std::to_string(t.lr_step_epochs) + " epochs");
  }
  take("--lr-factor", r.lr_factor, t.lr_factor, "lr factor " + num(t.lr_factor));
  take("--warmup-steps", r.warmup_steps, t.warmup_steps, "warm-up " + std::to_string(t.warmup_steps) + " steps");
  take("--dropout", r.dropout, t.dropout, "dropout " + num(t.dropout));
  take("--weight-decay", r.weight_decay, t.weight_decay, "weight decay " + num(t.weight_decay));
  take("--raw-targets", r.raw_targets, !t.normalised_targets, t.normalised_targets ? "normalised targets" : "raw targets");
  take("--standardise-descriptors", r.standardise_descriptors, c.descriptors.enabled(),
       c.descriptors.enabled() ? "standardised descriptors" : "d/255 descriptors");
  return taken;
}

// Every setting of a request as text, to compare ranks' (net/distributed/rank_agreement.h).
std::string settings_text(const TrainRequest& r) {
  char b[768];
  std::snprintf(b, sizeof b,
                "workspace %s, model %s, grid %d, width %.17g, pooling %s (%s bins, finest level %d), epochs %u, steps %llu, minutes %.17g, "
                "batch %u, lr %.9g, lr step %u/%u steps, lr factor %.9g, warm-up %u, dropout %.9g, weight decay "
                "%.9g, seed %llu, synthetic %d, real share %.17g, raw targets %d, standardised %d, position weight "
                "%.9g, resume %d, override %d, checkpoint every %.17g s",
                r.workspace.c_str(), r.model.c_str(), r.grid, r.width, r.pooling.c_str(), r.bin_pooling.c_str(),
                r.finest_level, r.epochs,
                (unsigned long long)r.steps, r.minutes, r.batch, double(r.lr), r.lr_step_epochs, r.lr_step_steps,
                double(r.lr_factor), r.warmup_steps, double(r.dropout), double(r.weight_decay),
                (unsigned long long)r.seed, r.synthetic, r.real_share, r.raw_targets, r.standardise_descriptors,
                double(r.position_weight), r.resume, r.allow_changes, r.checkpoint_seconds);
  return b;
}

// The trainer's options from a request (budget defaults, paths), before any workspace is read.
net::TrainOptions train_options(const TrainRequest& r) {
  net::TrainOptions o;
  o.config.parameter_multiplier = r.width;
  o.config.pooling = net::parse_pooling(r.pooling);
  o.config.bin_pooling = net::parse_bin_pooling(r.bin_pooling);
  o.config.finest_level = r.finest_level;
  o.epochs = r.epochs;
  o.max_steps = r.steps;
  if (!std::isfinite(r.minutes) || r.minutes < 0) {
    throw std::invalid_argument("train: expected --minutes of 0 (none) or more, found " + std::to_string(r.minutes));
  }
  o.max_seconds = r.minutes * 60;
  if (!(r.real_share >= 0 && r.real_share < 1)) {
    throw std::invalid_argument("train: expected --real-share in [0, 1), found " + std::to_string(r.real_share));
  }
  if (o.epochs == 0 && o.max_steps == 0 && o.max_seconds == 0) o.epochs = 100;
  o.batch = r.batch;
  o.lr = r.lr;
  o.lr_step_epochs = r.lr_step_epochs;
  o.lr_step_steps = r.lr_step_steps;
  o.lr_factor = r.lr_factor;
  o.warmup_steps = r.warmup_steps;
  o.dropout = r.dropout;
  o.weight_decay = r.weight_decay;
  o.seed = r.seed;
  o.raw_targets = r.raw_targets;
  o.position_weight = r.position_weight;
  o.resume = r.resume;
  o.allow_changes = r.allow_changes;
  o.checkpoint_seconds = r.checkpoint_seconds;
  o.checkpoint = r.model.empty() ? default_model_path(r.workspace) : r.model;
  if (!r.recipe.is_null()) o.recipe = r.recipe.dump();
  o.log_csv = fs::path(o.checkpoint).replace_extension(".train.csv").string();
  return o;
}

std::string budget_text(const net::TrainOptions& o, uint32_t batches) {
  std::string parts;
  auto add = [&](const std::string& p) { parts += (parts.empty() ? "" : ", ") + p; };
  if (o.epochs) add(std::to_string(o.epochs) + " epochs (" + std::to_string(uint64_t(o.epochs) * batches) + " steps)");
  if (o.max_steps) add(std::to_string(o.max_steps) + " steps");
  if (o.max_seconds > 0) {
    char m[32];
    std::snprintf(m, sizeof m, "%g minutes", o.max_seconds / 60);
    add(m);
  }
  return parts;
}

const char* reason_text(net::StopReason r) {
  switch (r) {
    case net::StopReason::Epochs: return "epoch budget reached";
    case net::StopReason::Steps: return "step budget reached";
    case net::StopReason::Time: return "time budget reached";
    case net::StopReason::AlreadyDone: return "nothing to do";
  }
  return "";
}

void write_loss_curve(const std::string& csv, const std::string& svg, const std::string& model) {
  // A checkpoint due by time can come before the first log line (a long first epoch): no curve yet then.
  std::error_code ec;
  if (!fs::exists(csv, ec)) return;
  write_text_atomically(svg, loss_curve_svg(read_loss_log(csv), "training loss of " + fs::path(model).filename().string()));
}

}  // namespace

TrainSummary run_train(const TrainRequest& request) {
  // Data-parallel ranks (mpirun): every rank trains on its share of each batch; rank 0 alone prints and writes.
  net::distributed::Communicator& ranks = net::distributed::world();
  const bool writer = ranks.rank() == 0;
  std::FILE* const out = writer ? request.out : nullptr;
  if (request.allow_changes && !request.resume) {
    throw std::invalid_argument("train: --override continues a checkpoint with changed settings; give it with --resume");
  }
  TrainRequest r = request;
  const std::string model = r.model.empty() ? default_model_path(r.workspace) : r.model;
  if (r.resume && r.settings_from_checkpoint && fs::exists(model)) {
    const std::vector<std::string> taken = take_checkpoint_settings(r, net::read_checkpoint(model), model);
    std::string list;
    for (const std::string& t : taken) list += (list.empty() ? "" : ", ") + t;
    print(out, "resume: %s; from the checkpoint: %s\n", model.c_str(),
          list.empty() ? "nothing (the command line gives every setting it differs in)" : list.c_str());
  }
  // Every rank must train the same way: ranks of other budgets or sizes would wait for each other for ever.
  net::distributed::require_same_settings(ranks, "train", settings_text(r));
  net::TrainOptions o = train_options(r);
  if (ranks.size() > 1) o.ranks = &ranks;
  // Options first (a NaN rate is refused before any file is read), with the grid checked once it is known.
  o.config.grid = r.grid ? r.grid : 16;
  net::validate(o);
  // Outputs next: a folder, a FIFO or a device is never replaced by a model, a log or a curve.
  if (fs::is_directory(o.checkpoint)) throw std::invalid_argument(o.checkpoint + ": expected a model file, found a folder");
  for (const std::string& output : {o.checkpoint, o.log_csv, fs::path(o.checkpoint).replace_extension(".train.svg").string(),
                                    o.checkpoint + ".lock"}) {
    synth::require_regular_or_new(output);
  }

  const synth::Workspace ws = synth::read_workspace(r.workspace);
  o.config.grid = r.grid ? r.grid : ws.scene.grid;
  o.config.validate();
  const net::InMemoryViews real(ws.map.views);
  std::unique_ptr<net::ViewSource> synthetic;
  std::unique_ptr<net::RepeatedViews> real_repeated;
  std::unique_ptr<net::ConcatenatedViews> both;
  const net::ViewSource* views = &real;
  std::size_t real_repeats = 1;
  if (r.synthetic) {
    synthetic = open_synthetic_views(r.workspace, ws);
    real_repeats = net::real_repeats_for_share(r.real_share, real.size(), synthetic->size());
    real_repeated = std::make_unique<net::RepeatedViews>(real, real_repeats);
    both = std::make_unique<net::ConcatenatedViews>(*real_repeated, *synthetic);
    views = both.get();
  }
  if (real.size() == 0) throw std::invalid_argument(r.workspace + ": expected training views, found none");
  if (views->size() < o.batch) {
    print(out, "note: batch lowered from %u to %zu, the number of training views\n", o.batch, views->size());
    o.batch = uint32_t(views->size());
  }
  // The frame comes from the real cameras only: synthetic views lie around them, and the frame must not change
  // when synthetic views are added.
  if (!o.raw_targets) o.frame = net::fit_pose_frame(real);
  // Likewise the descriptor statistics: the synthetic views copy the real training views' descriptors.
  if (r.standardise_descriptors) o.descriptors = net::fit_descriptor_standardisation(ws.map.views);

  TrainSummary s;
  s.model = o.checkpoint;
  s.log_csv = o.log_csv;
  s.loss_svg = fs::path(o.checkpoint).replace_extension(".train.svg").string();
  s.real_views = real.size();
  s.synthetic_views = synthetic ? synthetic->size() : 0;
  s.synthetic_nearest_m = synthetic ? mean_distance_to_nearest(*synthetic, real) : 0;
  const fs::path model_dir = fs::path(o.checkpoint).parent_path();
  std::error_code ec;
  if (writer && !model_dir.empty()) fs::create_directories(model_dir, ec);
  if (ec) throw std::invalid_argument(model_dir.string() + ": expected a folder for the model, found " + ec.message());
  std::optional<ModelLock> lock;  // before reading a checkpoint to resume: no other run may replace it meanwhile
  if (writer) lock.emplace(o.checkpoint);
  // Checkpoints, logs and curves of killed runs (NAME.tmp-PID whose process is gone) would otherwise stay for ever:
  // in the workspace's own models/ every model's, elsewhere (-o into a folder other programs write in too) only
  // those of this model's files.
  const fs::path models = model_dir.empty() ? fs::path(".") : model_dir;
  const bool own_folder = fs::weakly_canonical(models, ec) == fs::weakly_canonical(fs::path(r.workspace) / "models", ec);
  const std::vector<std::string> names =
      own_folder ? std::vector<std::string>{""}
                 : std::vector<std::string>{fs::path(o.checkpoint).filename().string(),
                                            fs::path(o.log_csv).filename().string(),
                                            fs::path(s.loss_svg).filename().string()};
  for (const std::string& name : names) {
    for (const std::string& stale : writer ? remove_stale_leftovers(models.string(), name) : std::vector<std::string>{})
      print(out, "removed a killed run's leftover: %s\n", stale.c_str());
  }
  if (o.resume && !fs::exists(o.checkpoint)) {
    throw std::invalid_argument(o.checkpoint + ": expected a checkpoint to resume from, found no file");
  }

  print(out, "parameters: %s (%s)\n", with_commas(net::parameter_count(o.config)).c_str(),
        net::describe_config(o.config).c_str());
  rt::Context ctx;
  if (ctx.info().is_cpu() && r.recipe.is_null() && !r.resume && o.config.parameter_multiplier >= 1) {
    print(out, "note: %s is a CPU device, where the paper's width takes hours; `--recipe cpu` (or `sppnet fit`) "
               "trains the demo's setting in minutes\n", ctx.info().name.c_str());
  }
  net::Trainer trainer(ctx, o, *views);
  const net::PoseFrame& frame = trainer.frame();
  s.batches_per_epoch = trainer.batches_per_epoch();
  print(out, "training views: %zu real + %zu synthetic, batch %u, %u step%s per epoch, on %s\n", s.real_views,
        s.synthetic_views, o.batch, trainer.batches_per_epoch(), trainer.batches_per_epoch() == 1 ? "" : "s",
        ctx.info().name.c_str());
  if (real_repeats > 1) {
    print(out, "real views: each %zu times an epoch (--real-share %g: %.1f %% of the %zu views an epoch)\n",
          real_repeats, r.real_share, 100.0 * double(real_repeats * s.real_views) / double(views->size()),
          views->size());
  }
  if (s.synthetic_views) {
    print(out, "synthetic views: %.4g world units (mean) from the nearest training camera; a position term above "
               "that places them no better than the nearest camera would\n",
          s.synthetic_nearest_m);
  }
  print(out, "targets: %s\n",
        o.raw_targets ? "raw world coordinates (--raw-targets)"
                      : ("normalised, " + net::describe_frame(frame)).c_str());
  print(out, "descriptors: %s\n",
        trainer.options().descriptors.enabled()
            ? ("standardised, " + net::describe_standardisation(trainer.options().descriptors)).c_str()
            : "d/255, the paper's encoding");
  if (!o.resume) {
    const std::vector<float> w = trainer.network().download_parameters();
    const uint32_t s_t = trainer.network().layout().log_vars;
    print(out, "loss: Kendall's learned weights, from s_T = %.3g and s_q = %.3g (the paper's start", double(w[s_t]),
          double(w[s_t + 1]));
    if (o.position_weight != 1.f) print(out, ", the position term ×%g", double(o.position_weight));
    print(out, ")\n");
  }
  print(out, "budget: %s, whichever ends first; from step %u%s\n", budget_text(o, trainer.batches_per_epoch()).c_str(),
        trainer.start_step(), o.resume ? " (resumed)" : "");
  if (ranks.size() > 1) {
    print(out, "data parallel: %d ranks, each a share of every batch (rank 0: %zu views), one device each\n",
          ranks.size(), trainer.share().count);
  }
  if (trainer.log_epochs() == 1) {
    print(out, "log: one line per epoch\n");
  } else {
    print(out, "log: one line per %u epochs (%u steps), epochs being short\n", trainer.log_epochs(),
          trainer.log_epochs() * trainer.batches_per_epoch());
  }

  net::Trainer::Callbacks cb;
  const bool tty = out == stdout && ::isatty(STDOUT_FILENO) != 0;  // a live step counter only where \r redraws
  cb.on_step = [&](uint32_t step, const net::LossValues&) {
    if (tty && step % 10 == 0) print(out, "\rstep %u", step);
  };
  cb.on_log = [&](const net::TrainLog& e) {
    if (tty) print(out, "\r\033[K");
    std::string epochs = o.epochs ? "/" + std::to_string(o.epochs) : "";
    std::string steps = o.max_steps ? "/" + std::to_string(o.max_steps) : "";
    char epoch[32];
    std::snprintf(epoch, sizeof epoch, "%.6g", e.epoch);
    print(out, "epoch %s%s  step %u%s  loss %.5f  t %.4f (%.4g world units)  q %.4f  lr %g  %.2f s\n", epoch,
          epochs.c_str(), e.step, steps.c_str(), e.loss, e.t_term, e.t_term * frame.scale, e.q_term, double(e.lr),
          e.seconds);
    if (r.on_log) r.on_log(e);
  };
  cb.on_saved = [&](uint32_t) {
    if (writer) write_loss_curve(o.log_csv, s.loss_svg, o.checkpoint);
  };
  const net::TrainResult result = trainer.run(cb);

  s.first_step = result.first_step;
  s.last_step = result.last_step;
  s.epochs = double(result.last_step) / trainer.batches_per_epoch();
  s.seconds = result.seconds;
  s.host_seconds = result.host_seconds;
  s.device_seconds = result.device_seconds;
  s.prepare_seconds = result.prepare_seconds;
  s.reason = result.reason;
  if (result.logs.empty()) {
    print(out, "nothing to do: the checkpoint has %u steps (%u epochs), the budget ends there\n", trainer.start_step(),
          trainer.start_epoch());
    return s;
  }
  const net::TrainLog& last = result.logs.back();
  s.loss = last.loss;
  s.t_term = last.t_term;
  s.q_term = last.q_term;
  s.t_world = last.t_term * frame.scale;
  print(out, "trained %u steps (%u in all, %.3g epochs) in %.1f s, %s; final loss %.5f (t %.4f, q %.4f)\n",
        result.last_step - result.first_step, result.last_step, s.epochs, s.seconds, reason_text(s.reason), s.loss,
        s.t_term, s.q_term);
  const uint32_t steps_done = result.last_step - result.first_step;
  const double per_step = 1e3 / std::max(1u, steps_done);
  print(out,
        "per step: %.1f ms on the device; %.1f ms preparing the next batch beside it (views fetched and encoded), "
        "%.1f ms of host work the device waited for (the upload included)\n",
        per_step * result.device_seconds, per_step * result.prepare_seconds, per_step * result.host_seconds);
  print(out, "model: %s (%u checkpoint%s written)\nlog: %s\nloss curve: %s\n", s.model.c_str(), result.checkpoints,
        result.checkpoints == 1 ? "" : "s", s.log_csv.c_str(), s.loss_svg.c_str());
  return s;
}

void bind_train_options(CLI::App& cmd, TrainRequest& r) {
  cmd.add_option("--steps", r.steps, "total optimizer steps, counted from the start")->check(CLI::Range(1, 1 << 30));
  cmd.add_option("--epochs", r.epochs, "total epochs, counted from the start (default 100 without --steps/--minutes)")
      ->check(CLI::Range(1, 1000000));
  cmd.add_option("--minutes", r.minutes, "wall-clock budget of this run")->check(CLI::Range(0.001, 1e6));
  cmd.add_flag("--synthetic", r.synthetic, "train on the real and the synthetic views (run `sppnet synth` first)");
  cmd.add_option("--seed", r.seed, "seed of parameters, dropout, shuffling and encoding");
  const char* advanced = kAdvancedOptions;
  cmd.add_option("--grid", r.grid, "grid size (default: the workspace's)")->check(CLI::IsMember({16, 32}))->group(advanced);
  cmd.add_option("--width", r.width, "the paper's \"width\": a multiplier of the parameter count (0.25, 1, 4; channels "
                 "scale by its square root), not pixels")
      ->check(CLI::Range(0.01, 16.0))
      ->group(advanced);
  cmd.add_option("--pooling", r.pooling, "pyramid levels feeding fc6")
      ->check(CLI::IsMember({"spp", "single", "multi"}))
      ->group(advanced);
  cmd.add_option("--bin-pooling", r.bin_pooling,
                 "what each pyramid bin keeps of its cells: max (the paper's) or mean (not in the paper: one cell, "
                 "e.g. a keypoint the map cannot explain, no longer decides a unit)")
      ->check(CLI::IsMember({"max", "mean"}))
      ->group(advanced);
  cmd.add_option("--finest-level", r.finest_level,
                 "the pyramid level of branch 2: 2 (the paper's 4x4 bins) or 3 (8x8 bins, not in the paper: a finer "
                 "layout of where the features lie)")
      ->check(CLI::IsMember({2, 3}))
      ->group(advanced);
  cmd.add_option("--batch", r.batch, "views per batch")->check(CLI::Range(1, 4096))->group(advanced);
  cmd.add_option("--lr", r.lr, "initial learning rate, in (0, 1]")->group(advanced);
  CLI::Option* lr_step =
      cmd.add_option("--lr-step", r.lr_step_epochs, "epochs between learning-rate drops")->group(advanced);
  cmd.add_option("--lr-step-steps", r.lr_step_steps, "steps between learning-rate drops (instead of --lr-step)")
      ->check(CLI::Range(1, 1 << 30))
      ->excludes(lr_step)
      ->group(advanced);
  cmd.add_option("--lr-factor", r.lr_factor, "learning-rate factor at each drop, in (0, 1]")->group(advanced);
  cmd.add_option("--warmup-steps", r.warmup_steps,
                 "steps over which the learning rate rises linearly from 0 (default 0: none)")
      ->group(advanced);
  cmd.add_option("--dropout", r.dropout, "dropout probability of fc6/fc7, in [0, 1)")->group(advanced);
  cmd.add_option("--weight-decay", r.weight_decay, "Adam's weight decay")->group(advanced);
  cmd.add_flag("--raw-targets", r.raw_targets,
               "regress world coordinates as the paper does (default: a frame normalised to the training cameras)")
      ->group(advanced);
  cmd.add_flag("--standardise-descriptors", r.standardise_descriptors,
               "encode each descriptor channel as (d/255 - mean) / std over the real training keypoints, kept in the "
               "model (not in the paper; default: d/255)")
      ->group(advanced);
  cmd.add_option("--real-share", r.real_share,
                 "with --synthetic: repeat the real views so that they make about this share of each epoch (not in "
                 "the paper; 0: each once, their natural share); give it again with --resume")
      ->check(CLI::Range(0.0, 0.95))
      ->group(advanced);
  cmd.add_option("--position-weight", r.position_weight,
                 "start the position term's learned weight this many times the paper's (s_T lower by its log); a "
                 "short run keeps it near its start")
      ->check(CLI::Range(1e-3, 1e3))
      ->group(advanced);
  cmd.add_option("--checkpoint-seconds", r.checkpoint_seconds,
                 "write the checkpoint at most this often (and always at the end)")
      ->check(CLI::Range(0.0, 1e9))
      ->group(advanced);
}

void add_train_command(CLI::App& app) {
  auto* a = new RequestWithRecipe<TrainRequest>;  // lives as long as the App (the process)
  CLI::App* cmd = app.add_subcommand("train", "train SPP-Net on a workspace's training views");
  cmd->add_option("workspace", a->request.workspace, "the workspace folder")->required();
  add_recipe_option(*cmd, a->recipe);
  bind_train_options(*cmd, a->request);
  cmd->add_flag("--resume", a->request.resume,
                "continue from the model file: every setting not given here is the checkpoint's (the first line "
                "lists them)");
  cmd->add_flag("--override", a->request.allow_changes, "with --resume: continue with the settings given here "
                "although they differ from the checkpoint's")
      ->group(kAdvancedOptions);
  cmd->add_option("-o,--output", a->request.model, "model file (default: WS/models/model.sppc)");
  // Bad workspaces, checkpoints and a diverging run end as "error: …" with status 2.
  cmd->callback(as_bad_input<synth::FormatError, net::CheckpointError, net::DivergedError>([a, cmd] {
    TrainRequest& r = a->request;
    r.settings_from_checkpoint = true;
    r.given = given_options(*cmd);
    r.recipe = apply_verb_recipe(a->recipe, "train", r.workspace, *cmd,
                                 [&](CLI::App& c) { bind_train_options(c, r); }, stdout);
    run_train(r);
  }));
}

}  // namespace sppnet::apps
