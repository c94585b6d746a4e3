#pragma once
// The method of multipliers on the limit penalties (docs/optimizer.md, "Augmented objectives").
// torque_limit, joint_limit, speed_limit and slip_limit are constraints written as penalties: a residual
// r(x) = sqrt(w) g(x), g the smoothed excess beyond the limit, priced at 1/2 |r|^2. Driving g to
// zero by raising w alone makes the Gauss-Newton system ill-conditioned and the SQP stalls
// (docs/results.md). An augmented objective's residual carries an offset o instead, priced at
// 1/2 |r + o|^2, and after each solve
//     o <- (r(x*) + o) sqrt(w / w')                                 (w' the next solve's weight)
// the multiplier update lambda <- lambda + w g(x*) with o = lambda / sqrt(w). 2 o.r is then an
// exact penalty: an excess beyond the limit costs in proportion, however small. The excess has
// the sign of its side (above the upper limit +, below the lower -) and o keeps it, so a row
// that changes side (crosses the whole admissible range) would be pulled the wrong way: that is
// why only the limit terms may be augmented (contact_slip's tangential velocity turns freely and
// was driven faster by its multipliers: measured in docs/results.md; slip_limit prices the same
// sliding as an excess that is never negative). Where the worst excess of
// an objective falls by less than kStallFactor in a round its weight rises tenfold (the usual
// penalty update of augmented-Lagrangian methods), the offsets rescaled to keep the multipliers.
//
// Reads: the problem, its evaluation at a solve's result, the task's objectives. Writes: the
// next solve's residual offset (m x F) and, where the excess stalls, the objectives' weights.
#include <Eigen/Core>
#include <vector>

#include "core/optim/problem_evaluation.hpp"
#include "core/optim/trajectory_problem.hpp"
#include "core/task/task.hpp"

namespace trajopt {

// The objective types that may be augmented.
[[nodiscard]] bool augmentable(const std::string& type);

// The solves after the weight schedule that update multipliers: task.solver.augmented_rounds
// when an objective is augmented, else 0.
[[nodiscard]] int augmented_rounds(const Task& task);

// Per task objective: the worst |g| over its term's rows and frames at the evaluation (the
// residual without its offset, over sqrt(w)), in the term's units; -1 for objectives that are not
// augmented or have no term.
[[nodiscard]] std::vector<double> augmented_excess(const TrajectoryProblem& p, const ProblemEvaluation& e, const Task& task);

// A round's worst excess must fall below kStallFactor times the last round's, or the weight rises.
constexpr double kStallFactor = 0.25;
constexpr double kWeightRaise = 10.0;

// Multiplies by kWeightRaise the weight of each augmented objective whose excess `now` is above
// kStallFactor x `before` (both from augmented_excess; `before` empty: the first round, no
// change). Returns the number raised.
int raise_stalled_weights(Task& task, const std::vector<double>& now, const std::vector<double>& before);

// Rounds end early once every augmented objective's worst excess is below this, in the term's
// own units (N m or N, rad or m, rad/s or m/s): the smoothed excess of a value at its limit is
// 0.69 eps (eps = 5% of the limit, 5 mrad for joint limits), so this is met only with a margin.
constexpr double kExcessTolerance = 1e-3;

// Whether every augmented objective's excess (augmented_excess) is below kExcessTolerance.
[[nodiscard]] bool excess_settled(const std::vector<double>& excess);

// How far a solve is from meeting its limits: the largest augmented excess relative to that
// objective's excess in `reference` (the first round's start), for choosing the solve to keep
// when the rounds do not settle (a later round may be worse than an earlier one).
[[nodiscard]] double excess_score(const std::vector<double>& excess, const std::vector<double>& reference);

// The residual offset of the next solve: for the rows of augmented objectives' terms, the
// evaluation's (shifted) residual scaled by sqrt(w / w_next), w the problem's weight and w_next
// the task's; zero elsewhere and where either weight is 0.
[[nodiscard]] Eigen::MatrixXd next_residual_offset(const TrajectoryProblem& p, const ProblemEvaluation& e, const Task& next);

// The problem's own residual offset (the multipliers it was solved with) rescaled to the task's
// weights, o sqrt(w / w_next) on augmented rows, zero elsewhere: the offset of a round that keeps
// the multipliers and raises the weights (after a round that made things worse). Empty (no
// multipliers) where the problem has no offset.
[[nodiscard]] Eigen::MatrixXd rescaled_residual_offset(const TrajectoryProblem& p, const Task& next);

}  // namespace trajopt
