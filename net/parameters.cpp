#include "net/parameters.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace sppnet::net {

ParameterLayout::ParameterLayout(const ModelConfig& c, LayoutOrder o) : order(o) {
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
    layers.push_back(p);
  }
  branches = model_branches(c);
  const auto first = [&](const LayerParams& l) {
    return order == LayoutOrder::FirstLayersGrouped && is_first_layer(size_t(&l - layers.data()));
  };
  // The first convolutions' tensors kind by kind (each kind's rows end to end), then every other layer's in turn.
  auto each_first = [&](auto assign) {
    for (LayerParams& p : layers)
      if (first(p)) assign(p);
  };
  each_first([&](LayerParams& p) { p.weight = take(p.ld_out * p.ld_in); });  // padding rows: the columns go on
  each_first([&](LayerParams& p) { p.bias = take(uint32_t(p.shape.out)); });
  each_first([&](LayerParams& p) { p.gamma = take(uint32_t(p.shape.out)); });
  each_first([&](LayerParams& p) { p.beta = take(uint32_t(p.shape.out)); });
  each_first([&](LayerParams& p) { p.stat = stat, stat += p.ld_out; });
  for (LayerParams& p : layers) {
    if (first(p)) continue;
    p.weight = take(uint32_t(p.shape.out) * p.ld_in);
    p.bias = take(uint32_t(p.shape.out));
    if (p.shape.per_cell) {
      p.gamma = take(uint32_t(p.shape.out));
      p.beta = take(uint32_t(p.shape.out));
      p.stat = stat;
      stat += p.ld_out;
    }
  }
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

LayerParams ParameterLayout::first_layers() const {
  if (order != LayoutOrder::FirstLayersGrouped) throw std::logic_error("first_layers: a layer-by-layer layout");
  LayerParams g = conv_layer(0, 0);
  uint32_t width = 0;
  for (size_t k = 0; k < branches.size(); ++k) width += conv_layer(k, 0).ld_out;
  g.shape.name = "conv*/1";
  g.shape.out = int(width);
  g.ld_out = width;
  return g;
}

uint32_t ParameterLayout::first_layer_column(size_t branch) const {
  uint32_t column = 0;
  for (size_t k = 0; k < branch; ++k) column += conv_layer(k, 0).ld_out;
  conv_layer(branch, 0);  // throws for a branch the model lacks
  return column;
}

namespace {

void require_same_model(const ParameterLayout& from, const ParameterLayout& to) {
  bool same = from.layers.size() == to.layers.size() && from.stat_floats == to.stat_floats;
  for (size_t i = 0; same && i < from.layers.size(); ++i)
    same = from.layers[i].shape.in == to.layers[i].shape.in && from.layers[i].shape.out == to.layers[i].shape.out;
  if (!same) throw std::invalid_argument("relayout: the two layouts are not of the same model");
}

void move_floats(const std::vector<float>& src, uint32_t from, std::vector<float>& dst, uint32_t to, uint32_t n) {
  std::copy_n(src.begin() + from, n, dst.begin() + to);
}

// `values` (`size_from` floats, laid out by `from`) into `size_to` floats laid out by `to`, layer by layer.
template <class MoveLayer>
std::vector<float> relayout(const std::vector<float>& values, uint32_t size_from, uint32_t size_to, const char* what,
                            const ParameterLayout& from, const ParameterLayout& to, MoveLayer move_layer) {
  require_same_model(from, to);
  if (values.size() != size_from) throw std::invalid_argument(std::string("relayout: ") + what + " of another size");
  std::vector<float> out(size_to, 0.f);
  for (size_t i = 0; i < from.layers.size(); ++i) move_layer(from.layers[i], to.layers[i], out);
  return out;
}

}  // namespace

std::vector<float> relayout_parameters(const std::vector<float>& params, const ParameterLayout& from,
                                       const ParameterLayout& to) {
  std::vector<float> out = relayout(params, from.floats, to.floats, "parameters", from, to,
                                    [&](const LayerParams& a, const LayerParams& b, std::vector<float>& o) {
                                      move_floats(params, a.weight, o, b.weight, uint32_t(a.shape.out) * a.ld_in);
                                      move_floats(params, a.bias, o, b.bias, a.ld_out);
                                      if (!a.shape.per_cell) return;
                                      move_floats(params, a.gamma, o, b.gamma, a.ld_out);
                                      move_floats(params, a.beta, o, b.beta, a.ld_out);
                                    });
  move_floats(params, from.log_vars, out, to.log_vars, round_up4(2));  // with its padding, as every slot
  return out;
}

std::vector<float> relayout_statistics(const std::vector<float>& stats, const ParameterLayout& from,
                                       const ParameterLayout& to) {
  return relayout(stats, from.stat_floats, to.stat_floats, "statistics", from, to,
                  [&](const LayerParams& a, const LayerParams& b, std::vector<float>& o) {
                    if (a.shape.per_cell) move_floats(stats, a.stat, o, b.stat, a.ld_out);
                  });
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
