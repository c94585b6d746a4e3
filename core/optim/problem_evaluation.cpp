#include "core/optim/problem_evaluation.hpp"

#include "core/util/parallel.hpp"

namespace trajopt {

void evaluate_problem(const TrajectoryProblem& p, const Eigen::MatrixXd& C, ProblemEvaluation& out, bool derivatives) {
  const int n = p.n(), F = p.num_frames(), Z = p.num_control_points(), nc = p.nc();
  out.X = p.spline.evaluate(C);
  forward_kinematics(*p.dynamics.robot, out.X, out.kin, p.threads);
  evaluate_dynamics(p.dynamics, out.X, out.kin, out.dyn, derivatives, p.threads);
  out.m = p.residual_rows();
  const int m = out.m;
  out.r.setZero(m, F);
  if (derivatives) out.Jr.assign(static_cast<size_t>(F) * static_cast<size_t>(m) * 3 * static_cast<size_t>(n), 0.0);
  const int T = static_cast<int>(p.terms.size());
  const bool shifted = p.residual_offset.size() > 0;
  std::vector<double> tv(static_cast<size_t>(F) * static_cast<size_t>(T), 0.0);
  parallel_for(F - 2, p.threads, [&](int f) {
    const int i = f + 2;
    FrameContext ctx{p.dynamics, out.X, out.kin, out.dyn, i};
    int row = 0;
    Eigen::MatrixXd scratch;
    for (int t = 0; t < T; ++t) {
      const ResidualTerm& term = *p.terms[static_cast<size_t>(t)];
      const int rows = term.rows();
      auto r = out.r.col(i).segment(row, rows);
      if (derivatives) {
        Eigen::Map<Eigen::MatrixXd> J(out.Jr.data() + static_cast<size_t>(i) * static_cast<size_t>(m) * 3 * static_cast<size_t>(n), m,
                                      3 * n);
        term.evaluate(ctx, r, J.middleRows(row, rows), true);
      } else {
        scratch.resize(rows, 3 * n);
        term.evaluate(ctx, r, scratch, false);
      }
      if (shifted) r += p.residual_offset.col(i).segment(row, rows);
      tv[static_cast<size_t>(i) * static_cast<size_t>(T) + static_cast<size_t>(t)] = 0.5 * r.squaredNorm();
      row += rows;
    }
  });
  out.term_values.assign(static_cast<size_t>(T), 0.0);
  out.f = 0.0;
  for (int i = 0; i < F; ++i)
    for (int t = 0; t < T; ++t) out.term_values[static_cast<size_t>(t)] += tv[static_cast<size_t>(i) * static_cast<size_t>(T) + static_cast<size_t>(t)];
  for (double v : out.term_values) out.f += v;

  // Constraints: per frame, C_j[slot] = FD_i[root rows] for the frames j owns; Galerkin,
  // C_j = sum_{i >= 2} S_ij FD_i[root rows].
  const int nr = p.wrench_rows();
  out.Cg.setZero(nc, Z);
  if (nc > 0) {
    for (int i = 2; i < F; ++i) {
      if (p.layout.form == ConstraintForm::PerFrame) {
        const auto fi = static_cast<size_t>(i);
        out.Cg.col(p.layout.owner[fi]).segment(p.layout.slot[fi] * nr, nr) = out.dyn.FD.col(i).head(nr);
        continue;
      }
      const auto& w = p.spline.weights(i);
      for (int q = 0; q < 4; ++q) out.Cg.col(p.spline.first(i) + q) += w[static_cast<size_t>(q)] * out.dyn.FD.col(i).head(nr);
    }
  }
  out.c_inf = nc > 0 ? out.Cg.cwiseAbs().maxCoeff() : 0.0;
  out.c_l1 = nc > 0 ? out.Cg.cwiseAbs().sum() : 0.0;
}

}  // namespace trajopt
