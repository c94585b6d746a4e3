#pragma once
// The Gauss-Newton SQP loop (method.md section 6, the paper's Algorithm 1): at each iteration a
// KKT step from the backend, Levenberg-Marquardt damping, and a backtracking line search on the
// l1 merit phi = f + mu |C|_1, which acts on the whole step (the linearized constraints, not the
// damping, set the step's length: pitfall (c) of method.md). Stops on constraint violation,
// stationarity and relative decrease, on the iteration limit, on a stalled line search, or when
// asked to (Ctrl-C); always keeps the best iterate.
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "core/optim/solver_backend.hpp"

namespace trajopt {

struct SqpOptions {
  int max_iterations = 100;
  double tol_constraint = 1e-3;         // |C|_inf / (m g)
  double tol_stationarity = 1e-6;       // |b + A^T lambda|_inf / (1 + f)
  double tol_relative_decrease = 1e-8;  // |f_k - f_{k+1}| / (1 + f_k)
  double initial_damping = 1e-3;
  double min_damping = 1e-12, max_damping = 1e10;
  double delta = 1e-9;                  // multiplier regularization, at most (shrunk for large multipliers)
  double min_delta = 1e-15;             // ... and at least
  RefinementSettings refinement;        // of each KKT solve (core/linalg/iterative_refinement.hpp)
  double armijo = 1e-4;
  double min_step = 1e-4;               // smallest line-search fraction tried
  double body_weight = 1.0;             // m g [N], scales the constraint tolerance
  int nonmonotone_memory = 1;           // merits the line search may compare against (constrained problems)
  // Where the full step is rejected and leaves more constraint violation than it started from,
  // try it once more corrected for the constraints' curvature (SolverBackend::correct_step).
  bool second_order_correction = true;
};

struct IterationRecord {
  int iteration = 0;
  double f = 0.0, c_inf = 0.0, merit = 0.0;
  double step_inf = 0.0, alpha = 0.0, damping = 0.0, stationarity = 0.0;
  double ratio = 0.0;                   // actual over predicted decrease of the merit
  // The merit's decrease for the accepted alpha, by part, actual and as the model predicted it
  // (ratio = (objective + constraints actual) / (objective + constraints model)): objective f, and
  // constraints mu |C|_1 at the step's mu. Says which part of the model the step missed.
  double objective_actual = 0.0, objective_model = 0.0;
  double constraints_actual = 0.0, constraints_model = 0.0;
  double seconds = 0.0;                 // wall time of the iteration
  int line_search_trials = 0;
  bool corrected = false;               // the accepted step is the full step's second-order correction
};

enum class SqpStatus { Converged, IterationLimit, Stalled, Interrupted, Failed };

struct SqpResult {
  SqpStatus status = SqpStatus::Failed;
  std::string message;                  // what converged or what stalled
  bool start_kept = false;              // no iterate improved on the start, which is handed back
  int iterations = 0;
  double f = 0.0, c_inf = 0.0;          // of the best iterate
  std::vector<IterationRecord> history;
  double seconds = 0.0;
};

struct SqpCallbacks {
  std::function<void(const IterationRecord&)> on_iteration;  // after every iteration
  std::function<void(const PointValues&)> on_start;           // the starting point, before the first step
  const std::atomic<bool>* stop = nullptr;                    // set to ask for a clean stop
};

// Runs from the backend's current iterate; on return the backend holds the best iterate.
SqpResult solve_sqp(SolverBackend& backend, const SqpOptions& options, const SqpCallbacks& callbacks = {});

const char* to_string(SqpStatus s);

}  // namespace trajopt
