// The speed_limit objective: joints move within their URDF velocity limits. Per joint j with a
// limit s_j > 0, at frame i,
//     v_j = (q_j,i - q_j,i-1) / dt                                         [rad/s or m/s]
//     r_j = sqrt(w) eps [ softplus((v_j - s_j) / eps) - softplus((-v_j - s_j) / eps) ],  eps = 0.05 s_j
// the speed beyond the limit, smoothed over 5% of it (as torque_limit smooths the effort). The
// velocity is the backward difference the validity report measures (Trajectory::V). Terms are
// evaluated from frame 2 on, so at frame 2 a second set of rows prices frame 1's speed
// (q_1 - q_0) / dt too: without them the first step, where the pinned start state meets the free
// control points, was free, and the shipped quadruped trot kicked its knees at 65-85 rad/s
// (limit 25) there. Those rows are zero at every other frame.
// Rows: 2 per actuated coordinate (frame i's speeds, then frame i-1's at i = 2). Depends on x_i,
// x_{i-1} and x_{i-2}.
#include <cmath>
#include <memory>
#include <vector>

#include "core/optim/residual_term.hpp"
#include "core/optim/smooth_excess.hpp"

namespace trajopt {

namespace {

class SpeedLimitTerm final : public ResidualTerm {
 public:
  SpeedLimitTerm(double w, const RobotModel& rb) : w_(w), sw_(std::sqrt(w)), na_(rb.num_actuated()), nr_(rb.num_root()) {
    for (int j = 0; j < na_; ++j) speed_.push_back(rb.limits[static_cast<size_t>(nr_ + j)].velocity);
  }
  std::string name() const override { return "speed_limit"; }
  int rows() const override { return 2 * na_; }
  void evaluate(const FrameContext& c, Eigen::Ref<Eigen::VectorXd> r, Eigen::Ref<Eigen::MatrixXd> J,
                bool derivatives) const override {
    const int n = c.n();
    if (derivatives) J.setZero();
    r.setZero();
    // (rows block, newer frame's slot in [x_i, x_{i-1}, x_{i-2}]): frame i, then frame i-1 at i = 2.
    for (int part = 0; part < (c.i == 2 ? 2 : 1); ++part) {
      const int newer = c.i - part;
      for (int j = 0; j < na_; ++j) {
        const double s = speed_[static_cast<size_t>(j)];
        if (!(s > 0.0)) continue;
        const int a = nr_ + j, row = part * na_ + j;
        const SmoothExcess x = smooth_excess((c.X(a, newer) - c.X(a, newer - 1)) / c.dt(), s, 0.05 * s, sw_);
        r(row) = x.value;
        if (derivatives) {
          J(row, part * n + a) = x.slope / c.dt();
          J(row, (part + 1) * n + a) = -x.slope / c.dt();
        }
      }
    }
  }

  TermSpec spec() const override {
    TermSpec t = base_spec(TermType::SpeedLimit, w_);
    t.num_root = nr_;
    t.speed = speed_;
    return t;
  }

 private:
  double w_, sw_;
  int na_, nr_;
  std::vector<double> speed_;  // [rad/s or m/s] per actuated coordinate, <= 0: unlimited
};

}  // namespace

std::unique_ptr<ResidualTerm> make_speed_limit_term(double weight, const RobotModel& robot) {
  return std::make_unique<SpeedLimitTerm>(weight, robot);
}

}  // namespace trajopt
