#include "core/optim/sqp_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace trajopt {

namespace {
using Clock = std::chrono::steady_clock;
constexpr double kBiasFraction = 0.01;  // delta |lambda| at most this part of the constraint tolerance
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string fmt_g(double v) {
  std::ostringstream ss;
  ss.precision(3);
  ss << v;
  return ss.str();
}
}  // namespace

const char* to_string(SqpStatus s) {
  switch (s) {
    case SqpStatus::Converged: return "converged";
    case SqpStatus::IterationLimit: return "iteration limit";
    case SqpStatus::Stalled: return "stalled";
    case SqpStatus::Interrupted: return "interrupted";
    case SqpStatus::Failed: return "failed";
  }
  return "?";
}

SqpResult solve_sqp(SolverBackend& backend, const SqpOptions& o, const SqpCallbacks& cb) {
  const auto t_start = Clock::now();
  SqpResult res;
  backend.set_refinement(o.refinement);
  PointValues v = backend.evaluate();
  if (cb.on_start) cb.on_start(v);
  if (!v.finite) {
    res.status = SqpStatus::Failed;
    res.message = "the initial guess gives a non-finite objective or constraint";
    return res;
  }
  double gamma = o.initial_damping, mu = 0.0;
  Eigen::MatrixXd best_C = backend.iterate();
  PointValues best = v;
  bool improved = false;  // an accepted iterate was better than the start
  const auto merit = [&](const PointValues& p) { return p.f + mu * p.c_l1; };
  const auto feasible = [&](const PointValues& p) { return p.c_inf / o.body_weight <= o.tol_constraint; };
  // Best iterate: feasible beats infeasible; then the lower merit.
  const auto better = [&](const PointValues& a, const PointValues& b) {
    if (feasible(a) != feasible(b)) return feasible(a);
    return merit(a) < merit(b);
  };
  int failures = 0;
  std::string last_failure;
  double lambda_accepted = 0.0;  // |lambda|_inf of the last accepted step (delta is fixed between accepted steps)
  // Non-monotone reference (Grippo-Lampariello-Lucidi): the worst of the last few merits, so that
  // a step near the constraint manifold that trades a little feasibility for progress (the
  // Maratos effect of an l1 merit) is not cut down to nothing.
  std::vector<PointValues> recent{v};
  // Without constraints there is no Maratos effect to escape, and a monotone search converges
  // where the non-monotone one lets the objective wander (measured on configs/ur5_reach.yaml).
  const auto kMemory = static_cast<size_t>(v.c_l1 > 0.0 ? std::max(1, o.nonmonotone_memory) : 1);
  for (int k = 1; k <= o.max_iterations; ++k) {
    if (cb.stop && cb.stop->load()) {
      res.status = SqpStatus::Interrupted;
      res.message = "interrupted; the best iterate so far is kept";
      break;
    }
    const auto t_iter = Clock::now();
    IterationRecord rec;
    rec.iteration = k;
    // The multiplier regularization leaves c + A dc = delta lambda: with the multipliers of heavily
    // weighted objectives (|lambda| 1e7-1e8) that bias alone exceeds the constraint tolerance,
    // no step can remove it and the damping climbs until the solve stalls (docs/optimizer.md).
    // delta shrinks so that delta |lambda| stays a small part of the tolerance.
    const double delta = lambda_accepted > 0.0
                             ? std::clamp(kBiasFraction * o.tol_constraint * o.body_weight / lambda_accepted, o.min_delta, o.delta)
                             : o.delta;
    const StepInfo step = backend.compute_step(gamma, delta);
    res.iterations = k;
    if (!step.ok) {
      last_failure = "KKT solve failed (" + step.failure + ")";
      gamma = std::min(gamma * 10.0, o.max_damping);
      if (++failures > 8 || gamma >= o.max_damping) {
        res.status = SqpStatus::Failed;
        res.message = last_failure + " and more damping did not help";
        break;
      }
      continue;
    }
    if (feasible(v) && step.stationarity / (1.0 + v.f) <= o.tol_stationarity) {
      res.status = SqpStatus::Converged;
      res.message = "constraints within tolerance and stationary (|grad L| " + fmt_g(step.stationarity) + ")";
      break;
    }
    mu = std::max(mu, 1.1 * step.lambda_inf + 1e-12);
    const double phi0 = merit(v);
    double phi_ref = phi0;
    for (const PointValues& q : recent) phi_ref = std::max(phi_ref, merit(q));
    // The step's linearized constraints are c + A dc = delta lambda, not 0: the l1 violation it can
    // remove is at most |c|_1 - delta |lambda|_1. Counting the whole |c|_1 made the model promise
    // what no step delivers near the constraint manifold, where |c| is that bias: the ratio of
    // actual to predicted decrease fell to 0, the damping doubled each iteration and a solve that
    // was still descending ended "converged" (measured: the spider walk's warm-started solves,
    // 2026-12-18). Where the bias exceeds |c|_1 the step is judged, as before, by f alone.
    const double removable_l1 = std::max(0.0, v.c_l1 - delta * step.lambda_l1);
    const double dphi = step.grad_dot_step - mu * removable_l1;
    double alpha = 1.0, phit = phi0, step_inf = step.step_inf;  // |dc|_inf of the step taken
    PointValues t;
    bool accepted = false;
    int trials = 0;
    const auto sufficient = [&](const PointValues& p, double a) { return p.finite && merit(p) <= phi_ref + o.armijo * a * dphi; };
    if (dphi < 0.0) {
      for (; alpha >= o.min_step; alpha *= 0.5) {
        ++trials;
        t = backend.trial(alpha);
        phit = merit(t);
        if (sufficient(t, alpha)) {
          accepted = true;
          break;
        }
        // A full step that the constraints' curvature undid (more violation than at the start,
        // the Maratos effect): one try at its second-order correction before cutting it.
        if (alpha == 1.0 && o.second_order_correction && t.finite && t.c_l1 >= v.c_l1) {
          if (const std::optional<double> corrected_inf = backend.correct_step()) {
            ++trials;
            const PointValues tc = backend.trial(1.0);
            if (sufficient(tc, 1.0)) {
              t = tc;
              phit = merit(tc);
              step_inf = *corrected_inf;
              accepted = rec.corrected = true;
              break;
            }
            backend.restore_step();
          }
        }
      }
    }
    rec.line_search_trials = trials;
    if (!accepted && feasible(v) && step.model_decrease <= o.tol_relative_decrease * (1.0 + v.f)) {
      res.status = SqpStatus::Converged;
      res.message = "constraints within tolerance and the model predicts no further decrease";
      break;
    }
    if (!accepted) {
      last_failure = dphi >= 0.0 ? "the step is not a descent direction of the merit function"
                                 : "the line search found no decrease of the merit function";
      gamma = std::min(gamma * 10.0, o.max_damping);
      if (++failures > 8 || gamma >= o.max_damping) {
        res.status = SqpStatus::Stalled;
        res.message = "stalled: " + last_failure + " (damping " + fmt_g(gamma) + ", |C| " + fmt_g(v.c_inf) + " N)";
        break;
      }
      continue;
    }
    failures = 0;
    lambda_accepted = step.lambda_inf;
    const double f_prev = v.f;
    backend.accept(alpha);
    v = backend.evaluate();
    recent.push_back(v);
    if (recent.size() > kMemory) recent.erase(recent.begin());
    // Levenberg-Marquardt update from the agreement of the merit's actual decrease with the one
    // the Gauss-Newton model predicts for this alpha (quadratic in f, linear in the constraints,
    // which the step drives to zero): a full step that the model predicts well shrinks the
    // damping, a poor prediction or a cut step grows it.
    const double quad = std::max(0.0, -2.0 * (step.model_decrease + step.grad_dot_step));  // dc^T H dc
    const double objective_model = -(alpha * step.grad_dot_step + 0.5 * alpha * alpha * quad);
    const double constraints_model = alpha * mu * removable_l1;
    const double predicted = objective_model + constraints_model;
    const double rho = predicted > 0.0 ? (phi0 - phit) / predicted : 0.0;
    if (alpha >= 1.0 && rho > 0.75)
      gamma = std::max(gamma / 3.0, o.min_damping);
    else if (alpha < 1.0 || rho < 0.25)
      gamma = std::min(gamma * (alpha < 0.25 ? 4.0 : 2.0), o.max_damping);
    rec.f = v.f;
    rec.c_inf = v.c_inf;
    rec.merit = merit(v);
    rec.step_inf = alpha * step_inf;
    rec.alpha = alpha;
    rec.damping = gamma;
    rec.stationarity = step.stationarity;
    rec.ratio = rho;
    rec.objective_actual = f_prev - v.f;
    rec.objective_model = objective_model;
    rec.constraints_actual = (phi0 - phit) - rec.objective_actual;
    rec.constraints_model = constraints_model;
    rec.seconds = since(t_iter);
    res.history.push_back(rec);
    if (cb.on_iteration) cb.on_iteration(rec);
    if (better(v, best)) {
      best = v;
      best_C = backend.iterate();
      improved = true;
    }
    if (feasible(v) && std::abs(f_prev - v.f) / (1.0 + f_prev) <= o.tol_relative_decrease) {
      res.status = SqpStatus::Converged;
      res.message = "constraints within tolerance and the objective stopped decreasing";
      break;
    }
    if (k == o.max_iterations) {
      res.status = SqpStatus::IterationLimit;
      res.message = "iteration limit reached with |C| " + fmt_g(v.c_inf / o.body_weight) + " of the body weight" +
                    (feasible(v) ? " (feasible; the objective was still decreasing)" : " (constraints not met)");
    }
  }
  if (res.iterations == 0) {
    res.status = SqpStatus::IterationLimit;
    res.message = "no iterations were allowed";
  } else if (res.message.empty()) {
    // The last iterations ended on a rejected step (a KKT solve that failed, retried with more
    // damping): the limit, not a failure; every decided status above has its message.
    res.status = SqpStatus::IterationLimit;
    res.message = "iteration limit reached with |C| " + fmt_g(v.c_inf / o.body_weight) + " of the body weight" +
                  (last_failure.empty() ? std::string() : "; the last step: " + last_failure);
  }
  // A converged iterate is the answer; otherwise hand back the best one seen, and say so: the
  // message above describes the last iterate. A solve whose every iterate was worse than its
  // start (off the manifold, or above its merit) hands back the start unchanged, which a warm-
  // started round at large weights does (docs/optimizer.md, Known limitations).
  if (res.status != SqpStatus::Converged && better(best, v)) {
    backend.set_iterate(best_C);
    v = best;
    res.start_kept = !improved;
    res.message += improved ? "; the best iterate seen is kept" : "; no iterate improved on the start, which is kept";
  }
  res.f = v.f;
  res.c_inf = v.c_inf;
  res.seconds = since(t_start);
  return res;
}

}  // namespace trajopt
