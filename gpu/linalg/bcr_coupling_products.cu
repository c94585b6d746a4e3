// Block products of a BCR solve level (gpu/linalg/bcr_coupling_products.hpp). Both kernels read
// each coupling block once, along its columns (coalesced), and should be bound by that read: a
// level of n blocks of 188 moves n x 2 x 283 KB. What bounds a small level is the latency of the
// loads, so both keep kUnrollLoads loads a thread in flight (gpu/util/unrolled_sums.cuh): a first
// version without (H100, 2026-12-22) took 9 to 21 us a launch whatever the level's size, one
// memory latency after another.
//   reduce   thread block (even block i, kWarps columns c of the output), one warp a column: two
//            dot products of a column of G_{2i} or F_{2i} (contiguous) with r_{2i-1} or r_{2i+1},
//            lanes over rows, a shuffle sum
//   back     thread block (odd block j, 32 rows): lane = row, warp w takes the columns
//            c = w, w + kWarps, ... of W_j; the kWarps partial sums meet in shared memory.
//            Thread blocks past the odd blocks copy x'_i into x_{2i}.
#include <cuda_runtime.h>

#include <stdexcept>
#include <string>

#include "gpu/linalg/bcr_coupling_products.hpp"
#include "gpu/util/cuda_check.hpp"
#include "gpu/util/unrolled_sums.cuh"

namespace trajopt::gpu {

namespace {

constexpr int kWarps = 8;
constexpr int kChunk = 32;  // rows of a back-substitution thread block
constexpr int kBackUnroll = 24;

__global__ void __launch_bounds__(kWarps * 32) reduce_rhs_kernel(const double* __restrict__ W,
                                                                 const double* __restrict__ r, double* __restrict__ rn,
                                                                 int B, int m, int dk, long ldr, long ldn) {
  const int i = blockIdx.x;
  const int lane = threadIdx.x & 31;
  const int c = blockIdx.y * kWarps + (threadIdx.x >> 5);
  if (c >= B) return;
  const int n_odd = dk / 2;
  const long BB = static_cast<long>(B) * B;
  // Column c of G_{2i} (second half of W_{i-1}, i >= 1) and of F_{2i} (first half of W_i, i < n_odd).
  const double* g = i >= 1 ? W + (2 * (i - 1) + 1) * BB + static_cast<long>(c) * B : nullptr;
  const double* f = i < n_odd ? W + 2 * static_cast<long>(i) * BB + static_cast<long>(c) * B : nullptr;
  for (int q = 0; q < m; ++q) {
    const double* rq = r + q * ldr;
    const double* r_prev = rq + static_cast<long>(2 * i - 1) * B;  // r_{2i-1}
    const double* r_next = rq + static_cast<long>(2 * i + 1) * B;  // r_{2i+1}
    const double own = lane == 0 ? __ldg(rq + static_cast<long>(2 * i) * B + c) : 0.0;  // in flight with the products
    // Both products in one loop where both exist: their loads in flight together (two loops, one latency
    // each, took 8.5 us a launch on the small levels; H100, 2026-12-22), each summed as before.
    double sg = 0.0, sf = 0.0;
    if (g != nullptr && f != nullptr) lane_dot_pair(g, r_prev, f, r_next, B, lane, &sg, &sf);
    else if (g != nullptr) sg = lane_dot(g, r_prev, B, lane);
    else sf = lane_dot(f, r_next, B, lane);
    const double acc = warp_sum(sg + sf);
    if (lane == 0) rn[q * ldn + static_cast<long>(i) * B + c] = own - acc;
  }
}

__global__ void __launch_bounds__(kWarps * 32) back_substitute_kernel(const double* __restrict__ W,
                                                                      double* __restrict__ r,
                                                                      const double* __restrict__ xn, int B, int m,
                                                                      int dk, long ldr, long ldn) {
  const int n_odd = dk / 2, n_even = (dk + 1) / 2;
  const int lane = threadIdx.x & 31, warp = threadIdx.x >> 5;
  const int row = blockIdx.y * kChunk + lane;
  if (static_cast<int>(blockIdx.x) >= n_odd) {  // x_{2i} = x'_i
    const long i = blockIdx.x - n_odd;
    for (int q = warp; q < m; q += kWarps)
      if (row < B) r[q * ldr + 2 * i * B + row] = xn[q * ldn + i * B + row];
    return;
  }
  const int j = blockIdx.x;
  const long BB = static_cast<long>(B) * B;
  const double* Wj = W + 2 * static_cast<long>(j) * BB;
  const int cols = j + 1 < n_even ? 2 * B : B;  // x'_{j+1} exists only below n_even
  __shared__ double partial[kWarps][kChunk];
  for (int q = 0; q < m; ++q) {
    const double* x = xn + q * ldn + static_cast<long>(j) * B;  // [x'_j; x'_{j+1}], contiguous
    // kBackUnroll columns' loads in flight: a warp's 2B / kWarps = 47 columns (B = 188) in two batches; with
    // kUnrollLoads (six batches, one memory latency each) a small level took 14 us a launch (H100, 2026-12-22).
    const double acc = row < B ? strided_sum<kBackUnroll>(warp, kWarps, cols, [&](int c) {
      return __ldg(Wj + static_cast<long>(c) * B + row) * __ldg(x + c);
    })
                               : 0.0;
    partial[warp][lane] = acc;
    __syncthreads();
    if (warp == 0 && row < B) {
      double s = 0.0;
#pragma unroll
      for (int w = 0; w < kWarps; ++w) s += partial[w][lane];
      r[q * ldr + static_cast<long>(2 * j + 1) * B + row] -= s;
    }
    __syncthreads();
  }
}

void check(int B, int m, int dk, long ldr, long ldn, const char* what) {
  if (B < 1 || m < 0 || dk < 2 || ldr < static_cast<long>(dk) * B || ldn < static_cast<long>((dk + 1) / 2) * B) {
    throw std::invalid_argument(std::string(what) + ": need B >= 1, m >= 0, dk >= 2, ldr >= dk B, ldn >= ceil(dk/2) B; got B = " +
                                std::to_string(B) + ", m = " + std::to_string(m) + ", dk = " + std::to_string(dk) +
                                ", ldr = " + std::to_string(ldr) + ", ldn = " + std::to_string(ldn));
  }
}

}  // namespace

void bcr_reduce_rhs(const double* W, const double* r, double* rn, int B, int m, int dk, long ldr, long ldn,
                    void* stream) {
  check(B, m, dk, ldr, ldn, "bcr_reduce_rhs");
  if (m == 0) return;
  const dim3 grid((dk + 1) / 2, (B + kWarps - 1) / kWarps);
  reduce_rhs_kernel<<<grid, kWarps * 32, 0, static_cast<cudaStream_t>(stream)>>>(W, r, rn, B, m, dk, ldr, ldn);
  TRAJOPT_CUDA_CHECK_LAUNCH();
}

void bcr_back_substitute(const double* W, double* r, const double* xn, int B, int m, int dk, long ldr, long ldn,
                         void* stream) {
  check(B, m, dk, ldr, ldn, "bcr_back_substitute");
  if (m == 0) return;
  const dim3 grid(dk, (B + kChunk - 1) / kChunk);  // the dk / 2 odd blocks, then the ceil(dk / 2) even ones
  back_substitute_kernel<<<grid, kWarps * 32, 0, static_cast<cudaStream_t>(stream)>>>(W, r, xn, B, m, dk, ldr, ldn);
  TRAJOPT_CUDA_CHECK_LAUNCH();
}

}  // namespace trajopt::gpu
