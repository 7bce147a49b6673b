#pragma once
// What the trainer's tests share (tests/net/test_trainer.cpp, test_trainer_checkpoints.cpp): a tiny training setting,
// a dozen random views in the fixture, files read back, and bit-for-bit comparisons of two runs' losses.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "net/trainer.h"
#include "tests/support/random_views.h"
#include "tests/support/temp_dir.h"
#include "tests/support/vulkan_test.h"

namespace sppnet::test {

inline net::TrainOptions tiny(uint32_t epochs) {
  net::TrainOptions o;
  o.config.grid = 16;
  o.config.parameter_multiplier = 1.0 / 16;
  o.batch = 4;
  o.epochs = epochs;
  o.lr = 3e-3f;
  o.seed = 21;
  o.checkpoint_seconds = 0;  // after every step unless a test asks otherwise
  return o;
}

inline std::vector<unsigned char> bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

// Every step's loss terms, in order.
struct StepLosses {
  std::vector<net::LossValues> steps;
  net::Trainer::Callbacks callbacks() {
    net::Trainer::Callbacks cb;
    cb.on_step = [this](uint32_t, const net::LossValues& l) { steps.push_back(l); };
    return cb;
  }
};

inline void expect_same_steps(const std::vector<net::LossValues>& a, const std::vector<net::LossValues>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(std::memcmp(&a[i], &b[i], sizeof(net::LossValues)), 0)
        << "step " << i + 1 << ": " << a[i].loss << " vs " << b[i].loss;
  }
}

// Bit-for-bit equality of the loss terms of two runs' log lines.
inline void expect_same_logs(const std::vector<net::TrainLog>& a, const std::vector<net::TrainLog>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].step, b[i].step);
    EXPECT_EQ(std::memcmp(&a[i].loss, &b[i].loss, sizeof(double)), 0) << a[i].loss << " vs " << b[i].loss;
    EXPECT_EQ(std::memcmp(&a[i].t_term, &b[i].t_term, sizeof(double)), 0) << "step " << a[i].step;
    EXPECT_EQ(std::memcmp(&a[i].q_term, &b[i].q_term, sizeof(double)), 0) << "step " << a[i].step;
  }
}

class Trainer : public VulkanTest {
 protected:
  TempDir dir;
  std::vector<synth::View> views = random_views(12, 4);
  net::InMemoryViews source{views};
};

}  // namespace sppnet::test
