#include "core/optim/continuation.hpp"

#include <cmath>

#include "core/dynamics/contact_force.hpp"
#include "core/kinematics/forward_kinematics.hpp"

namespace trajopt {

namespace {

// Total vertical contact force at configuration x lifted by dz, at rest.
double support_force(const DynamicsModel& dm, const Eigen::VectorXd& x, double dz) {
  const LinkPoses lp = link_poses(*dm.robot, x);
  double fz = 0.0;
  for (const ContactSphere& c : dm.contacts) {
    const auto k = static_cast<size_t>(c.link);
    const Eigen::Vector3d P = lp.R[k] * c.p + lp.t[k] + Eigen::Vector3d(0, 0, dz);
    fz += contact_force(dm.terrain, dm.contact, c.radius, P, P, dm.dt, false).f.z();
  }
  return fz;
}

}  // namespace

double equilibrium_lift(const DynamicsModel& dm, const Eigen::VectorXd& x) {
  if (dm.robot->base != BaseType::Floating || dm.contacts.empty() || !dm.terrain.enabled) return 0.0;
  const double weight = -dm.robot->total_mass() * dm.robot->gravity.z();
  if (!(weight > 0.0)) return 0.0;
  // The support force falls monotonically as the body rises: bisect for support = weight.
  double lo = -0.05, hi = 0.1;
  if (support_force(dm, x, lo) < weight || support_force(dm, x, hi) > weight) return 0.0;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (support_force(dm, x, mid) > weight ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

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
    // The start (and final) pose is pinned; with this stage's contact model it must stand in
    // equilibrium, or the first frames launch or sink the body. Lift the whole iterate so that
    // the contact forces at rest carry the weight (softer contacts carry it from further away).
    if (problem.constrained && !problem.fixed.empty() && problem.fixed[0]) {
      Eigen::MatrixXd C = backend.iterate();
      const double lift = equilibrium_lift(problem.dynamics, C.col(0));
      if (lift != 0.0) {
        C.row(2).array() += lift;
        backend.set_iterate(C);
      }
      out.lifts.push_back(lift);
    }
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
