#include "core/trajectory/trajectory.hpp"

#include "core/dynamics/dynamics_residual.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "core/util/parallel.hpp"

namespace trajopt {

Trajectory make_trajectory(const DynamicsModel& model, const Eigen::MatrixXd& X, int threads) {
  const ThreadBudget budget(threads);
  const RobotModel& robot = *model.robot;
  const int F = static_cast<int>(X.cols()), n = robot.num_coords(), nr = robot.num_root();
  Trajectory tr;
  tr.dt = model.dt;
  tr.X = X;
  tr.V = Eigen::MatrixXd::Zero(n, F);
  for (int i = 1; i < F; ++i) tr.V.col(i) = (X.col(i) - X.col(i - 1)) / model.dt;
  KinematicsBatch kin;
  forward_kinematics(robot, X, kin, threads);
  DynamicsBatch dyn;
  evaluate_dynamics(model, X, kin, dyn, false, threads);
  tr.U = dyn.FD.bottomRows(n - nr);
  tr.root_residual = dyn.FD.topRows(nr);
  for (int i = 0; i < std::min(2, F); ++i) {
    const int src = std::min(2, F - 1);
    tr.U.col(i) = tr.U.col(src);
    tr.root_residual.col(i) = tr.root_residual.col(src);
  }
  tr.contacts = static_cast<int>(model.contacts.size());
  tr.contact_position = dyn.position;
  tr.contact_force = dyn.force;
  tr.penetration = dyn.penetration;
  // Frames 0 and 1: contact geometry from the poses (forces need a previous frame: zero).
  for (int i = 0; i < std::min(2, F); ++i)
    for (int c = 0; c < tr.contacts; ++c) {
      const ContactSphere& sp = model.contacts[static_cast<size_t>(c)];
      const Eigen::Vector3d P = kin.rot(i, sp.link) * sp.p + kin.pos(i, sp.link);
      const auto slot = static_cast<size_t>(i) * static_cast<size_t>(tr.contacts) + static_cast<size_t>(c);
      tr.contact_position[slot] = P;
      tr.penetration[slot] = sp.radius - terrain_distance(model.terrain, P).phi;
    }
  tr.com.resize(3, F);
  for (int i = 0; i < F; ++i) {
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    double m = 0.0;
    for (int k = 0; k < robot.num_links(); ++k) {
      const MassMoments& mm = robot.links[static_cast<size_t>(k)].moments;
      s += kin.rot(i, k) * mm.s + mm.m * kin.pos(i, k);
      m += mm.m;
    }
    tr.com.col(i) = m > 0 ? Eigen::Vector3d(s / m) : Eigen::Vector3d::Zero();
  }
  return tr;
}

}  // namespace trajopt
