#pragma once
// CPU twin of the ReLU parts of shaders/gemm.comp (forward, fused into the GEMM epilogue) and of the ReLU
// backward kernel. The backward reads the ReLU output, so the input need not be kept.
#include <cstddef>

namespace sppnet::net::reference {

template <class T>
void relu_forward(size_t n, const T* x, T* y) {
  for (size_t i = 0; i < n; ++i) y[i] = x[i] > T(0) ? x[i] : T(0);
}

// dx = dy where the output y is positive, else 0 (the subgradient at 0 is taken as 0, as PyTorch does).
template <class T>
void relu_backward(size_t n, const T* y, const T* dy, T* dx) {
  for (size_t i = 0; i < n; ++i) dx[i] = y[i] > T(0) ? dy[i] : T(0);
}

}  // namespace sppnet::net::reference
