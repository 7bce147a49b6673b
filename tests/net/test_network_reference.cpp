// The whole network against a double-precision reference composed from the kernels' twins
// (net/reference/network_reference.h): the reference against finite differences of its own loss, Network's loss
// and every parameter's gradient against the reference (llm.c style: every group, a fixed bound each), and both
// against the fixed batch PyTorch computed (tests/net/fixtures/network_fixture.json, scripts/make_network_fixture.py).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "net/network.h"
#include "net/reference/network_reference.h"
#include "tests/net/network_fixture.h"
#include "tests/support/vulkan_test.h"

namespace sppnet::test {
namespace {

namespace ref = net::reference;

enum class Kind { Weight, Bias, Gamma, Beta, LogVariance };

// One learnable tensor: a layer's W (out × ld_in, padding included: its gradient is 0 on both sides), b, γ or β,
// or one of s_T, s_q. Names as the fixture's keys.
struct Group {
  std::string name;
  Kind kind;
  uint32_t offset, count;
  const net::LayerParams* layer = nullptr;
};

std::vector<Group> parameter_groups(const net::ParameterLayout& L) {
  std::vector<Group> groups;
  for (const net::LayerParams& l : L.layers) {
    const std::string& n = l.shape.name;
    const uint32_t out = uint32_t(l.shape.out);
    groups.push_back({n + ".weight", Kind::Weight, l.weight, out * l.ld_in, &l});
    groups.push_back({n + ".bias", Kind::Bias, l.bias, out, &l});
    if (!l.shape.per_cell) continue;
    groups.push_back({n + ".gamma", Kind::Gamma, l.gamma, out, &l});
    groups.push_back({n + ".beta", Kind::Beta, l.beta, out, &l});
  }
  groups.push_back({"s_t", Kind::LogVariance, L.log_vars, 1});
  groups.push_back({"s_q", Kind::LogVariance, L.log_vars + 1, 1});
  return groups;
}

// max |a − b| over the group, relative to the group's largest |b|.
template <class A>
double group_error(const std::vector<A>& a, const std::vector<double>& b, const Group& g) {
  double num = 0, den = 1e-300;
  for (uint32_t i = g.offset; i < g.offset + g.count; ++i) {
    num = std::max(num, std::fabs(double(a[i]) - b[i]));
    den = std::max(den, std::fabs(b[i]));
  }
  return num / den;
}

double group_norm(const std::vector<double>& g, const Group& group) {
  double s = 0;
  for (uint32_t i = group.offset; i < group.offset + group.count; ++i) s += g[i] * g[i];
  return std::sqrt(s);
}

ref::NetworkReferenceSettings reference_settings(float dropout, uint32_t step) {
  ref::NetworkReferenceSettings s;
  s.config = fixture_config();
  s.batch = kFixtureViews;
  s.seed = 5;
  s.step = step;
  s.dropout = dropout;
  return s;
}

ref::NetworkReferenceResult run_reference(const ref::NetworkReferenceSettings& s, const std::vector<double>& w,
                                          const FixtureBatch& b, bool gradients = true) {
  return ref::network_reference(s, w, b.cells, b.t, b.q, gradients);
}

// The reference's own gradient against central differences of its loss, in double, at two entries of every group:
// the largest gradient and one further inside (a real weight, never padding). Dropout is on, so the masks and
// their scaling are part of what is differentiated.
TEST(NetworkReference, GradientMatchesFiniteDifferencesOfItsLoss) {
  const auto s = reference_settings(0.5f, 3);
  std::vector<double> w = fixture_parameters(s.config);
  const FixtureBatch b = fixture_batch(s.config, s.batch, fixture_fill());
  const auto base = run_reference(s, w, b);
  ASSERT_TRUE(std::isfinite(base.loss));
  const net::ParameterLayout L(s.config);
  int checked = 0;
  for (const Group& g : parameter_groups(L)) {
    uint32_t largest = g.offset;
    for (uint32_t i = g.offset; i < g.offset + g.count; ++i)
      if (std::fabs(base.gradients[i]) > std::fabs(base.gradients[largest])) largest = i;
    uint32_t inside = g.offset + g.count / 2;
    if (g.kind == Kind::Weight)  // row out/2, column in/3: inside the weight's real columns
      inside = g.offset + uint32_t(g.layer->shape.out / 2) * g.layer->ld_in + uint32_t(g.layer->shape.in / 3);
    for (uint32_t at : {largest, inside}) {
      const double keep = w[at], h = 1e-6 * std::max(1.0, std::fabs(keep));
      w[at] = keep + h;
      const double up = run_reference(s, w, b, false).loss;
      w[at] = keep - h;
      const double down = run_reference(s, w, b, false).loss;
      w[at] = keep;
      const double fd = (up - down) / (2 * h), analytic = base.gradients[at];
      // Central differences in double at h = 1e-6: truncation ~h², rounding ~1e-16·loss/h ≈ 1e-10. No ReLU or
      // max-pool decision flips within ±h here (a flip would show as a jump far above this bound).
      EXPECT_NEAR(analytic, fd, 1e-5 * std::fabs(fd) + 1e-8) << g.name << " entry " << at - g.offset;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 2 * int(parameter_groups(L).size()));
}

// Refused inputs name what was wrong.
TEST(NetworkReference, RefusesMismatchedSizes) {
  const auto s = reference_settings(0.f, 1);
  const FixtureBatch b = fixture_batch(s.config, s.batch, fixture_fill());
  std::vector<double> w = fixture_parameters(s.config);
  w.pop_back();
  try {
    run_reference(s, w, b);
    FAIL() << "a short parameter vector was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("parameters"), std::string::npos) << e.what();
  }
}

using NetworkMatchesReference = VulkanTest;

// Network (float32 on the device) against the reference (double, at the same float32 parameters) for one training
// step's loss and every parameter's gradient, with dropout on: with empty-cell skipping over a batch split into
// parts of 2 and 1 views, with the dense computation in one part, with the L1 pose loss and with each single-level
// pooling of the paper's ablation, and at a width whose channel counts leave padding between the branches' grouped
// first convolutions.
//
// Bound, for every group relative to its largest gradient: 5e-5. The device sums in float32 (ε = 6e-8) over the
// 768 cells of the batch, through four per-cell layers and four fc layers, and the worst group measured on
// lavapipe is 1.1e-5 (dense; 4e-6 skipping); the bound leaves 4× for other summation orders (real GPUs, other
// tile sizes) while a wrong mask, a transposed weight or a missing term shows as errors of order 1. Biases before
// batch norm and β, ill-conditioned where most cells are empty (see the skipping test in test_network.cpp), stay
// within it at this batch's fill. The loss is one float32 value of order 1: 1e-5.
TEST_F(NetworkMatchesReference, LossAndEveryGradient) {
  struct Case {
    const char* name;
    bool skip;
    uint32_t part_views;  // 0: one part
    net::LossNorm norm;
    net::Pooling pooling;
    net::BinPooling bins = net::BinPooling::Max;
    double width = 0;  // 0: the fixture's
    int finest_level = net::kPaperFinestLevel;
  };
  const Case cases[] = {
      {"skipping empty cells, parts of 2 and 1 views", true, 2, net::LossNorm::L2, net::Pooling::Spp},
      {"dense, one part", false, 0, net::LossNorm::L2, net::Pooling::Spp},
      {"L1 pose loss", true, 0, net::LossNorm::L1, net::Pooling::Spp},
      {"single pooling level (global max)", true, 0, net::LossNorm::L2, net::Pooling::Single},
      {"multi pooling level (4 x 4 bins)", true, 0, net::LossNorm::L2, net::Pooling::Multi},
      {"mean bins, skipping empty cells, parts of 2 and 1 views", true, 2, net::LossNorm::L2, net::Pooling::Spp,
       net::BinPooling::Mean},
      {"mean bins, dense", false, 0, net::LossNorm::L2, net::Pooling::Spp, net::BinPooling::Mean},
      // 18, 18 and 18 channels in the first convolutions: the grouped product's padding columns between branches.
      {"channels not a multiple of 4, parts of 2 and 1 views", true, 2, net::LossNorm::L2, net::Pooling::Spp,
       net::BinPooling::Max, 0.02},
      // Branch 2 into 8 x 8 bins of 2 x 2 cells: bins where only the shared empty row competes, and bins of one cell.
      {"finest level 3, skipping empty cells, parts of 2 and 1 views", true, 2, net::LossNorm::L2, net::Pooling::Spp,
       net::BinPooling::Max, 0, 3},
      {"finest level 3, mean bins, dense", false, 0, net::LossNorm::L2, net::Pooling::Spp, net::BinPooling::Mean, 0, 3},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    auto s = reference_settings(0.5f, 3);
    s.config.pooling = c.pooling;
    s.config.bin_pooling = c.bins;
    s.config.finest_level = c.finest_level;
    if (c.width) s.config.parameter_multiplier = c.width;
    s.norm = c.norm == net::LossNorm::L1 ? ref::PoseNorm::L1 : ref::PoseNorm::L2;
    const FixtureBatch b = fixture_batch(s.config, s.batch, fixture_fill());
    const std::vector<double> w = fixture_parameters(s.config);
    const std::vector<float> wf(w.begin(), w.end());
    const auto want = run_reference(s, std::vector<double>(wf.begin(), wf.end()), b);  // at the device's float32

    net::NetworkOptions o;
    o.config = s.config;
    o.batch = s.batch;
    o.seed = s.seed;
    o.dropout = s.dropout;
    o.norm = c.norm;
    o.skip_empty_cells = c.skip;
    o.max_part_views = c.part_views;
    net::Network net(ctx, o);
    net.upload_parameters(wf);
    net.upload_batch(b.cells.data(), b.t.data(), b.q.data());
    net.set_step(s.step, 1e-3f);
    net.recording(net::Network::Pass::TrainGradients).run();
    const net::LossValues loss = net.download_loss();
    EXPECT_NEAR(loss.loss, want.loss, 1e-5 * std::fabs(want.loss));
    EXPECT_NEAR(loss.t_term, want.t_term, 1e-5 * std::fabs(want.t_term));
    EXPECT_NEAR(loss.q_term, want.q_term, 1e-5 * std::fabs(want.q_term));
    const std::vector<float> grads = net.download_gradients();
    for (const Group& g : parameter_groups(net.layout())) {
      EXPECT_LE(group_error(grads, want.gradients, g), 5e-5) << g.name;
      EXPECT_GT(group_norm(want.gradients, g), 0) << g.name << ": a group without gradient tests nothing";
    }
  }
}

// The committed fixture, or the one SPPNET_NETWORK_FIXTURE names (ctest's NetworkMatchesReference.AgainstLivePyTorch
// writes it with the installed PyTorch just before, so the engine is held to PyTorch itself, not only to its record).
nlohmann::json read_fixture() {
  const char* live = std::getenv("SPPNET_NETWORK_FIXTURE");
  const std::string path = live && *live ? std::string(live) : std::string(SPPNET_NET_FIXTURES) + "/network_fixture.json";
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  return nlohmann::json::parse(in);
}

// The fixed batch PyTorch computed in float64 (dropout off: PyTorch's masks are not the engine's). The reference
// agrees to rounding: both are double and differ only in summation order (2e-14 measured), so 1e-12. Network, in
// float32 with the parameters rounded to float32, agrees with the norms to 4e-6 measured: 5e-5 as above.
TEST_F(NetworkMatchesReference, FixedBatchFromPyTorch) {
  const nlohmann::json fx = read_fixture();
  auto s = reference_settings(0.f, 1);
  ASSERT_EQ(fx.at("grid").get<int>(), s.config.grid);
  ASSERT_EQ(fx.at("width").get<double>(), s.config.parameter_multiplier);
  ASSERT_EQ(fx.at("views").get<uint32_t>(), s.batch);
  ASSERT_EQ(fx.at("fill").get<std::vector<double>>(), fixture_fill());
  const std::vector<double> w = fixture_parameters(s.config);
  const FixtureBatch b = fixture_batch(s.config, s.batch, fixture_fill());
  const auto r = run_reference(s, w, b);
  const double loss = fx.at("loss").get<double>();
  EXPECT_NEAR(r.loss, loss, 1e-12 * std::fabs(loss));
  EXPECT_NEAR(r.t_term, fx.at("t_term").get<double>(), 1e-12 * r.t_term);
  EXPECT_NEAR(r.q_term, fx.at("q_term").get<double>(), 1e-12 * r.q_term);
  const auto t = fx.at("t").get<std::vector<double>>(), q = fx.at("q").get<std::vector<double>>();
  ASSERT_EQ(t.size(), r.t.size());
  ASSERT_EQ(q.size(), r.q.size());
  for (size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(r.t[i], t[i], 1e-12 * (1 + std::fabs(t[i]))) << "t " << i;
  for (size_t i = 0; i < q.size(); ++i) EXPECT_NEAR(r.q[i], q[i], 1e-12 * (1 + std::fabs(q[i]))) << "q " << i;

  net::NetworkOptions o;
  o.config = s.config;
  o.batch = s.batch;
  o.dropout = 0;
  net::Network net(ctx, o);
  net.upload_parameters(std::vector<float>(w.begin(), w.end()));
  net.upload_batch(b.cells.data(), b.t.data(), b.q.data());
  net.recording(net::Network::Pass::TrainGradients).run();
  EXPECT_NEAR(net.download_loss().loss, loss, 1e-5 * std::fabs(loss));
  const std::vector<float> gf = net.download_gradients();
  const std::vector<double> device(gf.begin(), gf.end());

  const nlohmann::json& norms = fx.at("gradient_norms");
  const std::vector<Group> groups = parameter_groups(net.layout());
  EXPECT_EQ(norms.size(), groups.size()) << "the fixture names every group";
  for (const Group& g : groups) {
    ASSERT_TRUE(norms.contains(g.name)) << g.name;
    const double want = norms.at(g.name).get<double>();
    ASSERT_GT(want, 0) << g.name;
    EXPECT_NEAR(group_norm(r.gradients, g), want, 1e-12 * want) << "reference " << g.name;
    EXPECT_NEAR(group_norm(device, g), want, 5e-5 * want) << "network " << g.name;
  }
}

}  // namespace
}  // namespace sppnet::test
