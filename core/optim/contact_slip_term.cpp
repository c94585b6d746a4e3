// The contact_slip objective: loaded feet stay put. Per contact sphere c at frame i,
//     r_c = sqrt(w) g v_t                                                    [m/s]
//     v   = (P_i - P_{i-1}) / dt,  v_t = v - (n.v) n   (tangential velocity of the sphere's centre)
//     g   = 1 - exp(-lambda / L),  lambda = k eps softplus(d / eps),  d = radius - phi(P_i)
// (v_t and g with their derivatives: core/optim/sphere_slip.hpp, shared with slip_limit).
// lambda is the smooth normal force of method.md section 3 (without its damping factor) and L
// the load at which the validity report counts a contact as loaded (kLoadedFraction = 5% of the
// body weight, core/dynamics/contact_force.hpp), so g is 0.63 at that load, 0.95 at three times it, and
// about lambda / L below it (a swinging foot is free). The weight thus prices sliding in the
// report's own sense and carries over between robots of any mass; weighing by lambda itself
// (this term's first form) left light but loaded feet nearly free on heavy robots and every foot
// of a light one (docs/results.md). The smooth friction law lets a loaded sphere slide at any
// speed once its force reaches mu lambda; nothing else in the objective asks a stance foot to
// stick. eps is the contact model's current smoothing, so the term follows the solver's
// continuation on it.
// Rows: 3 per sphere. Depends on x_i and x_{i-1}.
#include <cmath>
#include <memory>

#include "core/optim/residual_term.hpp"
#include "core/optim/sphere_slip.hpp"

namespace trajopt {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

class ContactSlipTerm final : public ResidualTerm {
 public:
  ContactSlipTerm(double w, int spheres, double load) : w_(w), sw_(std::sqrt(w)), load_(load), spheres_(spheres) {}
  std::string name() const override { return "contact_slip"; }
  int rows() const override { return 3 * spheres_; }

  void evaluate(const FrameContext& c, Eigen::Ref<Eigen::VectorXd> r, Eigen::Ref<Eigen::MatrixXd> J,
                bool derivatives) const override {
    const int n = c.n();
    const double dt = c.dt();
    if (derivatives) J.setZero();
    for (int k = 0; k < spheres_; ++k) {
      const ContactSphere& s = c.model.contacts[static_cast<size_t>(k)];
      const SphereSlip o = sphere_slip(c, s, load_);
      r.segment<3>(3 * k) = sw_ * o.gate * o.vt;
      if (!derivatives) continue;
      const Matrix3d dr_dP = sw_ * (o.vt * o.dgate + o.gate * o.dvt_dP);
      const Matrix3d dr_dPp = -sw_ * o.gate * o.T / dt;
      for_sphere_coordinates(c, s, o, [&](int j, const Vector3d& dP, const Vector3d& dPp) {
        J.block<3, 1>(3 * k, j) = dr_dP * dP;
        J.block<3, 1>(3 * k, n + j) = dr_dPp * dPp;
      });
    }
  }

  TermSpec spec() const override {
    TermSpec t = base_spec(TermType::ContactSlip, w_);
    t.load = load_;
    return t;
  }

 private:
  double w_, sw_, load_;
  int spheres_;
};

}  // namespace

std::unique_ptr<ResidualTerm> make_contact_slip_term(double weight, int spheres, double load) {
  return std::make_unique<ContactSlipTerm>(weight, spheres, load);
}

}  // namespace trajopt
