#include "apps/problem_summary.hpp"

#include <fmt/format.h>

#include "core/optim/constraint_layout.hpp"
#include "core/optim/spline.hpp"

namespace trajopt::app {

std::string problem_summary(const TaskSetup& s) {
  const RobotModel& m = s.model;
  const int frames = s.task.horizon.num_frames();
  const int spans = CubicBSpline::spans_for(frames, s.task.horizon.frames_per_span);
  const int Z = spans + 3;
  const int n = m.num_coords(), nu = m.num_actuated();
  const int fixed_cp = 2 + (s.x_final ? 2 : 0);
  const int free_cp = Z - fixed_cp;
  const int nr = n - nu;  // root rows per frame
  const ConstraintLayout layout = make_constraint_layout(CubicBSpline(frames, spans), s.task.solver.dynamics_constraint);
  const bool per_frame = layout.form == ConstraintForm::PerFrame;
  const int constraints = nr * (per_frame ? frames - 2 : Z);  // every frame from 2 on, or one projection per point
  const int nc = nr * layout.slots;                           // constraint rows per control point in the KKT
  return fmt::format(
      "task '{}': robot '{}' ({} DOF, {} actuated, {} links, {:.3f} kg, {} contact spheres)\n"
      "  horizon {:.3f} s at dt {:.4f} s: {} frames, {} knot spans, {} control points ({} free)\n"
      "  unknowns {}, dynamics constraints {} ({}), objective terms {}, KKT system SBT({}) with {} diagonal blocks",
      s.task.name, m.name, n, nu, m.num_links(), m.total_mass(), s.contacts.size(), s.task.horizon.duration,
      s.task.horizon.dt, frames, spans, Z, free_cp, free_cp * n, constraints, per_frame ? "per frame" : "Galerkin", s.task.objectives.size(),
      4 * (n + nc), (Z + 3) / 4);
}

}  // namespace trajopt::app
