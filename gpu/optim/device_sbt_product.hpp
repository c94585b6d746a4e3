#pragma once
// y = K x for a symmetric block-tridiagonal matrix in SbtMatrix's compact storage
// (core/linalg/sbt_matrix.hpp) on the device: y_d = A_d x_d + L_{d-1} x_{d-1} + L_d^T x_{d+1}.
// Thread blocks of 32 rows of a block row. Plain C++ header; all pointers are device arrays; x and y must
// not alias. Asynchronous on `stream` (a cudaStream_t; nullptr = the default stream).
namespace trajopt::gpu {

// K: (2 D - 1) B^2 doubles; x, y: D B doubles.
void sbt_multiply(const double* K, long num_blocks, long block_size, const double* x, double* y,
                  void* stream = nullptr);

}  // namespace trajopt::gpu
