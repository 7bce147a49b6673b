// shaders/batchnorm.comp against net/reference/batchnorm.h (in double): training forward with running statistics,
// inference, backward (with the bias gradient of the layer before), and the weighted forms that stand one row for
// several — over several row chunks, with padded rows; and the halves a data-parallel rank records, combined
// over emulated ranks as the network does.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "net/batchnorm.h"
#include "net/distributed/batch_moments.h"
#include "net/distributed/communicator.h"
#include "net/reference/batchnorm.h"
#include "tests/support/random.h"
#include "tests/support/vulkan_test.h"

namespace sppnet::test {
namespace {

using BatchNormKernels = VulkanTest;

struct Host {
  std::vector<float> x, gamma, beta, run_mean, run_var, dy, weight;
};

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

  // The kernels: the map in two parts (as a batch split over buffers), the layer's tensors at offsets inside
  // flat buffers (as in the model).
  const uint32_t rows0 = rows > 512 ? 512 : rows, rows1 = rows - rows0;  // part 0: two whole row chunks
  auto xs = to_ld(h.x, rows, ch, ld, 1e30f), dys = to_ld(h.dy, rows, ch, ld, 0.f);
  auto slice = [&](const std::vector<float>& v, uint32_t first, uint32_t n) {
    return std::vector<float>(v.begin() + size_t(first) * ld, v.begin() + size_t(first + n) * ld);
  };
  const uint32_t off = 8;  // γ at 8, β at 8 + ld; statistics at 8
  std::vector<float> params(off + 2 * ld, 5.f), stats_mean(off + ch, 0.f), stats_var(off + ch, 0.f);
  for (uint32_t c = 0; c < ch; ++c) {
    params[off + c] = h.gamma[c], params[off + ld + c] = h.beta[c];
    stats_mean[off + c] = h.run_mean[c], stats_var[off + c] = h.run_var[c];
  }
  rt::Buffer P = device_copy(ctx, params, "params"), RM = device_copy(ctx, stats_mean, "run_mean"),
             RV = device_copy(ctx, stats_var, "run_var"), M(ctx, (off + ch) * 4, "mean"), IS(ctx, (off + ch) * 4, "invstd"),
             GR = device_copy(ctx, std::vector<float>(off + 3 * ld, 5.f), "grads");
  std::vector<std::unique_ptr<rt::Buffer>> keep;
  auto buf = [&](const std::vector<float>& v, const char* name) {
    keep.push_back(std::make_unique<rt::Buffer>(device_copy(ctx, v, name)));
    return keep.back().get();
  };
  auto empty = [&](uint32_t n, const char* name) {
    keep.push_back(std::make_unique<rt::Buffer>(ctx, size_t(n) * ld * 4, name));
    return keep.back().get();
  };
  std::vector<net::BatchNormPart> parts;
  for (auto [first, n] : {std::pair{0u, rows0}, {rows0, rows1}}) {
    if (!n) continue;
    net::BatchNormPart part;
    part.rows = n;
    part.x = buf(slice(xs, first, n), "x");
    part.y = empty(n, "y");
    part.dy = buf(slice(dys, first, n), "dy");
    part.dx = empty(n, "dx");
    if (weighted) part.weight = buf(std::vector<float>(h.weight.begin() + first, h.weight.begin() + first + n), "w");
    parts.push_back(part);
  }
  std::vector<net::BatchNormPart> infer_parts = parts;
  for (auto& part : infer_parts) part.y = empty(part.rows, "y_infer");
  net::BatchNormLayer layer{ch, ld, 1e-5f, 0.1f, &P, off, off + ld, &GR, off + ld, off, &M, &IS, &RM, &RV, off};
  rt::Buffer scratch(ctx, net::BatchNorm::scratch_floats(layer, parts) * 4, "scratch");
  net::BatchNorm bn(ctx);
  // Strides that are multiples of 8 take the apply passes' wide stores where the device has 64-bit integers
  // (lavapipe does); the others the plain ones: both against the same twin.
  EXPECT_EQ(bn.stores_wide(layer), ctx.info().int64 && ld % 8 == 0) << "ld " << ld;
  rt::Recording rec(ctx);
  bn.forward_train(rec, layer, parts, scratch, float(total));
  rec.barrier();
  bn.forward_infer(rec, layer, infer_parts);
  bn.backward(rec, layer, parts, scratch, float(total));
  // Again through the ReLU that made x (dx = 0 where x ≤ 0), as the network runs it, with the bias gradient of the
  // linear layer before: Σ dx over both parts' rows, at off + 2·ld of the gradients (5 there before).
  std::vector<net::BatchNormPart> masked_parts = parts;
  for (auto& part : masked_parts) part.dx = empty(part.rows, "dx_masked");
  rec.barrier();
  bn.backward(rec, layer, masked_parts, scratch, float(total), /*relu_mask=*/true,
              net::BatchNorm::BiasGradient{off + 2 * ld, &scratch});
  const uint32_t shift_base = off + ch + 5;
  rt::Buffer Affine(ctx, (shift_base + off + ch) * 4, "affine");
  const std::vector<uint32_t> table = net::infer_affine_table(std::span(&layer, 1), off + ch);
  rt::Buffer Table(ctx, table.size() * 4, "table");
  Table.upload(std::span<const uint32_t>(table));
  rec.barrier();  // the running statistics of forward_train
  bn.infer_affine(rec, P, RM, RV, Table, off + ch, layer.eps, Affine, shift_base);
  rec.run();

  auto gather = [&](auto member, const std::vector<net::BatchNormPart>& ps) {
    std::vector<float> all;
    for (const auto& part : ps) {
      auto v = host_copy(*(part.*member), size_t(part.rows) * ld);
      all.insert(all.end(), v.begin(), v.end());
    }
    return from_ld(all, rows, ch, ld);
  };
  auto at_off = [&](const rt::Buffer& b, uint32_t o) {
    auto v = host_copy(b, o + ch);
    return std::vector<double>(v.begin() + o, v.end());
  };
  EXPECT_LE(rel_err(at_off(M, off), mean), 1e-5);
  EXPECT_LE(rel_err(at_off(IS, off), invstd), 1e-5);
  EXPECT_LE(rel_err(at_off(RM, off), rm), 1e-5);
  EXPECT_LE(rel_err(at_off(RV, off), rv), 1e-5);
  EXPECT_LE(rel_err(gather(&net::BatchNormPart::y, parts), y), 1e-5);
  EXPECT_LE(rel_err(gather(&net::BatchNormPart::y, infer_parts), yi), 1e-5);
  EXPECT_LE(rel_err(gather(&net::BatchNormPart::dx, parts), dx), 1e-5);
  EXPECT_LE(rel_err(at_off(GR, off + ld), dgamma), 1e-5);
  EXPECT_LE(rel_err(at_off(GR, off), dbeta), 1e-5);
  std::vector<double> masked(dx.size()), dbias(ch, 0.0), magnitude(ch, 0.0);
  for (size_t i = 0; i < dx.size(); ++i) {
    masked[i] = xd[i] > 0 ? dx[i] : 0.0;
    dbias[i % ch] += masked[i], magnitude[i % ch] += std::fabs(masked[i]);
  }
  EXPECT_LE(rel_err(gather(&net::BatchNormPart::dx, masked_parts), masked), 1e-5);
  // Each channel's sum held to float32's error for a sum of its terms (relative to Σ |dx|).
  const std::vector<double> got_dbias = at_off(GR, off + 2 * ld);
  for (uint32_t c = 0; c < ch; ++c) EXPECT_NEAR(got_dbias[c], dbias[c], 1e-5 * magnitude[c] + 1e-9) << "channel " << c;

  // The inference map as scale and shift: against its twin, and applied to x it is forward_infer.
  std::vector<double> scale(ch), shift(ch);
  net::reference::batchnorm_infer_affine(ch, gd.data(), bd.data(), rm.data(), rv.data(), eps, scale.data(),
                                         shift.data());
  EXPECT_LE(rel_err(at_off(Affine, off), scale), 1e-5);
  EXPECT_LE(rel_err(at_off(Affine, shift_base + off), shift), 1e-5);
  auto ks = at_off(Affine, off), kt = at_off(Affine, shift_base + off);
  std::vector<double> mapped(xd.size());
  for (size_t i = 0; i < mapped.size(); ++i) mapped[i] = xd[i] * ks[i % ch] + kt[i % ch];
  EXPECT_LE(rel_err(mapped, yi), 1e-5);
}

// Ranks of a data-parallel pass, emulated in one process: each holds a share of the rows in its own buffers,
// computes its moments (against the twin), the host combines them (net/distributed/batch_moments.h), each applies
// them and sums its dβ, dγ, the host adds those up, and each applies the gradients. Everything equals the
// one-process twin of the whole map, and every rank ends with the same running statistics.
void check_shares(rt::Context& ctx, uint32_t rows, uint32_t ch, bool weighted, uint32_t seed, int ranks) {
  const uint32_t ld = (ch + 3) / 4 * 4;
  auto x = random_vector<float>(size_t(rows) * ch, seed, -1.f, 3.f), dy = random_vector<float>(size_t(rows) * ch, seed + 1);
  auto gamma = random_vector<float>(ch, seed + 2, 0.5f, 1.5f), beta = random_vector<float>(ch, seed + 3);
  std::vector<float> weight;
  double total = rows;
  if (weighted) {
    total = 0;
    for (uint32_t r = 0; r < rows; ++r) weight.push_back(float(1 + (r * 7919u) % 5)), total += weight.back();
  }
  auto xd = widen(x), dyd = widen(dy), gd = widen(gamma), bd = widen(beta), wd = widen(weight);
  std::vector<double> y(xd.size()), mean(ch), invstd(ch), dx(xd.size()), dgamma(ch), dbeta(ch), rm(ch, 0.0), rv(ch, 1.0);
  const double* w = weighted ? wd.data() : nullptr;
  net::reference::batchnorm_forward_train_weighted(rows, ch, xd.data(), w, gd.data(), bd.data(), 1e-5, y.data(),
                                                    mean.data(), invstd.data());
  net::reference::batchnorm_backward_weighted(rows, ch, xd.data(), w, gd.data(), mean.data(), invstd.data(),
                                              dyd.data(), dx.data(), dgamma.data(), dbeta.data());
  net::reference::batchnorm_update_running(ch, mean.data(), invstd.data(), 1e-5, size_t(total), 0.1, rm.data(), rv.data());

  struct Rank {
    uint32_t first = 0, rows = 0;
    std::vector<std::unique_ptr<rt::Buffer>> bufs;
    std::vector<net::BatchNormPart> parts;
    net::BatchNormLayer layer;
    rt::Buffer* grads = nullptr;
    rt::Buffer* add(rt::Buffer b) { return bufs.emplace_back(std::make_unique<rt::Buffer>(std::move(b))).get(); }
  };
  std::vector<Rank> rank(ranks);
  std::vector<float> params(2 * ld, 0.f);
  for (uint32_t c = 0; c < ch; ++c) params[c] = gamma[c], params[ld + c] = beta[c];
  auto xs = to_ld(x, rows, ch, ld, 1e30f), dys = to_ld(dy, rows, ch, ld, 0.f);
  auto rows_of = [&](const std::vector<float>& v, uint32_t first, uint32_t n) {
    return std::vector<float>(v.begin() + size_t(first) * ld, v.begin() + size_t(first + n) * ld);
  };
  for (int r = 0; r < ranks; ++r) {
    Rank& k = rank[r];
    const auto share = net::distributed::share_of(rows, r, ranks);
    k.first = uint32_t(share.first), k.rows = uint32_t(share.count);
    const rt::Buffer* P = k.add(device_copy(ctx, params, "params"));
    const rt::Buffer *M = k.add(rt::Buffer(ctx, ld * 4, "mean")), *IS = k.add(rt::Buffer(ctx, ld * 4, "invstd")),
                     *RM = k.add(device_copy(ctx, std::vector<float>(ld, 0.f), "run_mean")),
                     *RV = k.add(device_copy(ctx, std::vector<float>(ld, 1.f), "run_var")),
                     *GR = k.grads = k.add(device_copy(ctx, std::vector<float>(2 * ld, 0.f), "grads"));
    k.layer = {ch, ld, 1e-5f, 0.1f, P, 0, ld, GR, ld, 0, M, IS, RM, RV, 0};
    // The first rank's share in two parts (a batch split over buffers), the others in one.
    const uint32_t split = r == 0 && k.rows > 300 ? 300 : k.rows;
    for (auto [first, n] : {std::pair{k.first, split}, {k.first + split, k.rows - split}}) {
      if (!n) continue;
      net::BatchNormPart part;
      part.rows = n;
      part.x = k.add(device_copy(ctx, rows_of(xs, first, n), "x"));
      part.dy = k.add(device_copy(ctx, rows_of(dys, first, n), "dy"));
      part.y = k.add(rt::Buffer(ctx, size_t(n) * ld * 4, "y"));
      part.dx = k.add(rt::Buffer(ctx, size_t(n) * ld * 4, "dx"));
      if (weighted) part.weight = k.add(device_copy(ctx, std::vector<float>(weight.begin() + first, weight.begin() + first + n), "w"));
      k.parts.push_back(part);
    }
    k.add(rt::Buffer(ctx, net::BatchNorm::scratch_floats(k.layer, k.parts) * 4, "scratch"));
    k.add(rt::Buffer(ctx, net::BatchNorm::moment_floats(k.layer) * 4, "moments"));
  }
  auto scratch = [](Rank& k) -> const rt::Buffer& { return *k.bufs[k.bufs.size() - 2]; };
  auto moments = [](Rank& k) -> rt::Buffer& { return *k.bufs.back(); };
  net::BatchNorm bn(ctx);

  // 1. Each rank's moments, against the twin of its share; gathered and combined.
  std::vector<float> gathered;
  {
    rt::Recording rec(ctx);
    for (Rank& k : rank) bn.local_moments(rec, k.layer, k.parts, scratch(k), moments(k));
    rec.run();
  }
  for (Rank& k : rank) {
    double n = 0;
    std::vector<double> m, m2;
    net::reference::batchnorm_moments(k.rows, ch, xd.data() + size_t(k.first) * ch, weighted ? w + k.first : nullptr,
                                      n, m, m2);
    const auto got = host_copy(moments(k), 3 * ld);
    EXPECT_NEAR(got[0], n, 1e-6 * n);
    EXPECT_LE(rel_err(std::vector<double>(got.begin() + ld, got.begin() + ld + ch), m), 1e-5);
    EXPECT_LE(rel_err(std::vector<double>(got.begin() + 2 * ld, got.begin() + 2 * ld + ch), m2), 1e-5);
    gathered.insert(gathered.end(), got.begin(), got.end());
  }
  std::vector<float> combined(3 * ld);
  net::distributed::combine_moments(gathered, uint32_t(ranks), ch, ld, combined);
  for (Rank& k : rank) moments(k).upload(std::span<const float>(combined));

  // 2. The batch statistics from the combined moments, y, and each rank's dβ, dγ; summed on the host.
  {
    rt::Recording rec(ctx);
    for (Rank& k : rank) {
      bn.apply_moments(rec, k.layer, k.parts, moments(k), float(total));
      bn.gradient_sums(rec, k.layer, k.parts, scratch(k));
    }
    rec.run();
  }
  std::vector<float> grads(2 * ld, 0.f);
  for (Rank& k : rank) {
    const auto own = host_copy(*k.layer.grads, 2 * ld);
    for (size_t i = 0; i < grads.size(); ++i) grads[i] += own[i];
  }
  for (Rank& k : rank) k.grads->upload(std::span<const float>(grads));

  // 3. dx from the whole batch's dβ, dγ.
  {
    rt::Recording rec(ctx);
    for (Rank& k : rank) bn.apply_gradients(rec, k.layer, k.parts, float(total));
    rec.run();
  }
  std::vector<float> all_y, all_dx;
  for (Rank& k : rank) {
    for (const auto& part : k.parts) {
      const auto py = host_copy(*part.y, size_t(part.rows) * ld), pdx = host_copy(*part.dx, size_t(part.rows) * ld);
      all_y.insert(all_y.end(), py.begin(), py.end());
      all_dx.insert(all_dx.end(), pdx.begin(), pdx.end());
    }
    auto first_ch = [&](const rt::Buffer* b) {
      const auto v = host_copy(*b, ch);
      return std::vector<double>(v.begin(), v.end());
    };
    EXPECT_LE(rel_err(first_ch(k.layer.mean), mean), 1e-5);
    EXPECT_LE(rel_err(first_ch(k.layer.invstd), invstd), 1e-5);
    EXPECT_LE(rel_err(first_ch(k.layer.running_mean), rm), 1e-5);
    EXPECT_LE(rel_err(first_ch(k.layer.running_var), rv), 1e-5);
    EXPECT_EQ(host_copy(*k.layer.running_var, ch), host_copy(*rank[0].layer.running_var, ch));  // the same on every rank
  }
  EXPECT_LE(rel_err(from_ld(all_y, rows, ch, ld), y), 1e-5);
  EXPECT_LE(rel_err(from_ld(all_dx, rows, ch, ld), dx), 1e-5);
  EXPECT_LE(rel_err(std::vector<double>(grads.begin(), grads.begin() + ch), dbeta), 1e-5);
  EXPECT_LE(rel_err(std::vector<double>(grads.begin() + ld, grads.begin() + ld + ch), dgamma), 1e-5);
}

TEST_F(BatchNormKernels, SharesOfRanksCombineToTheWholeBatch) {
  check_shares(ctx, 1000, 12, false, 11, 2);
  check_shares(ctx, 901, 7, true, 12, 3);  // a short last chunk, padded channels, weights
  check_shares(ctx, 5, 5, true, 13, 4);    // ranks of one or two rows
}

TEST(BatchMoments, CombiningSplitsGivesTheMomentsOfTheWhole) {
  const uint32_t ch = 3, stride = 4;
  auto x = random_vector<double>(40 * ch, 21, -2.0, 5.0);
  auto moments_of = [&](size_t first, size_t rows) {
    double n = 0;
    std::vector<double> m, m2;
    net::reference::batchnorm_moments<double>(rows, ch, x.data() + first * ch, nullptr, n, m, m2);
    std::vector<float> block(3 * stride, -1.f);  // padding lanes hold garbage: they must be ignored
    for (uint32_t c = 0; c < ch; ++c) block[c] = float(n), block[stride + c] = float(m[c]), block[2 * stride + c] = float(m2[c]);
    return block;
  };
  std::vector<float> gathered;
  for (auto [first, rows] : {std::pair<size_t, size_t>{0, 13}, {13, 0}, {13, 27}}) {  // an empty rank too
    const auto b = moments_of(first, rows);
    gathered.insert(gathered.end(), b.begin(), b.end());
  }
  std::vector<float> out(3 * stride);
  net::distributed::combine_moments(gathered, 3, ch, stride, out);
  const auto whole = moments_of(0, 40);
  for (uint32_t c = 0; c < ch; ++c) {
    EXPECT_EQ(out[c], 40.f);
    EXPECT_NEAR(out[stride + c], whole[stride + c], 1e-5 * std::fabs(whole[stride + c]));
    EXPECT_NEAR(out[2 * stride + c], whole[2 * stride + c], 1e-5 * whole[2 * stride + c]);
  }
  EXPECT_EQ(out[3], 0.f);
  EXPECT_THROW(net::distributed::combine_moments(gathered, 2, ch, stride, out), std::invalid_argument);
}

TEST_F(BatchNormKernels, DenseMatchesTwinAcrossChunks) {
  check(ctx, 1000, 12, false, 1);  // four row chunks, the last one partial; stride 12: plain stores
  check(ctx, 3, 7, false, 2);      // fewer rows than a chunk, padded rows; stride 8: wide stores
  check(ctx, 4097, 32, false, 3);
  check(ctx, 300, 21, false, 6);   // stride 24: three pairs of channel groups, the last one padded
  EXPECT_TRUE(!ctx.info().is_cpu() || ctx.info().int64) << "lavapipe has shaderInt64, so CI tests the wide stores";
}

TEST_F(BatchNormKernels, WeightedRowsMatchTwin) {
  check(ctx, 700, 12, true, 4);
  check(ctx, 257, 5, true, 5);
}

}  // namespace
}  // namespace sppnet::test
