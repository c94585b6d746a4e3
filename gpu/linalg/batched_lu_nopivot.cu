// Blocked unpivoted LU, one thread block per matrix (gpu/linalg/batched_lu_nopivot.hpp).
// Per panel p (nb = min(32, n - p) columns; q = p + nb; rest = n - q), thread t holds in registers
// row p + t of the panel (v) and column q + t of the row block right of it (u):
//   eliminate  the panel's nb steps, all rows at once: at step k every row below p + k subtracts
//              its multiple of pivot row p + k, which its owner published to shared memory (two
//              buffers, one barrier a step); the panel ends as L11 \ U11 over L21
//   solve      each column of the row block: U12 = L11^-1 A12, L11 read from shared memory
//   update     A22 -= L21 U12 in global memory (the L2 holds it), each warp a 64 x 16 tile (rows
//              lane and lane + 32, 16 columns a lane), its A22 entries loaded before the products
// Shared memory: P[k * n + r] = the panel's column k (rows p ..), U[k * ldu + j] = U12 row-major.
// Why this shape (docs/performance.md, "fourth round"): Nsight Compute's source view of the
// first version (2026-12-22, H100) had the block's warps waiting at barriers while one warp
// factorized the diagonal block, and the loads' address arithmetic outnumbering the products.
#include <cuda_runtime.h>

#include <cstddef>
#include <stdexcept>
#include <string>

#include "gpu/linalg/batched_lu_nopivot.hpp"
#include "gpu/util/cuda_check.hpp"

namespace trajopt::gpu {

namespace {

constexpr int kPanel = 32;
constexpr int kTileRows = 64;  // a warp's update tile: 64 rows (2 a lane) x 16 columns
constexpr int kTileCols = 16;

// U's row stride: whole tiles of columns (the update reads 16 columns as 8 aligned pairs), plus 2.
__host__ __device__ constexpr int ld_u(int n) { return (n + kTileCols - 1) / kTileCols * kTileCols + 2; }

std::size_t shared_bytes(int n) {
  return (static_cast<std::size_t>(kPanel) * n + static_cast<std::size_t>(kPanel) * ld_u(n) + 2 * kPanel + 2) *
         sizeof(double);
}

// One warp's 64 x 16 tile of A22 -= L21 U12: rows r0 and r0 + 32 (lane's), columns q + j0 ...
// A is indexed in int: n^2 < 2^31 for n <= kLuNoPivotMaxBlock. The panel is a whole one: only the
// last panel can be narrower, and it leaves no A22 (so the products need no column predicate).
__device__ void update_tile(double* A, const double* P, const double* U, int n, int q, int ldu, int r0, int j0,
                            int cols) {
  const bool ok0 = r0 < n, ok1 = r0 + 32 < n;
  double* a = A + ((q + j0) * n + r0);
  double c0[kTileCols], c1[kTileCols];
#pragma unroll
  for (int j = 0; j < kTileCols; ++j) {
    const bool col = j0 + j < cols;
    c0[j] = ok0 && col ? a[j * n] : 0.0;
    c1[j] = ok1 && col ? a[j * n + 32] : 0.0;
  }
#pragma unroll 8
  for (int k = 0; k < kPanel; ++k) {
    const double l0 = ok0 ? P[k * n + r0] : 0.0;
    const double l1 = ok1 ? P[k * n + r0 + 32] : 0.0;
    const double2* u2 = reinterpret_cast<const double2*>(U + k * ldu + j0);
#pragma unroll
    for (int j = 0; j < kTileCols / 2; ++j) {
      const double2 u = u2[j];  // the same address for the whole warp: a broadcast
      c0[2 * j] -= l0 * u.x;
      c0[2 * j + 1] -= l0 * u.y;
      c1[2 * j] -= l1 * u.x;
      c1[2 * j + 1] -= l1 * u.y;
    }
  }
#pragma unroll
  for (int j = 0; j < kTileCols; ++j) {
    if (j0 + j < cols) {
      if (ok0) a[j * n] = c0[j];
      if (ok1) a[j * n + 32] = c1[j];
    }
  }
}

// kThreads >= n: one panel row and one row-block column a thread.
template <int kThreads>
__global__ void __launch_bounds__(kThreads) batched_lu_nopivot_kernel(double* const* __restrict__ As, int n) {
  constexpr int kWarps = kThreads / 32;
  extern __shared__ __align__(16) double smem[];  // 16: the update's double2 reads
  const int ldu = ld_u(n);
  double* P = smem;                  // kPanel * n
  double* U = P + kPanel * n;        // kPanel * ldu
  double* prow = U + kPanel * ldu;   // 2 x kPanel: the pivot rows of the elimination steps
  double* pinv = prow + 2 * kPanel;  // 2: their pivots' reciprocals
  double* A = As[blockIdx.x];
  const int t = threadIdx.x, lane = t & 31, warp = t >> 5;

  for (int p = 0; p < n; p += kPanel) {
    const int nb = min(kPanel, n - p);
    const int q = p + nb;    // first row / column after the panel
    const int rest = n - q;  // rows of L21 = columns of U12 = the order of A22
    const int cols_padded = (rest + kTileCols - 1) / kTileCols * kTileCols;
    const bool has_row = t < n - p, has_col = t < rest;
    double* arow = A + (p * n + p + t);  // &A(p + t, p)
    double* acol = A + ((q + t) * n + p);  // &A(p, q + t)
    double v[kPanel], u[kPanel];  // both loaded now: the column's latency hides behind the elimination
#pragma unroll
    for (int c = 0; c < kPanel; ++c) v[c] = has_row && c < nb ? arow[c * n] : 0.0;
#pragma unroll
    for (int k = 0; k < kPanel; ++k) u[k] = has_col ? acol[k] : 0.0;  // has_col: nb == kPanel

    // eliminate; columns past nb are zero in every row, so the steps need no column bounds
    if (t == 0) {
#pragma unroll
      for (int c = 0; c < kPanel; ++c) prow[c] = v[c];
      pinv[0] = 1.0 / v[0];
    }
    __syncthreads();
#pragma unroll
    for (int k = 0; k < kPanel; ++k) {
      if (k < nb) {
        const double* pr = prow + (k & 1) * kPanel;
        if (t > k && has_row) {
          v[k] *= pinv[k & 1];  // L(p + t, p + k); a zero pivot makes it inf or NaN, and U keeps the zero
#pragma unroll
          for (int c = k + 1; c < kPanel; ++c) v[c] -= v[k] * pr[c];
        }
        if (t == k + 1 && t < nb) {  // row p + k + 1 is final: the next step's pivot row
          double* next = prow + ((k + 1) & 1) * kPanel;
#pragma unroll
          for (int c = k + 1; c < kPanel; ++c) next[c] = v[c];
          pinv[(k + 1) & 1] = 1.0 / v[k + 1];
        }
        __syncthreads();
      }
    }
    if (has_row) {
#pragma unroll
      for (int c = 0; c < kPanel; ++c) {
        if (c < nb) {
          P[c * n + p + t] = v[c];
          arow[c * n] = v[c];
        }
      }
    }
    __syncthreads();

    // solve: U12(:, t) = L11^{-1} A12(:, t), L11 unit lower. A row block exists only right of a
    // whole panel (rest > 0 means nb == kPanel), so the steps need no bounds: with them, Nsight
    // Compute counted three predicate instructions (spilled to registers) a product.
    if (has_col) {
#pragma unroll
      for (int k = 0; k < kPanel; ++k) {
#pragma unroll
        for (int i = k + 1; i < kPanel; ++i) u[i] -= P[k * n + p + i] * u[k];
      }
#pragma unroll
      for (int k = 0; k < kPanel; ++k) {
        U[k * ldu + t] = u[k];
        acol[k] = u[k];
      }
    } else if (t < cols_padded) {  // the update's last tile reads whole tiles of columns
#pragma unroll
      for (int k = 0; k < kPanel; ++k) U[k * ldu + t] = 0.0;
    }
    __syncthreads();

    const int tile_rows = (rest + kTileRows - 1) / kTileRows;
    const int tile_cols = cols_padded / kTileCols;
    for (int tile = warp; tile < tile_rows * tile_cols; tile += kWarps) {
      update_tile(A, P, U, n, q, ldu, q + (tile % tile_rows) * kTileRows + lane, (tile / tile_rows) * kTileCols, rest);
    }
    __syncthreads();  // A22 is the next panel's input; P and U are rewritten
  }
}

template <int kThreads>
void launch(double* const* A, int n, int batch, cudaStream_t stream) {
  const std::size_t shared = shared_bytes(n);
  // Above 48 KiB a kernel must opt in to the larger shared memory (per kernel, per device: cheap to repeat).
  TRAJOPT_CUDA_CHECK(cudaFuncSetAttribute(batched_lu_nopivot_kernel<kThreads>,
                                          cudaFuncAttributeMaxDynamicSharedMemorySize, static_cast<int>(shared)));
  batched_lu_nopivot_kernel<kThreads><<<static_cast<unsigned>(batch), kThreads, shared, stream>>>(A, n);
  TRAJOPT_CUDA_CHECK_LAUNCH();
}

}  // namespace

void batched_lu_nopivot(double* const* A, int n, int batch, void* stream) {
  if (n < 1 || n > kLuNoPivotMaxBlock || batch < 0) {
    throw std::invalid_argument("batched_lu_nopivot: need 1 <= n <= " + std::to_string(kLuNoPivotMaxBlock) +
                                " and batch >= 0, got n = " + std::to_string(n) + ", batch = " + std::to_string(batch));
  }
  if (batch == 0) return;
  // Whole warps, at least one thread a row; 8 warps (2 on each of the SM's register files) allow
  // up to 255 registers a thread, 12 warps 168.
  const auto s = static_cast<cudaStream_t>(stream);
  if (n <= 128) launch<128>(A, n, batch, s);
  else if (n <= 256) launch<256>(A, n, batch, s);
  else launch<kLuNoPivotMaxBlock>(A, n, batch, s);
}

}  // namespace trajopt::gpu
