#include "core/report/validity_report.hpp"

#include <algorithm>
#include <cmath>

#include "core/dynamics/terrain.hpp"
#include "core/kinematics/forward_kinematics.hpp"

namespace trajopt {

namespace {

// Keeps the largest value seen (strictly larger: the earliest frame wins ties).
void keep_max(WorstValue& w, double value, int frame, double dt) {
  if (w.frame < 0 || value > w.value) {
    w.value = value;
    w.frame = frame;
    w.time = frame * dt;
  }
}

// Peak of |M(j, i)| (or of excursion(j, i) when given) over actuated joints and frames
// [first, F), against the per-joint limit.
template <class ValueFn, class LimitFn>
JointPeak joint_peak(const RobotModel& robot, int first, int F, double dt, ValueFn value, LimitFn limit) {
  JointPeak best;
  bool any_limit = false;
  for (int j = robot.num_root(); j < robot.num_coords(); ++j)
    any_limit = any_limit || limit(j) > 0.0;
  double best_key = -1.0;
  for (int j = robot.num_root(); j < robot.num_coords(); ++j) {
    const double lim = limit(j);
    if (any_limit && !(lim > 0.0)) continue;
    for (int i = first; i < F; ++i) {
      const double v = value(j, i);
      const double key = any_limit ? v / lim : v;
      if (key > best_key) {
        best_key = key;
        best = {v, any_limit ? lim : 0.0, any_limit ? key : 0.0, robot.coord_names[static_cast<size_t>(j)], i, i * dt};
      }
    }
  }
  return best;
}

}  // namespace

ValidityReport validity_report(const DynamicsModel& model, const Trajectory& tr, const ReportOptions& opt) {
  const RobotModel& robot = *model.robot;
  const int F = tr.num_frames(), C = tr.contacts, nr = robot.num_root();
  const double dt = tr.dt;
  const int first = std::clamp(opt.first_force_frame, 0, std::max(F - 1, 0));
  ValidityReport r;
  r.frames = F;
  r.dt = dt;
  r.duration = F > 0 ? (F - 1) * dt : 0.0;
  r.body_weight = robot.total_mass() * robot.gravity.norm();
  r.load_threshold = opt.load_fraction * r.body_weight;
  r.floating_base = nr > 0;
  const auto slot = [C](int i, int c) { return static_cast<size_t>(i) * static_cast<size_t>(C) + static_cast<size_t>(c); };

  // Root residual: force rows 0-2 (root translation), torque rows 3-5 (root rotation).
  r.lever_arm = 1.0;
  if (F > 0) r.lever_arm = std::max(terrain_distance(model.terrain, tr.com.col(0)).phi, 0.01);
  if (nr > 0 && r.body_weight > 0.0)
    for (int i = first; i < F; ++i) {
      const double f = tr.root_residual.col(i).head<3>().norm(), m = tr.root_residual.col(i).tail<3>().norm();
      keep_max(r.root_force_residual, f / r.body_weight, i, dt);
      keep_max(r.root_torque_residual, m / (r.body_weight * r.lever_arm), i, dt);
      if (r.root_force_residual.frame == i) r.root_force_residual_abs = {f, i, i * dt};
      if (r.root_torque_residual.frame == i) r.root_torque_residual_abs = {m, i, i * dt};
    }

  // Penetration: every frame (it is geometry); the mean over the samples that penetrate.
  double pen_sum = 0.0;
  int pen_count = 0;
  for (int i = 0; i < F; ++i)
    for (int c = 0; c < C; ++c) {
      const double p = tr.penetration[slot(i, c)];
      if (p > 0.0) {
        keep_max(r.max_penetration, p, i, dt);
        pen_sum += p;
        ++pen_count;
      }
    }
  r.mean_penetration = pen_count > 0 ? pen_sum / pen_count : 0.0;

  // Gait and slip: a sphere is loaded while its normal force exceeds the load threshold; its
  // slip is then the tangential part of its backward-difference velocity.
  for (int c = 0; c < C; ++c) {
    const ContactSphere& sp = model.contacts[static_cast<size_t>(c)];
    GaitRow row;
    row.contact = sp.name;
    row.link = robot.links[static_cast<size_t>(sp.link)].name;
    row.loaded.assign(static_cast<size_t>(F), 0);
    int loaded_frames = 0;
    for (int i = first; i < F; ++i) {
      const Eigen::Vector3d& P = tr.contact_position[slot(i, c)];
      const Eigen::Vector3d n = terrain_distance(model.terrain, P).n;
      const bool loaded = tr.contact_force[slot(i, c)].dot(n) > r.load_threshold;
      row.loaded[static_cast<size_t>(i)] = loaded ? 1 : 0;
      if (!loaded) continue;
      ++loaded_frames;
      if (i > first && !row.loaded[static_cast<size_t>(i - 1)]) ++row.touchdowns;
      if (i == 0) continue;  // no velocity at frame 0
      const Eigen::Vector3d v = (P - tr.contact_position[slot(i - 1, c)]) / dt;
      const double slip = (v - v.dot(n) * n).norm();
      if (r.max_slip.frame < 0 || slip > r.max_slip.value) {
        r.max_slip = {slip, i, i * dt};
        r.slip_contact = sp.name;
      }
    }
    row.duty_factor = F - first > 0 ? static_cast<double>(loaded_frames) / (F - first) : 0.0;
    r.gait.push_back(std::move(row));
  }

  // Joints: torques from the first force frame, speeds from frame 1 (V's column 0 is zero),
  // limits at every frame.
  const auto lim = [&robot](int j) -> const JointLimits& { return robot.limits[static_cast<size_t>(j)]; };
  r.peak_torque = joint_peak(
      robot, first, F, dt, [&](int j, int i) { return std::abs(tr.U(j - nr, i)); }, [&](int j) { return lim(j).effort; });
  r.peak_speed = joint_peak(
      robot, std::min(1, F), F, dt, [&](int j, int i) { return std::abs(tr.V(j, i)); },
      [&](int j) { return lim(j).velocity; });
  for (int j = nr; j < robot.num_coords(); ++j) {
    if (!lim(j).limited) continue;
    for (int i = 0; i < F; ++i) {
      const double q = tr.X(j, i);
      const double e = std::max({lim(j).lower - q, q - lim(j).upper, 0.0});
      if (e > r.joint_limit_excursion.value)
        r.joint_limit_excursion = {e, 0.0, 0.0, robot.coord_names[static_cast<size_t>(j)], i, i * dt};
    }
  }

  // Energy: the rectangle rule on |u_j v_j| over frames 1..F-1 (the frames that have a velocity).
  for (int i = 1; i < F; ++i)
    for (int j = nr; j < robot.num_coords(); ++j) r.energy += std::abs(tr.U(j - nr, i) * tr.V(j, i)) * dt;

  // Self-penetration of the checked sphere pairs, from the link poses.
  r.self_collision = model.self_collision.enabled;
  if (r.self_collision && !model.self_pairs.empty() && F > 0) {
    KinematicsBatch kin;
    forward_kinematics(robot, tr.X, kin);
    for (int i = 0; i < F; ++i)
      for (const auto& [a, b] : model.self_pairs) {
        const SelfCollisionSphere& sa = model.self_spheres[static_cast<size_t>(a)];
        const SelfCollisionSphere& sb = model.self_spheres[static_cast<size_t>(b)];
        const Eigen::Vector3d ca = kin.rot(i, sa.link) * sa.p + kin.pos(i, sa.link);
        const Eigen::Vector3d cb = kin.rot(i, sb.link) * sb.p + kin.pos(i, sb.link);
        const double overlap = sa.r + sb.r - (ca - cb).norm();
        if (overlap > 0.0) keep_max(r.self_penetration, overlap, i, dt);
      }
  }
  return r;
}

}  // namespace trajopt
