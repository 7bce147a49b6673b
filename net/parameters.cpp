#include "net/parameters.h"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace sppnet::net {

ParameterLayout::ParameterLayout(const ModelConfig& c) {
  uint32_t at = 0, stat = 0;
  auto take = [&](uint32_t n) {
    uint32_t off = at;
    at += round_up4(n);
    return off;
  };
  for (const LayerShape& s : model_layers(c)) {
    LayerParams p;
    p.shape = s;
    p.ld_in = round_up4(uint32_t(s.in));
    p.ld_out = round_up4(uint32_t(s.out));
    p.weight = take(uint32_t(s.out) * p.ld_in);
    p.bias = take(uint32_t(s.out));
    if (s.per_cell) {
      p.gamma = take(uint32_t(s.out));
      p.beta = take(uint32_t(s.out));
      p.stat = stat;
      stat += p.ld_out;
    }
    layers.push_back(p);
  }
  branches = model_branches(c);
  log_vars = take(2);
  floats = at;
  stat_floats = stat;
}

const LayerParams& ParameterLayout::layer(const std::string& name) const {
  for (const LayerParams& l : layers)
    if (l.shape.name == name) return l;
  throw std::out_of_range("no layer named '" + name + "'");
}

const LayerParams& ParameterLayout::conv_layer(size_t branch, uint32_t depth) const {
  if (branch >= branches.size() || depth >= uint32_t(kConvsPerBranch))
    throw std::out_of_range("no convolution " + std::to_string(depth) + " of branch " + std::to_string(branch));
  return layers[branch * kConvsPerBranch + depth];  // model_layers(): the convolutions branch by branch
}

uint32_t ParameterLayout::feature_column(size_t branch) const {
  if (branch >= branches.size()) throw std::out_of_range("no branch " + std::to_string(branch));
  uint32_t column = 0;
  for (size_t k = 0; k < branch; ++k) column += (1u << (2 * branches[k].level)) * uint32_t(branches[k].channels);
  return column;
}

std::vector<float> initial_parameters(const ParameterLayout& layout, uint64_t seed) {
  std::vector<float> w(layout.floats, 0.f);
  std::mt19937_64 rng(seed);
  for (const LayerParams& l : layout.layers) {
    const float bound = 1.0f / std::sqrt(float(l.shape.in));
    std::uniform_real_distribution<float> u(-bound, bound);
    for (int o = 0; o < l.shape.out; ++o)
      for (int i = 0; i < l.shape.in; ++i) w[l.weight + size_t(o) * l.ld_in + i] = u(rng);
    for (int o = 0; o < l.shape.out; ++o) w[l.bias + o] = u(rng);
    if (l.shape.per_cell)
      for (int o = 0; o < l.shape.out; ++o) w[l.gamma + o] = 1.f;  // β stays 0
  }
  w[layout.log_vars] = 0.f;
  w[layout.log_vars + 1] = -3.f;
  return w;
}

}  // namespace sppnet::net
