#pragma once
// Solves with a batch of LU factors for a few right-hand-side columns, one thread block per
// (block, column): DeviceBcr's solve levels (BcrSolve::LuKernel). The factors are what getrf
// writes (L unit lower and U in place, column-major, leading dimension n), with LAPACK's 1-based
// pivots or none. cuBLAS's trsm/getrs batched, which this replaces there, run a general blocked
// algorithm whose launches dominated the solves (about 0.1 ms each on 30 to 60 blocks of 188,
// docs/performance.md); one column of one block is a triangular solve by a single thread block:
// 32-row panels solved by one warp with shuffles, each panel's update of the rows after it
// (before it, for U) by all the block's threads, the right-hand side in shared memory.
// Plain C++ header: `stream` is a cudaStream_t.
namespace trajopt::gpu {

// The largest block size and column count batched_lu_solve takes (the right-hand side column
// lives in shared memory; more columns are a level-3 solve, cuBLAS's job).
inline constexpr int kLuSolveMaxBlock = 4096;
inline constexpr int kLuSolveMaxColumns = 8;

// factors: device array of `batch` device pointers to the n x n factors; pivots: device, n ints
// per block (block j's at pivots + j n), or nullptr for factors without row interchanges;
// rhs: device array of `batch` device pointers to n x m column-major right-hand sides (leading
// dimension ldb >= n), overwritten with the solutions. Asynchronous on `stream`.
// Throws std::invalid_argument unless 1 <= n <= kLuSolveMaxBlock, 0 <= m <= kLuSolveMaxColumns, ldb >= n.
void batched_lu_solve(const double* const* factors, const int* pivots, double* const* rhs, int n, int m, int ldb,
                      int batch, void* stream);

}  // namespace trajopt::gpu
