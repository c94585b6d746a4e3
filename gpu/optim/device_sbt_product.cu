#include "gpu/optim/device_sbt_product.hpp"

#include <cuda_runtime.h>

#include <stdexcept>
#include <string>

#include "gpu/util/cuda_check.hpp"

namespace trajopt::gpu {

namespace {

constexpr int kThreads = 256;
constexpr int kWarps = kThreads / 32;

// Block row d. A_d and L_{d-1} are read down their columns (thread = row: coalesced); L_d^T is
// read along L_d's columns by one warp per output row (lane = row of L_d: coalesced).
__global__ void sbt_multiply_kernel(const double* __restrict__ K, int D, int B, const double* __restrict__ x,
                                    double* __restrict__ y) {
  extern __shared__ double sh[];  // x_{d-1}, x_d, x_{d+1}, partial y: 4 B doubles
  const int d = blockIdx.x;
  double* xm = sh;
  double* xd = sh + B;
  double* xp = sh + 2 * B;
  double* yd = sh + 3 * B;
  const size_t BB = static_cast<size_t>(B) * B;
  for (int i = threadIdx.x; i < B; i += blockDim.x) {
    xm[i] = d > 0 ? x[static_cast<size_t>(d - 1) * B + i] : 0.0;
    xd[i] = x[static_cast<size_t>(d) * B + i];
    xp[i] = d + 1 < D ? x[static_cast<size_t>(d + 1) * B + i] : 0.0;
  }
  __syncthreads();
  const double* A = K + static_cast<size_t>(d) * BB;
  const double* Lm = d > 0 ? K + static_cast<size_t>(D + d - 1) * BB : nullptr;
  const double* Lp = d + 1 < D ? K + static_cast<size_t>(D + d) * BB : nullptr;
  for (int i = threadIdx.x; i < B; i += blockDim.x) {
    double s = 0.0;
    for (int j = 0; j < B; ++j) s += A[static_cast<size_t>(j) * B + i] * xd[j];
    if (Lm)
      for (int j = 0; j < B; ++j) s += Lm[static_cast<size_t>(j) * B + i] * xm[j];
    yd[i] = s;
  }
  __syncthreads();
  if (Lp) {
    const int warp = threadIdx.x / 32, lane = threadIdx.x % 32;
    for (int i = warp; i < B; i += kWarps) {
      double t = 0.0;
      for (int j = lane; j < B; j += 32) t += Lp[static_cast<size_t>(i) * B + j] * xp[j];
      for (int off = 16; off > 0; off /= 2) t += __shfl_down_sync(0xffffffffu, t, off);
      if (lane == 0) yd[i] += t;  // row i belongs to this warp alone
    }
  }
  __syncthreads();
  for (int i = threadIdx.x; i < B; i += blockDim.x) y[static_cast<size_t>(d) * B + i] = yd[i];
}

}  // namespace

void sbt_multiply(const double* K, long num_blocks, long block_size, const double* x, double* y, void* stream) {
  if (num_blocks < 0 || block_size < 0)
    throw std::invalid_argument("sbt_multiply: negative size (D = " + std::to_string(num_blocks) +
                                ", B = " + std::to_string(block_size) + ")");
  if (num_blocks == 0 || block_size == 0) return;
  const size_t shared = 4 * static_cast<size_t>(block_size) * sizeof(double);
  if (shared > 48 * 1024)
    throw std::invalid_argument("sbt_multiply: block size " + std::to_string(block_size) + " exceeds shared memory");
  sbt_multiply_kernel<<<static_cast<unsigned>(num_blocks), kThreads, shared, static_cast<cudaStream_t>(stream)>>>(
      K, static_cast<int>(num_blocks), static_cast<int>(block_size), x, y);
  TRAJOPT_CUDA_CHECK_LAUNCH();
}

}  // namespace trajopt::gpu
