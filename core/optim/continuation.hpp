#pragma once
// Continuation on the smoothing of the force model (method.md section 6, pitfall b): the
// residuals are strongly nonlinear at the scale of a step when the contact smoothing is tight,
// so the problem is solved first with softer contacts (eps and eta scaled up) and each stage
// warm-starts the next, ending with the task's own values.
#include <functional>

#include "core/optim/solver_backend.hpp"
#include "core/optim/sqp_solver.hpp"
#include "core/optim/trajectory_problem.hpp"

namespace trajopt {

struct ContinuationOptions {
  int stages = 3;
  double factor = 2.5;   // stage s of S uses eps, eta times factor^(S-1-s)
};

struct ContinuationResult {
  SqpResult final;                     // the last stage's result (status decides the exit code)
  std::vector<SqpResult> stages;
  std::vector<double> lifts;           // root lift applied before each stage [m]
  int total_iterations = 0;
  double seconds = 0.0;
};

// The vertical offset [m] that puts configuration x in static equilibrium on its contacts under
// the model's contact parameters (0 without contacts, gravity or terrain, or when none exists
// within -5..+10 cm).
double equilibrium_lift(const DynamicsModel& model, const Eigen::VectorXd& x);

// `on_stage(s, params)` is called before each stage (for the log). The problem's contact
// parameters are restored to their final values on return.
ContinuationResult solve_with_continuation(TrajectoryProblem& problem, SolverBackend& backend, const SqpOptions& options,
                                           const ContinuationOptions& cont, const SqpCallbacks& callbacks,
                                           const std::function<void(int, const ContactParams&)>& on_stage = {});

}  // namespace trajopt
