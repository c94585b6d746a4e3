#pragma once
// The Gauss-Newton KKT system of method.md section 6 in compact SBT storage:
//   [ H + gamma D   A^T      ] [ dc     ]     [ b ]
//   [ A            -delta I  ] [ lambda ] = - [ C ]
// with H = S^T (J^T J) S, b = S^T J^T r, A = dCx/dX S per frame (or S^T dCx/dX S, Galerkin),
// in the rows constraint_layout.hpp gives them, interleaved control point by
// control point and grouped four to a block (seed Figure 3). Every block is computed
// independently from the frames that touch its control points: the loop over block rows is the
// data-parallel dimension a GPU kernel mirrors.
//
// Reads: TrajectoryProblem, ProblemEvaluation (with derivatives). Writes: KktSystem.
#include <Eigen/Core>

#include "core/linalg/sbt_matrix.hpp"
#include "core/optim/problem_evaluation.hpp"
#include "core/optim/trajectory_problem.hpp"

namespace trajopt {

struct KktSystem {
  SbtMatrix K;                 // SBT(4 b), ceil(Z/4) blocks
  Eigen::VectorXd rhs;         // -[b; C] interleaved
  Eigen::VectorXd gradient;    // b = S^T J^T r, n x Z flattened (control point major)
  Eigen::VectorXd damping;     // D (Marquardt scaling), n x Z flattened
};

// Builds K and rhs; gamma scales D = diag(H) (floored), delta regularizes the multipliers.
void assemble_kkt(const TrajectoryProblem& p, const ProblemEvaluation& e, double gamma, double delta, KktSystem& out);

// Re-damps an assembled system in place: adds (gamma_new - gamma_old) D to the diagonal.
void redamp_kkt(const TrajectoryProblem& p, double gamma_old, double gamma_new, KktSystem& out);

// Sets the multiplier regularization of an assembled system in place: -delta on the diagonal of
// every multiplier row a constraint fills (the pinned ones of empty slots and padding keep -1).
void reregularize_kkt(const TrajectoryProblem& p, double delta, KktSystem& out);

// Splits a KKT solution into control-point steps (n x Z) and multipliers (nc x Z).
void split_kkt_solution(const TrajectoryProblem& p, const Eigen::VectorXd& sol, Eigen::MatrixXd& dC, Eigen::MatrixXd& lambda);

}  // namespace trajopt
