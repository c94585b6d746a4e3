#pragma once
// BCR's block elimination order is fixed, so on the quasi-definite KKT systems (damped H
// against -delta I, scales 1e-9 to 1e6 apart) a solve can lose digits that pivoting across
// blocks would have kept. A few steps of iterative refinement with the same factorization,
// x += A^{-1}(b - A x), win them back at the cost of one SBT product and one solve each.
#include <Eigen/Core>

#include "core/linalg/block_cyclic_reduction.hpp"
#include "core/linalg/sbt_matrix.hpp"

namespace trajopt {

// When refinement stops: after max_steps, or once |b - A x| / |b| is below tolerance. 1e-11: most
// of the suite's KKT solves start near 1e-11 (quadruped trot: median 6.5e-12), so one solve is
// usually enough; solving every step to 1e-13 took 2.3 BCR solves a step against 1.6 there and
// gave the same motion to every printed digit (docs/optimizer.md). Both backends use these.
struct RefinementSettings {
  int max_steps = 3;
  double tolerance = 1e-11;
};

struct RefinedSolve {
  Eigen::VectorXd x;
  double relative_residual = 0.0;  // |b - A x| / |b| after refinement
  int steps = 0;
};

// bcr must hold the factorization of A.
RefinedSolve solve_refined(BlockCyclicReduction& bcr, const SbtMatrix& A, const Eigen::VectorXd& b,
                           const RefinementSettings& settings = {});

}  // namespace trajopt
