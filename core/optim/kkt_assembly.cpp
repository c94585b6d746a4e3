#include "core/optim/kkt_assembly.hpp"

#include <algorithm>

#include "core/util/parallel.hpp"

namespace trajopt {

namespace {

// Frames whose residual touches control point j: j in [first(i-2), first(i)+3], i >= 2.
struct Support {
  std::vector<int> lo, hi;  // inclusive frame range per control point (lo > hi: none)
};

Support frame_support(const CubicBSpline& sp) {
  const int Z = sp.num_control_points(), F = sp.num_frames();
  Support s{std::vector<int>(static_cast<size_t>(Z), F), std::vector<int>(static_cast<size_t>(Z), -1)};
  for (int i = 2; i < F; ++i) {
    const int a = sp.first(i - 2), b = sp.first(i) + 3;
    for (int j = a; j <= b; ++j) {
      s.lo[static_cast<size_t>(j)] = std::min(s.lo[static_cast<size_t>(j)], i);
      s.hi[static_cast<size_t>(j)] = std::max(s.hi[static_cast<size_t>(j)], i);
    }
  }
  return s;
}

// Weight of control point j in frame a (0 when outside its 4-point support).
double basis(const CubicBSpline& sp, int a, int j) {
  const int q = j - sp.first(a);
  return (q >= 0 && q < 4) ? sp.weights(a)[static_cast<size_t>(q)] : 0.0;
}

// J_hat_{i,j} = sum_s S_{i-s,j} J_{i,s}: frame i's residual Jacobian with respect to c_j.
void projected_jacobian(const CubicBSpline& sp, const Eigen::Map<const Eigen::MatrixXd>& J, int i, int j, int n,
                        Eigen::MatrixXd& out) {
  out.setZero(J.rows(), n);
  for (int s = 0; s < 3; ++s) {
    const double w = basis(sp, i - s, j);
    if (w != 0.0) out.noalias() += w * J.middleCols(s * n, n);
  }
}

// A-hat_{i,k} = sum_s S_{i-s,k} D_{i,s}[root rows] (nr rows).
void projected_constraint(const CubicBSpline& sp, const DynamicsBatch& dyn, int i, int k, int nc, int n,
                          Eigen::MatrixXd& out) {
  out.setZero(nc, n);
  for (int s = 0; s < 3; ++s) {
    const double w = basis(sp, i - s, k);
    if (w != 0.0) out.noalias() += w * dyn.jac(i, s).topRows(nc);
  }
}

}  // namespace

void assemble_kkt(const TrajectoryProblem& p, const ProblemEvaluation& e, double gamma, double delta, KktSystem& out) {
  const int n = p.n(), nc = p.nc(), Z = p.num_control_points();
  const int b = p.point_block(), B = p.kkt_block(), D = p.kkt_blocks();
  const CubicBSpline& sp = p.spline;
  out.K.resize(D, B);
  out.K.setZero();
  out.rhs.setZero(static_cast<Eigen::Index>(D) * B);
  out.gradient.setZero(static_cast<Eigen::Index>(n) * Z);
  out.damping.setZero(static_cast<Eigen::Index>(n) * Z);
  const Support sup = frame_support(sp);
  const int nr = p.wrench_rows();
  const bool per_frame = p.layout.form == ConstraintForm::PerFrame;
  const auto super = [](int j) { return j / 4; };
  const auto local = [b](int j) { return (j % 4) * b; };

  parallel_for(D, p.threads, [&](int Jb) {
    Eigen::MatrixXd Jj, Jk, Aj, Ak, H(n, n), A(nc, n);
    auto diag = out.K.diag(Jb);
    for (int j = 4 * Jb; j < std::min(Z, 4 * Jb + 4); ++j) {
      const auto js = static_cast<size_t>(j);
      // Gradient b_j and H_jk for k <= j in this or the previous block.
      Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
      for (int i = sup.lo[js]; i <= sup.hi[js]; ++i) {
        projected_jacobian(sp, e.jac(i, n), i, j, n, Jj);
        g.noalias() += Jj.transpose() * e.r.col(i);
      }
      out.gradient.segment(static_cast<Eigen::Index>(j) * n, n) = g;
      for (int k = std::max(0, std::max(j - 4, 4 * (Jb - 1))); k <= j; ++k) {
        const auto ks = static_cast<size_t>(k);
        H.setZero();
        const int lo = std::max(sup.lo[js], sup.lo[ks]), hi = std::min(sup.hi[js], sup.hi[ks]);
        for (int i = lo; i <= hi; ++i) {
          projected_jacobian(sp, e.jac(i, n), i, j, n, Jj);
          projected_jacobian(sp, e.jac(i, n), i, k, n, Jk);
          H.noalias() += Jj.transpose() * Jk;
        }
        if (super(k) == Jb) {
          diag.block(local(j), local(k), n, n) = H;
          diag.block(local(k), local(j), n, n) = H.transpose();
        } else {
          out.K.lower(Jb - 1).block(local(j), local(k), n, n) = H;
        }
      }
      if (nc == 0) continue;
      // A_jk = sum_i S_ij A-hat_{i,k}, for k in this and the previous block (rows lambda_j),
      // and A_kj for k in the previous block (rows dc_j, columns lambda_k).
      // Per frame: the rows of the frames row_cp owns, each in its slot.
      const auto constraint_block = [&](int row_cp, int col_cp, Eigen::MatrixXd& Aout) {
        Aout.setZero(nc, n);
        if (per_frame) {
          const auto r = static_cast<size_t>(row_cp);
          for (int q = 0; q < p.layout.owned[r]; ++q) {
            projected_constraint(sp, e.dyn, p.layout.first_owned[r] + q, col_cp, nr, n, Aj);
            Aout.middleRows(q * nr, nr) = Aj;
          }
          return;
        }
        for (int i = std::max(2, sup.lo[static_cast<size_t>(row_cp)]); i <= sup.hi[static_cast<size_t>(row_cp)]; ++i) {
          const double w = basis(sp, i, row_cp);
          if (w == 0.0) continue;
          projected_constraint(sp, e.dyn, i, col_cp, nr, n, Aj);
          Aout.noalias() += w * Aj;
        }
      };
      for (int k = std::max(0, std::max(j - 4, 4 * (Jb - 1))); k <= std::min(Z - 1, std::min(j + 4, 4 * Jb + 3)); ++k) {
        constraint_block(j, k, A);
        if (super(k) == Jb) {
          diag.block(local(j) + n, local(k), nc, n) = A;
          diag.block(local(k), local(j) + n, n, nc) = A.transpose();
        } else {
          out.K.lower(Jb - 1).block(local(j) + n, local(k), nc, n) = A;
          constraint_block(k, j, Ak);
          out.K.lower(Jb - 1).block(local(j), local(k) + n, n, nc) = Ak.transpose();
        }
      }
      diag.block(local(j) + n, local(j) + n, nc, nc).diagonal().setConstant(-delta);
      // Slots no frame fills: the multiplier is pinned to 0 (its row of A is empty).
      for (int q = per_frame ? p.layout.owned[js] : p.layout.slots; q < p.layout.slots; ++q)
        diag.block(local(j) + n + q * nr, local(j) + n + q * nr, nr, nr).diagonal().setConstant(-1.0);
      out.rhs.segment(static_cast<Eigen::Index>(Jb) * B + local(j) + n, nc) = -e.Cg.col(j);
    }
  });

  // Damping, boundary pinning, padding; right-hand side of the control points.
  constexpr double floor = 1e-8;  // Marquardt scaling floor for coordinates H does not see
  for (int j = 0; j < 4 * D; ++j) {
    const int Jb = super(j);
    auto diag = out.K.diag(Jb);
    const bool pinned = j >= Z || p.fixed[static_cast<size_t>(j)];
    if (pinned) {
      // dc_j = 0: clear its rows and columns everywhere, put 1 on the diagonal.
      diag.middleRows(local(j), n).setZero();
      diag.middleCols(local(j), n).setZero();
      diag.block(local(j), local(j), n, n).setIdentity();
      if (Jb > 0) out.K.lower(Jb - 1).middleRows(local(j), n).setZero();
      if (Jb + 1 < D) out.K.lower(Jb).middleCols(local(j), n).setZero();
      if (j >= Z && nc > 0) diag.block(local(j) + n, local(j) + n, nc, nc).diagonal().setConstant(-1.0);
      continue;
    }
    for (int a = 0; a < n; ++a) {
      const double h = diag(local(j) + a, local(j) + a);
      const double d = std::max(h, floor);
      out.damping(static_cast<Eigen::Index>(j) * n + a) = d;
      diag(local(j) + a, local(j) + a) = h + gamma * d;
    }
    out.rhs.segment(static_cast<Eigen::Index>(Jb) * B + local(j), n) = -out.gradient.segment(static_cast<Eigen::Index>(j) * n, n);
  }
}

void redamp_kkt(const TrajectoryProblem& p, double gamma_old, double gamma_new, KktSystem& out) {
  const int n = p.n(), b = p.point_block(), Z = p.num_control_points();
  for (int j = 0; j < Z; ++j) {
    if (p.fixed[static_cast<size_t>(j)]) continue;
    auto diag = out.K.diag(j / 4);
    for (int a = 0; a < n; ++a)
      diag((j % 4) * b + a, (j % 4) * b + a) += (gamma_new - gamma_old) * out.damping(static_cast<Eigen::Index>(j) * n + a);
  }
}

void reregularize_kkt(const TrajectoryProblem& p, double delta, KktSystem& out) {
  const int n = p.n(), nc = p.nc(), nr = p.wrench_rows(), b = p.point_block(), Z = p.num_control_points();
  if (nc == 0) return;
  const bool per_frame = p.layout.form == ConstraintForm::PerFrame;
  for (int j = 0; j < Z; ++j) {
    const int filled = per_frame ? p.layout.owned[static_cast<size_t>(j)] * nr : nc;
    out.K.diag(j / 4).block((j % 4) * b + n, (j % 4) * b + n, filled, filled).diagonal().setConstant(-delta);
  }
}

void split_kkt_solution(const TrajectoryProblem& p, const Eigen::VectorXd& sol, Eigen::MatrixXd& dC, Eigen::MatrixXd& lambda) {
  const int n = p.n(), nc = p.nc(), Z = p.num_control_points(), b = p.point_block();
  dC.setZero(n, Z);
  lambda.setZero(nc, Z);
  for (int j = 0; j < Z; ++j) {
    const Eigen::Index o = static_cast<Eigen::Index>(j) * b;  // blocks of 4 points are contiguous
    dC.col(j) = sol.segment(o, n);
    if (nc > 0) lambda.col(j) = sol.segment(o + n, nc);
  }
}

}  // namespace trajopt
