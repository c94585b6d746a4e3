#pragma once
// A plain description of one objective term: its type, weight and every parameter the CPU term
// holds, so that a backend which cannot call ResidualTerm::evaluate (the CUDA backend) evaluates
// the same residual. ResidualTerm::spec() returns it; fields a type does not use keep their
// defaults. Units as in residual_terms.cpp.
#include <Eigen/Core>
#include <vector>

namespace trajopt {

enum class TermType {  // new types go last (tests/gpu/test_device_evaluation.cpp counts them)
  Torque,
  TorqueLimit,
  RootWrench,
  RootVelocity,
  ComVelocity,
  RootHeight,
  Upright,
  Heading,
  FrameTarget,
  NominalPose,
  Smoothness,
  JointLimit,
  ContactSlip,  // rows / 3 spheres: the first of the dynamics model's contact spheres; eps is the model's current smoothing
  SpeedLimit,   // rows 2 x actuated: frame i's joint speeds, then frame i-1's (non-zero at i = 2 only)
  SlipLimit,    // rows: spheres, the first of the dynamics model's contact spheres (as ContactSlip)
};

// slip_limit's smoothing of its excess and floor under the speed, as fractions of the allowed
// speed s (eps = 0.05 s as the limit terms smooth theirs; eta = 0.1 s keeps |v_t| differentiable
// at 0); one definition for both backends.
inline constexpr double kSlipLimitSmoothing = 0.05;
inline constexpr double kSlipLimitSpeedFloor = 0.1;

struct TermSpec {
  TermType type = TermType::Torque;
  double weight = 0.0;                                  // w; residuals carry sqrt(w)
  int rows = 0;                                         // rows of r_i
  // root_velocity, com_velocity: the target velocity [m/s].
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  // root_velocity, heading: whether a yaw rate was given, and the rate [rad/s] (heading: 0 when
  // none was given, as the term holds it).
  bool has_yaw_rate = false;
  double yaw_rate = 0.0;
  double initial_yaw = 0.0;                             // root_velocity: heading frame at t = 0 [rad]
  double ramp = 0.0;                                    // root_velocity, com_velocity, heading: start-up ramp [s]
  double yaw = 0.0;                                     // heading: target yaw at t = 0 [rad]
  double height = 0.0;                                  // root_height [m]
  // frame_target: the robot frame (RobotModel::frames index), and the frames i with their world
  // targets [m] (the first match of i counts).
  int frame = -1;
  std::vector<int> frames;
  std::vector<Eigen::Vector3d> targets;
  Eigen::VectorXd q_nominal;                            // nominal_pose: actuated coordinates [rad or m]
  // torque_limit: the root coordinates skipped, and the effort limit of each actuated
  // coordinate [N m or N] (<= 0: not penalized).
  int num_root = 0;
  std::vector<double> effort;
  // joint_limit (num_root as above): per actuated coordinate its limits [rad or m], whether it is
  // penalized (1) or unlimited (0), and the smoothing eps [rad or m].
  std::vector<double> lower, upper;
  std::vector<int> limited;
  double smoothing = 0.0;
  double load = 0.0;                                    // contact_slip, slip_limit: the load scale L [N]
  double slip_speed = 0.0;                              // slip_limit: the allowed tangential speed s [m/s]
  std::vector<double> speed;                            // speed_limit (num_root as above): URDF velocity limits [rad/s or m/s], <= 0: none
};

}  // namespace trajopt
