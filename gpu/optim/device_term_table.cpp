#include "gpu/optim/device_term_table.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace trajopt::gpu {

TermTable build_term_table(const TrajectoryProblem& p) {
  const RobotModel& rb = *p.dynamics.robot;
  TermTable tt;
  tt.n = rb.num_coords();
  tt.K = rb.num_links();
  tt.nr = rb.num_root();
  tt.dt = p.dynamics.dt;
  tt.coord_link = rb.coord_link;
  for (const Link& l : rb.links) {
    tt.parent.push_back(l.parent);
    tt.mass.push_back(l.moments.m);
    for (int r = 0; r < 3; ++r) tt.first_moment.push_back(l.moments.s(r));
  }
  FrameData dims;  // the sizes term_scratch reads
  dims.n = tt.n;
  dims.K = tt.K;
  for (size_t k = 0; k < p.terms.size(); ++k) {
    const TermSpec s = p.terms[k]->spec();
    DeviceTerm d;
    d.type = static_cast<int>(s.type);
    d.rows = s.rows;
    d.row0 = tt.m;
    d.sw = std::sqrt(s.weight);  // as the CPU terms form it
    switch (s.type) {
      case TermType::RootVelocity:
        for (int r = 0; r < 3; ++r) d.p[r] = s.velocity(r);
        d.p[3] = s.yaw_rate;
        d.p[4] = s.initial_yaw;
        d.has_rate = s.has_yaw_rate ? 1 : 0;
        d.ramp = s.ramp;
        break;
      case TermType::ComVelocity:
        for (int r = 0; r < 3; ++r) d.p[r] = s.velocity(r);
        d.ramp = s.ramp;
        break;
      case TermType::RootHeight: d.p[0] = s.height; break;
      case TermType::Heading:
        d.p[0] = s.yaw;
        d.p[1] = s.yaw_rate;
        d.ramp = s.ramp;
        break;
      case TermType::FrameTarget: {
        if (s.frame < 0 || s.frame >= static_cast<int>(rb.frames.size()))
          throw std::invalid_argument("device terms: frame_target on frame index " + std::to_string(s.frame) +
                                      ", the robot has " + std::to_string(rb.frames.size()) + " frames");
        const Frame& fr = rb.frames[static_cast<size_t>(s.frame)];
        d.link = fr.link;
        for (int r = 0; r < 3; ++r) d.frame_t[r] = fr.t(r);
        if (s.frames.size() != s.targets.size())
          throw std::invalid_argument("device terms: frame_target with " + std::to_string(s.frames.size()) +
                                      " frames but " + std::to_string(s.targets.size()) + " targets");
        d.count = static_cast<int>(s.frames.size());
        d.aux_i = static_cast<int>(tt.aux_i.size());
        tt.aux_i.insert(tt.aux_i.end(), s.frames.begin(), s.frames.end());
        for (int j = 0; j < tt.n; ++j)
          tt.aux_i.push_back(rb.is_ancestor_or_self(rb.coord_link[static_cast<size_t>(j)], fr.link) ? 1 : 0);
        d.aux_d = static_cast<int>(tt.aux_d.size());
        for (const Eigen::Vector3d& target : s.targets)
          for (int r = 0; r < 3; ++r) tt.aux_d.push_back(target(r));
        break;
      }
      case TermType::NominalPose:
        if (s.q_nominal.size() != s.rows) throw std::invalid_argument("device terms: nominal_pose of the wrong size");
        d.aux_d = static_cast<int>(tt.aux_d.size());
        for (Eigen::Index r = 0; r < s.q_nominal.size(); ++r) tt.aux_d.push_back(s.q_nominal(r));
        break;
      case TermType::TorqueLimit:
        if (s.num_root != tt.nr || static_cast<int>(s.effort.size()) != s.rows)
          throw std::invalid_argument("device terms: torque_limit built for another robot");
        d.aux_d = static_cast<int>(tt.aux_d.size());
        tt.aux_d.insert(tt.aux_d.end(), s.effort.begin(), s.effort.end());
        break;
      case TermType::JointLimit:
        if (s.num_root != tt.nr || static_cast<int>(s.lower.size()) != s.rows ||
            static_cast<int>(s.upper.size()) != s.rows || static_cast<int>(s.limited.size()) != s.rows)
          throw std::invalid_argument("device terms: joint_limit built for another robot");
        d.p[0] = s.smoothing;
        d.aux_d = static_cast<int>(tt.aux_d.size());
        tt.aux_d.insert(tt.aux_d.end(), s.lower.begin(), s.lower.end());
        tt.aux_d.insert(tt.aux_d.end(), s.upper.begin(), s.upper.end());
        for (int on : s.limited) tt.aux_d.push_back(on ? 1.0 : 0.0);
        break;
      case TermType::SpeedLimit:
        if (s.num_root != tt.nr || static_cast<int>(s.speed.size()) * 2 != s.rows)
          throw std::invalid_argument("device terms: speed_limit built for another robot");
        d.aux_d = static_cast<int>(tt.aux_d.size());
        tt.aux_d.insert(tt.aux_d.end(), s.speed.begin(), s.speed.end());
        break;
      case TermType::ContactSlip: {
        // The first rows / 3 contact spheres of the dynamics model, read from FrameData::model.
        const int spheres = s.rows / 3, have = static_cast<int>(p.dynamics.contacts.size());
        if (s.rows % 3 != 0 || spheres > have)
          throw std::invalid_argument("device terms: contact_slip with " + std::to_string(s.rows) + " rows, the model has " +
                                      std::to_string(have) + " contact spheres");
        if (!(s.load > 0.0)) throw std::invalid_argument("device terms: contact_slip without a load scale");
        d.count = spheres;
        d.p[0] = 1.0 / s.load;
        tt.needs_model = true;
        break;
      }
      case TermType::SlipLimit: {
        const int have = static_cast<int>(p.dynamics.contacts.size());
        if (s.rows > have)
          throw std::invalid_argument("device terms: slip_limit with " + std::to_string(s.rows) + " rows, the model has " +
                                      std::to_string(have) + " contact spheres");
        if (!(s.load > 0.0) || !(s.slip_speed > 0.0))
          throw std::invalid_argument("device terms: slip_limit without a load scale or an allowed speed");
        d.count = s.rows;
        d.p[0] = 1.0 / s.load;
        d.p[1] = s.slip_speed;
        tt.needs_model = true;
        break;
      }
      default: break;
    }
    d.scratch = tt.scratch;
    tt.scratch += term_scratch(dims, d);
    for (int part = 0; part < term_prework_tasks(d); ++part) {
      tt.tasks.push_back(static_cast<int>(k));
      tt.tasks.push_back(part);
    }
    for (int r = 0; r < s.rows; ++r) tt.row_term.push_back(static_cast<int>(k));
    tt.m += s.rows;
    tt.terms.push_back(d);
  }
  if (tt.m != p.residual_rows()) throw std::logic_error("device terms: the specs' rows differ from the terms' rows");
  return tt;
}

FrameData host_frame_data(const TermTable& t) {
  FrameData c;
  c.n = t.n;
  c.K = t.K;
  c.nr = t.nr;
  c.dt = t.dt;
  c.coord_link = t.coord_link.data();
  c.parent = t.parent.data();
  c.mass = t.mass.data();
  c.first_moment = t.first_moment.data();
  c.aux_i = t.aux_i.data();
  c.aux_d = t.aux_d.data();
  return c;
}

}  // namespace trajopt::gpu
