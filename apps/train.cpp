#include "apps/train.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "apps/bad_input.h"
#include "apps/model_file.h"
#include "net/checkpoint.h"
#include "net/model_config.h"
#include "net/trainer.h"
#include "runtime/context.h"
#include "synth/format_error.h"
#include "synth/workspace.h"

namespace sppnet::apps {

namespace fs = std::filesystem;

namespace {

struct TrainArgs {
  std::string workspace, model, pooling = "spp";
  int grid = 0;  // 0: the workspace's
  double width = 1.0;
  net::TrainOptions train;
};

std::string with_commas(int64_t n) {
  std::string s = std::to_string(n);
  for (int i = int(s.size()) - 3; i > 0; i -= 3) s.insert(size_t(i), ",");
  return s;
}

void progress(uint32_t epoch, uint32_t done, uint32_t batches) {
  constexpr int kWidth = 30;
  const int filled = int(uint64_t(done) * kWidth / batches);
  std::printf("\repoch %u [%s%s] %u/%u", epoch, std::string(size_t(filled), '#').c_str(),
              std::string(size_t(kWidth - filled), ' ').c_str(), done, batches);
  std::fflush(stdout);
}

void train(TrainArgs& a) {
  const synth::Workspace ws = synth::read_workspace(a.workspace);
  const std::vector<synth::View>& views = ws.map.views;  // the training views

  net::TrainOptions& o = a.train;
  o.config.grid = a.grid ? a.grid : ws.scene.grid;
  o.config.width = a.width;
  o.config.pooling = net::parse_pooling(a.pooling);
  o.config.validate();
  const fs::path root(a.workspace);
  o.checkpoint = a.model.empty() ? default_model_path(a.workspace) : a.model;
  o.log_csv = (root / "reports" / "train.csv").string();
  if (views.size() < o.batch) {
    if (views.empty()) throw std::invalid_argument(a.workspace + ": expected training views, found none");
    std::printf("note: batch lowered from %u to %zu, the workspace's training views\n", o.batch, views.size());
    o.batch = uint32_t(views.size());
  }
  if (o.resume && !fs::exists(o.checkpoint)) {
    throw std::invalid_argument(o.checkpoint + ": expected a checkpoint to resume from, found no file");
  }
  const fs::path model_dir = fs::path(o.checkpoint).parent_path();
  if (!model_dir.empty()) fs::create_directories(model_dir);
  fs::create_directories(root / "reports");

  std::printf("parameters: %s (%s)\n", with_commas(net::parameter_count(o.config)).c_str(),
              net::describe_config(o.config).c_str());
  rt::Context ctx;
  net::Trainer trainer(ctx, o, views);
  std::printf("training views: %zu, batch %u, %u batches per epoch, epochs %u to %u on %s\n", views.size(), o.batch,
              trainer.batches_per_epoch(), trainer.start_epoch() + 1, o.epochs, ctx.info().name.c_str());
  std::fflush(stdout);

  const bool tty = ::isatty(STDOUT_FILENO) != 0;  // a progress bar only where \r redraws it
  uint32_t current = trainer.start_epoch() + 1;
  double seconds = 0;
  const auto logs = trainer.run(
      [&](const net::EpochLog& e) {
        if (tty) std::printf("\r\033[K");
        std::printf("epoch %u/%u  loss %.5f  t %.4f  q %.4f  lr %g  %.2f s\n", e.epoch, o.epochs, e.loss, e.t_term,
                    e.q_term, double(e.lr), e.seconds);
        std::fflush(stdout);
        seconds += e.seconds;
        current = e.epoch + 1;
      },
      [&](uint32_t done, uint32_t batches) {
        if (tty) progress(current, done, batches);
      });
  if (logs.empty()) {
    std::printf("nothing to do: the checkpoint has %u of %u epochs\n", trainer.start_epoch(), o.epochs);
    return;
  }
  const net::EpochLog& last = logs.back();
  std::printf("trained %zu epochs (%u steps in all) in %.1f s; final loss %.5f (t %.4f, q %.4f)\n", logs.size(),
              last.step, seconds, last.loss, last.t_term, last.q_term);
  std::printf("model: %s\nlog: %s\n", o.checkpoint.c_str(), o.log_csv.c_str());
}

}  // namespace

void add_train_command(CLI::App& app) {
  auto* a = new TrainArgs;  // lives as long as the App (the process)
  CLI::App* cmd = app.add_subcommand("train", "train SPP-Net on a workspace's training views");
  cmd->add_option("workspace", a->workspace, "the workspace folder")->required();
  cmd->add_option("--grid", a->grid, "grid size (default: the workspace's)")->check(CLI::IsMember({16, 32}));
  cmd->add_option("--width", a->width, "parameter multiplier of the paper's size study (0.25, 1, 4)")
      ->check(CLI::Range(0.01, 16.0));
  cmd->add_option("--pooling", a->pooling, "pyramid levels feeding fc6")
      ->check(CLI::IsMember({"spp", "single", "multi"}));
  cmd->add_option("--epochs", a->train.epochs, "total epochs (a resumed run counts those already done)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--batch", a->train.batch, "views per batch")->check(CLI::Range(1, 4096));
  cmd->add_option("--lr", a->train.lr, "initial learning rate")->check(CLI::PositiveNumber);
  cmd->add_option("--lr-step", a->train.lr_step_epochs, "epochs between learning-rate drops (×0.1)");
  cmd->add_option("--seed", a->train.seed, "seed of parameters, dropout, shuffling and encoding");
  cmd->add_flag("--resume", a->train.resume, "continue from the model file (same configuration)");
  cmd->add_option("-o,--output", a->model, "model file (default: WS/models/model.sppc)");
  // Bad workspaces, checkpoints and a diverging run end as "error: …" with status 2.
  cmd->callback(as_bad_input<synth::FormatError, net::CheckpointError, net::DivergedError>([a] { train(*a); }));
}

}  // namespace sppnet::apps
