// x <- U^{-1} L^{-1} P x for each (block, column) of a batch (gpu/linalg/batched_lu_solve.hpp).
// Per thread block: the column is copied to shared memory and permuted (LAPACK's sequential row
// swaps, by one thread), then the forward and the backward substitution run panel by panel:
//   triangle  warp 0, lane i owns row p + i of the panel and holds its panel row of the factor in
//             registers; column c's final value reaches the other lanes by a shuffle (32 steps,
//             no barrier)
//   update    every thread takes rows after the panel (before it, for U) and subtracts the
//             panel's columns times the panel's solution: coalesced reads of the factor's columns
// two barriers a panel. The factor is read once from global memory (n^2 doubles a column).
#include <cuda_runtime.h>

#include <cstddef>
#include <stdexcept>
#include <string>

#include "gpu/linalg/batched_lu_solve.hpp"
#include "gpu/util/cuda_check.hpp"

namespace trajopt::gpu {

namespace {

constexpr int kPanel = 32;  // one warp's rows
constexpr unsigned kFull = 0xffffffffu;

__global__ void batched_lu_solve_kernel(const double* const* __restrict__ factors, const int* __restrict__ pivots,
                                        double* const* __restrict__ rhs, int n, int ldb) {
  extern __shared__ double x[];  // n doubles: this block's column
  const double* __restrict__ f = factors[blockIdx.x];
  double* b = rhs[blockIdx.x] + static_cast<std::size_t>(blockIdx.y) * ldb;
  const int tid = threadIdx.x, nt = blockDim.x, lane = tid & 31, warp = tid >> 5;
  const auto at = [&](int r, int c) { return f[static_cast<std::size_t>(c) * n + r]; };

  for (int r = tid; r < n; r += nt) x[r] = b[r];
  __syncthreads();
  if (pivots != nullptr && tid == 0) {  // P x: the swaps in getrf's order
    const int* piv = pivots + static_cast<std::size_t>(blockIdx.x) * n;
    for (int k = 0; k < n; ++k) {
      const int s = piv[k] - 1;
      if (s != k) {
        const double t = x[k];
        x[k] = x[s];
        x[s] = t;
      }
    }
  }
  __syncthreads();

  // Forward: L y = P b, L unit lower.
  for (int p = 0; p < n; p += kPanel) {
    const int nb = min(kPanel, n - p);
    if (warp == 0) {
      const bool mine = lane < nb;
      double xr = mine ? x[p + lane] : 0.0;
      double row[kPanel];  // L(p + lane, p + c) for c < lane
#pragma unroll
      for (int c = 0; c < kPanel; ++c) row[c] = (mine && c < lane) ? at(p + lane, p + c) : 0.0;
#pragma unroll
      for (int c = 0; c < kPanel; ++c) {  // lane c is final once columns 0 .. c-1 are applied
        const double xc = __shfl_sync(kFull, xr, c);
        if (c < lane) xr -= row[c] * xc;
      }
      if (mine) x[p + lane] = xr;
    }
    __syncthreads();
    for (int r = p + nb + tid; r < n; r += nt) {
      double acc = 0.0;
#pragma unroll 8
      for (int c = 0; c < nb; ++c) acc += at(r, p + c) * x[p + c];
      x[r] -= acc;
    }
    __syncthreads();
  }

  // Backward: U x = y, U upper with its diagonal; panels from the last.
  for (int p = ((n - 1) / kPanel) * kPanel; p >= 0; p -= kPanel) {
    const int nb = min(kPanel, n - p);
    if (warp == 0) {
      const bool mine = lane < nb;
      double xr = mine ? x[p + lane] : 0.0;
      double row[kPanel];  // U(p + lane, p + c) for lane <= c < nb
#pragma unroll
      for (int c = 0; c < kPanel; ++c) row[c] = (mine && c >= lane && c < nb) ? at(p + lane, p + c) : 0.0;
#pragma unroll
      for (int c = kPanel - 1; c >= 0; --c) {  // lane c is final once columns nb-1 .. c+1 are applied
        if (c < nb) {                          // the same for the whole warp
          if (lane == c) xr /= row[c];
          const double xc = __shfl_sync(kFull, xr, c);
          if (lane < c) xr -= row[c] * xc;
        }
      }
      if (mine) x[p + lane] = xr;
    }
    __syncthreads();
    for (int r = tid; r < p; r += nt) {
      double acc = 0.0;
#pragma unroll 8
      for (int c = 0; c < nb; ++c) acc += at(r, p + c) * x[p + c];
      x[r] -= acc;
    }
    __syncthreads();
  }

  for (int r = tid; r < n; r += nt) b[r] = x[r];
}

}  // namespace

void batched_lu_solve(const double* const* factors, const int* pivots, double* const* rhs, int n, int m, int ldb,
                      int batch, void* stream) {
  if (n < 1 || n > kLuSolveMaxBlock || m < 0 || m > kLuSolveMaxColumns || ldb < n || batch < 0) {
    throw std::invalid_argument("batched_lu_solve: need 1 <= n <= " + std::to_string(kLuSolveMaxBlock) +
                                ", 0 <= m <= " + std::to_string(kLuSolveMaxColumns) +
                                ", ldb >= n, batch >= 0; got n = " + std::to_string(n) + ", m = " +
                                std::to_string(m) + ", ldb = " + std::to_string(ldb) + ", batch = " +
                                std::to_string(batch));
  }
  if (m == 0 || batch == 0) return;
  // One thread a row up to 256 rows (the KKT blocks are 96 to 188), whole warps.
  const int threads = n >= 256 ? 256 : ((n + 31) / 32) * 32;
  const std::size_t shared = static_cast<std::size_t>(n) * sizeof(double);
  batched_lu_solve_kernel<<<dim3(static_cast<unsigned>(batch), static_cast<unsigned>(m)), threads, shared,
                            static_cast<cudaStream_t>(stream)>>>(factors, pivots, rhs, n, ldb);
  TRAJOPT_CUDA_CHECK_LAUNCH();
}

}  // namespace trajopt::gpu
