#include "core/optim/continuation.hpp"

#include <cmath>

namespace trajopt {

ContinuationResult solve_with_continuation(TrajectoryProblem& problem, SolverBackend& backend, const SqpOptions& options,
                                           const ContinuationOptions& cont, const SqpCallbacks& callbacks,
                                           const std::function<void(int, const ContactParams&)>& on_stage) {
  ContinuationResult out;
  const ContactParams final_params = problem.dynamics.contact;
  const int S = std::max(1, cont.stages);
  for (int s = 0; s < S; ++s) {
    ContactParams cp = final_params;
    const double scale = std::pow(cont.factor, S - 1 - s);
    cp.smoothing *= scale;
    cp.friction_smoothing *= scale;
    problem.dynamics.contact = cp;
    backend.set_contact_params(cp);
    if (on_stage) on_stage(s, cp);
    SqpResult r = solve_sqp(backend, options, callbacks);
    out.total_iterations += r.iterations;
    out.seconds += r.seconds;
    const bool stop = r.status == SqpStatus::Interrupted || r.status == SqpStatus::Failed;
    out.stages.push_back(r);
    out.final = r;
    if (stop) break;
  }
  problem.dynamics.contact = final_params;
  backend.set_contact_params(final_params);
  return out;
}

}  // namespace trajopt
