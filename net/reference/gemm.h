#pragma once
// CPU twin of shaders/gemm.comp in Eigen: the specification the kernel is tested against, and the reference the
// GEMM benchmark measures in the same run. T = float for benchmarks, double for gradient checks.
#include <Eigen/Core>

#include "net/gemm_types.h"

namespace sppnet::net::reference {

template <class T>
void gemm(GemmOp op, const GemmDims& d, const T* a, const T* b, T* c, const T* bias, GemmEpilogue e,
          const T* affine = nullptr) {
  using Mat = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  using Stride = Eigen::OuterStride<>;
  using CMap = Eigen::Map<const Mat, 0, Stride>;
  using MMap = Eigen::Map<Mat, 0, Stride>;
  const bool ta = op == GemmOp::TN, tb = op == GemmOp::NT;
  CMap A(a + d.a_off, ta ? d.k : d.m, ta ? d.m : d.k, Stride(d.lda));
  CMap B(b + d.b_off, tb ? d.n : d.k, tb ? d.k : d.n, Stride(d.ldb));
  MMap C(c + d.c_off, d.m, d.n, Stride(d.ldc));
  if (!e.accumulate) C.setZero();
  switch (op) {
    case GemmOp::NN: C.noalias() += A * B; break;
    case GemmOp::NT: C.noalias() += A * B.transpose(); break;
    case GemmOp::TN: C.noalias() += A.transpose() * B; break;
  }
  if (e.bias) C.rowwise() += Eigen::Map<const Eigen::Matrix<T, 1, Eigen::Dynamic>>(bias + d.bias_off, d.n);
  if (e.relu) C = C.cwiseMax(T(0));
  if (e.affine) {
    using Row = Eigen::Map<const Eigen::Matrix<T, 1, Eigen::Dynamic>>;
    C = (C.array().rowwise() * Row(affine + d.scale_off, d.n).array()).matrix();
    C.rowwise() += Row(affine + d.shift_off, d.n);
  }
}

}  // namespace sppnet::net::reference
