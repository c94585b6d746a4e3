// The slip_limit objective: a loaded foot slides no faster than an allowed speed s. Per contact
// sphere c at frame i, one row,
//     r_c = sqrt(w) g e                                                      [m/s]
//     e   = eps softplus((u - s) / eps),  u = sqrt(|v_t|^2 + eta^2),  eps = 0.05 s,  eta = 0.1 s
//     v   = (P_i - P_{i-1}) / dt,  v_t = v - (n.v) n,  g = 1 - exp(-lambda / L)
// with v_t, g and lambda exactly as contact_slip has them (core/optim/contact_slip_term.cpp): the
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

#include "core/dynamics/contact_force.hpp"
#include "core/dynamics/terrain.hpp"
#include "core/optim/residual_term.hpp"

namespace trajopt {

namespace {

using Eigen::Matrix3d;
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
    const RobotModel& robot = *c.model.robot;
    const int n = c.n();
    const double dt = c.dt(), eps = c.model.contact.smoothing, kL = c.model.contact.stiffness / load_;
    const double es = kExcessSmoothing * speed_, eta = kSpeedFloor * speed_;
    if (derivatives) J.setZero();
    for (int k = 0; k < spheres_; ++k) {
      const ContactSphere& s = c.model.contacts[static_cast<size_t>(k)];
      const Vector3d P = c.kin.rot(c.i, s.link) * s.p + c.kin.pos(c.i, s.link);
      const Vector3d Pp = c.kin.rot(c.i - 1, s.link) * s.p + c.kin.pos(c.i - 1, s.link);
      const DistanceSample g = terrain_distance(c.model.terrain, P);
      const double d = s.radius - g.phi;
      const double el = std::exp(-kL * eps * softplus(d / eps));  // exp(-lambda / L)
      const double gl = 1.0 - el;
      const Vector3d v = (P - Pp) / dt;
      const Matrix3d T = Matrix3d::Identity() - g.n * g.n.transpose();
      const Vector3d vt = T * v;
      const double u = std::sqrt(vt.squaredNorm() + eta * eta);
      const double e = es * softplus((u - speed_) / es);
      r(k) = sw_ * gl * e;
      if (!derivatives) continue;
      // d r / d P = sqrt(w) (e d g / d P + g d e / d P), d g / d P = -g'(d) dphi^T as in
      // contact_slip; d e / d v_t = logistic((u - s) / eps) v_t^T / u.
      const double dg = el * kL * logistic(d / eps);
      const RowVector3d de_dvt = logistic((u - speed_) / es) * vt.transpose() / u;
      const Matrix3d dvt_dP = T / dt - g.n.dot(v) * g.dn - g.n * (v.transpose() * g.dn);
      const RowVector3d dr_dP = sw_ * (-e * dg * g.dphi.transpose() + gl * de_dvt * dvt_dP);
      const RowVector3d dr_dPp = -sw_ * gl * de_dvt * T / dt;
      for (int j = 0; j < n; ++j) {
        if (!robot.is_ancestor_or_self(robot.coord_link[static_cast<size_t>(j)], s.link)) continue;
        const Vector3d dP = c.kin.ang(c.i, j).cross(P) + c.kin.lin(c.i, j);
        const Vector3d dPp = c.kin.ang(c.i - 1, j).cross(Pp) + c.kin.lin(c.i - 1, j);
        J(k, j) = dr_dP.dot(dP);
        J(k, n + j) = dr_dPp.dot(dPp);
      }
    }
  }

  TermSpec spec() const override {
    TermSpec t = base_spec(TermType::SlipLimit, w_);
    t.load = load_;
    t.slip_speed = speed_;
    return t;
  }

 private:
  static constexpr double kExcessSmoothing = 0.05;  // eps / s, as the limit terms
  static constexpr double kSpeedFloor = 0.1;        // eta / s
  double w_, sw_, load_, speed_;
  int spheres_;
};

}  // namespace

std::unique_ptr<ResidualTerm> make_slip_limit_term(double weight, int spheres, double load, double speed) {
  return std::make_unique<SlipLimitTerm>(weight, spheres, load, speed);
}

}  // namespace trajopt
