// Right-looking unblocked LU (LAPACK's dgetf2 order) by one thread block per matrix. Per column k:
// the pivot (largest |a_ik|, i >= k, lowest i on ties, as idamax), the row swap across all n
// columns, the column scaled by 1 / a_kk, and the rank-1 update of the trailing block, each
// step separated by a barrier. The matrix stays in global memory; as k grows its trailing block
// fits the SM's L1, so the later columns run from cache.
#include <cuda_runtime.h>

#include <cmath>

#include "gpu/linalg/batched_lu.hpp"
#include "gpu/util/cuda_check.hpp"

namespace trajopt::gpu {

namespace {

constexpr int kThreads = 512;
constexpr int kWarps = kThreads / 32;

__global__ void __launch_bounds__(kThreads) batched_lu_kernel(double* const* __restrict__ As, int n,
                                                              int* __restrict__ pivots) {
  double* A = As[blockIdx.x];
  int* piv = pivots + static_cast<std::size_t>(blockIdx.x) * n;
  __shared__ double s_val[kWarps];
  __shared__ int s_idx[kWarps];
  __shared__ int s_pivot;
  const int tid = threadIdx.x, lane = tid & 31, warp = tid >> 5;
  const auto at = [&](int i, int j) -> double& { return A[static_cast<std::size_t>(j) * n + i]; };

  for (int k = 0; k < n; ++k) {
    // 1. The pivot row: strict > keeps the lowest row among a thread's equal values (rows rise);
    //    NaN never wins (a column of NaN keeps row k, and the NaN propagates).
    double best = -1.0;
    int row = n;
    for (int i = k + tid; i < n; i += kThreads) {
      const double v = fabs(at(i, k));
      if (v > best) {
        best = v;
        row = i;
      }
    }
    for (int off = 16; off > 0; off >>= 1) {
      const double ov = __shfl_down_sync(0xffffffffu, best, off);
      const int oi = __shfl_down_sync(0xffffffffu, row, off);
      if (ov > best || (ov == best && oi < row)) {
        best = ov;
        row = oi;
      }
    }
    if (lane == 0) {
      s_val[warp] = best;
      s_idx[warp] = row;
    }
    __syncthreads();
    if (tid == 0) {
      double b = s_val[0];
      int p = s_idx[0];
      for (int w = 1; w < kWarps; ++w) {
        if (s_val[w] > b || (s_val[w] == b && s_idx[w] < p)) {
          b = s_val[w];
          p = s_idx[w];
        }
      }
      if (p >= n) p = k;
      s_pivot = p;
      piv[k] = p + 1;
    }
    __syncthreads();
    const int p = s_pivot;
    // 2. Swap rows k and p across the whole block (the L part too, as LAPACK's dlaswp does).
    if (p != k) {
      for (int j = tid; j < n; j += kThreads) {
        const double t = at(k, j);
        at(k, j) = at(p, j);
        at(p, j) = t;
      }
    }
    __syncthreads();
    const double akk = at(k, k);
    const int m = n - k - 1;
    if (akk != 0.0 && m > 0) {
      // 3. The multipliers.
      const double inv = 1.0 / akk;
      for (int i = k + 1 + tid; i < n; i += kThreads) at(i, k) *= inv;
      __syncthreads();
      // 4. The trailing block, a_ij -= l_ik u_kj; consecutive threads take consecutive rows.
      for (int t = tid; t < m * m; t += kThreads) {
        const int jj = t / m, ii = t - jj * m;
        at(k + 1 + ii, k + 1 + jj) -= at(k + 1 + ii, k) * at(k, k + 1 + jj);
      }
    }
    __syncthreads();
  }
}

}  // namespace

void batched_lu(double* const* A, int n, int* pivots, int batch, void* stream) {
  if (batch <= 0 || n <= 0) return;
  batched_lu_kernel<<<batch, kThreads, 0, static_cast<cudaStream_t>(stream)>>>(A, n, pivots);
  TRAJOPT_CUDA_CHECK_LAUNCH();
}

}  // namespace trajopt::gpu
