// `sppnet train` as a user runs it: import a tiny workspace, train two epochs, resume for a third; the parameter
// count comes first, then the views, targets, budget and log cadence, log lines, the model with its log and loss
// curve beside it; budgets in steps; bad resumes, bad options and a second run on a locked model are refused.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/file.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "tests/support/temp_dir.h"
#include "net/checkpoint.h"
#include "cli_workspace.h"

namespace sppnet::test {
namespace {

namespace fs = std::filesystem;

long lines_of(const std::string& path) {
  std::ifstream in(path);
  return std::count(std::istreambuf_iterator<char>(in), {}, '\n');
}

class CliTrain : public CliWorkspace {
 protected:
  void SetUp() override { import_colmap(); }
  static constexpr const char* kTiny = " --grid 16 --width 0.0625 --batch 2";
};

// An output that is not a regular file is never replaced: a FIFO as the model is refused (status 2) before any
// lock, log or curve is written beside it; a link as the model is written through to its target.
TEST_F(CliTrain, AModelPathThatIsNotARegularFileIsRefusedAndALinkIsWrittenThrough) {
  const std::string fifo = dir.file("pipe");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const RunResult r = sppnet("train " + ws() + kTiny + " --epochs 1 -o " + q("pipe"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: " + fifo + ": expected a regular file to write (or a new name), found a FIFO"),
            std::string::npos)
      << r.output;
  EXPECT_TRUE(fs::is_fifo(fifo));
  for (const char* beside : {"pipe.lock", "pipe.train.csv", "pipe.train.svg"}) EXPECT_FALSE(fs::exists(dir.file(beside)));

  fs::create_directory(dir.file("kept"));
  fs::create_symlink(dir.file("kept/real.sppc"), dir.file("link.sppc"));
  const RunResult l = sppnet("train " + ws() + kTiny + " --epochs 1 -o " + q("link.sppc"));
  ASSERT_EQ(l.status, 0) << l.output;
  EXPECT_TRUE(fs::is_symlink(dir.file("link.sppc")));
  EXPECT_TRUE(fs::is_regular_file(dir.file("kept/real.sppc")));
  EXPECT_EQ(net::read_checkpoint(dir.file("link.sppc")).step, 1u);  // 3 views, batch 2: one step an epoch
}

// A width whose parameters do not fit the device is bad input that says to lower the width (status 2), not an
// internal fault. On a device with room for it, it trains.
TEST_F(CliTrain, AWidthTooLargeForTheDeviceIsBadInputThatNamesTheWidth) {
  const RunResult r = sppnet("train " + ws() + " --grid 16 --width 16 --batch 2 --steps 1");
  EXPECT_NE(r.status, 1) << r.output;
  EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
  if (r.status == 2) EXPECT_NE(r.output.find("use a smaller batch or width"), std::string::npos) << r.output;
}

// A resume takes every setting the command line does not give from the checkpoint, and says which in its first
// line; a setting given with another value needs --override; another seed cannot be honoured and is refused;
// --override without --resume is refused.
TEST_F(CliTrain, AResumeTakesTheCheckpointsSettingsAndSaysWhich) {
  RunResult r = sppnet("train " + ws() + " --grid 16 --width 0.0625 --batch 2 --epochs 2 --lr 0.003 --dropout 0.25");
  ASSERT_EQ(r.status, 0) << r.output;
  r = sppnet("train " + ws() + " --epochs 3 --resume");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.rfind("resume: " + dir.file("ws/models/model.sppc") + "; from the checkpoint: ", 0), 0u)
      << r.output;
  for (const char* taken : {"width 0.0625", "batch 2", "lr 0.003", "dropout 0.25"})
    EXPECT_NE(r.output.substr(0, r.output.find('\n')).find(taken), std::string::npos) << taken << ": " << r.output;
  EXPECT_NE(r.output.find("from step 2 (resumed)"), std::string::npos) << r.output;
  r = sppnet("train " + ws() + " --epochs 4 --resume --lr 0.001");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("lr 0.003 (now 0.001)"), std::string::npos) << r.output;
  r = sppnet("train " + ws() + " --epochs 4 --resume --lr 0.001 --override");
  EXPECT_EQ(r.status, 0) << r.output;
  r = sppnet("train " + ws() + " --epochs 5 --resume --seed 7");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("found --seed 7"), std::string::npos) << r.output;
  r = sppnet("train " + ws() + kTiny + " --epochs 1 --override -o " + q("other.sppc"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("give it with --resume"), std::string::npos) << r.output;
}

// The log without its seconds column: what an interrupted and resumed run must give as an uninterrupted one does.
std::vector<std::string> log_rows_without_seconds(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> rows;
  for (std::string line; std::getline(in, line);) rows.push_back(line.substr(0, line.rfind(',')));
  return rows;
}

std::string final_loss(const std::string& output) {
  const std::size_t at = output.find("final loss ");
  return at == std::string::npos ? "" : output.substr(at, output.find(' ', at + 11) - at);
}

// A resume inside a log row's window writes the row an uninterrupted run writes: the checkpoint carries the row's
// sums (net/checkpoint.h, PartialLogRow). By a step budget (3, then 6), and by kill -9 at random moments of a run
// that checkpoints every step.
TEST_F(CliTrain, TheLogAndTheFinalLossAfterAResumeAreThoseOfAnUninterruptedRun) {
  const std::string tiny = std::string(kTiny) + " --dropout 0.25 --seed 9";
  RunResult whole = sppnet("train " + ws() + tiny + " --steps 6 -o " + q("whole.sppc"));
  ASSERT_EQ(whole.status, 0) << whole.output;
  ASSERT_EQ(sppnet("train " + ws() + tiny + " --steps 3 -o " + q("parts.sppc")).status, 0);
  RunResult rest = sppnet("train " + ws() + tiny + " --steps 6 --resume -o " + q("parts.sppc"));
  ASSERT_EQ(rest.status, 0) << rest.output;
  EXPECT_EQ(log_rows_without_seconds(dir.file("parts.train.csv")), log_rows_without_seconds(dir.file("whole.train.csv")));
  EXPECT_EQ(final_loss(rest.output), final_loss(whole.output)) << rest.output << whole.output;

  const std::string every_step = tiny + " --steps 60 --checkpoint-seconds 0";
  whole = sppnet("train " + ws() + every_step + " -o " + q("whole60.sppc"));
  ASSERT_EQ(whole.status, 0) << whole.output;
  std::mt19937 rng(1234);
  for (int trial = 0; trial < 3; ++trial) {
    const std::string model = "killed" + std::to_string(trial) + ".sppc";
    const int delay_ms = 300 + int(rng() % 1200);
    run_shell(std::string(SPPNET_BINARY) + " train " + ws() + every_step + " -o " + q(model) + " > /dev/null & pid=$!; " +
              "sleep " + std::to_string(delay_ms / 1000.0) + "; kill -9 $pid; wait $pid");
    const bool resumable = fs::exists(dir.file(model));
    rest = sppnet("train " + ws() + every_step + (resumable ? " --resume" : "") + " -o " + q(model));
    ASSERT_EQ(rest.status, 0) << rest.output;
    EXPECT_EQ(log_rows_without_seconds(dir.file("killed" + std::to_string(trial) + ".train.csv")),
              log_rows_without_seconds(dir.file("whole60.train.csv")))
        << "killed after " << delay_ms << " ms";
    EXPECT_EQ(final_loss(rest.output), final_loss(whole.output));
  }
}

TEST_F(CliTrain, TrainsThenResumes) {
  const RunResult r = sppnet("train " + ws() + kTiny + " --epochs 2 --seed 3");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.rfind("parameters: ", 0), 0u) << r.output;
  EXPECT_NE(r.output.find("training views: 3 real + 0 synthetic, batch 2, 1 step per epoch"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("targets: normalised, centre ("), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("budget: 2 epochs (2 steps), whichever ends first; from step 0"), std::string::npos)
      << r.output;
  // Epochs of one step are logged ten at a time, and the run's end is always logged.
  EXPECT_NE(r.output.find("log: one line per 10 epochs (10 steps)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("epoch 2/2  step 2  loss "), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find('\r'), std::string::npos) << "no progress bar when stdout is not a terminal";
  const std::string model = dir.file("ws/models/model.sppc"), csv = dir.file("ws/models/model.train.csv");
  const std::string svg = dir.file("ws/models/model.train.svg");
  EXPECT_TRUE(fs::exists(model));
  EXPECT_EQ(lines_of(csv), 2);  // header + the line of step 2
  std::ifstream plot(svg);
  const std::string text{std::istreambuf_iterator<char>(plot), {}};
  EXPECT_EQ(text.rfind("<svg", 0), 0u) << text.substr(0, 80);
  EXPECT_NE(text.find("data-series=\"t term\""), std::string::npos);

  const RunResult more = sppnet("train " + ws() + kTiny + " --epochs 3 --resume");
  ASSERT_EQ(more.status, 0) << more.output;
  EXPECT_NE(more.output.find("from step 2 (resumed)"), std::string::npos) << more.output;
  EXPECT_NE(more.output.find("epoch 3/3  step 3  loss "), std::string::npos) << more.output;
  EXPECT_EQ(lines_of(csv), 2);  // the row of step 2 fell inside a 10-epoch window: step 3's row covers it

  // A step budget ends before the epochs do; the checkpoint holds exactly the steps done.
  const RunResult steps = sppnet("train " + ws() + kTiny + " --epochs 100 --steps 5 --resume");
  ASSERT_EQ(steps.status, 0) << steps.output;
  EXPECT_NE(steps.output.find("trained 2 steps (5 in all"), std::string::npos) << steps.output;
  EXPECT_NE(steps.output.find("step budget reached"), std::string::npos) << steps.output;
}

// A checkpoint due by time before the first log line (here: every step, the log every 10 epochs) writes no curve
// yet instead of failing on the missing log.
TEST_F(CliTrain, ACheckpointBeforeTheFirstLogLineIsFine) {
  const RunResult r = sppnet("train " + ws() + kTiny + " --steps 3 --checkpoint-seconds 0");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir.file("ws/models/model.sppc")));
}

TEST_F(CliTrain, LeftoversOfKilledRunsAreRemovedAndLiveOnesKept) {
  ASSERT_EQ(sppnet("train " + ws() + kTiny + " --epochs 1").status, 0);
  // PID 2^22 + 1 is above Linux's largest (pid_max ≤ 2^22): no such process.
  const std::string dead = dir.file("ws/models/model.sppc.tmp-4194305");
  const std::string live = dir.file("ws/models/model.sppc.tmp-" + std::to_string(::getpid()));
  std::ofstream(dead) << "half a checkpoint";
  std::ofstream(live) << "being written";
  const RunResult r = sppnet("train " + ws() + kTiny + " --epochs 1 -o " + q("ws/models/other.sppc"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(fs::exists(dead)) << r.output;
  EXPECT_TRUE(fs::exists(live));
  EXPECT_NE(r.output.find("removed a killed run's leftover"), std::string::npos) << r.output;
}

// Outside the workspace's models/ a folder may hold other programs' files: only this model's leftovers go.
TEST_F(CliTrain, ElsewhereOnlyTheModelsOwnLeftoversAreRemoved) {
  fs::create_directories(dir.file("elsewhere"));
  const std::string mine = dir.file("elsewhere/m.sppc.tmp-4194305"), theirs = dir.file("elsewhere/notes.txt.tmp-4194305");
  std::ofstream(mine) << "half a checkpoint";
  std::ofstream(theirs) << "another program's";
  const RunResult r = sppnet("train " + ws() + kTiny + " --epochs 1 -o " + q("elsewhere/m.sppc"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(fs::exists(mine)) << r.output;
  EXPECT_TRUE(fs::exists(theirs)) << r.output;
}

TEST_F(CliTrain, BadOptionsAndChangedSettingsAreRefused) {
  for (const char* bad : {" --lr nan", " --lr 1e30", " --lr -1", " --dropout 1", " --lr-factor inf",
                          " --lr-step 3 --lr-step-steps 10", " --lr-step-steps 0", " --position-weight 0",
                          " --position-weight nan", " --real-share 1", " --real-share -0.1"}) {
    const RunResult r = sppnet("train " + ws() + kTiny + " --epochs 1" + bad);
    EXPECT_EQ(r.status, 2) << bad << ": " << r.output;
    EXPECT_NE(r.output.find("error: "), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir.file("ws/models/model.sppc"))) << bad;
  }
  ASSERT_EQ(sppnet("train " + ws() + kTiny + " --epochs 1").status, 0);
  RunResult r = sppnet("train " + ws() + kTiny + " --epochs 2 --resume --lr 0.01");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("lr 0.001 (now 0.01)"), std::string::npos) << r.output;
  r = sppnet("train " + ws() + kTiny + " --epochs 2 --resume --lr 0.01 --override");
  EXPECT_EQ(r.status, 0) << r.output;
  r = sppnet("train " + ws() + kTiny + " --epochs 3 --resume --raw-targets --override");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("normalised"), std::string::npos) << r.output;
}

// The s_T a run prints it starts from ("loss: Kendall's learned weights, from s_T = X and s_q = Y (…").
double printed_start_of_s_t(const std::string& output) {
  const std::string key = "from s_T = ";
  const size_t at = output.find(key);
  return at == std::string::npos ? NAN : std::strtod(output.c_str() + at + key.size(), nullptr);
}

TEST_F(CliTrain, APositionWeightStartsThePositionLogVarianceLower) {
  RunResult r = sppnet("train " + ws() + kTiny + " --epochs 1 -o " + q("paper.sppc"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("and s_q = -3 (the paper's start)"), std::string::npos) << r.output;
  const double paper = printed_start_of_s_t(r.output);
  r = sppnet("train " + ws() + kTiny + " --epochs 1 --position-weight 2 -o " + q("weighted.sppc"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("(the paper's start, the position term ×2)"), std::string::npos) << r.output;
  EXPECT_NEAR(printed_start_of_s_t(r.output), paper - std::log(2.0), 2e-3) << r.output;
  // A resumed run goes on from its checkpoint's weights and says nothing of a start.
  r = sppnet("train " + ws() + kTiny + " --epochs 2 --resume -o " + q("weighted.sppc"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("from s_T = "), std::string::npos) << r.output;
}

TEST_F(CliTrain, ADeviceTooSmallForTheModelIsAClearErrorNotAnInternalOne) {
  const RunResult r = run_shell("SPPNET_MEMORY_BUDGET=1M " + std::string(SPPNET_BINARY) + " train " + ws() + kTiny +
                                " --epochs 1");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: buffer"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("of device memory"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir.file("ws/models/model.sppc")));
}

TEST_F(CliTrain, SyntheticViewsJoinTheRealOnes) {
  RunResult r = sppnet("train " + ws() + kTiny + " --epochs 1 --synthetic");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("synth.views"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("sppnet synth"), std::string::npos) << r.output;
  // The tiny map (12 points) gives few synthetic views; the count train prints must be synth's.
  r = sppnet("synth " + ws() + " --per-pose 40 --seed 4 --threads 2");
  ASSERT_EQ(r.status, 0) << r.output;
  const size_t made = r.output.find("synthetic views: ");
  ASSERT_NE(made, std::string::npos) << r.output;
  const int count = std::atoi(r.output.c_str() + made + 17);
  r = sppnet("train " + ws() + kTiny + " --epochs 1 --synthetic");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("training views: 3 real + " + std::to_string(count) + " synthetic"), std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("real views: each"), std::string::npos) << "the paper's share: each once\n" << r.output;
  // --real-share repeats the real views to about that share of an epoch: 3·n of 3·n + count, n = 0.9·count / (0.1·3).
  r = sppnet("train " + ws() + kTiny + " --epochs 1 --synthetic --real-share 0.9 -o " + q("shared.sppc"));
  ASSERT_EQ(r.status, 0) << r.output;
  const int repeats = int(std::lround(3.0 * count));
  ASSERT_GT(repeats, 1);
  EXPECT_NE(r.output.find("real views: each " + std::to_string(repeats) + " times an epoch (--real-share 0.9"),
            std::string::npos) << r.output;
  EXPECT_NE(r.output.find("of the " + std::to_string(3 * repeats + count) + " views an epoch)"), std::string::npos)
      << r.output;
  // A resumed run names the share again: without it the epoch would be another size, and that is refused.
  r = sppnet("train " + ws() + kTiny + " --epochs 2 --synthetic --resume -o " + q("shared.sppc"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("training views " + std::to_string(3 * repeats + count) + " (now " +
                          std::to_string(3 + count) + ")"), std::string::npos) << r.output;
  r = sppnet("train " + ws() + kTiny + " --epochs 2 --synthetic --real-share 0.9 --resume -o " + q("shared.sppc"));
  EXPECT_EQ(r.status, 0) << r.output;
}

std::string text_of(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST_F(CliTrain, StandardisedDescriptorsAreKeptInTheModelAndPredictWithIt) {
  RunResult r = sppnet("train " + ws() + kTiny + " --epochs 2 -o " + q("plain.sppc"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("descriptors: d/255, the paper's encoding"), std::string::npos) << r.output;
  EXPECT_FALSE(net::read_checkpoint(dir.file("plain.sppc")).descriptors.enabled());
  r = sppnet("train " + ws() + kTiny + " --epochs 2 --standardise-descriptors -o " + q("std.sppc"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("descriptors: standardised, mean "), std::string::npos) << r.output;
  net::Checkpoint c = net::read_checkpoint(dir.file("std.sppc"));
  ASSERT_TRUE(c.descriptors.enabled());
  EXPECT_GE(c.version, 3u);  // 4 when the checkpoint falls inside a log row (net/checkpoint.h)
  // Prediction applies the model's statistics: the same weights without them predict otherwise.
  c.descriptors = {};
  net::write_checkpoint(dir.file("stripped.sppc"), c);
  for (const char* m : {"std", "stripped"}) {
    r = sppnet("eval " + ws() + " --views train --model " + q(std::string(m) + ".sppc") + " --csv " +
               q(std::string(m) + ".csv"));
    ASSERT_EQ(r.status, 0) << m << ": " << r.output;
  }
  EXPECT_NE(text_of(dir.file("std.csv")), text_of(dir.file("stripped.csv")));
  // The first layer learnt one encoding: a resume continues it when none is asked for, and says so ...
  r = sppnet("train " + ws() + kTiny + " --epochs 3 --resume -o " + q("std.sppc"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("from the checkpoint: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("standardised descriptors"), std::string::npos) << r.output;
  r = sppnet("train " + ws() + kTiny + " --epochs 4 --resume --standardise-descriptors -o " + q("std.sppc"));
  EXPECT_EQ(r.status, 0) << r.output;
  // ... and refuses the other one when it is asked for.
  r = sppnet("train " + ws() + kTiny + " --epochs 3 --resume --standardise-descriptors -o " + q("plain.sppc"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("trained on (d/255), found standardised descriptors"), std::string::npos) << r.output;
}

TEST_F(CliTrain, PredictingVerbsRefuseAModelWithNonFiniteWeights) {
  ASSERT_EQ(sppnet("train " + ws() + kTiny + " --epochs 1").status, 0);
  const std::string model = dir.file("ws/models/model.sppc");
  ASSERT_EQ(sppnet("eval " + ws() + " --views train").status, 0);
  net::Checkpoint c = net::read_checkpoint(model);
  c.state.params[c.state.params.size() / 3] = std::numeric_limits<float>::quiet_NaN();
  net::write_checkpoint(model, c);  // a well-formed file of a diverged model
  for (const std::string& verb : {"eval " + ws() + " --views train", "localize " + ws() + " " + q("seq1/frame00001.png")}) {
    const RunResult r = sppnet(verb);
    EXPECT_EQ(r.status, 2) << verb << ": " << r.output;
    EXPECT_NE(r.output.find("error: " + model + ": expected finite parameters, found NaN"), std::string::npos)
        << r.output;
  }
}

TEST_F(CliTrain, ASecondRunOnALockedModelIsRefusedNamingTheHolder) {
  ASSERT_EQ(sppnet("train " + ws() + kTiny + " --epochs 1").status, 0);
  const std::string model = dir.file("ws/models/model.sppc");
  const auto before = fs::last_write_time(model);
  // Hold the lock as a running `train` does: an exclusive flock on MODEL.lock, which holds the holder's PID.
  const int fd = ::open((model + ".lock").c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const std::string pid = std::to_string(::getpid());
  ASSERT_EQ(::ftruncate(fd, 0), 0);
  ASSERT_EQ(::pwrite(fd, pid.data(), pid.size(), 0), ssize_t(pid.size()));
  const RunResult r = sppnet("train " + ws() + kTiny + " --epochs 2 --resume");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: " + model + ": expected no other training of this model, found one running (PID " +
                          pid + ","),
            std::string::npos)
      << r.output;
  EXPECT_EQ(fs::last_write_time(model), before);
  ::close(fd);  // released: training goes on
  EXPECT_EQ(sppnet("train " + ws() + kTiny + " --epochs 2 --resume").status, 0);
}

// Mean bins are the model's: the checkpoint keeps them, a resume continues with them and refuses max bins, and
// the model's description (eval, info) names them.
TEST_F(CliTrain, MeanBinsAreKeptByTheModelAndAResumeCannotChangeThem) {
  const std::string model = dir.file("mean.sppc");
  ASSERT_EQ(sppnet("train " + ws() + kTiny + " --bin-pooling mean --epochs 1 -o " + q("mean.sppc")).status, 0);
  EXPECT_EQ(net::read_checkpoint(model).config.bin_pooling, net::BinPooling::Mean);
  RunResult r = sppnet("train " + ws() + kTiny + " --epochs 2 --resume -o " + q("mean.sppc"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(net::read_checkpoint(model).config.bin_pooling, net::BinPooling::Mean);
  r = sppnet("train " + ws() + kTiny + " --bin-pooling max --epochs 3 --resume -o " + q("mean.sppc"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: " + model), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("found one of grid 16, width 0.0625, pooling spp (mean bins)"), std::string::npos) << r.output;
  r = sppnet("eval " + ws() + " --views train --model " + q("mean.sppc"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("pooling spp (mean bins)"), std::string::npos) << r.output;
  r = sppnet("train " + ws() + kTiny + " --bin-pooling median --epochs 1 -o " + q("other.sppc"));
  EXPECT_NE(r.status, 0);
  EXPECT_FALSE(fs::exists(dir.file("other.sppc")));
}

// The finest level is the model's like its bins: kept, continued by a resume, refused when a resume asks another,
// and only 2 or 3.
TEST_F(CliTrain, TheFinestLevelIsKeptByTheModel) {
  const std::string model = dir.file("finer.sppc");
  ASSERT_EQ(sppnet("train " + ws() + kTiny + " --finest-level 3 --epochs 1 -o " + q("finer.sppc")).status, 0);
  EXPECT_EQ(net::read_checkpoint(model).config.finest_level, 3);
  RunResult r = sppnet("train " + ws() + kTiny + " --epochs 2 --resume -o " + q("finer.sppc"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(net::read_checkpoint(model).config.finest_level, 3);
  r = sppnet("train " + ws() + kTiny + " --finest-level 2 --epochs 3 --resume -o " + q("finer.sppc"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("finest level 3"), std::string::npos) << r.output;
  r = sppnet("eval " + ws() + " --views train --model " + q("finer.sppc"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("finest level 3"), std::string::npos) << r.output;
  r = sppnet("train " + ws() + kTiny + " --finest-level 4 --epochs 1 -o " + q("other.sppc"));
  EXPECT_NE(r.status, 0);
  EXPECT_FALSE(fs::exists(dir.file("other.sppc")));
}

TEST_F(CliTrain, ModelPathAndBadResumes) {
  const std::string model = dir.file("elsewhere.sppc");
  RunResult r = sppnet("train " + ws() + kTiny + " --epochs 1 --resume -o " + q("elsewhere.sppc"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: " + model), std::string::npos) << r.output;

  ASSERT_EQ(sppnet("train " + ws() + kTiny + " --epochs 1 -o " + q("elsewhere.sppc")).status, 0);
  EXPECT_TRUE(fs::exists(model));
  r = sppnet("train " + ws() + kTiny + " --pooling single --epochs 2 --resume -o " + q("elsewhere.sppc"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: " + model), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("pooling single"), std::string::npos) << r.output;

  dir.write("elsewhere.sppc", "not a model");
  r = sppnet("train " + ws() + kTiny + " --epochs 2 --resume -o " + q("elsewhere.sppc"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("magic SPPC"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace sppnet::test
