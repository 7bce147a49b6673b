#pragma once
// CPU twin of shaders/pose_loss.comp: Kendall's learned-uncertainty pose loss (SPP-Net eq. 1, as
// the PyTorch peer computes it), loss = e^{-s_t}·mean‖t_gt − t‖ + s_t + e^{-s_q}·mean‖q_gt − q/‖q‖‖ + s_q.
#include <cmath>
#include <cstddef>

namespace sppnet::net::reference {

enum class PoseNorm { L2, L1 };

struct PoseLoss {
  double loss = 0;
  double t_term = 0;  // mean ‖t_gt − t‖ over the batch, before weighting
  double q_term = 0;  // mean ‖q_gt − q/‖q‖‖ over the batch, before weighting
};

namespace detail {

// ‖r‖ and its gradient g (n components). The gradient at a zero residual is 0: a valid subgradient, and finite.
inline double pose_norm(int n, const double* r, PoseNorm norm, double* g) {
  double s = 0;
  if (norm == PoseNorm::L1) {
    for (int i = 0; i < n; ++i) s += std::fabs(r[i]), g[i] = r[i] > 0 ? 1.0 : r[i] < 0 ? -1.0 : 0.0;
    return s;
  }
  for (int i = 0; i < n; ++i) s += r[i] * r[i];
  s = std::sqrt(s);
  for (int i = 0; i < n; ++i) g[i] = s > 0 ? r[i] / s : 0.0;
  return s;
}

}  // namespace detail

// t: batch × 3, q: batch × 4 (unnormalised network output), t_gt, q_gt likewise (q_gt unit). Writes the gradients
// of `loss` w.r.t. t, q (through the normalisation), s_t and s_q; any gradient pointer may be null to skip it.
// Arithmetic is in double whatever T is. A data-parallel rank's share of a global batch: `total` views in all
// (0: this batch), and the constant terms only where `constants` (see net/pose_loss.h, LossShare).
template <class T>
PoseLoss pose_loss(size_t batch, const T* t, const T* q, const T* t_gt, const T* q_gt, T s_t, T s_q, PoseNorm norm,
                   T* dt, T* dq, T* ds_t, T* ds_q, size_t total = 0, bool constants = true) {
  const double wt = std::exp(-double(s_t)), wq = std::exp(-double(s_q)),
               inv_b = 1.0 / double(total ? total : batch), one = constants ? 1.0 : 0.0;
  PoseLoss out;
  for (size_t b = 0; b < batch; ++b) {
    double r[4], g[4];
    // Translation: d/dt of ‖t − t_gt‖ (the norm is symmetric, so the residual's sign is free).
    for (int i = 0; i < 3; ++i) r[i] = double(t[b * 3 + i]) - double(t_gt[b * 3 + i]);
    out.t_term += detail::pose_norm(3, r, norm, g);
    if (dt)
      for (int i = 0; i < 3; ++i) dt[b * 3 + i] = T(wt * inv_b * g[i]);

    // Rotation: q̂ = q/‖q‖, residual q̂ − q_gt; dq = (g − q̂·(q̂·g)) / ‖q‖ (the Jacobian of the normalisation).
    double qn = 0, qh[4];
    for (int i = 0; i < 4; ++i) qn += double(q[b * 4 + i]) * double(q[b * 4 + i]);
    qn = std::sqrt(qn);
    // A zero quaternion has no direction: treat q̂ as 0 and give it no gradient rather than NaN.
    for (int i = 0; i < 4; ++i) qh[i] = qn > 0 ? double(q[b * 4 + i]) / qn : 0.0;
    for (int i = 0; i < 4; ++i) r[i] = qh[i] - double(q_gt[b * 4 + i]);
    out.q_term += detail::pose_norm(4, r, norm, g);
    if (dq) {
      double dot = 0;
      for (int i = 0; i < 4; ++i) dot += qh[i] * g[i];
      for (int i = 0; i < 4; ++i) dq[b * 4 + i] = T(qn > 0 ? wq * inv_b * (g[i] - qh[i] * dot) / qn : 0.0);
    }
  }
  out.t_term *= inv_b;
  out.q_term *= inv_b;
  out.loss = wt * out.t_term + wq * out.q_term + one * (double(s_t) + double(s_q));
  if (ds_t) *ds_t = T(one - wt * out.t_term);
  if (ds_q) *ds_q = T(one - wq * out.q_term);
  return out;
}

}  // namespace sppnet::net::reference
