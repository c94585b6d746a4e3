#pragma once
// The interface between the SQP driver (sqp_solver.hpp) and a backend that holds the iterate and
// does all the heavy work: evaluation, KKT assembly, BCR and the line-search trials. Only
// scalars cross it per iteration, so a GPU backend keeps everything on the device; the driver
// does not know which backend it drives.
#include <Eigen/Core>
#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "core/dynamics/contact_force.hpp"
#include "core/linalg/iterative_refinement.hpp"

namespace trajopt {

struct PointValues {
  double f = 0.0;                   // objective 1/2 sum |r|^2
  double c_inf = 0.0, c_l1 = 0.0;   // constraint norms [N, N m]
  bool finite = true;
};

struct StepInfo {
  bool ok = false;                  // the KKT solve succeeded
  std::string failure;              // why not
  double grad_dot_step = 0.0;       // b^T dc (directional derivative of f)
  double step_inf = 0.0;            // |dc|_inf
  double lambda_inf = 0.0;          // |lambda|_inf
  double lambda_l1 = 0.0;           // |lambda|_1: delta times it is the l1 bias c + A dc the step leaves
  double stationarity = 0.0;        // |b + A^T lambda|_inf of the new multipliers
  double model_decrease = 0.0;      // predicted decrease of f by the Gauss-Newton model
};

struct BackendTimings {             // cumulative seconds
  double evaluate = 0.0, assemble = 0.0, solve = 0.0, line_search = 0.0;
  double factorize = 0.0;           // the BCR factorizations alone (part of solve)
  long kkt_solves = 0;              // compute_step calls that reached the BCR solve
  long bcr_solves = 0;              // BCR solves, iterative-refinement steps included
  // The largest relative residual |b - K x| / |b| a KKT solve ended with (after refinement): how
  // accurate the steps were, which the solve counts alone cannot say (refinement also stops when
  // it makes no progress).
  double worst_kkt_residual = 0.0;

  // The sum over several backends (the solves of a weight schedule).
  BackendTimings& operator+=(const BackendTimings& o) {
    evaluate += o.evaluate;
    assemble += o.assemble;
    solve += o.solve;
    line_search += o.line_search;
    factorize += o.factorize;
    kkt_solves += o.kkt_solves;
    bcr_solves += o.bcr_solves;
    worst_kkt_residual = std::max(worst_kkt_residual, o.worst_kkt_residual);
    return *this;
  }
};

class SolverBackend {
 public:
  virtual ~SolverBackend() = default;
  [[nodiscard]] virtual std::string name() const = 0;
  virtual void set_iterate(const Eigen::MatrixXd& C) = 0;   // control points n x Z
  [[nodiscard]] virtual Eigen::MatrixXd iterate() const = 0;
  // Evaluates the current iterate with derivatives (for the next step).
  virtual PointValues evaluate() = 0;
  // Builds and solves the KKT system at the last evaluate() with damping gamma and multiplier
  // regularization delta; called again before the next evaluate(), it may reuse the assembled
  // system but solves it at the new gamma and delta.
  virtual StepInfo compute_step(double gamma, double delta) = 0;
  // Values at iterate + alpha * step (no derivatives).
  virtual PointValues trial(double alpha) = 0;
  // iterate += alpha * step.
  virtual void accept(double alpha) = 0;
  // Second-order correction (Nocedal & Wright, section 18.3): replaces the step by the solution
  // of the factorized KKT system whose constraint rows ask A dc = -(C(x + step) - A step), C at
  // the last trial, which must have been trial(1): where the full step failed only because the
  // constraints curve, the corrected step lands on their linearization at x + step. Returns the
  // corrected step's |dc|_inf, or nothing (the step unchanged) where the solve fails.
  // restore_step() brings the original back.
  virtual std::optional<double> correct_step() = 0;
  virtual void restore_step() = 0;
  // Per-term objective values at the last evaluate(), for the log.
  [[nodiscard]] virtual std::vector<std::pair<std::string, double>> term_values() const = 0;
  [[nodiscard]] virtual BackendTimings timings() const = 0;
  // The continuation changes the force model's smoothing between solves.
  virtual void set_contact_params(const ContactParams& params) = 0;
  // How far compute_step refines its KKT solve (the driver sets it before its first step).
  virtual void set_refinement(const RefinementSettings& settings) = 0;
};

}  // namespace trajopt
