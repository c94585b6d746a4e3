#pragma once
// The physical validity of a motion (issue 7 item 1): how far a Trajectory is from one a real
// robot could perform. Every figure carries its unit (in the field's comment) and its worst
// frame; definitions and units are in docs/report.md. Reads a Trajectory (make_trajectory)
// and the DynamicsModel it was computed with; pure, no I/O (io/report_writer formats it).
#include <string>
#include <vector>

#include "core/dynamics/dynamics_model.hpp"
#include "core/trajectory/trajectory.hpp"

namespace trajopt {

struct ReportOptions {
  double load_fraction = kLoadedFraction;  // a contact is loaded while its normal force > this x body weight
  // Forces, torques and the residual are those of FD_i, which needs frames i-2..i: make_trajectory
  // gives frames 0 and 1 zero contact forces and copies frame 2's torques and residual there.
  // Force-derived figures (residual, slip, torque, gait) start at this frame.
  int first_force_frame = 2;
};

// A figure and where it is worst (frame -1: no frame qualifies, e.g. nothing penetrates; value 0).
struct WorstValue {
  double value = 0.0;
  int frame = -1;
  double time = 0.0;  // [s] = frame * dt
};

// A per-joint peak against its URDF limit: the joint with the largest ratio |value| / limit
// among joints that have a limit; when none has one, the largest |value| (limit and ratio 0).
// For the excursion: the joint furthest beyond its limits (frame -1, joint "" when none is).
struct JointPeak {
  double value = 0.0;  // |torque| [N m or N], |speed| [rad/s or m/s], or excursion [rad or m]
  double limit = 0.0;  // the URDF limit (0: none given)
  double ratio = 0.0;  // value / limit (0 when no limit)
  std::string joint;   // coordinate name ("" when the robot has no actuated joint)
  int frame = -1;
  double time = 0.0;   // [s]
};

// One contact sphere's row of the gait diagram.
struct GaitRow {
  std::string contact;        // the sphere's name ("<urdf link>/<index>")
  std::string link;           // the reduced link it moves with
  std::vector<char> loaded;   // per frame: normal force > load_fraction x body weight
  double duty_factor = 0.0;   // loaded frames / frames from first_force_frame on [-]
  int touchdowns = 0;         // unloaded -> loaded transitions from first_force_frame on
};

struct ValidityReport {
  int frames = 0;
  double dt = 0.0;                 // [s]
  double duration = 0.0;           // [s] = (frames - 1) dt
  double body_weight = 0.0;        // m |g| [N]
  double lever_arm = 0.0;          // l: height of the centre of mass above the terrain at frame 0 [m] (>= 1 cm)
  double load_threshold = 0.0;     // load_fraction x body weight [N]
  bool floating_base = true;
  WorstValue root_force_residual;  // max_i |force rows of the root residual| / body weight [-]
  WorstValue root_torque_residual; // max_i |torque rows| / (body weight x lever_arm) [-]
  WorstValue root_force_residual_abs;   // the same frame's |force rows| [N]
  WorstValue root_torque_residual_abs;  // the same frame's |torque rows| [N m]
  WorstValue max_penetration;      // max over frames and spheres of the penetration, >= 0 [m]
  double mean_penetration = 0.0;   // mean over the (frame, sphere) samples that penetrate [m]
  WorstValue max_slip;             // max tangential speed of a loaded sphere [m/s]
  std::string slip_contact;        // the sphere that slips most ("" when none is loaded)
  JointPeak peak_torque;           // [N m or N]
  JointPeak peak_speed;            // [rad/s or m/s]
  JointPeak joint_limit_excursion; // beyond [lower, upper], >= 0 [rad or m]
  bool self_collision = false;     // whether the task checks self-collision
  WorstValue self_penetration;     // max overlap r_a + r_b - |c_a - c_b| of a checked pair, >= 0 [m]
  double energy = 0.0;             // sum_i sum_j |u_j v_j| dt over frames 1..F-1 [J]
  std::vector<GaitRow> gait;       // one row per contact sphere
};

// The report of `tr`, a trajectory of `model` (make_trajectory(model, X)).
ValidityReport validity_report(const DynamicsModel& model, const Trajectory& tr, const ReportOptions& opt = {});

}  // namespace trajopt
