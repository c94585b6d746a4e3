// BCR on the KKT systems of a shipped task, not random ones: the humanoid walk's first system (at
// its initial guess, damping 1e-3, regularization 1e-9, as `trajopt bench` times it) spans entries
// from 1e-9 to 1e6. With partial-pivoting LU inside the blocks (until 2026-12-21) its refined
// solves ended at a relative residual of 6.6e-7 at the task's horizon (39 blocks of 188), and
// `trajopt bench` measured 1.7e-4, 2.7e-5 and 8.3e-3 at 400, 1000 and 10000 frames; the blocks'
// LDL^T keeps the system quasi-definite and ends at 8.0e-12 here (docs/linear-algebra.md,
// "Pivoting").
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <string>

#include "core/linalg/block_cyclic_reduction.hpp"
#include "core/linalg/iterative_refinement.hpp"
#include "core/optim/kkt_assembly.hpp"
#include "core/optim/problem_builder.hpp"
#include "core/optim/problem_evaluation.hpp"
#include "io/task_setup.hpp"
#include "test_support.hpp"

namespace trajopt {
namespace {

TEST(KktAccuracy, TheHumanoidsFirstSystemSolvesToTheRefinementTolerance) {
  const TaskSetup setup = load_task_setup(testing::source_dir() + "/configs/humanoid_walk.yaml", {}, {});
  const TrajectoryProblem p = build_problem(setup.problem_inputs());
  ProblemEvaluation e;
  evaluate_problem(p, p.C0, e, true);
  KktSystem kkt;
  assemble_kkt(p, e, 1e-3, 1e-9, kkt);
  BcrOptions bo;
  bo.min_rcond = 0.0;  // as the CPU backend: quasi-definite blocks are legitimately ill-conditioned
  BlockCyclicReduction bcr(bo);
  bcr.factorize(kkt.K);
  const RefinedSolve r = solve_refined(bcr, kkt.K, kkt.rhs);
  std::printf("humanoid_walk's first KKT system (%ld blocks of %ld): relative residual %.2e after %d refinement steps\n",
              static_cast<long>(kkt.K.num_blocks()), static_cast<long>(kkt.K.block_size()), r.relative_residual, r.steps);
  EXPECT_LT(r.relative_residual, 1e-9);
}

}  // namespace
}  // namespace trajopt
