// The contact_slip objective: loaded feet stay put. Per contact sphere c at frame i,
//     r_c = sqrt(w) psi(d) v_t                                               [m/s]
//     v   = (P_i - P_{i-1}) / dt,  v_t = v - (n.v) n   (tangential velocity of the sphere's centre)
//     psi = softplus(d / eps) / ln 2,  d = radius - phi(P_i)  (penetration)
// psi is the smooth normal force of method.md section 3 divided by its value at touching
// (k eps ln 2), so the term weighs a sphere's sliding by the load it carries: 1 at touching,
// e^(-c/eps)/ln 2 at clearance c (a swinging foot is free), about d/eps when pressed in. The
// smooth friction law lets a loaded sphere slide at any speed once its force reaches mu lambda
// (docs/results.md: the suite's feet skated at metres per second); nothing else in the
// objective asks a stance foot to stick. eps is the contact model's current smoothing, so the
// term follows the solver's continuation on it.
// Rows: 3 per sphere. Depends on x_i and x_{i-1}.
#include <cmath>
#include <memory>

#include "core/dynamics/contact_force.hpp"
#include "core/dynamics/terrain.hpp"
#include "core/optim/residual_term.hpp"

namespace trajopt {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kLn2 = 0.69314718055994531;  // softplus(0): psi's normalization

class ContactSlipTerm final : public ResidualTerm {
 public:
  ContactSlipTerm(double w, int spheres) : w_(w), sw_(std::sqrt(w)), spheres_(spheres) {}
  std::string name() const override { return "contact_slip"; }
  int rows() const override { return 3 * spheres_; }

  void evaluate(const FrameContext& c, Eigen::Ref<Eigen::VectorXd> r, Eigen::Ref<Eigen::MatrixXd> J,
                bool derivatives) const override {
    const RobotModel& robot = *c.model.robot;
    const int n = c.n();
    const double dt = c.dt(), eps = c.model.contact.smoothing;
    if (derivatives) J.setZero();
    for (int k = 0; k < spheres_; ++k) {
      const ContactSphere& s = c.model.contacts[static_cast<size_t>(k)];
      const Vector3d P = c.kin.rot(c.i, s.link) * s.p + c.kin.pos(c.i, s.link);
      const Vector3d Pp = c.kin.rot(c.i - 1, s.link) * s.p + c.kin.pos(c.i - 1, s.link);
      const DistanceSample g = terrain_distance(c.model.terrain, P);
      const double d = s.radius - g.phi;
      const double psi = softplus(d / eps) / kLn2;
      const Vector3d v = (P - Pp) / dt;
      const Matrix3d T = Matrix3d::Identity() - g.n * g.n.transpose();
      const Vector3d vt = T * v;
      r.segment<3>(3 * k) = sw_ * psi * vt;
      if (!derivatives) continue;
      // d psi / d P = psi'(d) d d / d P = -psi' dphi^T; d v_t / d P (n depends on P too).
      const double dpsi = logistic(d / eps) / (eps * kLn2);
      const Matrix3d dvt_dP = T / dt - g.n.dot(v) * g.dn - g.n * (v.transpose() * g.dn);
      const Matrix3d dr_dP = sw_ * (vt * (-dpsi * g.dphi.transpose()) + psi * dvt_dP);
      const Matrix3d dr_dPp = -sw_ * psi * T / dt;
      for (int j = 0; j < n; ++j) {
        if (!robot.is_ancestor_or_self(robot.coord_link[static_cast<size_t>(j)], s.link)) continue;
        const Vector3d dP = c.kin.ang(c.i, j).cross(P) + c.kin.lin(c.i, j);
        const Vector3d dPp = c.kin.ang(c.i - 1, j).cross(Pp) + c.kin.lin(c.i - 1, j);
        J.block<3, 1>(3 * k, j) = dr_dP * dP;
        J.block<3, 1>(3 * k, n + j) = dr_dPp * dPp;
      }
    }
  }

  TermSpec spec() const override { return base_spec(TermType::ContactSlip, w_); }

 private:
  double w_, sw_;
  int spheres_;
};

}  // namespace

std::unique_ptr<ResidualTerm> make_contact_slip_term(double weight, int spheres) {
  return std::make_unique<ContactSlipTerm>(weight, spheres);
}

}  // namespace trajopt
