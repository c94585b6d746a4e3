// x <- U^{-1} L^{-1} P x for each (block, column) of a batch (gpu/linalg/batched_lu_solve.hpp).
// Per thread block: the column is copied to shared memory and permuted (LAPACK's sequential row
// swaps, by one thread), then the forward and the backward substitution run panel by panel:
//   triangle  warp 0, lane i owns row p + i of the panel and holds its panel row of the factor in
//             registers (with U, the reciprocal of its pivot); column c's final value reaches the
//             other lanes by a shuffle (32 steps, no barrier)
//   update    every thread takes rows after the panel (before it, for U) and subtracts the
//             panel's columns times the panel's solution: coalesced reads of the factor's
//             columns, all 32 of a row issued together
// two barriers a panel. Warp 0 loads the next panel's rows before its share of the update, and
// for n <= 192 (one row a thread) every thread loads its part of the next panel's update right
// after the current one, so that the loads fly during the next triangle. Measured (H100,
// 2026-12-22, docs/performance.md "fourth round"): issuing a row's 32 loads together took a
// launch from 83 to 34.5 us, the early loads to 33.8; what bounds it now is the triangle (the
// other warps wait at the barrier). The factor is read once from global memory (n^2 doubles a column).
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

// A factor of order n, column-major. Offsets in int: n^2 < 2^31 for n <= kLuSolveMaxBlock, and
// 32-bit offsets from a per-panel base keep the address arithmetic to one multiply-add a load
// (size_t products cost about ten instructions each, 2026-12-22's Nsight source view).
struct Factor {
  const double* __restrict__ f;
  int n;
  // &F(r, c), for loads through the read-only path (the factor does not change during a solve)
  __device__ const double* at(int r, int c) const { return f + (c * n + r); }
};

// Lane's row of the panel at p in L (columns before the diagonal), zero elsewhere.
__device__ void load_lower_row(const Factor& F, int p, int lane, double (&row)[kPanel]) {
  const int nb = min(kPanel, F.n - p);
  const double* base = F.at(p + lane, p);
#pragma unroll
  for (int c = 0; c < kPanel; ++c) row[c] = (lane < nb && c < lane) ? __ldg(base + c * F.n) : 0.0;
}

// Lane's row of the panel at p in U (columns after the diagonal) and its pivot's reciprocal.
__device__ void load_upper_row(const Factor& F, int p, int lane, double (&row)[kPanel], double& pivot_inv) {
  const int nb = min(kPanel, F.n - p);
  const double* base = F.at(p + lane, p);
#pragma unroll
  for (int c = 0; c < kPanel; ++c) row[c] = (lane < nb && c > lane && c < nb) ? __ldg(base + c * F.n) : 0.0;
  pivot_inv = lane < nb ? 1.0 / __ldg(base + lane * F.n) : 1.0;
}

// F(r, p + c) for the panel's columns c < nb, zero past them: a row's part of a panel update.
__device__ void load_panel_row(const Factor& F, int p, int nb, int r, double (&a)[kPanel]) {
  const double* base = F.at(r, p);
  if (nb == kPanel) {
#pragma unroll
    for (int c = 0; c < kPanel; ++c) a[c] = __ldg(base + c * F.n);
  } else {
#pragma unroll
    for (int c = 0; c < kPanel; ++c) a[c] = c < nb ? __ldg(base + c * F.n) : 0.0;
  }
}

// x[r] -= sum over the panel's columns c < nb of a[c] x[p + c] (a[c] = 0 from nb on).
__device__ void subtract_row(const double (&a)[kPanel], const double* x, int p, int nb, double& xr) {
  double s[4] = {0.0, 0.0, 0.0, 0.0};  // four partial sums: a chain of 8 products, not 32
#pragma unroll
  for (int c = 0; c < kPanel; ++c) s[c % 4] += a[c] * x[p + min(c, nb - 1)];
  xr -= (s[0] + s[1]) + (s[2] + s[3]);
}

// x[r] -= sum over the panel's columns c of F(r, p + c) x[p + c]. The 32 loads are issued before
// the products (a load next to its product exposed the memory latency 32 times a panel).
__device__ void subtract_panel(const Factor& F, const double* x, int p, int nb, int r, double& xr) {
  double a[kPanel];
  load_panel_row(F, p, nb, r, a);
  subtract_row(a, x, p, nb, xr);
}

// kOwnRows: n <= kOwnRowsMax and at least n threads, one row a thread (a separate instantiation,
// so that the general case does not pay the early loads' registers), two blocks an SM (up to 170
// registers a thread).
constexpr int kOwnRowsMax = 192;
template <bool kOwnRows>
__global__ void __launch_bounds__(kOwnRows ? kOwnRowsMax : 256, kOwnRows ? 2 : 1)
    batched_lu_solve_kernel(const double* const* __restrict__ factors, const int* __restrict__ pivots,
                            double* const* __restrict__ rhs, int n, int ldb) {
  extern __shared__ double x[];  // n doubles: this block's column
  const Factor F{factors[blockIdx.x], n};
  double* b = rhs[blockIdx.x] + static_cast<std::size_t>(blockIdx.y) * ldb;
  const int tid = threadIdx.x, nt = blockDim.x, lane = tid & 31, warp = tid >> 5;
  double row[kPanel];  // warp 0: lane's row of the current panel
  double pivot_inv = 1.0;
  if (warp == 0) load_lower_row(F, 0, lane, row);
  // kOwnRows: thread tid updates row tid and loads its part of the next panel's update right after
  // the current one.
  const int last = ((n - 1) / kPanel) * kPanel;  // the last panel, the backward sweep's first
  double a[kPanel];
  if (kOwnRows && tid >= min(kPanel, n) && tid < n) load_panel_row(F, 0, min(kPanel, n), tid, a);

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
      double xr = lane < nb ? x[p + lane] : 0.0;
#pragma unroll
      for (int c = 0; c < kPanel; ++c) {  // lane c is final once columns 0 .. c-1 are applied
        const double xc = __shfl_sync(kFull, xr, c);
        if (c < lane) xr -= row[c] * xc;
      }
      if (lane < nb) x[p + lane] = xr;
    }
    __syncthreads();
    if (warp == 0) {  // the next panel's rows (the first of U after the last of L)
      if (p + kPanel < n) load_lower_row(F, p + kPanel, lane, row);
      else load_upper_row(F, last, lane, row, pivot_inv);
    }
    if constexpr (kOwnRows) {  // row tid: this panel's factor entries were loaded a panel ago
      if (tid >= p + nb && tid < n) subtract_row(a, x, p, nb, x[tid]);
      const int pn = p + kPanel;  // the next panel's (forward) or the last panel's (backward)
      if (pn < n) {
        if (tid >= pn + min(kPanel, n - pn) && tid < n) load_panel_row(F, pn, min(kPanel, n - pn), tid, a);
      } else if (tid < last) {
        load_panel_row(F, last, n - last, tid, a);
      }
    } else {
      for (int r = p + nb + tid; r < n; r += nt) subtract_panel(F, x, p, nb, r, x[r]);
    }
    __syncthreads();
  }

  // Backward: U x = y, U upper with its diagonal; panels from the last.
  for (int p = last; p >= 0; p -= kPanel) {
    const int nb = min(kPanel, n - p);
    if (warp == 0) {
      double xr = lane < nb ? x[p + lane] : 0.0;
#pragma unroll
      for (int c = kPanel - 1; c >= 0; --c) {  // lane c is final once columns nb-1 .. c+1 are applied
        if (c < nb) {                          // the same for the whole warp
          if (lane == c) xr *= pivot_inv;
          const double xc = __shfl_sync(kFull, xr, c);
          if (lane < c) xr -= row[c] * xc;
        }
      }
      if (lane < nb) x[p + lane] = xr;
    }
    __syncthreads();
    if (warp == 0 && p > 0) load_upper_row(F, p - kPanel, lane, row, pivot_inv);
    if constexpr (kOwnRows) {
      if (tid < p) subtract_row(a, x, p, nb, x[tid]);
      if (tid < p - kPanel) load_panel_row(F, p - kPanel, kPanel, tid, a);
    } else {
      for (int r = tid; r < p; r += nt) subtract_panel(F, x, p, nb, r, x[r]);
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
  const dim3 grid(static_cast<unsigned>(batch), static_cast<unsigned>(m));
  const auto s = static_cast<cudaStream_t>(stream);
  if (n <= kOwnRowsMax) batched_lu_solve_kernel<true><<<grid, threads, shared, s>>>(factors, pivots, rhs, n, ldb);
  else batched_lu_solve_kernel<false><<<grid, threads, shared, s>>>(factors, pivots, rhs, n, ldb);
  TRAJOPT_CUDA_CHECK_LAUNCH();
}

}  // namespace trajopt::gpu
