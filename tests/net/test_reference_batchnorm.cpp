// net/reference/batchnorm.h: training forward statistics, finite-difference gradients of the batch-stat backward,
// running statistics and inference, and the weighted forms against the same rows expanded.
#include <gtest/gtest.h>

#include <cmath>

#include "net/reference/batchnorm.h"
#include "tests/support/gradcheck.h"
#include "tests/support/random.h"

namespace sppnet::test {
namespace {

namespace ref = net::reference;

constexpr double kEps = 1e-5;

TEST(ReferenceBatchNorm, TrainForwardNormalisesEachChannel) {
  const size_t rows = 37, ch = 5;
  auto x = random_vector<double>(rows * ch, 1, -3.0, 5.0);
  std::vector<double> gamma(ch, 1.0), beta(ch, 0.0), y(rows * ch), mean(ch), invstd(ch);
  ref::batchnorm_forward_train(rows, ch, x.data(), gamma.data(), beta.data(), kEps, y.data(), mean.data(),
                               invstd.data());
  for (size_t c = 0; c < ch; ++c) {
    double m = 0, v = 0, xm = 0, xv = 0;
    for (size_t r = 0; r < rows; ++r) m += y[r * ch + c], xm += x[r * ch + c];
    m /= rows, xm /= rows;
    for (size_t r = 0; r < rows; ++r) {
      v += (y[r * ch + c] - m) * (y[r * ch + c] - m);
      xv += (x[r * ch + c] - xm) * (x[r * ch + c] - xm);
    }
    v /= rows, xv /= rows;  // biased, as BatchNorm normalises with
    EXPECT_NEAR(m, 0.0, 1e-12);
    EXPECT_NEAR(v, xv / (xv + kEps), 1e-12);
    EXPECT_NEAR(mean[c], xm, 1e-12);
    EXPECT_NEAR(invstd[c], 1.0 / std::sqrt(xv + kEps), 1e-9);
  }
}

TEST(ReferenceBatchNorm, BackwardMatchesFiniteDifferences) {
  const size_t rows = 13, ch = 4;
  auto x = random_vector<double>(rows * ch, 2);
  auto gamma = random_vector<double>(ch, 3, 0.5, 1.5), beta = random_vector<double>(ch, 4);
  const auto r = random_vector<double>(rows * ch, 5);  // the objective Σ r·y, so dy = r
  std::vector<double> y(rows * ch), mean(ch), invstd(ch);
  auto objective = [&] {
    ref::batchnorm_forward_train(rows, ch, x.data(), gamma.data(), beta.data(), kEps, y.data(), mean.data(),
                                 invstd.data());
    double s = 0;
    for (size_t i = 0; i < y.size(); ++i) s += r[i] * y[i];
    return s;
  };
  objective();
  std::vector<double> dx(rows * ch), dgamma(ch), dbeta(ch);
  ref::batchnorm_backward(rows, ch, x.data(), gamma.data(), mean.data(), invstd.data(), r.data(), dx.data(),
                          dgamma.data(), dbeta.data());
  expect_gradient_near(dx, numeric_gradient(x, objective), "dx");
  expect_gradient_near(dgamma, numeric_gradient(gamma, objective), "dgamma");
  expect_gradient_near(dbeta, numeric_gradient(beta, objective), "dbeta");
}

TEST(ReferenceBatchNorm, RunningStatisticsFollowPyTorch) {
  const size_t rows = 9, ch = 3;
  const double momentum = 0.1;
  auto x = random_vector<double>(rows * ch, 6, -2.0, 3.0);
  std::vector<double> gamma(ch, 1.0), beta(ch, 0.0), y(rows * ch), mean(ch), invstd(ch);
  ref::batchnorm_forward_train(rows, ch, x.data(), gamma.data(), beta.data(), kEps, y.data(), mean.data(),
                               invstd.data());
  auto rm = random_vector<double>(ch, 7), rv = random_vector<double>(ch, 8, 0.5, 2.0);
  const auto rm0 = rm, rv0 = rv;
  ref::batchnorm_update_running(ch, mean.data(), invstd.data(), kEps, rows, momentum, rm.data(), rv.data());
  for (size_t c = 0; c < ch; ++c) {
    double m = 0, ss = 0;
    for (size_t r = 0; r < rows; ++r) m += x[r * ch + c];
    m /= rows;
    for (size_t r = 0; r < rows; ++r) ss += (x[r * ch + c] - m) * (x[r * ch + c] - m);
    EXPECT_NEAR(rm[c], 0.9 * rm0[c] + 0.1 * m, 1e-12);
    EXPECT_NEAR(rv[c], 0.9 * rv0[c] + 0.1 * ss / (rows - 1), 1e-10);  // unbiased
  }
}

TEST(ReferenceBatchNorm, InferenceWithBatchStatisticsEqualsTraining) {
  const size_t rows = 11, ch = 4;
  auto x = random_vector<double>(rows * ch, 9);
  auto gamma = random_vector<double>(ch, 10, 0.5, 1.5), beta = random_vector<double>(ch, 11);
  std::vector<double> y(rows * ch), mean(ch), invstd(ch), var(ch), yi(rows * ch);
  ref::batchnorm_forward_train(rows, ch, x.data(), gamma.data(), beta.data(), kEps, y.data(), mean.data(),
                               invstd.data());
  for (size_t c = 0; c < ch; ++c) var[c] = 1.0 / (invstd[c] * invstd[c]) - kEps;
  ref::batchnorm_forward_infer(rows, ch, x.data(), gamma.data(), beta.data(), mean.data(), var.data(), kEps,
                               yi.data());
  for (size_t i = 0; i < y.size(); ++i) EXPECT_NEAR(yi[i], y[i], 1e-10) << i;
}

// Row r of the compact matrix stands for weight[r] identical rows of the dense one.
TEST(ReferenceBatchNorm, WeightedEqualsExpandedRows) {
  const size_t rows = 7, ch = 3;
  const std::vector<double> weight = {1, 3, 1, 5, 2, 1, 4};
  auto x = random_vector<double>(rows * ch, 12);
  auto gamma = random_vector<double>(ch, 13, 0.5, 1.5), beta = random_vector<double>(ch, 14);
  std::vector<double> xe;
  std::vector<size_t> owner;  // dense row → compact row
  for (size_t r = 0; r < rows; ++r)
    for (int k = 0; k < int(weight[r]); ++k) {
      xe.insert(xe.end(), x.begin() + r * ch, x.begin() + (r + 1) * ch);
      owner.push_back(r);
    }
  const size_t dense = owner.size();

  std::vector<double> y(rows * ch), mean(ch), invstd(ch), ye(dense * ch), meane(ch), invstde(ch);
  ref::batchnorm_forward_train_weighted(rows, ch, x.data(), weight.data(), gamma.data(), beta.data(), kEps,
                                        y.data(), mean.data(), invstd.data());
  ref::batchnorm_forward_train(dense, ch, xe.data(), gamma.data(), beta.data(), kEps, ye.data(), meane.data(),
                               invstde.data());
  for (size_t c = 0; c < ch; ++c) {
    EXPECT_NEAR(mean[c], meane[c], 1e-12);
    EXPECT_NEAR(invstd[c], invstde[c], 1e-10);
  }
  for (size_t d = 0; d < dense; ++d)
    for (size_t c = 0; c < ch; ++c) EXPECT_NEAR(y[owner[d] * ch + c], ye[d * ch + c], 1e-12);

  // Distinct dy for every dense row; the compact row's dy is their sum, and so is its dx.
  const auto dye = random_vector<double>(dense * ch, 15);
  std::vector<double> dy(rows * ch, 0.0);
  for (size_t d = 0; d < dense; ++d)
    for (size_t c = 0; c < ch; ++c) dy[owner[d] * ch + c] += dye[d * ch + c];
  std::vector<double> dx(rows * ch), dg(ch), db(ch), dxe(dense * ch), dge(ch), dbe(ch);
  ref::batchnorm_backward_weighted(rows, ch, x.data(), weight.data(), gamma.data(), mean.data(), invstd.data(),
                                   dy.data(), dx.data(), dg.data(), db.data());
  ref::batchnorm_backward(dense, ch, xe.data(), gamma.data(), meane.data(), invstde.data(), dye.data(), dxe.data(),
                          dge.data(), dbe.data());
  std::vector<double> dx_sum(rows * ch, 0.0);
  for (size_t d = 0; d < dense; ++d)
    for (size_t c = 0; c < ch; ++c) dx_sum[owner[d] * ch + c] += dxe[d * ch + c];
  for (size_t i = 0; i < dx.size(); ++i) EXPECT_NEAR(dx[i], dx_sum[i], 1e-10) << i;
  for (size_t c = 0; c < ch; ++c) {
    EXPECT_NEAR(dg[c], dge[c], 1e-10);
    EXPECT_NEAR(db[c], dbe[c], 1e-10);
  }
}

TEST(ReferenceBatchNorm, FloatTwinAgreesWithDouble) {
  const size_t rows = 300, ch = 8;
  const auto xd = random_vector<double>(rows * ch, 16, -2.0, 4.0);
  const auto gd = random_vector<double>(ch, 17, 0.5, 1.5), bd = random_vector<double>(ch, 18);
  std::vector<float> xf(xd.begin(), xd.end()), gf(gd.begin(), gd.end()), bf(bd.begin(), bd.end());
  std::vector<double> y(rows * ch), mean(ch), invstd(ch);
  std::vector<float> yf(rows * ch), meanf(ch), invstdf(ch);
  ref::batchnorm_forward_train(rows, ch, xd.data(), gd.data(), bd.data(), kEps, y.data(), mean.data(),
                               invstd.data());
  ref::batchnorm_forward_train(rows, ch, xf.data(), gf.data(), bf.data(), float(kEps), yf.data(), meanf.data(),
                               invstdf.data());
  for (size_t i = 0; i < y.size(); ++i) EXPECT_NEAR(yf[i], y[i], 1e-5) << i;
}

}  // namespace
}  // namespace sppnet::test
