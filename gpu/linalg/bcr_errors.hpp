#pragma once
// Host-side error reporting for DeviceBcr, kept out of the .cu so nvcc never compiles Eigen for it.
namespace trajopt::gpu::detail {

// Throws trajopt::SingularBlockError for block `block` of reduction level `level` (B the block size):
// an exactly zero pivot (non_finite = false, rcond 0) or non-finite factor entries (rcond NaN).
[[noreturn]] void throw_singular_block(int level, long block, long block_size, bool non_finite);

}  // namespace trajopt::gpu::detail
