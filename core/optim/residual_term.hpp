#pragma once
// Objective terms (method.md section 5): E = sum_i |r_i|^2, every r_i a weighted residual of at
// most three consecutive frames. Each term gives its value and its Jacobians with respect to
// x_i, x_{i-1} and x_{i-2} side by side (Crocoddyl style), so a new term never touches the solver;
// tests/core/test_residual_terms.cpp checks every term against central differences.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "core/dynamics/dynamics_model.hpp"
#include "core/dynamics/dynamics_residual.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "core/optim/term_spec.hpp"

namespace trajopt {

// What a term may read at frame i (i >= 2): the configurations, the kinematics of all frames
// and the dynamics of frame i.
struct FrameContext {
  const DynamicsModel& model;
  const Eigen::MatrixXd& X;
  const KinematicsBatch& kin;
  const DynamicsBatch& dyn;
  int i = 2;
  [[nodiscard]] double dt() const { return model.dt; }
  [[nodiscard]] double time() const { return i * model.dt; }
  [[nodiscard]] int n() const { return model.robot->num_coords(); }
};

class ResidualTerm {
 public:
  virtual ~ResidualTerm() = default;
  [[nodiscard]] virtual std::string name() const = 0;
  [[nodiscard]] virtual int rows() const = 0;
  // Terms may be active at some frames only (a waypoint); inactive frames give zero rows.
  [[nodiscard]] virtual bool active(int /*i*/) const { return true; }
  // r: rows(); J: rows() x 3n, the blocks d r / d x_i, d x_{i-1}, d x_{i-2} side by side.
  virtual void evaluate(const FrameContext& ctx, Eigen::Ref<Eigen::VectorXd> r, Eigen::Ref<Eigen::MatrixXd> J,
                        bool derivatives) const = 0;
  // The term as plain data (type, weight, parameters), for backends that evaluate it themselves.
  [[nodiscard]] virtual TermSpec spec() const = 0;

 protected:
  // The part of spec() every term shares: its type, weight and rows().
  [[nodiscard]] TermSpec base_spec(TermType type, double weight) const {
    TermSpec t;
    t.type = type;
    t.weight = weight;
    t.rows = rows();
    return t;
  }
};

using TermList = std::vector<std::unique_ptr<ResidualTerm>>;

// Factories, one per objective type of the task format (docs/task-format.md).
std::unique_ptr<ResidualTerm> make_torque_term(double weight, const RobotModel& robot);
std::unique_ptr<ResidualTerm> make_torque_limit_term(double weight, const RobotModel& robot);
std::unique_ptr<ResidualTerm> make_root_wrench_term(double weight);
// Velocity targets start at rest: they are scaled by the start-up ramp s(t) of duration `ramp`
// [s] (core/optim/velocity_ramp.hpp; 0: the full target from t = 0), and a yaw rate turns the
// heading by rate x D(t). With a yaw rate the target velocity is given in the heading frame
// psi(t) = initial_yaw + rate D(t).
std::unique_ptr<ResidualTerm> make_root_velocity_term(double weight, const Eigen::Vector3d& velocity, bool has_yaw_rate,
                                                      double yaw_rate, double initial_yaw, double ramp = 0.0);
std::unique_ptr<ResidualTerm> make_com_velocity_term(double weight, const Eigen::Vector3d& velocity, double ramp = 0.0);
std::unique_ptr<ResidualTerm> make_root_height_term(double weight, double height);
std::unique_ptr<ResidualTerm> make_upright_term(double weight);
std::unique_ptr<ResidualTerm> make_heading_term(double weight, double yaw, bool has_yaw_rate, double yaw_rate, double ramp = 0.0);
std::unique_ptr<ResidualTerm> make_frame_target_term(double weight, int frame, std::vector<int> frames,
                                                     std::vector<Eigen::Vector3d> targets);
std::unique_ptr<ResidualTerm> make_nominal_pose_term(double weight, Eigen::VectorXd q_nominal);
std::unique_ptr<ResidualTerm> make_smoothness_term(double weight, const RobotModel& robot);
// core/optim/joint_limit_term.cpp: the excursion of each actuated joint beyond its URDF limits.
std::unique_ptr<ResidualTerm> make_joint_limit_term(double weight, const RobotModel& robot);
// core/optim/speed_limit_term.cpp: the backward-difference speed of each actuated joint beyond its
// URDF velocity limit.
std::unique_ptr<ResidualTerm> make_speed_limit_term(double weight, const RobotModel& robot);
// core/optim/contact_slip_term.cpp: the first `spheres` contact spheres of the dynamics model;
// `load` [N] the normal force at which a sphere's sliding is priced at 63% of its full weight
// (kLoadedFraction of the body weight).
std::unique_ptr<ResidualTerm> make_contact_slip_term(double weight, int spheres, double load);
// core/optim/slip_limit_term.cpp: the tangential speed beyond `speed` [m/s] of the first `spheres`
// contact spheres, gated by the load as contact_slip is (`load` as there).
std::unique_ptr<ResidualTerm> make_slip_limit_term(double weight, int spheres, double load, double speed);

}  // namespace trajopt
