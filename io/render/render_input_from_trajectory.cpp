#include <Eigen/Geometry>

#include "core/kinematics/forward_kinematics.hpp"
#include "io/render/render_input.hpp"

namespace trajopt::render {

RenderInput render_input_from_trajectory(const TaskSetup& setup, const Trajectory& tr) {
  RenderInput in;
  in.model = setup.model;
  in.terrain = setup.terrain;
  Motion& m = in.motion;
  m.name = setup.task.name;
  m.dt = tr.dt;
  for (const ContactSphere& c : setup.contacts) m.contact_radius.push_back(c.radius);
  const double g = setup.model.gravity.norm();
  m.weight = setup.model.total_mass() * (g > 0.0 ? g : 9.81);
  KinematicsBatch kin;
  forward_kinematics(setup.model, tr.X, kin);
  const int F = tr.num_frames(), K = setup.model.num_links(), C = tr.contacts;
  m.frames.resize(static_cast<size_t>(F));
  for (int i = 0; i < F; ++i) {
    MotionFrame& f = m.frames[static_cast<size_t>(i)];
    f.time = i * tr.dt;
    for (int k = 0; k < K; ++k) {
      f.link_p.push_back(kin.pos(i, k));
      f.link_q.emplace_back(kin.rot(i, k));
    }
    f.com = tr.com.col(i);
    for (int c = 0; c < C; ++c) {
      const auto s = static_cast<size_t>(i) * static_cast<size_t>(C) + static_cast<size_t>(c);
      f.contact_p.push_back(tr.contact_position[s]);
      f.contact_f.push_back(tr.contact_force[s]);
      f.penetration.push_back(tr.penetration[s]);
    }
  }
  return in;
}

}  // namespace trajopt::render
