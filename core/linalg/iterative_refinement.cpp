#include "core/linalg/iterative_refinement.hpp"

namespace trajopt {

RefinedSolve solve_refined(BlockCyclicReduction& bcr, const SbtMatrix& A, const Eigen::VectorXd& b,
                           const RefinementSettings& settings) {
  RefinedSolve out;
  out.x = bcr.solve(b);
  const double bn = std::max(b.norm(), 1e-300);
  Eigen::VectorXd r = b - A.multiply(out.x);
  out.relative_residual = r.norm() / bn;
  while (out.steps < settings.max_steps && out.relative_residual > settings.tolerance) {
    const Eigen::VectorXd x_new = out.x + bcr.solve(r);
    const Eigen::VectorXd r_new = b - A.multiply(x_new);
    const double res = r_new.norm() / bn;
    ++out.steps;
    if (!(res < out.relative_residual)) break;  // no more progress (or not finite)
    out.x = x_new;
    r = r_new;
    out.relative_residual = res;
  }
  return out;
}

}  // namespace trajopt
