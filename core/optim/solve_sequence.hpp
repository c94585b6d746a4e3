#pragma once
// A task's whole solve (docs/optimizer.md): the continuation on the contact smoothing in the
// first solve (continuation.hpp), then one solve per weight of the objectives' schedules
// (weight_schedule.hpp), then the multiplier rounds of augmented objectives
// (multiplier_update.hpp). Each solve after the first builds the problem with its weights and
// residual offsets and runs on a fresh backend warm-started from the last solve's frames. The
// answer is the last solve, or, with multiplier rounds, the feasible solve whose limits are met
// best (a later round can end worse than an earlier one). A round after one that did not improve
// on that best solve starts from it again, with its multipliers and raised weights; a round after
// one that changed nothing (its solve handed back its start) starts from it at its weights with
// its own multiplier update instead, and when that changes nothing too the rounds end.
//
// Reads: the task's schedules, rounds and solver settings, the problem inputs, a backend factory
// (so the sequence does not know the device). Writes: the task's scheduled and augmented weights
// (left at the last solve's), the result.
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/optim/continuation.hpp"
#include "core/optim/problem_builder.hpp"
#include "core/optim/solver_backend.hpp"
#include "core/optim/sqp_solver.hpp"
#include "core/optim/trajectory_problem.hpp"
#include "core/task/task.hpp"

namespace trajopt {

using NamedValues = std::vector<std::pair<std::string, double>>;

struct ObjectiveValue {               // a value of one of the task's objectives
  int objective = 0;                  // its index in task.objectives
  std::string type;
  double value = 0.0;
};

struct SolveSummary {                 // one solve of the sequence
  int index = 0;                      // 0-based
  bool round = false;                 // a multiplier round (else a solve of the weight schedule)
  std::vector<ObjectiveValue> weights;  // of the scheduled and augmented objectives
  bool multipliers = false;           // residual offsets applied
  int restarted_from = -1;            // a round restarted from this earlier solve (-1: from the last)
  bool at_kept_weights = false;       // ... at its weights with its own multiplier update (the last round changed nothing)
  SqpStatus status = SqpStatus::Failed;
  std::string message;                // the SQP's account of how it ended
  bool start_kept = false;            // the solve handed back its start: it changed nothing
  int iterations = 0;
  double objective = 0.0;             // sum |r|^2 at its end (2 f, as logged)
  double constraint_inf = 0.0;        // |C|_inf at its end [N]
  std::vector<ObjectiveValue> excess;  // augmented objectives' worst excess after it (their units)
};

// Makes the backend of one solve; the problem outlives it.
using BackendFactory = std::function<std::unique_ptr<SolverBackend>(const TrajectoryProblem&)>;

struct SolveSequenceEvents {          // all optional, for the log
  std::function<void(const SolveSummary&, int solves, int weight_solves)> on_solve_start;
  std::function<void(int stage, int stages, const ContactParams&)> on_stage;
  std::function<void(const SolveSummary&)> on_solve_end;
  std::function<void()> on_settled;   // every augmented excess below kExcessTolerance
  std::function<void()> on_rounds_stalled;  // two rounds in a row changed nothing: no more rounds
  std::function<void(int kept, int last)> on_keep_earlier;
};

struct SolveSequenceResult {
  std::unique_ptr<TrajectoryProblem> problem;  // the last solve's (declared first: outlives backend)
  std::unique_ptr<SolverBackend> backend;      // the last solve's
  SqpResult result;          // status, message, f, c_inf of the answer; iterations, seconds, history of every solve
  Eigen::MatrixXd X;         // the answer's frames, n x F
  NamedValues terms;         // the answer's per-term objective values (1/2 |r|^2)
  BackendTimings timings;    // over every solve
  std::vector<SolveSummary> solves;
  int weight_solves = 1;     // solves of the weight schedule (the rest are multiplier rounds)
  int kept_solve = 0;        // index of the answer in solves
};

// options.body_weight is taken from the problem. The continuation's stages apply to the first
// solve only (later ones start at the final smoothing).
SolveSequenceResult solve_sequence(Task& task, ProblemInputs inputs, const BackendFactory& make_backend,
                                   SqpOptions options, const ContinuationOptions& continuation,
                                   const SqpCallbacks& callbacks = {}, const SolveSequenceEvents& events = {});

}  // namespace trajopt
