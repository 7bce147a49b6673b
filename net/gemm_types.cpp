#include "net/gemm_types.h"

#include <algorithm>
#include <cmath>

namespace sppnet::net {
namespace {
uint32_t round_up(uint32_t v, uint32_t a) { return (v + a - 1) / a * a; }
}  // namespace

const char* gemm_op_name(GemmOp op) {
  switch (op) {
    case GemmOp::NN: return "NN";
    case GemmOp::NT: return "NT";
    case GemmOp::TN: return "TN";
  }
  return "?";
}

GemmDims GemmDims::resolved(GemmOp op, uint32_t align) const {
  GemmDims d = *this;
  if (!d.lda) d.lda = round_up(op == GemmOp::TN ? m : k, align);
  if (!d.ldb) d.ldb = round_up(op == GemmOp::NT ? k : n, align);
  if (!d.ldc) d.ldc = round_up(n, align);
  return d;
}

uint64_t GemmDims::a_extent(GemmOp op) const { return a_off + uint64_t(op == GemmOp::TN ? k : m) * lda; }
uint64_t GemmDims::b_extent(GemmOp op) const { return b_off + uint64_t(op == GemmOp::NT ? n : k) * ldb; }
uint64_t GemmDims::c_extent() const { return c_off + uint64_t(m) * ldc; }

double gemm_relative_error(const float* got, const float* want, const GemmDims& d) {
  double num = 0, den = 0;
  for (uint32_t r = 0; r < d.m; ++r)
    for (uint32_t c = 0; c < d.n; ++c) {
      size_t i = d.c_off + size_t(r) * d.ldc + c;
      num = std::max(num, double(std::fabs(got[i] - want[i])));
      den = std::max(den, double(std::fabs(want[i])));
    }
  return den > 0 ? num / den : num;
}

}  // namespace sppnet::net
