#pragma once
// The dynamics stage on the device: forward kinematics (stage 1) then FD_i and D_{i,s} (stages 2 and 3) for
// every frame, the CUDA mirror of core/kinematics/forward_kinematics.hpp + core/dynamics/dynamics_residual.hpp.
// Plain C++ (pimpl; the stream is a void* holding a cudaStream_t), so host code compiled by g++ may include it.
//
// Reads: the DynamicsModel (uploaded once by the constructor), X (device, n x F column-major).
// Writes (device buffers it owns, in the layouts of KinematicsBatch and DynamicsBatch):
//   R[(f*K+k)*9 + col*3 + row], t[(f*K+k)*3 + r], a[(f*n+j)*3 + r], v[(f*n+j)*3 + r];
//   FD n x F (columns 0, 1 zero); D[((i*3+s)*n*n) + col*n + row] (frames 0, 1 zero; written only with
//   derivatives); force[(i*C+c)*3 + r] [N], penetration[i*C+c] [m], position[(i*C+c)*3 + r] [m].
#include <memory>

#include "core/dynamics/dynamics_model.hpp"

namespace trajopt::gpu {

class DeviceDynamics {
 public:
  // Self-collision included (the model must then have been finalize()d). Throws std::invalid_argument on a model
  // it cannot take, std::runtime_error on CUDA errors (e.g. a robot too large for one block's shared memory).
  explicit DeviceDynamics(const DynamicsModel& model);
  ~DeviceDynamics();
  DeviceDynamics(DeviceDynamics&&) noexcept;
  DeviceDynamics& operator=(DeviceDynamics&&) noexcept;
  DeviceDynamics(const DeviceDynamics&) = delete;
  DeviceDynamics& operator=(const DeviceDynamics&) = delete;

  // Takes effect at the next evaluate.
  void set_contact_params(const ContactParams& p);
  // X: device pointer n x F. Runs kinematics then dynamics (frames 2..F-1) on the stream, asynchronously. Output
  // buffers grow on first use and when F grows (a reallocation synchronizes).
  void evaluate(const double* X, int frames, bool derivatives, void* stream = nullptr);

  // Device pointers, valid until the next evaluate with more frames (D: or the first with derivatives).
  [[nodiscard]] const double* R() const;
  [[nodiscard]] const double* t() const;
  [[nodiscard]] const double* a() const;
  [[nodiscard]] const double* v() const;
  [[nodiscard]] const double* FD() const;
  [[nodiscard]] const double* D() const;
  [[nodiscard]] const double* force() const;
  [[nodiscard]] const double* penetration() const;
  [[nodiscard]] const double* position() const;
  [[nodiscard]] int n() const;
  [[nodiscard]] int links() const;
  [[nodiscard]] int contacts() const;
  [[nodiscard]] int frames() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace trajopt::gpu
