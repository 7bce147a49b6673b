#pragma once
// The plain description of one matrix product, shared by the Vulkan kernel (net/gemm.h) and its CPU twin
// (net/reference/gemm.h). All matrices are row-major; leading dimensions and offsets are in elements.
#include <cstdint>
#include <string>

namespace sppnet::net {

// C(m×n) = op(A)·op(B):  NN: A m×k, B k×n;  NT: A m×k, B n×k;  TN: A k×m, B k×n.
enum class GemmOp { NN, NT, TN };
const char* gemm_op_name(GemmOp op);

struct GemmDims {
  uint32_t m = 0, n = 0, k = 0;
  uint32_t lda = 0, ldb = 0, ldc = 0;  // 0: the tight value for the op (k or m for A, n or k for B, n for C)
  uint32_t a_off = 0, b_off = 0, c_off = 0, bias_off = 0;
  uint32_t scale_off = 0, shift_off = 0;  // affine epilogue: per-column scale and shift in the affine buffer

  // Fills zero leading dimensions with their tight values (rounded up to `align`).
  GemmDims resolved(GemmOp op, uint32_t align = 1) const;
  // Elements of each operand's storage that the product touches: to the last row's last vec4 of its columns.
  uint64_t a_extent(GemmOp op) const;
  uint64_t b_extent(GemmOp op) const;
  uint64_t c_extent() const;
  double flops() const { return 2.0 * m * n * k; }
};

struct GemmEpilogue {
  bool bias = false;        // C += bias[n]
  bool accumulate = false;  // C += previous C (β = 1)
  bool relu = false;        // C = max(C, 0), after bias and accumulate
  bool affine = false;      // C = C·scale[n] + shift[n], applied last (batch norm at inference, folded)
};

// Largest |got − want| over the largest |want| on the m×n part of C (both laid out as C: c_off, ldc).
double gemm_relative_error(const float* got, const float* want, const GemmDims& d);

}  // namespace sppnet::net
