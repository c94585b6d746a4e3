#pragma once
// Stage 1 on the device (mirrors core/kinematics/forward_kinematics.cpp): world pose of every link and the world
// twist (a_j, v_j) of every coordinate, for every frame.
//
// Reads: DeviceModelView, X (device, n x F column-major).
// Writes (device, the layouts of KinematicsBatch): R[(f*K+k)*9 + col*3 + row], t[(f*K+k)*3 + r],
// a[(f*n+j)*3 + r], v[(f*n+j)*3 + r].
#include <cuda_runtime_api.h>

#include "gpu/model/device_model.hpp"

namespace trajopt::gpu {

// One thread block per frame; inside, the links of one depth level at a time, in parallel. Asynchronous on stream.
void launch_forward_kinematics(const DeviceModelView& m, const double* X, int frames, double* R, double* t, double* a,
                               double* v, cudaStream_t stream);

}  // namespace trajopt::gpu
