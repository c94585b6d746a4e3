#pragma once
// What the two slip objectives (contact_slip_term.cpp, slip_limit_term.cpp) share: a contact
// sphere's tangential velocity and its load gate at frame i, with their derivatives.
//     P, P_{i-1}  the sphere's centre at frames i and i-1 [m]
//     v   = (P - P_{i-1}) / dt,  v_t = T v,  T = I - n n^T  (n the terrain normal at P)
//     g   = 1 - exp(-lambda / L),  lambda = k eps softplus(d / eps),  d = radius - phi(P)
// lambda is the smooth normal force of method.md section 3 (without its damping factor), L the
// load scale (contact_slip_term.cpp says why), eps the model's current contact smoothing.
#include <Eigen/Core>
#include <cmath>

#include "core/dynamics/contact_force.hpp"
#include "core/dynamics/contact_spheres.hpp"
#include "core/dynamics/terrain.hpp"
#include "core/optim/residual_term.hpp"

namespace trajopt {

struct SphereSlip {
  Eigen::Vector3d P, Pp;           // centre at frames i and i-1 [m]
  DistanceSample ground;           // the terrain at P
  double gate = 0.0;               // g [-]
  Eigen::RowVector3d dgate;        // d g / d P [1/m]
  Eigen::Vector3d v, vt;           // velocity and its tangential part [m/s]
  Eigen::Matrix3d T;               // the tangential projection at P
  Eigen::Matrix3d dvt_dP;          // d v_t / d P (n depends on P too); d v_t / d P_{i-1} = -T / dt
};

inline SphereSlip sphere_slip(const FrameContext& c, const ContactSphere& s, double load) {
  SphereSlip o;
  const double dt = c.dt(), eps = c.model.contact.smoothing, kL = c.model.contact.stiffness / load;
  o.P = c.kin.rot(c.i, s.link) * s.p + c.kin.pos(c.i, s.link);
  o.Pp = c.kin.rot(c.i - 1, s.link) * s.p + c.kin.pos(c.i - 1, s.link);
  o.ground = terrain_distance(c.model.terrain, o.P);
  const DistanceSample& g = o.ground;
  const double d = s.radius - g.phi;
  const double e = std::exp(-kL * eps * softplus(d / eps));  // exp(-lambda / L)
  o.gate = 1.0 - e;
  // d g / d P = g'(d) d d / d P = -g' dphi^T, g' = e k logistic(d / eps) / L.
  o.dgate = -e * kL * logistic(d / eps) * g.dphi.transpose();
  o.v = (o.P - o.Pp) / dt;
  o.T = Eigen::Matrix3d::Identity() - g.n * g.n.transpose();
  o.vt = o.T * o.v;
  o.dvt_dP = o.T / dt - g.n.dot(o.v) * g.dn - g.n * (o.v.transpose() * g.dn);
  return o;
}

// Calls f(j, d P / d x_j at frame i, d P_{i-1} / d x_j at frame i-1) for every coordinate j that
// moves the sphere's link (d P / d x_j = a_j x P + v_j, with frame i-1's twists for P_{i-1}).
template <class F>
void for_sphere_coordinates(const FrameContext& c, const ContactSphere& s, const SphereSlip& o, F&& f) {
  const RobotModel& robot = *c.model.robot;
  for (int j = 0; j < c.n(); ++j) {
    if (!robot.is_ancestor_or_self(robot.coord_link[static_cast<size_t>(j)], s.link)) continue;
    const Eigen::Vector3d dP = c.kin.ang(c.i, j).cross(o.P) + c.kin.lin(c.i, j);
    const Eigen::Vector3d dPp = c.kin.ang(c.i - 1, j).cross(o.Pp) + c.kin.lin(c.i - 1, j);
    f(j, dP, dPp);
  }
}

}  // namespace trajopt
