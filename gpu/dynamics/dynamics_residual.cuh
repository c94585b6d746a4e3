#pragma once
// Stages 2 and 3 on the device (mirrors core/dynamics/dynamics_residual.cpp, dynamics_frame): FD_i and
// D_{i,s} = dFD_i / dx_{i-s}, s = 0, 1, 2, for the frames i = 2 .. F-1; frames 0 and 1 are written as zeros.
//
// Reads: DeviceModelView, X (n x F), the kinematics of forward_kinematics.cuh (R, t, a, v of all frames).
// Writes (device, the layouts of DynamicsBatch): FD n x F; with derivatives D[((i*3+s)*n*n) + col*n + row];
// force[(i*C+c)*3 + r], penetration[i*C+c], position[(i*C+c)*3 + r].
#include <cuda_runtime_api.h>

#include <cstddef>

#include "gpu/model/device_model.hpp"

namespace trajopt::gpu {

// Bytes of shared memory one frame's block needs; throws std::runtime_error when the current device cannot give
// that much. Call once per model before launching (it raises the kernel's shared-memory limit where needed).
size_t prepare_dynamics_kernel(const DeviceModelView& m);

// One thread block per frame: threads over links and contacts for stage 2, over (link, frame offset, twist
// column) for the 6x6 maps Phi, over coordinates for FD and over the entries of D. Asynchronous on stream.
// psi: scratch of frames * num_link_pairs * 36 doubles when self-collision is on with derivatives (else unused).
void launch_dynamics(const DeviceModelView& m, const double* X, int frames, const double* R, const double* t,
                     const double* a, const double* v, bool derivatives, double* FD, double* D, double* force,
                     double* penetration, double* position, double* psi, cudaStream_t stream);

}  // namespace trajopt::gpu
