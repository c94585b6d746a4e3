// X <- U^{-1} L^{-1} X for each (block, tile of 32 columns) of a batch (gpu/linalg/batched_lu_solve_wide.hpp).
// Shared memory of a thread block:
//   Xs[r * kLdX + j]  the tile: row r, column j0 + j (odd stride: a warp's 32 rows of one column
//                     fall into distinct bank pairs half a warp at a time)
//   Ps[r * kLdP + k]  the factor's panel being applied: F(r, p + k) for the rows the step needs, zero
//                     for the columns past a last, partial panel (row-major: a row's 32 entries sit at
//                     constant offsets from one address, and the update needs no predicates)
// Forward (L, unit lower) panel by panel from the first, backward (U) from the last; per panel,
// each phase ended by a barrier:
//   stage     all warps copy the panel's columns (the rows from the panel on, for L; the rows up
//             to its end, for U) into Ps, up to 48 loads a lane in flight
//   triangle  warp 0, lane j column j: the panel's rows of the tile solved in registers,
//             right-looking (one step's updates are independent), the factor read from Ps
//   update    every warp a share of the other rows: row r -= F(r, panel) X(panel, :), lane j
//             column j, the panel's solution in registers, F(r, panel) a broadcast from Ps
// Measured (Nsight Compute, H100, 2026-12-22): with the panel column-major (Ps[k * n + r]) and a
// predicate a column, the update's loop took about 490 instructions a row (predicate spills, the
// stride reloaded from constant memory) for its 32 products, 86% of the kernel's instructions.
#include <cuda_runtime.h>

#include <cstddef>
#include <stdexcept>
#include <string>

#include "gpu/linalg/batched_lu_solve_wide.hpp"
#include "gpu/util/cuda_check.hpp"

namespace trajopt::gpu {

namespace {

constexpr int kPanel = 32;  // rows of a panel = columns of a tile = lanes of a warp
constexpr int kLdX = kPanel + 1;
constexpr int kLdP = kPanel + 1;  // odd stride: the stage's stores of 32 rows fall into distinct bank pairs
constexpr int kThreads = 256;
constexpr int kWarps = kThreads / 32;
constexpr int kChunks = (kLuSolveWideMaxBlock + 31) / 32;  // 32-row chunks of a column at most

std::size_t shared_bytes(int n) { return static_cast<std::size_t>(kLdX + kLdP) * n * sizeof(double); }

// Ps[r * kLdP + k] = F(r, p + k) for k < nb (zero for k >= nb) and rows r0 <= r < r1: warp w takes columns w, w + 8, ...,
// all four columns' loads issued before any store (a load may not pass a store to shared memory
// in program order, so column by column would pay the memory latency four times).
__device__ void stage_panel(const double* __restrict__ F, double* Ps, int n, int p, int nb, int r0, int r1, int lane,
                            int warp) {
  constexpr int kCols = kPanel / kWarps;
  double v[kCols][kChunks];
#pragma unroll
  for (int c = 0; c < kCols; ++c) {
    const int k = warp + c * kWarps;
    const double* col = F + ((p + k) * n);  // int offsets: n^2 < 2^31
#pragma unroll
    for (int i = 0; i < kChunks; ++i) {
      const int r = r0 + lane + 32 * i;
      v[c][i] = k < nb && r < r1 ? __ldg(col + r) : 0.0;
    }
  }
#pragma unroll
  for (int c = 0; c < kCols; ++c) {
    const int k = warp + c * kWarps;
#pragma unroll
    for (int i = 0; i < kChunks; ++i) {
      const int r = r0 + lane + 32 * i;
      if (r < r1) Ps[r * kLdP + k] = v[c][i];  // v is zero for k >= nb
    }
  }
}

// Warp 0: the panel's rows p .. p+nb-1 of column `lane` of the tile, L y = x (unit lower).
__device__ void forward_triangle(const double* Ps, double* Xs, int n, int p, int nb, int lane) {
  double x[kPanel];
#pragma unroll
  for (int i = 0; i < kPanel; ++i) x[i] = i < nb ? Xs[(p + i) * kLdX + lane] : 0.0;
#pragma unroll
  for (int k = 0; k < kPanel; ++k) {
#pragma unroll
    for (int i = k + 1; i < kPanel; ++i) {
      if (i < nb) x[i] -= Ps[(p + i) * kLdP + k] * x[k];
    }
  }
#pragma unroll
  for (int i = 0; i < kPanel; ++i) {
    if (i < nb) Xs[(p + i) * kLdX + lane] = x[i];
  }
}

// Warp 0: U x = y on the panel's rows, U upper with its diagonal (the pivots' reciprocals first,
// all at once, so that the 32 dependent steps multiply instead of divide).
__device__ void backward_triangle(const double* Ps, double* Xs, int n, int p, int nb, int lane) {
  double x[kPanel], d[kPanel];
#pragma unroll
  for (int i = 0; i < kPanel; ++i) {
    x[i] = i < nb ? Xs[(p + i) * kLdX + lane] : 0.0;
    d[i] = i < nb ? 1.0 / Ps[(p + i) * kLdP + i] : 1.0;
  }
#pragma unroll
  for (int k = kPanel - 1; k >= 0; --k) {
    if (k < nb) {
      x[k] *= d[k];
#pragma unroll
      for (int i = 0; i < k; ++i) x[i] -= Ps[(p + i) * kLdP + k] * x[k];
    }
  }
#pragma unroll
  for (int i = 0; i < kPanel; ++i) {
    if (i < nb) Xs[(p + i) * kLdX + lane] = x[i];
  }
}

// Rows r0 <= r < r1 (warp-strided) of the tile -= F(r, p ..) X(p .., :), lane j column j.
__device__ void update_rows(const double* Ps, double* Xs, int n, int p, int nb, int r0, int r1, int lane, int warp) {
  double xp[kPanel];
#pragma unroll
  for (int k = 0; k < kPanel; ++k) xp[k] = k < nb ? Xs[(p + k) * kLdX + lane] : 0.0;
  for (int r = r0 + warp; r < r1; r += kWarps) {
    const double* pr = Ps + r * kLdP;  // F(r, p ..), zero past nb
    double s[4] = {0.0, 0.0, 0.0, 0.0};
#pragma unroll
    for (int k = 0; k < kPanel; ++k) s[k % 4] += pr[k] * xp[k];
    Xs[r * kLdX + lane] -= (s[0] + s[1]) + (s[2] + s[3]);
  }
}

__global__ void __launch_bounds__(kThreads) batched_lu_solve_wide_kernel(const double* const* __restrict__ factors,
                                                                         double* const* __restrict__ rhs, int n, int m,
                                                                         int ldb) {
  extern __shared__ double smem[];
  double* Xs = smem;             // n x kLdX
  double* Ps = smem + n * kLdX;  // n x kLdP
  const double* F = factors[blockIdx.x];
  const int j0 = static_cast<int>(blockIdx.y) * kPanel;
  const int mt = min(kPanel, m - j0);  // columns of this tile
  double* X = rhs[blockIdx.x] + static_cast<std::size_t>(j0) * ldb;
  const int tid = threadIdx.x, lane = tid & 31, warp = tid >> 5;

  for (int j = warp; j < kPanel; j += kWarps) {  // the tile, columns past mt zero
    double v[kChunks];
#pragma unroll
    for (int i = 0; i < kChunks; ++i) {
      const int r = lane + 32 * i;
      v[i] = j < mt && r < n ? X[static_cast<std::size_t>(j) * ldb + r] : 0.0;
    }
#pragma unroll
    for (int i = 0; i < kChunks; ++i) {
      const int r = lane + 32 * i;
      if (r < n) Xs[r * kLdX + j] = v[i];
    }
  }

  for (int p = 0; p < n; p += kPanel) {  // forward: L y = x
    const int nb = min(kPanel, n - p);
    stage_panel(F, Ps, n, p, nb, p, n, lane, warp);
    __syncthreads();
    if (warp == 0) forward_triangle(Ps, Xs, n, p, nb, lane);
    __syncthreads();
    update_rows(Ps, Xs, n, p, nb, p + nb, n, lane, warp);
    __syncthreads();
  }
  for (int p = ((n - 1) / kPanel) * kPanel; p >= 0; p -= kPanel) {  // backward: U x = y
    const int nb = min(kPanel, n - p);
    stage_panel(F, Ps, n, p, nb, 0, p + nb, lane, warp);
    __syncthreads();
    if (warp == 0) backward_triangle(Ps, Xs, n, p, nb, lane);
    __syncthreads();
    update_rows(Ps, Xs, n, p, nb, 0, p, lane, warp);
    __syncthreads();
  }

  for (int j = warp; j < mt; j += kWarps) {
    for (int r = lane; r < n; r += 32) X[static_cast<std::size_t>(j) * ldb + r] = Xs[r * kLdX + j];
  }
}

}  // namespace

void batched_lu_solve_wide(const double* const* factors, double* const* rhs, int n, int m, int ldb, int batch,
                           void* stream) {
  if (n < 1 || n > kLuSolveWideMaxBlock || m < 0 || ldb < n || batch < 0) {
    throw std::invalid_argument("batched_lu_solve_wide: need 1 <= n <= " + std::to_string(kLuSolveWideMaxBlock) +
                                ", m >= 0, ldb >= n, batch >= 0; got n = " + std::to_string(n) + ", m = " +
                                std::to_string(m) + ", ldb = " + std::to_string(ldb) + ", batch = " +
                                std::to_string(batch));
  }
  if (m == 0 || batch == 0) return;
  const std::size_t shared = shared_bytes(n);
  // Above 48 KiB a kernel must opt in to the larger shared memory (per kernel, per device: cheap to repeat).
  TRAJOPT_CUDA_CHECK(cudaFuncSetAttribute(batched_lu_solve_wide_kernel, cudaFuncAttributeMaxDynamicSharedMemorySize,
                                          static_cast<int>(shared)));
  const dim3 grid(static_cast<unsigned>(batch), static_cast<unsigned>((m + kPanel - 1) / kPanel));
  batched_lu_solve_wide_kernel<<<grid, kThreads, shared, static_cast<cudaStream_t>(stream)>>>(factors, rhs, n, m, ldb);
  TRAJOPT_CUDA_CHECK_LAUNCH();
}

}  // namespace trajopt::gpu
