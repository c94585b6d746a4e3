#pragma once
// LU with partial pivoting of a batch of n x n column-major blocks, one thread block per matrix:
// the factorization of DeviceBcr's odd diagonal blocks. It writes what cublasDgetrfBatched
// writes (L unit lower and U in place, LAPACK's 1-based pivots: row k was swapped with
// pivots[k] - 1), so cublasDgetrsBatched solves with its factors. Not the default: Nsight Compute
// (caches flushed per kernel) blamed cuBLAS's row interchanges for most of the factorization,
// but in the pipeline this unblocked version measured slower than cuBLAS (H100: 12.6 against
// 8.7 ms for 126 blocks of 188; docs/performance.md). It is the base for a blocked one.
// A zero pivot leaves its column unscaled (as LAPACK's dgetf2 does); non-finite entries
// propagate. Neither is reported here: DeviceBcr's check of the factors decides.
// Plain C++ header: `stream` is a cudaStream_t.
namespace trajopt::gpu {

// A: device array of `batch` device pointers to the blocks (leading dimension n); pivots: device,
// n ints per block, block j's at pivots + j n. Asynchronous on `stream`.
void batched_lu(double* const* A, int n, int* pivots, int batch, void* stream);

}  // namespace trajopt::gpu
