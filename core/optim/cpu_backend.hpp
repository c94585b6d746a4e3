#pragma once
// The CPU backend: evaluation, assembly and BCR on the CPU's threads (OpenMP).
#include <memory>

#include "core/linalg/block_cyclic_reduction.hpp"
#include "core/optim/kkt_assembly.hpp"
#include "core/optim/problem_evaluation.hpp"
#include "core/optim/solver_backend.hpp"
#include "core/optim/trajectory_problem.hpp"

namespace trajopt {

class CpuBackend final : public SolverBackend {
 public:
  explicit CpuBackend(const TrajectoryProblem& problem);
  [[nodiscard]] std::string name() const override { return "cpu"; }
  void set_iterate(const Eigen::MatrixXd& C) override { C_ = C; }
  [[nodiscard]] Eigen::MatrixXd iterate() const override { return C_; }
  PointValues evaluate() override;
  StepInfo compute_step(double gamma, double delta) override;
  PointValues trial(double alpha) override;
  void accept(double alpha) override { C_ += alpha * dC_; }
  std::optional<double> correct_step() override;
  void restore_step() override { dC_ = uncorrected_; }
  [[nodiscard]] std::vector<std::pair<std::string, double>> term_values() const override;
  [[nodiscard]] BackendTimings timings() const override { return timings_; }
  // The problem is shared with the caller, who changes its contact parameters; nothing is cached.
  void set_contact_params(const ContactParams& /*params*/) override {}
  void set_refinement(const RefinementSettings& settings) override { refinement_ = settings; }

  // For tests and diagnostics: the last evaluation and KKT system.
  [[nodiscard]] const ProblemEvaluation& evaluation() const { return eval_; }
  [[nodiscard]] const KktSystem& kkt() const { return kkt_; }
  [[nodiscard]] const Eigen::MatrixXd& step() const { return dC_; }
  [[nodiscard]] const Eigen::MatrixXd& multipliers() const { return lambda_; }

 private:
  const TrajectoryProblem& p_;
  Eigen::MatrixXd C_, dC_, lambda_;
  Eigen::MatrixXd uncorrected_;    // the step before correct_step()
  Eigen::VectorXd Kstep_;          // K [dc; 0] of compute_step's step: its constraint rows are A dc
  ProblemEvaluation eval_, trial_eval_;
  KktSystem kkt_;
  BlockCyclicReduction bcr_;
  double assembled_gamma_ = -1.0;  // the damping and regularization K holds (-1: K is to assemble)
  double assembled_delta_ = -1.0;
  RefinementSettings refinement_;
  BackendTimings timings_;
};

}  // namespace trajopt
