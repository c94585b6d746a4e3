// Forward kinematics on the device, mirroring core/kinematics/forward_kinematics.cpp: one thread block per frame;
// the items of forward_kinematics_frame.cuh: the root first, then one depth level of the tree at a time (the links
// of a level are independent: each needs only its parent's pose), poses kept in shared memory.
//
// Reads: DeviceModelView, X (n x F). Writes: R, t per (frame, link) and a, v per (frame, coordinate), in the
// layouts of forward_kinematics.cuh.
#include "gpu/kinematics/forward_kinematics.cuh"
#include "gpu/kinematics/forward_kinematics_frame.cuh"
#include "gpu/util/cuda_check.hpp"

namespace trajopt::gpu {

namespace {

constexpr int kThreads = 32;

__global__ void forward_kinematics_kernel(DeviceModelView m, const double* __restrict__ X, double* __restrict__ Rout,
                                          double* __restrict__ tout, double* __restrict__ aout,
                                          double* __restrict__ vout) {
  extern __shared__ double sh[];
  const int K = m.K, n = m.n;
  double* Rs = sh;          // [9K]
  double* ts = sh + 9 * K;  // [3K]
  const int f = blockIdx.x;
  const double* x = X + static_cast<size_t>(f) * n;
  double* a = aout + static_cast<size_t>(f) * n * 3;
  double* v = vout + static_cast<size_t>(f) * n * 3;

  if (threadIdx.x == 0) fk_root(m, x, Rs, ts, a, v);
  __syncthreads();
  for (int d = 1; d <= m.max_depth; ++d) {
    for (int q = m.level_begin[d] + threadIdx.x; q < m.level_begin[d + 1]; q += blockDim.x)
      fk_link(m, x, m.level_links[q], Rs, ts, a, v);
    __syncthreads();
  }

  double* R = Rout + static_cast<size_t>(f) * K * 9;
  double* t = tout + static_cast<size_t>(f) * K * 3;
  for (int e = threadIdx.x; e < 9 * K; e += blockDim.x) R[e] = Rs[e];
  for (int e = threadIdx.x; e < 3 * K; e += blockDim.x) t[e] = ts[e];
}

}  // namespace

void launch_forward_kinematics(const DeviceModelView& m, const double* X, int frames, double* R, double* t, double* a,
                               double* v, cudaStream_t stream) {
  if (frames <= 0) return;
  const size_t shared = static_cast<size_t>(12 * m.K) * sizeof(double);
  forward_kinematics_kernel<<<frames, kThreads, shared, stream>>>(m, X, R, t, a, v);
  TRAJOPT_CUDA_CHECK_LAUNCH();
}

}  // namespace trajopt::gpu
