#pragma once
// The residual half of one problem evaluation on the device (core/optim/problem_evaluation.cpp):
// X = spline(C), then from the device kinematics and dynamics of X every frame's residual r_i and
// Jacobian (d r_i / d x_i, d x_{i-1}, d x_{i-2}), the Galerkin constraints Cg, and the scalar
// summaries f = 1/2 sum |r_i|^2, the per-term values and the norms of Cg. Layouts as on the CPU
// (ProblemEvaluation): r m x F (columns 0, 1 zero), Jr [i m 3n + col m + row], Cg nc x Z.
// One thread block per frame; everything stays on the device except the scalars, which come back
// in one small copy at the end of evaluate().
//
// Plain C++ header (pimpl; streams are cudaStream_t passed as void*).
#include <memory>
#include <vector>

#include "core/optim/trajectory_problem.hpp"

namespace trajopt::gpu {

// Device batches in the layouts of KinematicsBatch / DynamicsBatch (all double, column-major).
struct DeviceKinematicsView {
  const double *R, *t, *a, *v;   // [(f K + k) 9], [(f K + k) 3], [(f n + j) 3], [(f n + j) 3]
};
struct DeviceDynamicsView {
  const double *FD, *D, *force, *penetration, *position;  // n x F, [(i 3 + s) n n], [i C + c] ...
};

class DeviceEvaluation {
 public:
  // Uploads the spline weights, the term specs and the robot constants the terms read, and
  // allocates r, Jr, Cg, X and the reduction scratch. Keeps no reference to the problem, except,
  // when it has a contact_slip term, to its contact parameters p.dynamics.contact: that term
  // reads their current smoothing at every evaluate(), as the CPU term reads the problem's (the
  // continuation changes it between solves), so the problem must then outlive this object, as
  // it outlives the CPU backend. Such a term also has its own device copy of p.dynamics (its
  // contact spheres and terrain).
  explicit DeviceEvaluation(const TrajectoryProblem& p);
  ~DeviceEvaluation();
  DeviceEvaluation(DeviceEvaluation&&) noexcept;
  DeviceEvaluation& operator=(DeviceEvaluation&&) noexcept;

  // X = spline(C) into the owned buffer (C: device, n x Z); returns the device X. evaluate()
  // reads this X.
  const double* spline(const double* C, void* stream = nullptr);
  // r, (with derivatives) Jr, Cg and the scalars from kin and dyn of the current X. Blocks until
  // the scalars are on the host; without derivatives Jr is left as it was.
  void evaluate(const DeviceKinematicsView& kin, const DeviceDynamicsView& dyn, bool derivatives,
                void* stream = nullptr);

  [[nodiscard]] double f() const;                           // 1/2 sum |r_i|^2
  [[nodiscard]] double c_inf() const;                       // max |Cg| [N, N m]
  [[nodiscard]] double c_l1() const;                        // sum |Cg|
  [[nodiscard]] const std::vector<double>& term_values() const;  // 1/2 sum |r|^2 per term
  [[nodiscard]] const double* X() const;                    // device, n x F
  [[nodiscard]] const double* r() const;                    // device, m x F
  [[nodiscard]] const double* Jr() const;                   // device, F m 3n
  [[nodiscard]] const double* Cg() const;                   // device, nc x Z
  [[nodiscard]] int m() const;                              // residual rows per frame

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace trajopt::gpu
