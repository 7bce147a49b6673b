#pragma once
// CPU twin of shaders/batchnorm.comp: BatchNorm1d over the rows of a channels-last (rows × ch)
// matrix, PyTorch semantics. The weighted forms let one row stand for several identical rows (empty grid cells).
#include <cmath>
#include <cstddef>
#include <vector>

namespace sppnet::net::reference {

namespace detail {

// Row r counts weight[r] times (1 for all rows when weight is null). Sums are taken in double so the float twin
// stays a trustworthy specification at training batch sizes (tens of thousands of rows).
template <class T>
void batchnorm_stats(size_t rows, size_t ch, const T* x, const T* weight, T eps, T* mean, T* invstd) {
  std::vector<double> sum(ch, 0.0), sq(ch, 0.0);
  double total = 0;
  for (size_t r = 0; r < rows; ++r) {
    const double w = weight ? double(weight[r]) : 1.0;
    total += w;
    for (size_t c = 0; c < ch; ++c) sum[c] += w * double(x[r * ch + c]);
  }
  for (size_t c = 0; c < ch; ++c) sum[c] /= total;
  // Two passes: the variance as a mean of squared deviations does not cancel catastrophically.
  for (size_t r = 0; r < rows; ++r) {
    const double w = weight ? double(weight[r]) : 1.0;
    for (size_t c = 0; c < ch; ++c) {
      const double d = double(x[r * ch + c]) - sum[c];
      sq[c] += w * d * d;
    }
  }
  for (size_t c = 0; c < ch; ++c) {
    mean[c] = T(sum[c]);
    invstd[c] = T(1.0 / std::sqrt(sq[c] / total + double(eps)));  // biased variance, as in the forward pass
  }
}

template <class T>
void batchnorm_apply(size_t rows, size_t ch, const T* x, const T* gamma, const T* beta, const T* mean,
                     const T* invstd, T* y) {
  for (size_t r = 0; r < rows; ++r)
    for (size_t c = 0; c < ch; ++c) y[r * ch + c] = gamma[c] * (x[r * ch + c] - mean[c]) * invstd[c] + beta[c];
}

// With N = Σw and x̂ = (x − mean)·invstd: dbeta = Σ dy, dgamma = Σ dy·x̂ and
// dx_r = gamma·invstd/N · (N·dy_r − w_r·dbeta − w_r·x̂_r·dgamma). With w_r > 1 and dy_r the sum over the w_r rows,
// dx_r is the sum of their dx (what the layer below needs: its weight gradient sums over those rows anyway).
template <class T>
void batchnorm_backward(size_t rows, size_t ch, const T* x, const T* weight, const T* gamma, const T* mean,
                        const T* invstd, const T* dy, T* dx, T* dgamma, T* dbeta) {
  std::vector<double> db(ch, 0.0), dg(ch, 0.0);
  double total = 0;
  for (size_t r = 0; r < rows; ++r) {
    total += weight ? double(weight[r]) : 1.0;
    for (size_t c = 0; c < ch; ++c) {
      const double xhat = (double(x[r * ch + c]) - double(mean[c])) * double(invstd[c]);
      db[c] += double(dy[r * ch + c]);
      dg[c] += double(dy[r * ch + c]) * xhat;
    }
  }
  for (size_t r = 0; r < rows; ++r) {
    const double w = weight ? double(weight[r]) : 1.0;
    for (size_t c = 0; c < ch; ++c) {
      const double is = double(invstd[c]);
      const double xhat = (double(x[r * ch + c]) - double(mean[c])) * is;
      dx[r * ch + c] =
          T(double(gamma[c]) * is / total * (total * double(dy[r * ch + c]) - w * db[c] - w * xhat * dg[c]));
    }
  }
  for (size_t c = 0; c < ch; ++c) dgamma[c] = T(dg[c]), dbeta[c] = T(db[c]);
}

}  // namespace detail

// Per-channel moments of the rows, as a data-parallel rank exchanges them (shaders/batchnorm.comp,
// BN_STATS_LOCAL): n = Σ w, mean = Σ w·x / n, m2 = Σ w (x − mean)² (weight null: every row counts once).
template <class T>
void batchnorm_moments(size_t rows, size_t ch, const T* x, const T* weight, double& n, std::vector<double>& mean,
                       std::vector<double>& m2) {
  n = 0;
  mean.assign(ch, 0.0);
  m2.assign(ch, 0.0);
  for (size_t r = 0; r < rows; ++r) {
    const double w = weight ? double(weight[r]) : 1.0;
    n += w;
    for (size_t c = 0; c < ch; ++c) mean[c] += w * double(x[r * ch + c]);
  }
  for (size_t c = 0; c < ch; ++c) mean[c] = n > 0 ? mean[c] / n : 0.0;
  for (size_t r = 0; r < rows; ++r) {
    const double w = weight ? double(weight[r]) : 1.0;
    for (size_t c = 0; c < ch; ++c) m2[c] += w * (double(x[r * ch + c]) - mean[c]) * (double(x[r * ch + c]) - mean[c]);
  }
}

// Training forward with the statistics of this batch: writes y (rows × ch), mean[ch] and invstd[ch] =
// 1/sqrt(var + eps), var being the biased variance over all rows.
template <class T>
void batchnorm_forward_train(size_t rows, size_t ch, const T* x, const T* gamma, const T* beta, T eps, T* y,
                             T* mean, T* invstd) {
  detail::batchnorm_stats<T>(rows, ch, x, nullptr, eps, mean, invstd);
  detail::batchnorm_apply(rows, ch, x, gamma, beta, mean, invstd, y);
}

// As batchnorm_forward_train, row r counting weight[r] times in the statistics (mean = Σ w·x / Σ w, …).
template <class T>
void batchnorm_forward_train_weighted(size_t rows, size_t ch, const T* x, const T* weight, const T* gamma,
                                      const T* beta, T eps, T* y, T* mean, T* invstd) {
  detail::batchnorm_stats(rows, ch, x, weight, eps, mean, invstd);
  detail::batchnorm_apply(rows, ch, x, gamma, beta, mean, invstd, y);
}

// PyTorch's running statistics: running = (1 − momentum)·running + momentum·batch, the variance unbiased
// (var·rows/(rows − 1)). `rows` is the number of rows the statistics covered (Σ weight for the weighted form).
// The batch variance is recovered from invstd, the only form the forward pass keeps.
template <class T>
void batchnorm_update_running(size_t ch, const T* mean, const T* invstd, T eps, size_t rows, T momentum,
                              T* running_mean, T* running_var) {
  // PyTorch refuses one row per channel in training; here it keeps the biased variance rather than divide by 0.
  const double unbias = rows > 1 ? double(rows) / double(rows - 1) : 1.0;
  for (size_t c = 0; c < ch; ++c) {
    const double is = double(invstd[c]);
    const double var = 1.0 / (is * is) - double(eps);
    running_mean[c] = T((1.0 - momentum) * double(running_mean[c]) + double(momentum) * double(mean[c]));
    running_var[c] = T((1.0 - momentum) * double(running_var[c]) + double(momentum) * var * unbias);
  }
}

// Inference forward with the running statistics.
template <class T>
void batchnorm_forward_infer(size_t rows, size_t ch, const T* x, const T* gamma, const T* beta,
                             const T* running_mean, const T* running_var, T eps, T* y) {
  std::vector<T> invstd(ch);
  for (size_t c = 0; c < ch; ++c) invstd[c] = T(1.0 / std::sqrt(double(running_var[c]) + double(eps)));
  detail::batchnorm_apply(rows, ch, x, gamma, beta, running_mean, invstd.data(), y);
}

// Inference batch norm as one affine map per channel, y = x·scale + shift (what the GEMM epilogue applies when
// the layer's linear + ReLU and its batch norm are fused at inference).
template <class T>
void batchnorm_infer_affine(size_t ch, const T* gamma, const T* beta, const T* running_mean, const T* running_var,
                            T eps, T* scale, T* shift) {
  for (size_t c = 0; c < ch; ++c) {
    const double s = double(gamma[c]) / std::sqrt(double(running_var[c]) + double(eps));
    scale[c] = T(s);
    shift[c] = T(double(beta[c]) - double(running_mean[c]) * s);
  }
}

// Backward of batchnorm_forward_train (the batch statistics depend on x, so dx has the full three terms).
// dgamma[ch] and dbeta[ch] are overwritten, not accumulated.
template <class T>
void batchnorm_backward(size_t rows, size_t ch, const T* x, const T* gamma, const T* mean, const T* invstd,
                        const T* dy, T* dx, T* dgamma, T* dbeta) {
  detail::batchnorm_backward<T>(rows, ch, x, nullptr, gamma, mean, invstd, dy, dx, dgamma, dbeta);
}

// Backward of batchnorm_forward_train_weighted. dy of a row of weight w is the sum of the dy of the w identical
// rows it stands for; its dx is likewise the sum of their dx.
template <class T>
void batchnorm_backward_weighted(size_t rows, size_t ch, const T* x, const T* weight, const T* gamma,
                                 const T* mean, const T* invstd, const T* dy, T* dx, T* dgamma, T* dbeta) {
  detail::batchnorm_backward(rows, ch, x, weight, gamma, mean, invstd, dy, dx, dgamma, dbeta);
}

}  // namespace sppnet::net::reference
