#pragma once
// The CUDA backend: the SolverBackend of core/optim/solver_backend.hpp with everything on the
// device across iterations, the mirror of core/optim/cpu_backend.hpp stage by stage:
//   evaluate      X = spline(C) (device_spline), kinematics and dynamics (device_dynamics),
//                 residuals, Jacobians and Galerkin constraints (device_evaluation)
//   compute_step  KKT assembly or re-damping (device_kkt), block cyclic reduction (device_bcr),
//                 the step's summaries (device_kkt)
//   trial         the same evaluation without derivatives at C + alpha dC
//   correct_step  the factorized system solved again, its constraint rows from the trial
//                 (device_kkt's correction_rhs), and refined
// Only scalars cross to the host per iteration; the control points come back on iterate().
// Each backend owns a CUDA stream, so several backends (a batch of tasks) share the device
// concurrently. Plain C++ header (pimpl).
#include <memory>

#include "core/optim/solver_backend.hpp"
#include "core/optim/trajectory_problem.hpp"

namespace trajopt::gpu {

// Device memory a task needs, estimated from its sizes before anything is allocated [bytes].
std::size_t estimated_device_bytes(const TrajectoryProblem& problem);

class CudaBackend final : public SolverBackend {
 public:
  // Throws std::invalid_argument for a problem the backend cannot take and std::runtime_error
  // for CUDA errors (too little shared memory for the robot, say), before the solve starts.
  explicit CudaBackend(const TrajectoryProblem& problem, int device = 0);
  ~CudaBackend() override;
  CudaBackend(const CudaBackend&) = delete;
  CudaBackend& operator=(const CudaBackend&) = delete;

  [[nodiscard]] std::string name() const override { return "cuda"; }
  void set_iterate(const Eigen::MatrixXd& C) override;
  [[nodiscard]] Eigen::MatrixXd iterate() const override;
  PointValues evaluate() override;
  StepInfo compute_step(double gamma, double delta) override;
  PointValues trial(double alpha) override;
  void accept(double alpha) override;
  std::optional<double> correct_step() override;
  void restore_step() override;
  [[nodiscard]] std::vector<std::pair<std::string, double>> term_values() const override;
  [[nodiscard]] BackendTimings timings() const override;
  void set_contact_params(const ContactParams& params) override;
  void set_refinement(const RefinementSettings& settings) override;

  // Device memory this backend's task needs, by estimated_device_bytes [bytes].
  [[nodiscard]] std::size_t device_bytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace trajopt::gpu
