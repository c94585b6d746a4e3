// The slip_limit objective: a loaded foot slides no faster than an allowed speed s. Per contact
// sphere c at frame i, one row,
//     r_c = sqrt(w) g e                                                      [m/s]
//     e   = eps softplus((u - s) / eps),  u = sqrt(|v_t|^2 + eta^2),  eps = 0.05 s,  eta = 0.1 s
//     v   = (P_i - P_{i-1}) / dt,  v_t = v - (n.v) n,  g = 1 - exp(-lambda / L)
// with v_t, g and lambda exactly as contact_slip has them (core/optim/sphere_slip.hpp): the
// tangential speed beyond s, smoothed over 5% of it as the limit terms smooth theirs, gated by the
// load. Why a second slip term: contact_slip prices every tangential velocity, so it cannot be
// augmented (its rows are a velocity whose direction turns freely between solves) and has to
// act through its weight alone; a weight large enough to stop the last fast touchdowns (the
// spider's walk: 0.98 m/s at 2e7) dominates the objective. This row is an excess, never
// negative, so the method of multipliers applies to it (core/optim/multiplier_update.hpp) as to
// torque_limit: its multiplier grows at the frames that still slide until they stop. eta keeps u
// differentiable at v_t = 0, where the excess is zero to e^-20 anyway.
// Rows: 1 per sphere. Depends on x_i and x_{i-1}.
#include <cmath>
#include <memory>
#include <stdexcept>

#include "core/optim/residual_term.hpp"
#include "core/optim/sphere_slip.hpp"

namespace trajopt {

namespace {

using Eigen::RowVector3d;
using Eigen::Vector3d;

class SlipLimitTerm final : public ResidualTerm {
 public:
  SlipLimitTerm(double w, int spheres, double load, double speed)
      : w_(w), sw_(std::sqrt(w)), load_(load), speed_(speed), spheres_(spheres) {
    if (!(speed > 0.0)) throw std::invalid_argument("slip_limit: the allowed speed must be positive");
  }
  std::string name() const override { return "slip_limit"; }
  int rows() const override { return spheres_; }

  void evaluate(const FrameContext& c, Eigen::Ref<Eigen::VectorXd> r, Eigen::Ref<Eigen::MatrixXd> J,
                bool derivatives) const override {
    const int n = c.n();
    const double dt = c.dt(), es = kSlipLimitSmoothing * speed_, eta = kSlipLimitSpeedFloor * speed_;
    if (derivatives) J.setZero();
    for (int k = 0; k < spheres_; ++k) {
      const ContactSphere& s = c.model.contacts[static_cast<size_t>(k)];
      const SphereSlip o = sphere_slip(c, s, load_);
      const double u = std::sqrt(o.vt.squaredNorm() + eta * eta);
      const double e = es * softplus((u - speed_) / es);
      r(k) = sw_ * o.gate * e;
      if (!derivatives) continue;
      // d r / d P = sqrt(w) (e d g / d P + g d e / d P), d e / d v_t = logistic((u - s) / eps) v_t^T / u.
      const RowVector3d de_dvt = logistic((u - speed_) / es) * o.vt.transpose() / u;
      const RowVector3d dr_dP = sw_ * (e * o.dgate + o.gate * de_dvt * o.dvt_dP);
      const RowVector3d dr_dPp = -sw_ * o.gate * de_dvt * o.T / dt;
      for_sphere_coordinates(c, s, o, [&](int j, const Vector3d& dP, const Vector3d& dPp) {
        J(k, j) = dr_dP.dot(dP);
        J(k, n + j) = dr_dPp.dot(dPp);
      });
    }
  }

  TermSpec spec() const override {
    TermSpec t = base_spec(TermType::SlipLimit, w_);
    t.load = load_;
    t.slip_speed = speed_;
    return t;
  }

 private:
  double w_, sw_, load_, speed_;
  int spheres_;
};

}  // namespace

std::unique_ptr<ResidualTerm> make_slip_limit_term(double weight, int spheres, double load, double speed) {
  return std::make_unique<SlipLimitTerm>(weight, spheres, load, speed);
}

}  // namespace trajopt
