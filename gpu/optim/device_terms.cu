// The per-frame residual kernel: one thread block per frame, the phases of device_terms.cuh
// spread over the block's threads with a barrier between them.
#include <cuda_runtime.h>

#include <stdexcept>
#include <string>

#include "gpu/optim/device_terms.cuh"
#include "gpu/util/cuda_check.hpp"

namespace trajopt::gpu {

namespace {

constexpr int kFrameThreads = 256;  // a multiple of the warp size (the term sums use shuffles)

size_t shared_bytes(const FrameKernelArgs& a) {
  return static_cast<size_t>(a.num_terms) * sizeof(DeviceTerm) +
         (static_cast<size_t>(a.scratch) + static_cast<size_t>(a.m)) * sizeof(double) +
         static_cast<size_t>(a.m) * sizeof(int);
}

__global__ void __launch_bounds__(kFrameThreads) frame_residuals_kernel(FrameKernelArgs a) {
  const int i = blockIdx.x, tid = static_cast<int>(threadIdx.x), nt = static_cast<int>(blockDim.x);
  const int m = a.m, T = a.num_terms;
  const size_t jsize = static_cast<size_t>(m) * 3 * static_cast<size_t>(a.frame.n);
  if (i < 2) {  // no residual at frames 0 and 1 (whole block returns together)
    for (int row = tid; row < m; row += nt) a.r[static_cast<size_t>(i) * m + row] = 0.0;
    for (int t = tid; t < T; t += nt) a.term_values[static_cast<size_t>(i) * T + t] = 0.0;
    if (a.derivatives)
      for (size_t e = tid; e < jsize; e += nt) a.Jr[i * jsize + e] = 0.0;
    return;
  }
  // Shared: the terms, their scratch, the frame's residual, the row -> term map. DeviceTerm holds
  // doubles, so each part stays 8-byte aligned up to the int map at the end.
  extern __shared__ double shared[];
  auto* ts = reinterpret_cast<DeviceTerm*>(shared);
  double* scratch = reinterpret_cast<double*>(ts + T);
  double* rs = scratch + a.scratch;
  int* rt = reinterpret_cast<int*>(rs + m);
  for (int t = tid; t < T; t += nt) ts[t] = a.terms[t];
  for (int row = tid; row < m; row += nt) rt[row] = a.row_term[row];
  FrameData c = a.frame;
  c.i = i;
  __syncthreads();
  frame_prework(c, ts, a.tasks, a.num_tasks, scratch, tid, nt);
  __syncthreads();
  frame_values(c, ts, rt, m, scratch, rs, tid, nt);
  __syncthreads();
  // The offset (multipliers, core/optim/multiplier_update.hpp) shifts the written residual only:
  // rs stays the term's own value, which the Jacobian phase may read.
  const double* off = a.offset ? a.offset + static_cast<size_t>(i) * m : nullptr;
  for (int row = tid; row < m; row += nt) a.r[static_cast<size_t>(i) * m + row] = rs[row] + (off ? off[row] : 0.0);
  // 1/2 |r_t|^2 per term: one warp per term, lanes over its rows, then a shuffle tree.
  const int warp = tid / 32, lane = tid % 32, warps = nt / 32;
  for (int t = warp; t < T; t += warps) {
    double acc = 0.0;
    for (int k = lane; k < ts[t].rows; k += 32) {
      const double x = rs[ts[t].row0 + k] + (off ? off[ts[t].row0 + k] : 0.0);
      acc += x * x;
    }
    for (int off = 16; off > 0; off >>= 1) acc += __shfl_down_sync(0xffffffffu, acc, off);
    if (lane == 0) a.term_values[static_cast<size_t>(i) * T + t] = 0.5 * acc;
  }
  if (a.derivatives) frame_jacobian(c, ts, rt, m, scratch, a.Jr + i * jsize, tid, nt);
}

}  // namespace

void launch_frame_residuals(const FrameKernelArgs& args, void* stream) {
  if (args.frames <= 0) return;
  const size_t bytes = shared_bytes(args);
  if (bytes > 48 * 1024) {
    int device = 0, optin = 0;
    TRAJOPT_CUDA_CHECK(cudaGetDevice(&device));
    TRAJOPT_CUDA_CHECK(cudaDeviceGetAttribute(&optin, cudaDevAttrMaxSharedMemoryPerBlockOptin, device));
    if (bytes > static_cast<size_t>(optin))
      throw std::runtime_error("device terms: " + std::to_string(bytes) + " bytes of shared memory per frame needed, the device has " +
                               std::to_string(optin));
    TRAJOPT_CUDA_CHECK(cudaFuncSetAttribute(frame_residuals_kernel, cudaFuncAttributeMaxDynamicSharedMemorySize,
                                            static_cast<int>(bytes)));
  }
  frame_residuals_kernel<<<args.frames, kFrameThreads, bytes, static_cast<cudaStream_t>(stream)>>>(args);
  TRAJOPT_CUDA_CHECK_LAUNCH();
}

}  // namespace trajopt::gpu
