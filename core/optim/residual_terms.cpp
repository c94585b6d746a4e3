// The objective terms. Each class: rows, value, and Jacobians with respect to (x_i, x_{i-1},
// x_{i-2}) in one evaluate(), derived in the comment above it. Units of each residual are stated;
// the weight w enters as sqrt(w) so that E = sum w |residual|^2.
#include <cmath>

#include "core/dynamics/contact_force.hpp"
#include "core/kinematics/so3.hpp"
#include "core/optim/residual_term.hpp"
#include "core/optim/smooth_excess.hpp"
#include "core/optim/velocity_ramp.hpp"

namespace trajopt {

namespace {

using Eigen::Vector3d;

// Joint torques u_i = FD_i[actuated rows] [N m]; J = the same rows of D_{i,s}.
class TorqueTerm final : public ResidualTerm {
 public:
  TorqueTerm(double w, const RobotModel& rb) : w_(w), sw_(std::sqrt(w)), rows_(rb.num_actuated()) {}
  std::string name() const override { return "torque"; }
  int rows() const override { return rows_; }
  void evaluate(const FrameContext& c, Eigen::Ref<Eigen::VectorXd> r, Eigen::Ref<Eigen::MatrixXd> J,
                bool derivatives) const override {
    const int n = c.n();
    r = sw_ * c.dyn.FD.col(c.i).tail(rows_);
    if (derivatives)
      for (int s = 0; s < 3; ++s) J.middleCols(s * n, n) = sw_ * c.dyn.jac(c.i, s).bottomRows(rows_);
  }

  TermSpec spec() const override {
    return base_spec(TermType::Torque, w_);
  }

 private:
  double w_, sw_;
  int rows_;
};

// Smooth two-sided excess of |u_j| over the URDF effort e_j [N m]:
// r_j = sp(u_j - e_j) - sp(-u_j - e_j), sp(z) = eps softplus(z / eps), eps = 5% of e_j.
class TorqueLimitTerm final : public ResidualTerm {
 public:
  TorqueLimitTerm(double w, const RobotModel& rb)
      : w_(w), sw_(std::sqrt(w)), rows_(rb.num_actuated()), nr_(rb.num_root()) {
    for (int j = 0; j < rows_; ++j) effort_.push_back(rb.limits[static_cast<size_t>(nr_ + j)].effort);
  }
  std::string name() const override { return "torque_limit"; }
  int rows() const override { return rows_; }
  void evaluate(const FrameContext& c, Eigen::Ref<Eigen::VectorXd> r, Eigen::Ref<Eigen::MatrixXd> J,
                bool derivatives) const override {
    const int n = c.n();
    for (int j = 0; j < rows_; ++j) {
      const double e = effort_[static_cast<size_t>(j)];
      if (!(e > 0.0)) {
        r(j) = 0.0;
        if (derivatives) J.row(j).setZero();
        continue;
      }
      const SmoothExcess x = smooth_excess(c.dyn.FD(nr_ + j, c.i), e, 0.05 * e, sw_);
      r(j) = x.value;
      if (derivatives)
        for (int s = 0; s < 3; ++s) J.block(j, s * n, 1, n) = x.slope * c.dyn.jac(c.i, s).row(nr_ + j);
    }
  }

  TermSpec spec() const override {
    TermSpec t = base_spec(TermType::TorqueLimit, w_);
    t.num_root = nr_;
    t.effort = effort_;
    return t;
  }

 private:
  double w_, sw_;
  int rows_, nr_;
  std::vector<double> effort_;  // [N m or N] per actuated coordinate, <= 0: unlimited
};

// The root wrench residual of each frame, FD_i[root rows] [N, N m]: the per-frame form of the
// dynamics constraint, which the Galerkin projection holds only in a weak sense.
class RootWrenchTerm final : public ResidualTerm {
 public:
  explicit RootWrenchTerm(double w) : w_(w), sw_(std::sqrt(w)) {}
  std::string name() const override { return "root_wrench"; }
  int rows() const override { return 6; }
  void evaluate(const FrameContext& c, Eigen::Ref<Eigen::VectorXd> r, Eigen::Ref<Eigen::MatrixXd> J,
                bool derivatives) const override {
    const int n = c.n();
    r = sw_ * c.dyn.FD.col(c.i).head<6>();
    if (derivatives)
      for (int s = 0; s < 3; ++s) J.middleCols(s * n, n) = sw_ * c.dyn.jac(c.i, s).topRows<6>();
  }

  TermSpec spec() const override {
    return base_spec(TermType::RootWrench, w_);
  }

 private:
  double w_, sw_;
};

// Root velocity (p_i - p_{i-1})/dt against a target [m/s] (world frame, or the heading frame
// turning at yaw_rate when one is given), and with a yaw rate the turning rate
// omega_z = vee(R_i R_{i-1}^T)_z / dt [rad/s] against it as a fourth row; both targets scaled
// by the start-up ramp s(t) (velocity_ramp.hpp).
class RootVelocityTerm final : public ResidualTerm {
 public:
  RootVelocityTerm(double w, Vector3d v, bool has_rate, double rate, double yaw0, double ramp)
      : w_(w), sw_(std::sqrt(w)), v_(std::move(v)), has_rate_(has_rate), rate_(rate), yaw0_(yaw0), ramp_(ramp) {}
  std::string name() const override { return "root_velocity"; }
  int rows() const override { return has_rate_ ? 4 : 3; }
  void evaluate(const FrameContext& c, Eigen::Ref<Eigen::VectorXd> r, Eigen::Ref<Eigen::MatrixXd> J,
                bool derivatives) const override {
    const int n = c.n();
    const double dt = c.dt();
    const double s = ramp_factor(c.time(), ramp_);
    Vector3d target = s * v_;
    if (has_rate_) {
      const double psi = yaw0_ + rate_ * ramp_distance(c.time(), ramp_);
      target = Eigen::AngleAxisd(psi, Vector3d::UnitZ()) * target;
    }
    r.head<3>() = sw_ * ((c.X.col(c.i).head<3>() - c.X.col(c.i - 1).head<3>()) / dt - target);
    if (derivatives) {
      J.setZero();
      J.block<3, 3>(0, 0) = sw_ / dt * Eigen::Matrix3d::Identity();
      J.block<3, 3>(0, n) = -sw_ / dt * Eigen::Matrix3d::Identity();
    }
    if (!has_rate_) return;
    // Q = R_i R_{i-1}^T; omega = vee(Q - Q^T)/2 / dt; dQ/dw_m (frame i) = [a_m] Q,
    // dQ/dw_m (frame i-1) = -Q [a'_m] (a' the twists at frame i-1).
    const Eigen::Matrix3d& Ri = c.kin.rot(c.i, 0);
    const Eigen::Matrix3d& Rp = c.kin.rot(c.i - 1, 0);
    const Eigen::Matrix3d Q = Ri * Rp.transpose();
    const auto omega_z = [&](const Eigen::Matrix3d& M) { return 0.5 * (M(1, 0) - M(0, 1)) / dt; };
    r(3) = sw_ * (omega_z(Q) - s * rate_);
    if (!derivatives) return;
    for (int m = 0; m < 3; ++m) {
      J(3, 3 + m) = sw_ * omega_z(so3::skew(c.kin.ang(c.i, 3 + m)) * Q);
      J(3, n + 3 + m) = sw_ * omega_z(-Q * so3::skew(c.kin.ang(c.i - 1, 3 + m)));
    }
  }

  TermSpec spec() const override {
    TermSpec t = base_spec(TermType::RootVelocity, w_);
    t.velocity = v_;
    t.has_yaw_rate = has_rate_;
    t.yaw_rate = rate_;
    t.initial_yaw = yaw0_;
    t.ramp = ramp_;
    return t;
  }

 private:
  double w_, sw_;
  Vector3d v_;
  bool has_rate_;
  double rate_, yaw0_, ramp_;
};

// First moment of every subtree in the world, S1_k = sum (R s + m t), and subtree masses.
void subtree_moments(const FrameContext& c, int f, std::vector<Vector3d>& S1, std::vector<double>& m) {
  const RobotModel& rb = *c.model.robot;
  const int K = rb.num_links();
  S1.assign(static_cast<size_t>(K), Vector3d::Zero());
  m.assign(static_cast<size_t>(K), 0.0);
  for (int k = K - 1; k >= 0; --k) {
    const auto ks = static_cast<size_t>(k);
    const MassMoments& mm = rb.links[ks].moments;
    S1[ks] += c.kin.rot(f, k) * mm.s + mm.m * c.kin.pos(f, k);
    m[ks] += mm.m;
    if (k > 0) {
      const auto p = static_cast<size_t>(rb.links[ks].parent);
      S1[p] += S1[ks];
      m[p] += m[ks];
    }
  }
}

// Centre-of-mass velocity (com_i - com_{i-1})/dt against a target [m/s]. With S1 the subtree
// first moments, d com / d x_j = (a_j x S1_j + m_j v_j) / M.
class ComVelocityTerm final : public ResidualTerm {
 public:
  ComVelocityTerm(double w, Vector3d v, double ramp) : w_(w), sw_(std::sqrt(w)), v_(std::move(v)), ramp_(ramp) {}
  std::string name() const override { return "com_velocity"; }
  int rows() const override { return 3; }
  void evaluate(const FrameContext& c, Eigen::Ref<Eigen::VectorXd> r, Eigen::Ref<Eigen::MatrixXd> J,
                bool derivatives) const override {
    const int n = c.n();
    const double dt = c.dt();
    std::vector<Vector3d> S1i, S1p;
    std::vector<double> mi, mp;
    subtree_moments(c, c.i, S1i, mi);
    subtree_moments(c, c.i - 1, S1p, mp);
    const double M = mi[0];
    r = sw_ * ((S1i[0] - S1p[0]) / (M * dt) - ramp_factor(c.time(), ramp_) * v_);
    if (!derivatives) return;
    J.setZero();
    for (int j = 0; j < n; ++j) {
      const auto lj = static_cast<size_t>(c.model.robot->coord_link[static_cast<size_t>(j)]);
      J.col(j) = sw_ / (M * dt) * (c.kin.ang(c.i, j).cross(S1i[lj]) + mi[lj] * c.kin.lin(c.i, j));
      J.col(n + j) = -sw_ / (M * dt) * (c.kin.ang(c.i - 1, j).cross(S1p[lj]) + mp[lj] * c.kin.lin(c.i - 1, j));
    }
  }

  TermSpec spec() const override {
    TermSpec t = base_spec(TermType::ComVelocity, w_);
    t.velocity = v_;
    t.ramp = ramp_;
    return t;
  }

 private:
  double w_, sw_;
  Vector3d v_;
  double ramp_;
};

// Root height p_z - h [m].
class RootHeightTerm final : public ResidualTerm {
 public:
  RootHeightTerm(double w, double h) : w_(w), sw_(std::sqrt(w)), h_(h) {}
  std::string name() const override { return "root_height"; }
  int rows() const override { return 1; }
  void evaluate(const FrameContext& c, Eigen::Ref<Eigen::VectorXd> r, Eigen::Ref<Eigen::MatrixXd> J,
                bool derivatives) const override {
    r(0) = sw_ * (c.X(2, c.i) - h_);
    if (derivatives) {
      J.setZero();
      J(0, 2) = sw_;
    }
  }

  TermSpec spec() const override {
    TermSpec t = base_spec(TermType::RootHeight, w_);
    t.height = h_;
    return t;
  }

 private:
  double w_, sw_, h_;
};

// Upright: the horizontal part of the root's z axis, (R e_z)_xy [-]; d(R e)/dw_m = a_m x (R e).
class UprightTerm final : public ResidualTerm {
 public:
  explicit UprightTerm(double w) : w_(w), sw_(std::sqrt(w)) {}
  std::string name() const override { return "upright"; }
  int rows() const override { return 2; }
  void evaluate(const FrameContext& c, Eigen::Ref<Eigen::VectorXd> r, Eigen::Ref<Eigen::MatrixXd> J,
                bool derivatives) const override {
    const Vector3d z = c.kin.rot(c.i, 0).col(2);
    r = sw_ * z.head<2>();
    if (!derivatives) return;
    J.setZero();
    for (int m = 0; m < 3; ++m) J.col(3 + m) = sw_ * c.kin.ang(c.i, 3 + m).cross(z).head<2>();
  }

  TermSpec spec() const override {
    return base_spec(TermType::Upright, w_);
  }

 private:
  double w_, sw_;
};

// Heading: the root's x axis in the ground plane against (cos psi, sin psi) [-], with
// psi = yaw + yaw_rate D(t) (a turn; D the start-up ramp's integral, velocity_ramp.hpp) or the
// constant yaw.
class HeadingTerm final : public ResidualTerm {
 public:
  HeadingTerm(double w, double yaw, bool has_rate, double rate, double ramp)
      : w_(w), sw_(std::sqrt(w)), yaw_(yaw), rate_(has_rate ? rate : 0.0), ramp_(ramp), has_rate_(has_rate) {}
  std::string name() const override { return "heading"; }
  int rows() const override { return 2; }
  void evaluate(const FrameContext& c, Eigen::Ref<Eigen::VectorXd> r, Eigen::Ref<Eigen::MatrixXd> J,
                bool derivatives) const override {
    const Vector3d x = c.kin.rot(c.i, 0).col(0);
    const double psi = yaw_ + rate_ * ramp_distance(c.time(), ramp_);
    r = sw_ * (x.head<2>() - Eigen::Vector2d(std::cos(psi), std::sin(psi)));
    if (!derivatives) return;
    J.setZero();
    for (int m = 0; m < 3; ++m) J.col(3 + m) = sw_ * c.kin.ang(c.i, 3 + m).cross(x).head<2>();
  }

  TermSpec spec() const override {
    TermSpec t = base_spec(TermType::Heading, w_);
    t.yaw = yaw_;
    t.has_yaw_rate = has_rate_;
    t.yaw_rate = rate_;
    t.ramp = ramp_;
    return t;
  }

 private:
  double w_, sw_, yaw_, rate_, ramp_;
  bool has_rate_;
};

// A frame's origin at given frames against world targets [m]; d P / d x_j = a_j x P + v_j for
// the coordinates that move the frame's link.
class FrameTargetTerm final : public ResidualTerm {
 public:
  FrameTargetTerm(double w, int frame, std::vector<int> frames, std::vector<Vector3d> targets)
      : w_(w), sw_(std::sqrt(w)), frame_(frame), frames_(std::move(frames)), targets_(std::move(targets)) {}
  std::string name() const override { return "frame_target"; }
  int rows() const override { return 3; }
  bool active(int i) const override { return index(i) >= 0; }
  void evaluate(const FrameContext& c, Eigen::Ref<Eigen::VectorXd> r, Eigen::Ref<Eigen::MatrixXd> J,
                bool derivatives) const override {
    const int w = index(c.i);
    if (derivatives) J.setZero();
    if (w < 0) {
      r.setZero();
      return;
    }
    const Frame& fr = c.model.robot->frames[static_cast<size_t>(frame_)];
    const Vector3d P = c.kin.rot(c.i, fr.link) * fr.t + c.kin.pos(c.i, fr.link);
    r = sw_ * (P - targets_[static_cast<size_t>(w)]);
    if (!derivatives) return;
    for (int j = 0; j < c.n(); ++j)
      if (c.model.robot->is_ancestor_or_self(c.model.robot->coord_link[static_cast<size_t>(j)], fr.link))
        J.col(j) = sw_ * (c.kin.ang(c.i, j).cross(P) + c.kin.lin(c.i, j));
  }

  TermSpec spec() const override {
    TermSpec t = base_spec(TermType::FrameTarget, w_);
    t.frame = frame_;
    t.frames = frames_;
    t.targets = targets_;
    return t;
  }

 private:
  int index(int i) const {
    for (size_t k = 0; k < frames_.size(); ++k)
      if (frames_[k] == i) return static_cast<int>(k);
    return -1;
  }
  double w_, sw_;
  int frame_;
  std::vector<int> frames_;
  std::vector<Vector3d> targets_;
};

// Joint coordinates against a nominal pose [rad or m].
class NominalPoseTerm final : public ResidualTerm {
 public:
  NominalPoseTerm(double w, Eigen::VectorXd q) : w_(w), sw_(std::sqrt(w)), q_(std::move(q)) {}
  std::string name() const override { return "nominal_pose"; }
  int rows() const override { return static_cast<int>(q_.size()); }
  void evaluate(const FrameContext& c, Eigen::Ref<Eigen::VectorXd> r, Eigen::Ref<Eigen::MatrixXd> J,
                bool derivatives) const override {
    const int nr = c.model.robot->num_root();
    r = sw_ * (c.X.col(c.i).tail(rows()) - q_);
    if (derivatives) {
      J.setZero();
      J.block(0, nr, rows(), rows()).diagonal().setConstant(sw_);
    }
  }

  TermSpec spec() const override {
    TermSpec t = base_spec(TermType::NominalPose, w_);
    t.q_nominal = q_;
    return t;
  }

 private:
  double w_, sw_;
  Eigen::VectorXd q_;
};

// Second differences (x_i - 2 x_{i-1} + x_{i-2}) / dt^2 [per s^2] of every coordinate.
class SmoothnessTerm final : public ResidualTerm {
 public:
  SmoothnessTerm(double w, const RobotModel& rb) : w_(w), sw_(std::sqrt(w)), rows_(rb.num_coords()) {}
  std::string name() const override { return "smoothness"; }
  int rows() const override { return rows_; }
  void evaluate(const FrameContext& c, Eigen::Ref<Eigen::VectorXd> r, Eigen::Ref<Eigen::MatrixXd> J,
                bool derivatives) const override {
    const double k = sw_ / (c.dt() * c.dt());
    const int n = c.n();
    r = k * (c.X.col(c.i) - 2.0 * c.X.col(c.i - 1) + c.X.col(c.i - 2));
    if (derivatives) {
      J.setZero();
      for (int s = 0; s < 3; ++s) J.middleCols(s * n, n).diagonal().setConstant(k * (s == 1 ? -2.0 : 1.0));
    }
  }

  TermSpec spec() const override {
    return base_spec(TermType::Smoothness, w_);
  }

 private:
  double w_, sw_;
  int rows_;
};

}  // namespace

std::unique_ptr<ResidualTerm> make_torque_term(double weight, const RobotModel& robot) {
  return std::make_unique<TorqueTerm>(weight, robot);
}
std::unique_ptr<ResidualTerm> make_torque_limit_term(double weight, const RobotModel& robot) {
  return std::make_unique<TorqueLimitTerm>(weight, robot);
}
std::unique_ptr<ResidualTerm> make_root_wrench_term(double weight) { return std::make_unique<RootWrenchTerm>(weight); }
std::unique_ptr<ResidualTerm> make_root_velocity_term(double weight, const Eigen::Vector3d& velocity, bool has_yaw_rate,
                                                      double yaw_rate, double initial_yaw, double ramp) {
  return std::make_unique<RootVelocityTerm>(weight, velocity, has_yaw_rate, yaw_rate, initial_yaw, ramp);
}
std::unique_ptr<ResidualTerm> make_com_velocity_term(double weight, const Eigen::Vector3d& velocity, double ramp) {
  return std::make_unique<ComVelocityTerm>(weight, velocity, ramp);
}
std::unique_ptr<ResidualTerm> make_root_height_term(double weight, double height) {
  return std::make_unique<RootHeightTerm>(weight, height);
}
std::unique_ptr<ResidualTerm> make_upright_term(double weight) { return std::make_unique<UprightTerm>(weight); }
std::unique_ptr<ResidualTerm> make_heading_term(double weight, double yaw, bool has_yaw_rate, double yaw_rate, double ramp) {
  return std::make_unique<HeadingTerm>(weight, yaw, has_yaw_rate, yaw_rate, ramp);
}
std::unique_ptr<ResidualTerm> make_frame_target_term(double weight, int frame, std::vector<int> frames,
                                                     std::vector<Eigen::Vector3d> targets) {
  return std::make_unique<FrameTargetTerm>(weight, frame, std::move(frames), std::move(targets));
}
std::unique_ptr<ResidualTerm> make_nominal_pose_term(double weight, Eigen::VectorXd q_nominal) {
  return std::make_unique<NominalPoseTerm>(weight, std::move(q_nominal));
}
std::unique_ptr<ResidualTerm> make_smoothness_term(double weight, const RobotModel& robot) {
  return std::make_unique<SmoothnessTerm>(weight, robot);
}

}  // namespace trajopt
