// The joint_limit objective: joints stay within their URDF limits. Per limited joint j at frame i,
//     r_j = sqrt(w) [ sp(q_j - upper_j) - sp(lower_j - q_j) ]               [rad or m]
//     sp(z) = eps softplus(z / eps),  eps = 5 mrad (or 5 mm for a prismatic joint)
// the signed excursion beyond the nearer limit, smoothed over eps (3.5 mrad at the limit itself,
// e^(-d/eps) eps at a distance d inside). Why a term when the dynamics has a joint-limit stop
// (core/dynamics/joint_limit_penalty.hpp): the stop is a torque, and the optimizer's joint
// torques are free, so it simply pushes back against the stop; the only cost of an excursion
// was that torque (docs/results.md: excursions of 0.02 to 8 rad). This term prices the
// excursion itself. Unlimited (continuous) joints give a zero row.
// Rows: one per actuated coordinate. Depends on x_i only.
#include <cmath>
#include <memory>
#include <vector>

#include "core/dynamics/contact_force.hpp"  // softplus, logistic
#include "core/optim/residual_term.hpp"

namespace trajopt {

namespace {

class JointLimitObjective final : public ResidualTerm {
 public:
  JointLimitObjective(double w, const RobotModel& rb)
      : w_(w), sw_(std::sqrt(w)), rows_(rb.num_actuated()), nr_(rb.num_root()) {
    for (int j = 0; j < rows_; ++j) {
      const JointLimits& l = rb.limits[static_cast<size_t>(nr_ + j)];
      const bool on = l.limited && l.upper > l.lower;
      lower_.push_back(on ? l.lower : 0.0);
      upper_.push_back(on ? l.upper : 0.0);
      limited_.push_back(on ? 1 : 0);
    }
  }
  std::string name() const override { return "joint_limit"; }
  int rows() const override { return rows_; }
  void evaluate(const FrameContext& c, Eigen::Ref<Eigen::VectorXd> r, Eigen::Ref<Eigen::MatrixXd> J,
                bool derivatives) const override {
    if (derivatives) J.setZero();
    for (int j = 0; j < rows_; ++j) {
      const auto k = static_cast<size_t>(j);
      if (!limited_[k]) {
        r(j) = 0.0;
        continue;
      }
      const double q = c.X(nr_ + j, c.i);
      const double a = (q - upper_[k]) / kSmoothing, b = (lower_[k] - q) / kSmoothing;
      r(j) = sw_ * kSmoothing * (softplus(a) - softplus(b));
      if (derivatives) J(j, nr_ + j) = sw_ * (logistic(a) + logistic(b));
    }
  }

  TermSpec spec() const override {
    TermSpec t = base_spec(TermType::JointLimit, w_);
    t.num_root = nr_;
    t.lower = lower_;
    t.upper = upper_;
    t.limited = limited_;
    t.smoothing = kSmoothing;
    return t;
  }

  static constexpr double kSmoothing = 0.005;  // eps [rad or m]: a quarter of the report's 0.02 rad threshold

 private:
  double w_, sw_;
  int rows_, nr_;
  std::vector<double> lower_, upper_;  // [rad or m] per actuated coordinate
  std::vector<int> limited_;           // 1: penalized
};

}  // namespace

std::unique_ptr<ResidualTerm> make_joint_limit_term(double weight, const RobotModel& robot) {
  return std::make_unique<JointLimitObjective>(weight, robot);
}

}  // namespace trajopt
