// y = K x on the device (gpu/optim/device_sbt_product.hpp). Thread block (block row d, 32 rows):
//   A_d x_d + L_{d-1} x_{d-1}   lane = row (coalesced down the columns), warp w takes the columns
//                               c = w, w + 8, ... of [A_d | L_{d-1}]; kUnrollLoads loads in flight a thread
//   L_d^T x_{d+1}               row r of L_d^T is column r of L_d (contiguous): one warp a row, lanes
//                               over the column, a shuffle sum
// the partial sums meeting in shared memory. The refinement of every KKT solve computes one of these
// per step; the first version (one thread block a block row, one thread a row looping over all 2B
// columns one load at a time) was bound by one memory latency after another, as the BCR's first
// product kernels were (gpu/linalg/bcr_coupling_products.cu).
#include "gpu/optim/device_sbt_product.hpp"

#include <cuda_runtime.h>

#include <stdexcept>
#include <string>

#include "gpu/util/cuda_check.hpp"
#include "gpu/util/unrolled_sums.cuh"

namespace trajopt::gpu {

namespace {

constexpr int kWarps = 8;
constexpr int kRows = 32;  // rows of a thread block

__global__ void __launch_bounds__(kWarps * 32) sbt_multiply_kernel(const double* __restrict__ K, int D, int B,
                                                                   const double* __restrict__ x,
                                                                   double* __restrict__ y) {
  __shared__ double partial[kWarps][kRows];
  __shared__ double upper[kRows];  // (L_d^T x_{d+1}) of this block's rows
  const int d = blockIdx.x;
  const int lane = threadIdx.x & 31, warp = threadIdx.x >> 5;
  const int row0 = blockIdx.y * kRows;
  const int row = row0 + lane;
  const long BB = static_cast<long>(B) * B;
  const double* A = K + d * BB;
  const double* Lm = d > 0 ? K + (D + d - 1) * BB : nullptr;  // L_{d-1}
  const double* Lp = d + 1 < D ? K + (D + d) * BB : nullptr;  // L_d
  const double* xd = x + static_cast<long>(d) * B;

  // Columns 0 .. B-1 are A_d's (x_d), B .. 2B-1 are L_{d-1}'s (x_{d-1}).
  const int cols = Lm != nullptr ? 2 * B : B;
  const double acc = row < B ? strided_sum(warp, kWarps, cols,
                                           [&](int c) {
                                             if (c < B) return __ldg(A + static_cast<long>(c) * B + row) * __ldg(xd + c);
                                             const int k = c - B;  // L_{d-1}'s column k, x_{d-1}
                                             return __ldg(Lm + static_cast<long>(k) * B + row) * __ldg(xd - B + k);
                                           })
                             : 0.0;
  partial[warp][lane] = acc;
  for (int r = warp; r < kRows; r += kWarps) {
    double t = 0.0;
    if (Lp != nullptr && row0 + r < B) t = warp_sum(lane_dot(Lp + static_cast<long>(row0 + r) * B, xd + B, B, lane));
    if (lane == 0) upper[r] = t;
  }
  __syncthreads();
  if (warp == 0 && row < B) {
    double s = upper[lane];
#pragma unroll
    for (int w = 0; w < kWarps; ++w) s += partial[w][lane];
    y[static_cast<long>(d) * B + row] = s;
  }
}

}  // namespace

void sbt_multiply(const double* K, long num_blocks, long block_size, const double* x, double* y, void* stream) {
  if (num_blocks < 0 || block_size < 0)
    throw std::invalid_argument("sbt_multiply: negative size (D = " + std::to_string(num_blocks) +
                                ", B = " + std::to_string(block_size) + ")");
  if (num_blocks == 0 || block_size == 0) return;
  if (num_blocks > 0x7fffffffL || block_size > 65535L * kRows)
    throw std::invalid_argument("sbt_multiply: too large (D = " + std::to_string(num_blocks) +
                                ", B = " + std::to_string(block_size) + ")");
  const dim3 grid(static_cast<unsigned>(num_blocks), static_cast<unsigned>((block_size + kRows - 1) / kRows));
  sbt_multiply_kernel<<<grid, kWarps * 32, 0, static_cast<cudaStream_t>(stream)>>>(
      K, static_cast<int>(num_blocks), static_cast<int>(block_size), x, y);
  TRAJOPT_CUDA_CHECK_LAUNCH();
}

}  // namespace trajopt::gpu
