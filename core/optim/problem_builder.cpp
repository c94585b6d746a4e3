#include "core/optim/problem_builder.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "core/kinematics/so3.hpp"
#include "core/optim/stepping_guess.hpp"
#include "core/optim/velocity_ramp.hpp"

namespace trajopt {

namespace {

// The root position at time t on the polyline from the start through the waypoints, sorted by
// time (held after the last).
Eigen::Vector3d root_path_guess(const std::vector<std::pair<double, Eigen::Vector3d>>& wps, const Eigen::Vector3d& start,
                                double t) {
  double t0 = 0.0;
  Eigen::Vector3d p0 = start;
  for (const auto& [t1, p1] : wps) {
    if (t <= t1) return t1 > t0 ? Eigen::Vector3d(p0 + (p1 - p0) * ((t - t0) / (t1 - t0))) : p1;
    t0 = t1;
    p0 = p1;
  }
  return p0;
}

// Frame index nearest to time t, kept where the residual is defined (i >= 2).
int frame_at(double t, double dt, int F) {
  return std::clamp(static_cast<int>(std::lround(t / dt)), 2, F - 1);
}

}  // namespace

TrajectoryProblem build_problem(const ProblemInputs& in) {
  const Task& task = *in.task;
  TrajectoryProblem p;
  p.dynamics = in.dynamics;
  p.dynamics.finalize();
  const RobotModel& robot = *p.dynamics.robot;
  const int n = robot.num_coords(), nr = robot.num_root();
  const int F = task.horizon.num_frames();
  p.spline = CubicBSpline(F, CubicBSpline::spans_for(F, task.horizon.frames_per_span));
  p.constrained = robot.base == BaseType::Floating;
  p.layout = make_constraint_layout(p.spline, task.solver.dynamics_constraint);
  p.threads = task.solver.threads;
  const double dt = task.horizon.dt;

  Eigen::Vector3d guess_velocity = Eigen::Vector3d::Zero();
  double guess_yaw_rate = 0.0;  // [rad/s]
  double guess_ramp = 0.0;      // [s] the target's start-up ramp (velocity_ramp.hpp)
  std::vector<std::pair<double, Eigen::Vector3d>> root_waypoints;  // (time [s], root position [m])
  for (size_t oi = 0; oi < task.objectives.size(); ++oi) {
    const ObjectiveSpec& o = task.objectives[oi];
    const double w = o.weight;
    if (o.type == "torque") {
      p.terms.push_back(make_torque_term(w, robot));
    } else if (o.type == "torque_limit") {
      p.terms.push_back(make_torque_limit_term(w, robot));
    } else if (o.type == "joint_limit") {
      p.terms.push_back(make_joint_limit_term(w, robot));
    } else if (o.type == "speed_limit") {
      p.terms.push_back(make_speed_limit_term(w, robot));
    } else if (o.type == "root_wrench") {
      if (nr) p.terms.push_back(make_root_wrench_term(w));
    } else if (o.type == "root_velocity") {
      const double yaw0 = nr ? so3::to_rpy(so3::exp(in.x_initial.segment<3>(3))).z() : 0.0;
      p.terms.push_back(make_root_velocity_term(w, o.velocity, o.has_yaw_rate, o.yaw_rate, yaw0, o.ramp));
      guess_velocity = o.velocity;
      guess_ramp = o.ramp;
      if (o.has_yaw_rate) guess_yaw_rate = o.yaw_rate;
    } else if (o.type == "com_velocity") {
      p.terms.push_back(make_com_velocity_term(w, o.velocity, o.ramp));
      guess_velocity = o.velocity;
      guess_ramp = o.ramp;
    } else if (o.type == "root_height") {
      p.terms.push_back(make_root_height_term(w, o.height));
    } else if (o.type == "upright") {
      p.terms.push_back(make_upright_term(w));
    } else if (o.type == "heading") {
      p.terms.push_back(make_heading_term(w, o.yaw, o.has_yaw_rate, o.yaw_rate, o.ramp));
      if (o.has_yaw_rate) {
        guess_yaw_rate = o.yaw_rate;
        guess_ramp = o.ramp;
      }
    } else if (o.type == "frame_target") {
      std::vector<int> frames;
      std::vector<Eigen::Vector3d> targets;
      for (const Waypoint& wp : o.waypoints) {
        frames.push_back(frame_at(wp.time, dt, F));
        targets.push_back(wp.position);
      }
      const int fi = robot.find_frame(o.frame);
      p.terms.push_back(make_frame_target_term(w, fi, frames, targets));
      // Waypoints of the root link's own origin also shape the initial guess (below).
      const Frame& fr = robot.frames[static_cast<size_t>(fi)];
      if (nr && w > 0.0 && fr.link == 0 && fr.t.norm() < 1e-12)
        for (const Waypoint& wp : o.waypoints) root_waypoints.emplace_back(wp.time, wp.position);
    } else if (o.type == "nominal_pose") {
      Eigen::VectorXd q = in.x_initial.tail(n - nr);
      for (const auto& [name, value] : o.joints) q(robot.find_coord(name) - nr) = value;
      p.terms.push_back(make_nominal_pose_term(w, q));
    } else if (o.type == "smoothness") {
      p.terms.push_back(make_smoothness_term(w, robot));
    } else if (o.type == "contact_slip") {
      if (!p.dynamics.contacts.empty())
        p.terms.push_back(make_contact_slip_term(w, static_cast<int>(p.dynamics.contacts.size()),
                                                 kLoadedFraction * p.body_weight()));
    } else if (o.type == "slip_limit") {
      if (!p.dynamics.contacts.empty())
        p.terms.push_back(make_slip_limit_term(w, static_cast<int>(p.dynamics.contacts.size()),
                                               kLoadedFraction * p.body_weight(), o.slip_speed));
    } else {
      throw std::invalid_argument("unknown objective type '" + o.type + "'");
    }
    p.term_objective.resize(p.terms.size(), static_cast<int>(oi));  // an objective gives at most one term
  }
  if (in.residual_offset.size() > 0) {
    if (in.residual_offset.rows() != p.residual_rows() || in.residual_offset.cols() != F)
      throw std::invalid_argument("residual offset: expected " + std::to_string(p.residual_rows()) + " x " + std::to_string(F));
    p.residual_offset = in.residual_offset;
  }

  // Initial guess: the start pose at every control point, the root translated along the target
  // velocity (or through the root's own waypoints, linearly in time, when a frame_target names
  // the root link: a jump's apex then starts in the air) and turned about the world z axis at
  // the target yaw rate, at the control points' Greville abscissae (their "times"). Without the turn a turning task starts at a local
  // minimum that does not turn (measured: the spider's 90-degree turn in place reached 10 degrees).
  const int Z = p.spline.num_control_points();
  const double T = task.horizon.duration;
  std::sort(root_waypoints.begin(), root_waypoints.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  p.C0.resize(n, Z);
  const Eigen::Matrix3d R0 = nr ? so3::exp(in.x_initial.segment<3>(3)) : Eigen::Matrix3d::Identity();
  Eigen::Vector3d w_prev = nr ? Eigen::Vector3d(in.x_initial.segment<3>(3)) : Eigen::Vector3d::Zero();
  for (int j = 0; j < Z; ++j) {
    const double u = p.spline.greville(j);
    p.C0.col(j) = in.x_initial;
    if (!nr) continue;
    const double travelled = ramp_distance(u * T, guess_ramp);  // [s] at the full target (velocity_ramp.hpp)
    p.C0.col(j).head<3>() += guess_velocity * travelled;
    if (!root_waypoints.empty()) p.C0.col(j).head<3>() = root_path_guess(root_waypoints, in.x_initial.head<3>(), u * T);
    if (guess_yaw_rate != 0.0) {
      const double yaw = guess_yaw_rate * travelled;
      Eigen::Vector3d w = so3::log(Eigen::Matrix3d(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())) * R0);
      // Continue the rotation vector (it may pass pi) rather than wrap it.
      const double a = w.norm();
      if (a > 1e-12) {
        Eigen::Vector3d best = w;
        for (int k : {-2, -1, 1, 2}) {
          const Eigen::Vector3d c = w * (1.0 + 2.0 * M_PI * k / a);
          if ((c - w_prev).norm() < (best - w_prev).norm()) best = c;
        }
        w = best;
      }
      p.C0.col(j).segment<3>(3) = w;
      w_prev = w;
    }
  }
  // The stepping guess (stepping_guess.hpp) on top, where the task asks for it and walks or
  // turns: measured per frame on 2026-12-15 (docs/results.md), it halves the spider walk's peak
  // torque and lets the biped walk converge; the quadruped's trot came out worse with it.
  const bool walking = guess_velocity.head<2>().norm() > 0.0 || guess_yaw_rate != 0.0;
  if (nr && task.solver.initial_guess == InitialGuess::Stepping && walking && root_waypoints.empty() &&
      !p.dynamics.contacts.empty()) {
    SteppingParams sp;
    sp.step_length = task.solver.step_length;
    const Eigen::MatrixXd planned = p.spline.evaluate(p.C0);
    p.C0 = p.spline.fit(stepping_guess(robot, p.dynamics.contacts, p.dynamics.terrain, in.x_initial,
                                       planned.topRows(nr), dt, sp));
  }
  if (in.warm_start_frames) {
    const Eigen::MatrixXd& W = *in.warm_start_frames;
    if (W.rows() != n) throw std::invalid_argument("warm start: wrong number of coordinates");
    // Resample to this horizon's frames (nearest earlier frame), then fit control points.
    Eigen::MatrixXd Xw(n, F);
    for (int i = 0; i < F; ++i) Xw.col(i) = W.col(std::min<Eigen::Index>(i, W.cols() - 1));
    // Those frames start at the start pose as the continuation lifted it onto its contacts
    // (continuation.cpp), and the start pinned below is the unlifted one, which the continuation
    // lifts again together with the whole iterate: without this shift the motion would be lifted
    // twice (on the 15-degree slope by centimetres: the hexapod's second scheduled solve started
    // at 17 mg of root residual where the first had ended at 1e-7 mg).
    if (robot.base == BaseType::Floating) Xw.row(2).array() -= W(2, 0) - in.x_initial(2);
    p.C0 = p.spline.fit(Xw);
  }
  p.fixed.assign(static_cast<size_t>(Z), 0);
  p.C0.col(0) = p.C0.col(1) = in.x_initial;  // start pose, zero start velocity
  p.fixed[0] = p.fixed[1] = 1;
  if (in.x_final) {
    p.C0.col(Z - 1) = p.C0.col(Z - 2) = *in.x_final;
    p.fixed[static_cast<size_t>(Z - 1)] = p.fixed[static_cast<size_t>(Z - 2)] = 1;
  }
  if (in.add_initial_noise && task.solver.initial_noise > 0.0) {
    std::mt19937 rng(static_cast<unsigned>(task.solver.seed));
    std::normal_distribution<double> g(0.0, task.solver.initial_noise);
    for (int j = 0; j < Z; ++j)
      if (!p.fixed[static_cast<size_t>(j)])
        for (int a = 0; a < n; ++a) p.C0(a, j) += g(rng);
  }
  return p;
}

}  // namespace trajopt
