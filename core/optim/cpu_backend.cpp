#include "core/optim/cpu_backend.hpp"

#include <chrono>
#include <cmath>

#include "core/linalg/iterative_refinement.hpp"
#include "core/util/parallel.hpp"

namespace trajopt {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

PointValues values_of(const ProblemEvaluation& e) {
  PointValues v{e.f, e.c_inf, e.c_l1, std::isfinite(e.f) && std::isfinite(e.c_l1)};
  return v;
}
}  // namespace

CpuBackend::CpuBackend(const TrajectoryProblem& problem) : p_(problem), C_(problem.C0) {
  BcrOptions o;
  o.threads = problem.threads;
  // Quasi-definite KKT blocks are legitimately ill-conditioned (damped H against -delta I);
  // only exactly singular or non-finite pivots are failures here.
  o.min_rcond = 0.0;
  bcr_.set_options(o);
}

PointValues CpuBackend::evaluate() {
  const ThreadBudget budget(p_.threads);
  const auto t0 = Clock::now();
  evaluate_problem(p_, C_, eval_, true);
  assembled_gamma_ = -1.0;
  timings_.evaluate += since(t0);
  return values_of(eval_);
}

StepInfo CpuBackend::compute_step(double gamma, double delta) {
  const ThreadBudget budget(p_.threads);
  StepInfo info;
  auto t0 = Clock::now();
  if (assembled_gamma_ < 0.0) {
    assemble_kkt(p_, eval_, gamma, delta, kkt_);
  } else {
    redamp_kkt(p_, assembled_gamma_, gamma, kkt_);
    if (delta != assembled_delta_) reregularize_kkt(p_, delta, kkt_);
  }
  assembled_gamma_ = gamma;
  assembled_delta_ = delta;
  timings_.assemble += since(t0);
  t0 = Clock::now();
  Eigen::VectorXd sol;
  try {
    bcr_.factorize(kkt_.K);
    timings_.factorize += since(t0);
    RefinedSolve refined = solve_refined(bcr_, kkt_.K, kkt_.rhs, refinement_);
    sol = std::move(refined.x);
    ++timings_.kkt_solves;
    timings_.bcr_solves += 1 + refined.steps;
    timings_.worst_kkt_residual = std::max(timings_.worst_kkt_residual, refined.relative_residual);
  } catch (const std::exception& ex) {
    timings_.solve += since(t0);
    info.failure = ex.what();
    return info;
  }
  timings_.solve += since(t0);
  if (!sol.allFinite()) {
    info.failure = "the KKT solution is not finite";
    return info;
  }
  split_kkt_solution(p_, sol, dC_, lambda_);
  const Eigen::Map<const Eigen::VectorXd> dc(dC_.data(), dC_.size());
  info.ok = true;
  info.grad_dot_step = kkt_.gradient.dot(dc);
  info.step_inf = dC_.cwiseAbs().maxCoeff();
  info.lambda_inf = lambda_.size() ? lambda_.cwiseAbs().maxCoeff() : 0.0;
  info.lambda_l1 = lambda_.cwiseAbs().sum();
  // From the control-point rows of the KKT system, (H + gamma D) dc + A^T lambda = -b, so the
  // stationarity of the Lagrangian is |b + A^T lambda| = |(H + gamma D) dc|; and the model
  // decrease of f is -(b^T dc + 1/2 dc^T H dc). Both need (H + gamma D) dc: K times [dc; 0].
  const int n = p_.n(), b = p_.point_block(), Z = p_.num_control_points();
  Eigen::VectorXd dc_only = Eigen::VectorXd::Zero(sol.size());
  for (int j = 0; j < Z; ++j) dc_only.segment(static_cast<Eigen::Index>(j) * b, n) = sol.segment(static_cast<Eigen::Index>(j) * b, n);
  Kstep_ = kkt_.K.multiply(dc_only);
  const Eigen::VectorXd& Kdc = Kstep_;
  double stat = 0.0, quad = 0.0;
  for (int j = 0; j < Z; ++j) {
    if (p_.fixed[static_cast<size_t>(j)]) continue;
    const Eigen::Index o = static_cast<Eigen::Index>(j) * b;
    const Eigen::VectorXd dcj = sol.segment(o, n);
    const Eigen::VectorXd damped = Kdc.segment(o, n);
    stat = std::max(stat, damped.cwiseAbs().maxCoeff());
    quad += dcj.dot(damped - gamma * kkt_.damping.segment(static_cast<Eigen::Index>(j) * n, n).cwiseProduct(dcj));
  }
  info.stationarity = stat;
  info.model_decrease = -info.grad_dot_step - 0.5 * quad;
  return info;
}

std::optional<double> CpuBackend::correct_step() {
  const ThreadBudget budget(p_.threads);
  const auto t0 = Clock::now();
  const int n = p_.n(), nc = p_.nc(), b = p_.point_block(), Z = p_.num_control_points();
  if (nc == 0 || Kstep_.size() != kkt_.rhs.size() || trial_eval_.Cg.cols() != Z) return std::nullopt;  // no step or no trial yet
  // The control-point rows keep -b; the constraint rows take -(C(x + dc) - A dc). Point j's rows
  // start at j b (blocks of 4 points are contiguous, as in split_kkt_solution).
  Eigen::VectorXd rhs = kkt_.rhs;
  for (int j = 0; j < Z; ++j) {
    const Eigen::Index o = static_cast<Eigen::Index>(j) * b + n;
    rhs.segment(o, nc) = Kstep_.segment(o, nc) - trial_eval_.Cg.col(j);
  }
  Eigen::VectorXd sol;
  try {
    RefinedSolve refined = solve_refined(bcr_, kkt_.K, rhs, refinement_);
    sol = std::move(refined.x);
    timings_.bcr_solves += 1 + refined.steps;
    timings_.worst_kkt_residual = std::max(timings_.worst_kkt_residual, refined.relative_residual);
  } catch (const std::exception&) {
    timings_.solve += since(t0);
    return std::nullopt;
  }
  timings_.solve += since(t0);
  if (!sol.allFinite()) return std::nullopt;
  uncorrected_ = dC_;
  Eigen::MatrixXd unused;
  split_kkt_solution(p_, sol, dC_, unused);
  return dC_.cwiseAbs().maxCoeff();
}

PointValues CpuBackend::trial(double alpha) {
  const ThreadBudget budget(p_.threads);
  const auto t0 = Clock::now();
  evaluate_problem(p_, C_ + alpha * dC_, trial_eval_, false);
  timings_.line_search += since(t0);
  return values_of(trial_eval_);
}

std::vector<std::pair<std::string, double>> CpuBackend::term_values() const {
  std::vector<std::pair<std::string, double>> out;
  for (size_t t = 0; t < p_.terms.size(); ++t)
    out.emplace_back(p_.terms[t]->name(), t < eval_.term_values.size() ? eval_.term_values[t] : 0.0);
  return out;
}

}  // namespace trajopt
