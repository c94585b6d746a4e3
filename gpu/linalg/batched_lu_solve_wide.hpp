#pragma once
// Solves with a batch of unpivoted LU factors for many right-hand-side columns, one thread block
// per (block, tile of 32 columns): DeviceBcr's factorization-time solves A_d^{-1} [L | L^T]
// (2B columns) with BcrSolve::LuKernel on the levels with few blocks (BcrWide::Auto), where
// cuBLAS's batched trsm takes about 0.28 ms a level whatever the batch; on the levels with many
// it loses to cuBLAS (H100, 2026-12-22, docs/performance.md "fourth round"). The factors
// are what getrf without pivots writes (L unit lower and U in place, column-major, leading
// dimension n). Per tile, the right-hand sides live in shared memory; per 32-row panel of the
// factor, its columns are staged in shared memory, one warp solves the panel's triangle (a lane
// a column, in registers) and all warps update the other rows. Plain C++ header: `stream` is a
// cudaStream_t.
namespace trajopt::gpu {

// The largest block the kernel takes (its tile of right-hand sides and a panel of the factor,
// about 65 n doubles, in one SM's shared memory); DeviceBcr uses cuBLAS above it.
inline constexpr int kLuSolveWideMaxBlock = 384;

// factors: device array of `batch` device pointers to the n x n unpivoted factors; rhs: device
// array of `batch` device pointers to n x m column-major right-hand sides (leading dimension
// ldb >= n), overwritten with U^{-1} L^{-1} rhs. Asynchronous on `stream`.
// Throws std::invalid_argument unless 1 <= n <= kLuSolveWideMaxBlock, m >= 0, ldb >= n, batch >= 0.
void batched_lu_solve_wide(const double* const* factors, double* const* rhs, int n, int m, int ldb, int batch,
                           void* stream);

}  // namespace trajopt::gpu
