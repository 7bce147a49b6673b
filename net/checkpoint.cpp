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

#include <unistd.h>
#include <zlib.h>

#include "net/parameters.h"

namespace sppnet::net {

namespace {

constexpr char kMagic[4] = {'S', 'P', 'P', 'C'};
constexpr std::size_t kChecksumBytes = 4, kSizeOffset = 8;
constexpr std::size_t header_bytes(uint32_t version) { return version == 1 ? 64 : 128; }
constexpr uint32_t kNormalisedTargets = 1;
constexpr uint32_t kLrStepInSteps = 2;  // the lr-step word counts steps, not epochs
constexpr uint32_t kStandardisedDescriptors = 4;  // version 3: the descriptor statistics follow the header
constexpr std::size_t kStandardisationFloats = 2 * 128;

// Statistics written or read must be usable: refused naming the file otherwise.
void require_valid_statistics(const std::string& path, const DescriptorStandardisation& s) {
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(path, "finite descriptor statistics", e.what());
  }
}

uint32_t crc32_of(const unsigned char* p, std::size_t n) {
  uLong crc = crc32(0L, Z_NULL, 0);
  while (n > 0) {  // zlib takes uInt lengths
    const uInt chunk = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
    crc = crc32(crc, p, chunk);
    p += chunk;
    n -= chunk;
  }
  return static_cast<uint32_t>(crc);
}

// Little-endian on every host, so checkpoints move between machines unchanged.
class Writer {
 public:
  void u32(uint32_t v) {
    for (int i = 0; i < 4; ++i) bytes.push_back(static_cast<unsigned char>(v >> (8 * i)));
  }
  void u64(uint64_t v) {
    for (int i = 0; i < 8; ++i) bytes.push_back(static_cast<unsigned char>(v >> (8 * i)));
  }
  void f32(float v) { u32(std::bit_cast<uint32_t>(v)); }
  void f64(double v) { u64(std::bit_cast<uint64_t>(v)); }
  void floats(const std::vector<float>& v) {
    bytes.reserve(bytes.size() + v.size() * 4);
    for (float x : v) f32(x);
  }
  void patch_u64(std::size_t at, uint64_t v) {
    for (int i = 0; i < 8; ++i) bytes[at + i] = static_cast<unsigned char>(v >> (8 * i));
  }
  std::vector<unsigned char> bytes;
};

// Reads within [pos, end); the caller has checked the size, so running past `end` is a bug in the format code.
class Reader {
 public:
  Reader(const std::vector<unsigned char>& d, std::size_t end) : d_(d), end_(end) {}
  uint32_t u32() {
    need(4);
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= uint32_t(d_[pos_ + i]) << (8 * i);
    pos_ += 4;
    return v;
  }
  uint64_t u64() {
    const uint64_t lo = u32();
    return lo | uint64_t(u32()) << 32;
  }
  float f32() { return std::bit_cast<float>(u32()); }
  double f64() { return std::bit_cast<double>(u64()); }
  std::vector<float> floats(std::size_t n) {
    std::vector<float> v(n);
    for (float& x : v) x = f32();
    return v;
  }

 private:
  void need(std::size_t n) const {
    if (pos_ + n > end_) throw std::logic_error("checkpoint reader ran past the checked size");
  }
  const std::vector<unsigned char>& d_;
  std::size_t pos_ = 0, end_;
};

std::vector<unsigned char> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError(path, "a readable checkpoint", "a missing or unreadable file");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_atomically(const std::string& path, const std::vector<unsigned char>& data) {
  namespace fs = std::filesystem;
  // Same folder as the target, so the rename never crosses file systems; the pid keeps writers apart.
  const std::string temp = path + ".tmp-" + std::to_string(::getpid());
  std::FILE* f = std::fopen(temp.c_str(), "wb");
  if (!f) throw CheckpointError(path, "a writable location", "cannot create " + fs::path(temp).filename().string());
  const bool written = std::fwrite(data.data(), 1, data.size(), f) == data.size();
  const bool closed = std::fclose(f) == 0;
  std::error_code ec;
  if (!(written && closed)) {
    fs::remove(temp, ec);
    throw CheckpointError(path, "room to write " + std::to_string(data.size()) + " bytes", "a write error");
  }
  fs::rename(temp, path, ec);
  if (ec) {
    fs::remove(temp, ec);
    throw CheckpointError(path, "a file that can be replaced", ec.message());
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

void check_size(const std::string& path, const char* name, std::size_t got, std::size_t want) {
  if (got != want) {
    throw CheckpointError(path, std::string(name) + " of " + std::to_string(want) + " floats (the configuration's)",
                          std::to_string(got));
  }
}

}  // namespace

CheckpointError::CheckpointError(const std::string& path, const std::string& expected, const std::string& found)
    : std::runtime_error(path + ": expected " + expected + ", found " + found) {}

std::string describe_config(const ModelConfig& c) {
  char w[32];
  std::snprintf(w, sizeof w, "%g", c.parameter_multiplier);
  return "grid " + std::to_string(c.grid) + ", width " + w + ", pooling " + pooling_name(c.pooling);
}

void write_checkpoint(const std::string& path, const Checkpoint& c) {
  const ParameterLayout layout(c.config);
  const NetworkState& s = c.state;
  check_size(path, "params", s.params.size(), layout.floats);
  check_size(path, "adam_m", s.adam_m.size(), layout.floats);
  check_size(path, "adam_v", s.adam_v.size(), layout.floats);
  check_size(path, "running_mean", s.running_mean.size(), layout.stat_floats);
  check_size(path, "running_var", s.running_var.size(), layout.stat_floats);

  Writer w;
  for (char ch : kMagic) w.bytes.push_back(static_cast<unsigned char>(ch));
  w.u32(kCheckpointVersion);
  w.u64(0);  // size, patched below
  w.u32(static_cast<uint32_t>(c.config.grid));
  w.u32(pooling_code(c.config.pooling));
  w.f64(c.config.parameter_multiplier);
  w.u32(layout.floats);
  w.u32(layout.stat_floats);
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
        (c.descriptors.enabled() ? kStandardisedDescriptors : 0));
  w.u64(t.views);
  if (w.bytes.size() != header_bytes(kCheckpointVersion)) throw std::logic_error("checkpoint header size");
  require_valid_statistics(path, c.descriptors);
  if (c.descriptors.enabled()) {
    w.floats(c.descriptors.mean);
    w.floats(c.descriptors.std);
  }
  for (const auto* v : {&s.params, &s.adam_m, &s.adam_v, &s.running_mean, &s.running_var}) w.floats(*v);
  w.patch_u64(kSizeOffset, w.bytes.size() + kChecksumBytes);
  w.u32(crc32_of(w.bytes.data(), w.bytes.size()));
  write_atomically(path, w.bytes);
}

Checkpoint read_checkpoint(const std::string& path) {
  const std::vector<unsigned char> d = read_all(path);
  if (d.size() < 4 || std::memcmp(d.data(), kMagic, 4) != 0) {
    throw CheckpointError(path, "an SPP-Net checkpoint (magic SPPC)", "another kind of file");
  }
  if (d.size() < 8) throw CheckpointError(path, "at least 8 bytes", std::to_string(d.size()) + " (truncated)");
  uint32_t version = 0;
  for (int i = 0; i < 4; ++i) version |= uint32_t(d[4 + i]) << (8 * i);
  if (version < 1 || version > 3) {
    throw CheckpointError(path, "checkpoint version 1, 2 or 3", "version " + std::to_string(version));
  }
  const std::size_t header = header_bytes(version);
  if (d.size() < header + kChecksumBytes) {
    throw CheckpointError(path, "at least " + std::to_string(header + kChecksumBytes) + " bytes",
                          std::to_string(d.size()) + " (truncated)");
  }
  Reader in(d, d.size() - kChecksumBytes);
  in.u32();  // the magic and the version, checked above
  in.u32();
  const uint64_t size = in.u64();
  if (size != d.size()) {
    throw CheckpointError(path, std::to_string(size) + " bytes (the size its header gives)",
                          std::to_string(d.size()) + (d.size() < size ? " (truncated)" : " (trailing bytes)"));
  }
  uint32_t stored = 0;
  for (int i = 0; i < 4; ++i) stored |= uint32_t(d[d.size() - kChecksumBytes + i]) << (8 * i);
  const uint32_t actual = crc32_of(d.data(), d.size() - kChecksumBytes);
  if (stored != actual) {
    char buf[80];
    std::snprintf(buf, sizeof buf, "CRC-32 %08x (stored %08x): the file is corrupt", actual, stored);
    throw CheckpointError(path, "a matching checksum", buf);
  }

  Checkpoint c;
  c.version = version;
  c.config.grid = static_cast<int32_t>(in.u32());
  const uint32_t pooling = in.u32();
  c.config.parameter_multiplier = in.f64();
  if (pooling > 2) throw CheckpointError(path, "pooling 0, 1 or 2", std::to_string(pooling));
  c.config.pooling = pooling == 0 ? Pooling::Spp : pooling == 1 ? Pooling::Single : Pooling::Multi;
  try {
    c.config.validate();
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(path, "a valid model configuration", e.what());
  }
  const uint32_t floats = in.u32(), stat_floats = in.u32();
  const ParameterLayout layout(c.config);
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
  const uint64_t want = header + (standardised ? kStandardisationFloats * 4 : 0) +
                        (3ull * floats + 2ull * stat_floats) * 4 + kChecksumBytes;
  if (size != want) {
    throw CheckpointError(path, std::to_string(want) + " bytes for " + describe_config(c.config),
                          std::to_string(size));
  }
  c.epoch = in.u32();
  c.step = in.u32();
  c.seed = in.u64();
  c.training.lr = in.f32();
  const uint32_t warmup = in.u32();  // reserved (0) in version 1
  if (version >= 2) c.training.warmup_steps = warmup;
  if (version == 1) {
    c.training.normalised_targets = false;  // version 1 regressed world coordinates; its other settings are unknown
  } else {
    for (int i = 0; i < 3; ++i) c.frame.centre[i] = in.f64();
    c.frame.scale = in.f64();
    TrainingSettings& t = c.training;
    t.lr_step_epochs = in.u32();
    t.lr_factor = in.f32();
    t.batch = in.u32();
    t.dropout = in.f32();
    t.weight_decay = in.f32();
    const uint32_t flags = in.u32();
    t.views = in.u64();
    const uint32_t known = kNormalisedTargets | kLrStepInSteps | (version >= 3 ? kStandardisedDescriptors : 0);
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
    c.descriptors.mean = in.floats(kStandardisationFloats / 2);
    c.descriptors.std = in.floats(kStandardisationFloats / 2);
    require_valid_statistics(path, c.descriptors);
  }
  c.state.params = in.floats(floats);
  c.state.adam_m = in.floats(floats);
  c.state.adam_v = in.floats(floats);
  c.state.running_mean = in.floats(stat_floats);
  c.state.running_var = in.floats(stat_floats);
  return c;
}

void require_config(const Checkpoint& c, const ModelConfig& expected, const std::string& path) {
  if (c.config.grid != expected.grid || c.config.parameter_multiplier != expected.parameter_multiplier || c.config.pooling != expected.pooling) {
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
