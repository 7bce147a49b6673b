#pragma once
// The fixed network, batch and parameters of the whole-network tests, from a formula scripts/make_network_fixture.py
// computes the same way, so the PyTorch fixture (tests/net/fixtures/network_fixture.json) stays a few numbers.
//
//   value(n, salt) = hash32(n xor hash32(salt + 1)) / 2³¹ − 1 ∈ [−1, 1)
//
// with hash32 the dropout masks' 32-bit mixer (lowbias32, net/reference/dropout.h): integer arithmetic and a
// division by a power of two, so Python and C++ get the same doubles bit for bit, and no structure (a linear
// sequence would give nearly low-rank weights). With layer li in
// model_layers() order and PyTorch's indexing (W is out × in; fc6's input columns in PyTorch's order, see
// torch_feature_column):
//   W[o][i] = value(o·in + i, 4·li) / √in,  b[o] = value(o, 4·li + 1) / √in,
//   γ[o] = 1 + value(o, 4·li + 2) / 4,       β[o] = value(o, 4·li + 3) / 4,     s_T = 1/4, s_q = −5/2;
//   cell r (view-major, r = v·G² + cy·G + cx) is filled iff (value(r, 1000) + 1)/2 < fill[v], and then channel c
//   holds (value(133·r + c, 1001) + 1)/2; t†[v][i] = 2·value(3v + i, 1002); q†[v] = normalised value(4v + i, 1003).
#include <cmath>
#include <cstdint>
#include <vector>

#include "net/grid_encoder.h"
#include "net/model_config.h"
#include "net/parameters.h"
#include "net/reference/dropout.h"

namespace sppnet::test {

inline double fixture_value(uint64_t n, uint32_t salt) {
  const uint32_t m = net::reference::hash32(uint32_t(n) ^ net::reference::hash32(salt + 1));
  return double(m) / 2147483648.0 - 1.0;
}

// The tiny network of these tests: a 16 × 16 grid (the smallest the model allows), every channel count a quarter
// of the paper's (width 1/16), three views.
inline net::ModelConfig fixture_config() {
  net::ModelConfig c;
  c.grid = 16;
  c.parameter_multiplier = 0.0625;
  return c;
}
constexpr uint32_t kFixtureViews = 3;
// A view of ordinary fill, a nearly empty one and a full one: the shared empty row, sparse and dense pooling bins.
inline std::vector<double> fixture_fill() { return {0.6, 0.15, 1.0}; }

struct FixtureBatch {
  std::vector<float> cells, t, q;  // as Network::upload_batch takes them
};

inline FixtureBatch fixture_batch(const net::ModelConfig& config, uint32_t views, const std::vector<double>& fill) {
  FixtureBatch b;
  const uint32_t per_view = uint32_t(config.grid * config.grid), rows = views * per_view;
  b.cells.assign(size_t(rows) * net::kEncodedLd, 0.f);
  for (uint32_t r = 0; r < rows; ++r) {
    if (!((fixture_value(r, 1000) + 1) / 2 < fill[r / per_view])) continue;
    for (int c = 0; c < net::kInputChannels; ++c)
      b.cells[size_t(r) * net::kEncodedLd + c] = float((fixture_value(uint64_t(r) * 133 + c, 1001) + 1) / 2);
  }
  for (uint32_t v = 0; v < views; ++v) {
    for (int i = 0; i < 3; ++i) b.t.push_back(float(2 * fixture_value(3 * v + i, 1002)));
    double q[4], n = 0;
    for (int i = 0; i < 4; ++i) q[i] = fixture_value(4 * v + i, 1003), n += q[i] * q[i];
    for (int i = 0; i < 4; ++i) b.q.push_back(float(q[i] / std::sqrt(n)));
  }
  return b;
}

// PyTorch's column of fc6's input for the engine's column `column`: the engine lays each pyramid level out as
// bin·channels + channel (channels-last), PyTorch's flatten of (view, channel, bin y, bin x) as channel·bins + bin.
inline uint32_t torch_feature_column(const net::ModelConfig& config, uint32_t column) {
  uint32_t first = 0;
  for (const net::BranchShape& b : net::model_branches(config)) {
    const uint32_t ch = uint32_t(b.channels), bins = 1u << (2 * b.level);
    if (column < first + bins * ch) {
      const uint32_t j = column - first;
      return first + (j % ch) * bins + j / ch;
    }
    first += bins * ch;
  }
  return column;  // past the features: not a column of fc6
}

// The parameters above in the engine's flat layout (padding zero).
inline std::vector<double> fixture_parameters(const net::ModelConfig& config) {
  const net::ParameterLayout L(config);
  std::vector<double> w(L.floats, 0.0);
  for (size_t li = 0; li < L.layers.size(); ++li) {
    const net::LayerParams& l = L.layers[li];
    const uint32_t salt = 4 * uint32_t(li), in = uint32_t(l.shape.in), out = uint32_t(l.shape.out);
    const double scale = 1.0 / std::sqrt(double(in));
    const bool fc6 = l.shape.name == "fc6";
    for (uint32_t o = 0; o < out; ++o) {
      for (uint32_t i = 0; i < in; ++i) {
        const uint32_t torch_i = fc6 ? torch_feature_column(config, i) : i;
        w[l.weight + size_t(o) * l.ld_in + i] = fixture_value(uint64_t(o) * in + torch_i, salt) * scale;
      }
      w[l.bias + o] = fixture_value(o, salt + 1) * scale;
      if (l.shape.per_cell) {
        w[l.gamma + o] = 1 + fixture_value(o, salt + 2) / 4;
        w[l.beta + o] = fixture_value(o, salt + 3) / 4;
      }
    }
  }
  w[L.log_vars] = 0.25;
  w[L.log_vars + 1] = -2.5;
  return w;
}

}  // namespace sppnet::test
