#pragma once
// Blocked LU without pivoting of a batch of n x n column-major blocks, one thread block per
// matrix: the factorization of DeviceBcr's odd diagonal blocks with BcrLu::OwnNoPivot. It writes
// what cublasDgetrfBatched without pivots writes (L unit lower and U in place). Why our own:
// cuBLAS's batched getrf took about 0.6 ms a BCR level on 63 blocks of 188 (H200, 2026-12-21,
// `gpu_bcr_bench --profile`), half of the whole factorization, for 0.3 GFLOP.
// Right-looking, 32-column panels; per panel: the panel eliminated with one row a thread in
// registers (one barrier a step), the row block (U12 = L11^-1 A12) solved with one column a
// thread, then the trailing update A22 -= L21 U12 with register tiles, reading A22 from global
// memory (the L2 holds it). The kernel file has the details and what Nsight Compute showed.
// A zero pivot propagates as inf or NaN and leaves the zero on U's diagonal: DeviceBcr's check of
// the factors reports it. Plain C++ header: `stream` is a cudaStream_t.
namespace trajopt::gpu {

// The largest block the kernel takes: its panel and row block (about 64 n doubles) must fit the shared
// memory of one SM (227 KiB on H100 / H200); DeviceBcr uses cuBLAS above it.
inline constexpr int kLuNoPivotMaxBlock = 384;

// A: device array of `batch` device pointers to the blocks (leading dimension n), factorized in
// place. Asynchronous on `stream`. Throws std::invalid_argument unless 1 <= n <= kLuNoPivotMaxBlock
// and batch >= 0, std::runtime_error (from the CUDA check) where the card's shared memory is smaller.
void batched_lu_nopivot(double* const* A, int n, int batch, void* stream);

}  // namespace trajopt::gpu
