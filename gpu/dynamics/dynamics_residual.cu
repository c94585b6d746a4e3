// The forward-dynamics residual FD_i and its derivatives D_{i,s} on the device, mirroring
// core/dynamics/dynamics_residual.cpp: one thread block per frame i, its scratch in shared memory, the work items
// of dynamics_frame.cuh run over the block's threads phase by phase with a barrier between phases (see there for
// what each phase computes and in which order). Frames 0 and 1 are written as zeros.
//
// Reads: DeviceModelView, X, R, t, a, v. Writes: FD, D, force, penetration, position (dynamics_residual.cuh), and
// the scratch psi.
#include <stdexcept>
#include <string>

#include "gpu/dynamics/dynamics_frame.cuh"
#include "gpu/dynamics/dynamics_residual.cuh"
#include "gpu/util/cuda_check.hpp"

namespace trajopt::gpu {

namespace {

constexpr int kThreads = 256;

// Two thread blocks an SM: the compiler fits 128 registers a thread (about 0.9 KB of spills, which the L1
// holds) instead of 252, one block an SM. Measured on an H100 (2026-12-22, docs/performance.md "sixth
// round"): the humanoid's evaluation at 1000 frames 0.72 -> 0.55 ms, a line-search trial 0.23 -> 0.16 ms;
// the arithmetic is the same.
__global__ void __launch_bounds__(kThreads, 2)
    dynamics_kernel(DeviceModelView m, const double* __restrict__ X, const double* __restrict__ Rg,
                    const double* __restrict__ tg, const double* __restrict__ ag, const double* __restrict__ vg,
                    bool derivatives, double* __restrict__ FD, double* __restrict__ D, double* __restrict__ force,
                    double* __restrict__ penetration, double* __restrict__ position, double* __restrict__ psi_all) {
  const int n = m.n, C = m.C;
  const int i = blockIdx.x;
  const int tid = threadIdx.x, nt = blockDim.x;
  const size_t nn = static_cast<size_t>(n) * n;

  if (i < 2) {  // frames 0 and 1 carry no residual: zeros, as the CPU's DynamicsBatch::resize leaves them
    for (int j = tid; j < n; j += nt) FD[static_cast<size_t>(i) * n + j] = 0.0;
    if (derivatives)
      for (size_t e = tid; e < 3 * nn; e += nt) D[static_cast<size_t>(i) * 3 * nn + e] = 0.0;
    for (int c = tid; c < C; c += nt) {
      const size_t slot = static_cast<size_t>(i) * C + c;
      penetration[slot] = 0.0;
      store3(force + 3 * slot, zero3());
      store3(position + 3 * slot, zero3());
    }
    return;
  }

  extern __shared__ double sh[];
  const FrameLayout L(m, derivatives);
  const size_t psi_stride = static_cast<size_t>(m.self_enabled ? m.num_link_pairs : 0) * 36;
  const FrameScratch f(i, sh, L, psi_all ? psi_all + static_cast<size_t>(i) * psi_stride : nullptr);

  for (int item = tid; item < load_items(m); item += nt) load_item(m, f, item, Rg, tg, ag, vg);
  __syncthreads();
  for (int item = tid; item < phase1_items(m); item += nt) phase1_item(m, f, item, derivatives, force, penetration, position);
  __syncthreads();
  for (int item = tid; item < phase2_items(m, derivatives); item += nt) phase2_item(m, f, item);
  __syncthreads();
  if (m.self_enabled) {
    for (int k = tid; k < m.K; k += nt) self_collision_link(m, f, k, derivatives);
    __syncthreads();
    if (derivatives && tid == 0) active_pairs(m, f);
    __syncthreads();
  }
  for (int level = m.max_depth - 1; level >= 0; --level) {
    for (int item = tid; item < subtree_items(m, level, derivatives); item += nt) subtree_item(m, f, level, item, derivatives);
    __syncthreads();
  }
  const double* x = X + static_cast<size_t>(i) * n;
  for (int j = tid; j < n; j += nt) FD[static_cast<size_t>(i) * n + j] = fd_entry(m, f, x, j);
  if (!derivatives) return;
  double* Di = D + static_cast<size_t>(i) * 3 * nn;
  for (size_t item = tid; item < 3 * nn; item += nt) Di[item] = d_entry(m, f, x, item);
}

}  // namespace

size_t prepare_dynamics_kernel(const DeviceModelView& m) {
  const size_t bytes = FrameLayout(m, true).bytes;
  int device = 0, optin = 0;
  TRAJOPT_CUDA_CHECK(cudaGetDevice(&device));
  TRAJOPT_CUDA_CHECK(cudaDeviceGetAttribute(&optin, cudaDevAttrMaxSharedMemoryPerBlockOptin, device));
  if (bytes > static_cast<size_t>(optin))
    throw std::runtime_error("CUDA dynamics: a frame needs " + std::to_string(bytes) + " bytes of shared memory (" +
                             std::to_string(m.K) + " links, " + std::to_string(m.n) + " coordinates, " +
                             std::to_string(m.C) + " contact spheres); this device allows " + std::to_string(optin));
  if (bytes > 48 * 1024)
    TRAJOPT_CUDA_CHECK(
        cudaFuncSetAttribute(dynamics_kernel, cudaFuncAttributeMaxDynamicSharedMemorySize, static_cast<int>(bytes)));
  return bytes;
}

void launch_dynamics(const DeviceModelView& m, const double* X, int frames, const double* R, const double* t,
                     const double* a, const double* v, bool derivatives, double* FD, double* D, double* force,
                     double* penetration, double* position, double* psi, cudaStream_t stream) {
  if (frames <= 0) return;
  const size_t shared = FrameLayout(m, derivatives).bytes;
  dynamics_kernel<<<frames, kThreads, shared, stream>>>(m, X, R, t, a, v, derivatives, FD, D, force, penetration,
                                                        position, psi);
  TRAJOPT_CUDA_CHECK_LAUNCH();
}

}  // namespace trajopt::gpu
