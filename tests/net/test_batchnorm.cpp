// shaders/batchnorm.comp against net/reference/batchnorm.h (in double): training forward with running statistics,
// inference, backward, and the weighted forms that stand one row for several — over several row chunks, with
// padded rows.
#include <gtest/gtest.h>

#include <cmath>

#include "net/batchnorm.h"
#include "net/reference/batchnorm.h"
#include "tests/support/random.h"
#include "tests/support/vulkan_test.h"

namespace sppnet::test {
namespace {

using BatchNormKernels = VulkanTest;

struct Host {
  std::vector<float> x, gamma, beta, run_mean, run_var, dy, weight;
};

rt::Buffer upload(rt::Context& ctx, const std::vector<float>& v, const char* name) {
  rt::Buffer b(ctx, std::max<size_t>(v.size(), 1) * 4, name);
  if (!v.empty()) b.upload(std::span<const float>(v));
  return b;
}

std::vector<float> download(const rt::Buffer& b, size_t n) {
  std::vector<float> v(n);
  b.download(std::span<float>(v));
  return v;
}

// Tight (rows × ch) ↔ strided (rows × ld).
std::vector<float> to_ld(const std::vector<float>& t, size_t rows, size_t ch, size_t ld, float pad) {
  std::vector<float> out(rows * ld, pad);
  for (size_t r = 0; r < rows; ++r)
    for (size_t c = 0; c < ch; ++c) out[r * ld + c] = t[r * ch + c];
  return out;
}
std::vector<double> from_ld(const std::vector<float>& s, size_t rows, size_t ch, size_t ld) {
  std::vector<double> out(rows * ch);
  for (size_t r = 0; r < rows; ++r)
    for (size_t c = 0; c < ch; ++c) out[r * ch + c] = s[r * ld + c];
  return out;
}
std::vector<double> widen(const std::vector<float>& v) { return {v.begin(), v.end()}; }

// max |got − want| / max(1, max |want|)
double rel_err(const std::vector<double>& got, const std::vector<double>& want) {
  double num = 0, den = 1;
  for (size_t i = 0; i < want.size(); ++i) {
    num = std::max(num, std::fabs(got[i] - want[i]));
    den = std::max(den, std::fabs(want[i]));
  }
  return num / den;
}

void check(rt::Context& ctx, uint32_t rows, uint32_t ch, bool weighted, uint32_t seed) {
  const uint32_t ld = (ch + 3) / 4 * 4;
  Host h;
  h.x = random_vector<float>(size_t(rows) * ch, seed, -1.f, 3.f);
  h.gamma = random_vector<float>(ch, seed + 1, 0.5f, 1.5f);
  h.beta = random_vector<float>(ch, seed + 2);
  h.run_mean = random_vector<float>(ch, seed + 3);
  h.run_var = random_vector<float>(ch, seed + 4, 0.5f, 2.f);
  h.dy = random_vector<float>(size_t(rows) * ch, seed + 5);
  double total = rows;
  if (weighted) {
    h.weight.resize(rows);
    total = 0;
    for (uint32_t r = 0; r < rows; ++r) total += h.weight[r] = float(1 + (r * 7919u) % 5);  // 1..5
  }

  // The twin, in double.
  auto xd = widen(h.x), gd = widen(h.gamma), bd = widen(h.beta), wd = widen(h.weight), dyd = widen(h.dy);
  std::vector<double> y(xd.size()), mean(ch), invstd(ch), rm = widen(h.run_mean), rv = widen(h.run_var);
  std::vector<double> dx(xd.size()), dgamma(ch), dbeta(ch), yi(xd.size());
  const double eps = 1e-5, momentum = 0.1;
  if (weighted) {
    net::reference::batchnorm_forward_train_weighted(rows, ch, xd.data(), wd.data(), gd.data(), bd.data(), eps,
                                                      y.data(), mean.data(), invstd.data());
    net::reference::batchnorm_backward_weighted(rows, ch, xd.data(), wd.data(), gd.data(), mean.data(),
                                                invstd.data(), dyd.data(), dx.data(), dgamma.data(), dbeta.data());
  } else {
    net::reference::batchnorm_forward_train(rows, ch, xd.data(), gd.data(), bd.data(), eps, y.data(), mean.data(),
                                            invstd.data());
    net::reference::batchnorm_backward(rows, ch, xd.data(), gd.data(), mean.data(), invstd.data(), dyd.data(),
                                       dx.data(), dgamma.data(), dbeta.data());
  }
  net::reference::batchnorm_update_running(ch, mean.data(), invstd.data(), eps, size_t(total), momentum, rm.data(),
                                           rv.data());
  net::reference::batchnorm_forward_infer(rows, ch, xd.data(), gd.data(), bd.data(), rm.data(), rv.data(), eps,
                                          yi.data());

  // The kernels.
  rt::Buffer X = upload(ctx, to_ld(h.x, rows, ch, ld, 1e30f), "x"), DY = upload(ctx, to_ld(h.dy, rows, ch, ld, 0.f), "dy");
  rt::Buffer G = upload(ctx, h.gamma, "gamma"), B = upload(ctx, h.beta, "beta"), M(ctx, ch * 4, "mean"),
             IS(ctx, ch * 4, "invstd"), RM = upload(ctx, h.run_mean, "run_mean"), RV = upload(ctx, h.run_var, "run_var"),
             W = upload(ctx, h.weight, "weight");
  rt::Buffer Y(ctx, size_t(rows) * ld * 4, "y"), YI(ctx, size_t(rows) * ld * 4, "y_infer"),
      DX(ctx, size_t(rows) * ld * 4, "dx"), DG(ctx, ch * 4, "dgamma"), DB(ctx, ch * 4, "dbeta");
  net::BatchNormShape s{rows, ch, ld, 1e-5f, 0.1f, float(total)};
  rt::Buffer scratch(ctx, net::BatchNorm::scratch_floats(s) * 4, "scratch");
  net::BatchNormTensors t{&G, &B, &M, &IS, &RM, &RV};
  net::BatchNorm bn(ctx);
  rt::Recording rec(ctx);
  bn.forward_train(rec, s, X, t, Y, scratch, weighted ? &W : nullptr);
  rec.barrier();
  bn.forward_infer(rec, s, X, t, YI);
  bn.backward(rec, s, X, t, DY, DX, DG, DB, scratch, weighted ? &W : nullptr);
  rec.run();

  EXPECT_LE(rel_err(widen(download(M, ch)), mean), 1e-5);
  EXPECT_LE(rel_err(widen(download(IS, ch)), invstd), 1e-5);
  EXPECT_LE(rel_err(widen(download(RM, ch)), rm), 1e-5);
  EXPECT_LE(rel_err(widen(download(RV, ch)), rv), 1e-5);
  EXPECT_LE(rel_err(from_ld(download(Y, size_t(rows) * ld), rows, ch, ld), y), 1e-5);
  EXPECT_LE(rel_err(from_ld(download(YI, size_t(rows) * ld), rows, ch, ld), yi), 1e-5);
  EXPECT_LE(rel_err(from_ld(download(DX, size_t(rows) * ld), rows, ch, ld), dx), 1e-5);
  EXPECT_LE(rel_err(widen(download(DG, ch)), dgamma), 1e-5);
  EXPECT_LE(rel_err(widen(download(DB, ch)), dbeta), 1e-5);
}

TEST_F(BatchNormKernels, DenseMatchesTwinAcrossChunks) {
  check(ctx, 1000, 12, false, 1);  // four row chunks, the last one partial
  check(ctx, 3, 7, false, 2);      // fewer rows than a chunk, padded rows
  check(ctx, 4097, 32, false, 3);
}

TEST_F(BatchNormKernels, WeightedRowsMatchTwin) {
  check(ctx, 700, 12, true, 4);
  check(ctx, 257, 5, true, 5);
}

}  // namespace
}  // namespace sppnet::test
