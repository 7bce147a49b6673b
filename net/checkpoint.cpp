#include "net/checkpoint.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "net/parameters.h"
#include "synth/core/checked_file.h"

namespace sppnet::net {

namespace {

constexpr synth::FileKind kCheckpointKind{"SPPC", kCheckpointVersionWithRecipe, "an SPP-Net checkpoint", 1};
constexpr std::size_t kChecksumBytes = 4;
constexpr std::size_t header_bytes(uint32_t version) { return version == 1 ? 64 : 128; }
constexpr uint32_t kNormalisedTargets = 1;
constexpr uint32_t kLrStepInSteps = 2;  // the lr-step word counts steps, not epochs
constexpr uint32_t kStandardisedDescriptors = 4;  // version 3: the descriptor statistics follow the header
constexpr uint32_t kPartialLogRow = 8;            // version 4: the partial log row follows them
constexpr uint32_t kRecipeRecord = 16;            // version 5: the recipe record follows them
constexpr uint32_t kMaxRecipeBytes = 1u << 20;
constexpr std::size_t kPartialLogBytes = 8 + 4 * 8;
constexpr std::size_t kStandardisationFloats = 2 * 128;

// Statistics written or read must be usable: refused naming the file otherwise.
void require_valid_statistics(const std::string& path, const DescriptorStandardisation& s) {
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(path, "finite descriptor statistics", e.what());
  }
}

uint32_t pooling_code(Pooling p) {
  switch (p) {
    case Pooling::Spp: return 0;
    case Pooling::Single: return 1;
    case Pooling::Multi: return 2;
  }
  return 0;
}

// The pooling word: the levels' code, plus 3 for mean bins, plus 6 for the finest level at 8×8 bins (files from
// before mean bins hold 0-2 and read as max, files from before the finer level hold 0-5 and read as the paper's).
constexpr uint32_t kMeanBinsWord = 3, kFinerLevelWord = 6, kLargestPoolingWord = 11;
uint32_t pooling_word(const ModelConfig& c) {
  return pooling_code(c.pooling) + (c.bin_pooling == BinPooling::Mean ? kMeanBinsWord : 0) +
         (c.finest_level == kMaxFinestLevel ? kFinerLevelWord : 0);
}

void set_pooling_from_word(uint32_t word, ModelConfig& c) {
  c.finest_level = word >= kFinerLevelWord ? kMaxFinestLevel : kPaperFinestLevel;
  word %= kFinerLevelWord;
  c.bin_pooling = word >= kMeanBinsWord ? BinPooling::Mean : BinPooling::Max;
  word %= kMeanBinsWord;
  c.pooling = word == 0 ? Pooling::Spp : word == 1 ? Pooling::Single : Pooling::Multi;
}

void check_size(const std::string& path, const char* name, std::size_t got, std::size_t want) {
  if (got != want) {
    throw CheckpointError(path, std::string(name) + " of " + std::to_string(want) + " floats (the configuration's)",
                          std::to_string(got));
  }
}

}  // namespace

CheckpointError::CheckpointError(const std::string& path, const std::string& expected, const std::string& found)
    : synth::FormatError(path, "", expected, found) {}

std::string describe_config(const ModelConfig& c) {
  char w[32];
  std::snprintf(w, sizeof w, "%g", c.parameter_multiplier);
  return "grid " + std::to_string(c.grid) + ", width " + w + ", pooling " + pooling_name(c.pooling) +
         (c.bin_pooling == BinPooling::Mean ? " (mean bins)" : "") +
         (c.finest_level != kPaperFinestLevel ? ", finest level " + std::to_string(c.finest_level) : "");
}

namespace {

// Files keep every tensor layer by layer, the order of every version so far, so that builds before and after the
// engine grouped its first convolutions (net/parameters.h) read each other's checkpoints; the arrays move between
// the two orders here.
ParameterLayout file_layout(const ModelConfig& c) { return ParameterLayout(c, LayoutOrder::LayerByLayer); }

void write_checkpoint_file(const std::string& path, const Checkpoint& c) {
  const ParameterLayout layout(c.config), file = file_layout(c.config);
  const NetworkState& s = c.state;
  check_size(path, "params", s.params.size(), layout.floats);
  check_size(path, "adam_m", s.adam_m.size(), layout.floats);
  check_size(path, "adam_v", s.adam_v.size(), layout.floats);
  check_size(path, "running_mean", s.running_mean.size(), layout.stat_floats);
  check_size(path, "running_var", s.running_var.size(), layout.stat_floats);

  const bool partial = c.partial_log.steps > 0;
  const bool recipe = !c.recipe.empty();
  if (c.recipe.size() > kMaxRecipeBytes) throw CheckpointError(path, "a recipe record of at most 1 MiB", std::to_string(c.recipe.size()) + " bytes");
  synth::FileKind kind = kCheckpointKind;
  // The oldest version that holds what this checkpoint has, so that older builds still read what they can.
  kind.version = recipe ? kCheckpointVersionWithRecipe : partial ? kCheckpointVersionWithPartialLog : kCheckpointVersion;
  synth::ByteWriter w = synth::begin_checked_file(kind);
  w.u32(static_cast<uint32_t>(c.config.grid));
  w.u32(pooling_word(c.config));
  w.f64(c.config.parameter_multiplier);
  w.u32(file.floats);
  w.u32(file.stat_floats);
  w.u32(c.epoch);
  w.u32(c.step);
  w.u64(c.seed);
  w.f32(c.training.lr);
  w.u32(c.training.warmup_steps);  // a reserved word of version 2 (0 in older files: no warm-up)
  const TrainingSettings& t = c.training;
  for (int i = 0; i < 3; ++i) w.f64(c.frame.centre[i]);
  w.f64(c.frame.scale);
  w.u32(t.lr_step_steps ? t.lr_step_steps : t.lr_step_epochs);
  w.f32(t.lr_factor);
  w.u32(t.batch);
  w.f32(t.dropout);
  w.f32(t.weight_decay);
  w.u32((t.normalised_targets ? kNormalisedTargets : 0) | (t.lr_step_steps ? kLrStepInSteps : 0) |
        (c.descriptors.enabled() ? kStandardisedDescriptors : 0) | (partial ? kPartialLogRow : 0) |
        (recipe ? kRecipeRecord : 0));
  w.u64(t.views);
  if (w.size() != header_bytes(kind.version)) throw std::logic_error("checkpoint header size");
  require_valid_statistics(path, c.descriptors);
  if (c.descriptors.enabled()) {
    w.f32s(c.descriptors.mean);
    w.f32s(c.descriptors.std);
  }
  if (partial) {
    const PartialLogRow& p = c.partial_log;
    w.u32(p.steps);
    w.u32(0);
    for (double x : {p.loss, p.t_term, p.q_term, p.seconds}) w.f64(x);
  }
  if (recipe) {
    w.u32(static_cast<uint32_t>(c.recipe.size()));
    w.bytes(reinterpret_cast<const unsigned char*>(c.recipe.data()), c.recipe.size());
  }
  for (const auto* v : {&s.params, &s.adam_m, &s.adam_v}) w.f32s(relayout_parameters(*v, layout, file));
  for (const auto* v : {&s.running_mean, &s.running_var}) w.f32s(relayout_statistics(*v, layout, file));
  synth::finish_checked_file(w, path);
}

Checkpoint read_checkpoint_file(const std::string& path) {
  uint32_t version = 0;
  synth::ByteReader in = synth::open_checked_file(path, kCheckpointKind, &version);
  const std::vector<unsigned char>& d = in.data();  // the file without its checksum
  const std::size_t header = header_bytes(version);
  const uint64_t size = d.size() + kChecksumBytes;
  if (size < header + kChecksumBytes) {
    throw CheckpointError(path, "at least " + std::to_string(header + kChecksumBytes) + " bytes",
                          std::to_string(size) + " (truncated)");
  }

  Checkpoint c;
  c.version = version;
  c.config.grid = static_cast<int32_t>(in.u32("the grid"));
  const uint32_t pooling = in.u32("the pooling");
  c.config.parameter_multiplier = in.f64("the width");
  if (pooling > kLargestPoolingWord) {
    throw CheckpointError(path, "pooling 0 to " + std::to_string(kLargestPoolingWord), std::to_string(pooling));
  }
  set_pooling_from_word(pooling, c.config);
  try {
    c.config.validate();
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(path, "a valid model configuration", e.what());
  }
  const uint32_t floats = in.u32("the parameter count"), stat_floats = in.u32("the statistics count");
  const ParameterLayout layout = file_layout(c.config);
  if (floats != layout.floats || stat_floats != layout.stat_floats) {
    throw CheckpointError(path,
                          std::to_string(layout.floats) + " parameters and " + std::to_string(layout.stat_floats) +
                              " statistics (the layout of " + describe_config(c.config) + ")",
                          std::to_string(floats) + " and " + std::to_string(stat_floats));
  }
  // The flags word sits at byte 116 of a version 2 or 3 header; the sizes below depend on it.
  constexpr std::size_t kFlagsOffset = 116;
  uint32_t header_flags = 0;
  for (int i = 0; version >= 2 && i < 4; ++i) header_flags |= uint32_t(d[kFlagsOffset + i]) << (8 * i);
  const bool standardised = version >= 3 && (header_flags & kStandardisedDescriptors) != 0;
  const bool partial = version >= 4 && (header_flags & kPartialLogRow) != 0;
  const bool recipe = version >= 5 && (header_flags & kRecipeRecord) != 0;
  const std::size_t recipe_at = header + (standardised ? kStandardisationFloats * 4 : 0) + (partial ? kPartialLogBytes : 0);
  uint32_t recipe_bytes = 0;
  for (int i = 0; recipe && i < 4 && recipe_at + 4 <= d.size(); ++i) recipe_bytes |= uint32_t(d[recipe_at + i]) << (8 * i);
  if (recipe_bytes > kMaxRecipeBytes)
    throw CheckpointError(path, "a recipe record of at most 1 MiB", std::to_string(recipe_bytes) + " bytes");
  const uint64_t want = recipe_at + (recipe ? 4 + uint64_t(recipe_bytes) : 0) +
                        (3ull * floats + 2ull * stat_floats) * 4 + kChecksumBytes;
  if (size != want) {
    throw CheckpointError(path, std::to_string(want) + " bytes for " + describe_config(c.config),
                          std::to_string(size));
  }
  c.epoch = in.u32("the epoch");
  c.step = in.u32("the step");
  c.seed = in.u64("the seed");
  c.training.lr = in.f32("the learning rate");
  const uint32_t warmup = in.u32("the warm-up steps");  // reserved (0) in version 1
  if (version >= 2) c.training.warmup_steps = warmup;
  if (version == 1) {
    c.training.normalised_targets = false;  // version 1 regressed world coordinates; its other settings are unknown
  } else {
    for (int i = 0; i < 3; ++i) c.frame.centre[i] = in.f64("the frame centre");
    c.frame.scale = in.f64("the frame scale");
    TrainingSettings& t = c.training;
    t.lr_step_epochs = in.u32("the lr step");
    t.lr_factor = in.f32("the lr factor");
    t.batch = in.u32("the batch");
    t.dropout = in.f32("the dropout");
    t.weight_decay = in.f32("the weight decay");
    const uint32_t flags = in.u32("the flags");
    t.views = in.u64("the training views");
    const uint32_t known = kNormalisedTargets | kLrStepInSteps | (version >= 3 ? kStandardisedDescriptors : 0) |
                           (version >= 4 ? kPartialLogRow : 0) | (version >= 5 ? kRecipeRecord : 0);
    if (flags & ~known)
      throw CheckpointError(path, "flags 0 to " + std::to_string(known), std::to_string(flags));
    t.normalised_targets = (flags & kNormalisedTargets) != 0;
    if (flags & kLrStepInSteps) {
      if (t.lr_step_epochs == 0) throw CheckpointError(path, "a step count between lr drops above 0", "0");
      t.lr_step_steps = t.lr_step_epochs;
      t.lr_step_epochs = TrainingSettings{}.lr_step_epochs;
    }
    if (!c.frame.centre.allFinite() || !std::isfinite(c.frame.scale) || c.frame.scale <= 0) {
      throw CheckpointError(path, "a regression frame of finite centre and positive scale", describe_frame(c.frame));
    }
  }
  if (standardised) {
    c.descriptors.mean = in.f32s(kStandardisationFloats / 2, "descriptor means");
    c.descriptors.std = in.f32s(kStandardisationFloats / 2, "descriptor deviations");
    require_valid_statistics(path, c.descriptors);
  }
  if (partial) {
    PartialLogRow& p = c.partial_log;
    p.steps = in.u32("the partial log row's steps");
    in.u32("a reserved word");
    p.loss = in.finite_f64("the partial log row's loss");
    p.t_term = in.finite_f64("the partial log row's t term");
    p.q_term = in.finite_f64("the partial log row's q term");
    p.seconds = in.finite_f64("the partial log row's seconds");
    if (p.steps == 0 || p.steps > c.step) {
      throw CheckpointError(path, "a partial log row of 1 to " + std::to_string(c.step) + " steps",
                            std::to_string(p.steps));
    }
  }
  if (recipe) {
    in.u32("the recipe record's size");
    c.recipe.resize(recipe_bytes);
    in.bytes(reinterpret_cast<unsigned char*>(c.recipe.data()), recipe_bytes, "the recipe record");
  }
  const ParameterLayout memory(c.config);
  c.state.params = relayout_parameters(in.f32s(floats, "parameters"), layout, memory);
  c.state.adam_m = relayout_parameters(in.f32s(floats, "first moments"), layout, memory);
  c.state.adam_v = relayout_parameters(in.f32s(floats, "second moments"), layout, memory);
  c.state.running_mean = relayout_statistics(in.f32s(stat_floats, "running means"), layout, memory);
  c.state.running_var = relayout_statistics(in.f32s(stat_floats, "running variances"), layout, memory);
  return c;
}

}  // namespace

// The framing's errors are the checkpoint's: callers catch one type for every bad model file.
void write_checkpoint(const std::string& path, const Checkpoint& c) {
  try {
    write_checkpoint_file(path, c);
  } catch (const CheckpointError&) {
    throw;
  } catch (const synth::FormatError& e) {
    throw CheckpointError(e);
  }
}

Checkpoint read_checkpoint(const std::string& path) {
  try {
    return read_checkpoint_file(path);
  } catch (const CheckpointError&) {
    throw;
  } catch (const synth::FormatError& e) {
    throw CheckpointError(e);
  }
}

void require_config(const Checkpoint& c, const ModelConfig& expected, const std::string& path) {
  if (c.config != expected) {
    throw CheckpointError(path, "a model of " + describe_config(expected), "one of " + describe_config(c.config));
  }
}

std::vector<std::string> training_changes(const Checkpoint& c, const TrainingSettings& wanted) {
  std::vector<std::string> changes;
  auto num = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return std::string(b);
  };
  auto differs = [&](const char* name, double was, double now) {
    if (was != now) changes.push_back(std::string(name) + " " + num(was) + " (now " + num(now) + ")");
  };
  const TrainingSettings& t = c.training;
  differs("lr", t.lr, wanted.lr);
  if (t.normalised_targets != wanted.normalised_targets) {
    changes.push_back(std::string("targets ") + (t.normalised_targets ? "normalised" : "raw") + " (now " +
                      (wanted.normalised_targets ? "normalised" : "raw") + ")");
  }
  if (c.version == 1) return changes;
  if (t.lr_step_steps || wanted.lr_step_steps)
    differs("lr step in steps", t.lr_step_steps, wanted.lr_step_steps);
  else
    differs("lr step", t.lr_step_epochs, wanted.lr_step_epochs);
  differs("lr factor", t.lr_factor, wanted.lr_factor);
  differs("warm-up steps", t.warmup_steps, wanted.warmup_steps);
  differs("batch", t.batch, wanted.batch);
  differs("dropout", t.dropout, wanted.dropout);
  differs("weight decay", t.weight_decay, wanted.weight_decay);
  differs("training views", double(t.views), double(wanted.views));
  return changes;
}

bool has_finite_weights(const NetworkState& s) {
  auto finite = [](const std::vector<float>& v) {
    return std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x); });
  };
  return finite(s.params) && finite(s.running_mean) && finite(s.running_var);
}

}  // namespace sppnet::net
