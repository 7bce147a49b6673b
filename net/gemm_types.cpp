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

namespace {
// rows × cols at `off` with leading dimension ld: the last row ends at its last whole vec4 of the columns (the
// kernels read no further), so an operand may be some columns of a wider map.
uint64_t extent(uint32_t off, uint32_t rows, uint32_t cols, uint32_t ld) {
  return rows == 0 ? off : off + uint64_t(rows - 1) * ld + (cols + 3) / 4 * 4;
}
}  // namespace

uint64_t GemmDims::a_extent(GemmOp op) const {
  return op == GemmOp::TN ? extent(a_off, k, m, lda) : extent(a_off, m, k, lda);
}
uint64_t GemmDims::b_extent(GemmOp op) const {
  return op == GemmOp::NT ? extent(b_off, n, k, ldb) : extent(b_off, k, n, ldb);
}
uint64_t GemmDims::c_extent() const { return extent(c_off, m, n, ldc); }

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
