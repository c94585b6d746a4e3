// Blocked unpivoted LU, one thread block per matrix (gpu/linalg/batched_lu_nopivot.hpp).
// Shared memory per panel p (nb = min(32, n - p) columns, rows p .. n-1):
//   P[k * n + r]   = A(r, p + k)            the panel: L11 \ U11 on rows p .. p+nb-1, L21 below
//   U[j * kLdU + k] = A(p + k, p + nb + j)  the row block right of the panel: A12, then U12
// Phases, each ended by a barrier:
//   load     P and U from A
//   diag     warp 0 factorizes the nb x nb diagonal block of P (lane i owns row p + i; __syncwarp
//            between the 32 elimination steps)
//   solves   rows r >= p + nb:  L21(r, :) = A21(r, :) U11^-1  (one thread a row, in P)
//            columns j:         U12(:, j) = L11^-1 A12(:, j)  (one thread a column, in U)
//   update   A22 -= L21 U12 in global memory, each warp a 64 x 8 tile (2 rows x 8 columns a
//            lane, rows lane and lane + 32), and P, U written back to A
#include <cuda_runtime.h>

#include <cstddef>
#include <stdexcept>
#include <string>

#include "gpu/linalg/batched_lu_nopivot.hpp"
#include "gpu/util/cuda_check.hpp"

namespace trajopt::gpu {

namespace {

constexpr int kPanel = 32;
constexpr int kLdU = kPanel + 1;  // odd stride: threads of consecutive columns hit different banks
constexpr int kThreads = 256;
constexpr int kWarps = kThreads / 32;
constexpr int kTileRows = 64;     // a warp's update tile: 64 rows (2 a lane) x 8 columns
constexpr int kTileCols = 8;

std::size_t shared_bytes(int n) { return static_cast<std::size_t>(kPanel + kLdU) * n * sizeof(double); }

__global__ void __launch_bounds__(kThreads) batched_lu_nopivot_kernel(double* const* __restrict__ As, int n) {
  extern __shared__ double smem[];
  double* P = smem;                  // kPanel * n
  double* U = smem + kPanel * n;     // kLdU * n (at most n - nb columns used)
  double* A = As[blockIdx.x];
  const int tid = threadIdx.x, lane = tid & 31, warp = tid >> 5;

  for (int p = 0; p < n; p += kPanel) {
    const int nb = min(kPanel, n - p);
    const int q = p + nb;       // first row / column after the panel
    const int rows = n - q;     // of L21 and A22
    const int cols = n - q;     // of U12 and A22
    // load
    for (int t = tid; t < nb * (n - p); t += kThreads) {
      const int k = t / (n - p), r = p + t % (n - p);
      P[k * n + r] = A[static_cast<std::size_t>(p + k) * n + r];
    }
    for (int t = tid; t < cols * nb; t += kThreads) {
      const int j = t / nb, k = t % nb;
      U[j * kLdU + k] = A[static_cast<std::size_t>(q + j) * n + p + k];
    }
    __syncthreads();
    // diag: unblocked right-looking LU of the nb x nb block, rows p .. q-1 of P
    if (warp == 0) {
      const int i = lane;
      for (int k = 0; k < nb - 1; ++k) {
        if (i > k && i < nb) {
          const double l = P[k * n + p + i] / P[k * n + p + k];
          P[k * n + p + i] = l;
          for (int c = k + 1; c < nb; ++c) P[c * n + p + i] -= l * P[c * n + p + k];
        }
        __syncwarp();
      }
    }
    __syncthreads();
    // solves: rows of L21, then columns of U12
    for (int t = tid; t < rows + cols; t += kThreads) {
      if (t < rows) {
        const int r = q + t;
        for (int c = 0; c < nb; ++c) {
          double v = P[c * n + r];
          for (int k = 0; k < c; ++k) v -= P[k * n + r] * P[c * n + p + k];
          P[c * n + r] = v / P[c * n + p + c];
        }
      } else {
        double* u = U + (t - rows) * kLdU;
        for (int k = 1; k < nb; ++k) {
          double v = u[k];
          for (int i = 0; i < k; ++i) v -= P[i * n + p + k] * u[i];
          u[k] = v;
        }
      }
    }
    __syncthreads();
    // update: A22 -= L21 U12, warp tiles of 64 x 8
    const int tile_rows = (rows + kTileRows - 1) / kTileRows;
    const int tile_cols = (cols + kTileCols - 1) / kTileCols;
    for (int tile = warp; tile < tile_rows * tile_cols; tile += kWarps) {
      const int r0 = q + (tile % tile_rows) * kTileRows + lane;
      const int j0 = (tile / tile_rows) * kTileCols;  // column index into U12 (A22 column q + j)
      const bool ok0 = r0 < n, ok1 = r0 + 32 < n;
      double acc[2][kTileCols] = {};
      for (int k = 0; k < nb; ++k) {
        const double l0 = ok0 ? P[k * n + r0] : 0.0;
        const double l1 = ok1 ? P[k * n + r0 + 32] : 0.0;
#pragma unroll
        for (int j = 0; j < kTileCols; ++j) {
          const double u = j0 + j < cols ? U[(j0 + j) * kLdU + k] : 0.0;
          acc[0][j] += l0 * u;
          acc[1][j] += l1 * u;
        }
      }
#pragma unroll
      for (int j = 0; j < kTileCols; ++j) {
        if (j0 + j >= cols) break;
        if (ok0) A[static_cast<std::size_t>(q + j0 + j) * n + r0] -= acc[0][j];
        if (ok1) A[static_cast<std::size_t>(q + j0 + j) * n + r0 + 32] -= acc[1][j];
      }
    }
    // write back the panel (L11 \ U11 and L21) and U12: regions the update does not touch
    for (int t = tid; t < nb * (n - p); t += kThreads) {
      const int k = t / (n - p), r = p + t % (n - p);
      A[static_cast<std::size_t>(p + k) * n + r] = P[k * n + r];
    }
    for (int t = tid; t < cols * nb; t += kThreads) {
      const int j = t / nb, k = t % nb;
      A[static_cast<std::size_t>(q + j) * n + p + k] = U[j * kLdU + k];
    }
    __syncthreads();  // A22 and the smem buffers are the next panel's input
  }
}

}  // namespace

void batched_lu_nopivot(double* const* A, int n, int batch, void* stream) {
  if (n < 1 || n > kLuNoPivotMaxBlock || batch < 0) {
    throw std::invalid_argument("batched_lu_nopivot: need 1 <= n <= " + std::to_string(kLuNoPivotMaxBlock) +
                                " and batch >= 0, got n = " + std::to_string(n) + ", batch = " + std::to_string(batch));
  }
  if (batch == 0) return;
  const std::size_t shared = shared_bytes(n);
  // Above 48 KiB a kernel must opt in to the larger shared memory (per kernel, per device: cheap to repeat).
  TRAJOPT_CUDA_CHECK(cudaFuncSetAttribute(batched_lu_nopivot_kernel, cudaFuncAttributeMaxDynamicSharedMemorySize,
                                          static_cast<int>(shared)));
  batched_lu_nopivot_kernel<<<static_cast<unsigned>(batch), kThreads, shared, static_cast<cudaStream_t>(stream)>>>(A, n);
  TRAJOPT_CUDA_CHECK_LAUNCH();
}

}  // namespace trajopt::gpu
