// The independent physics check of method.md section 2: on a smooth contact-free motion of a
// fixed-base robot, the discrete forward-dynamics residual FD_i (a backward second difference
// of the link poses at x_i, x_{i-1}, x_{i-2}) must converge to the inverse dynamics
// M(q) qdd + c(q, qd) + g(q) of a trusted engine, here KDL's recursive Newton-Euler solver
// (KDL::TreeIdSolver_RNE) evaluated at t_i with the exact q, qd, qdd, at rate O(dt).
//
// Motion: q_j(t) = c_j + sum of 3 sinusoids of 1 to 4 rad/s (periods 1.6 s to 6.3 s) with a
// total amplitude of up to 1 rad, inside the joint limits. The leading error term is
// -dt * integral rho J^T dddP (the backward second difference lags by one step), so the relative
// error is about dt times the motion's frequency: faster motions need a smaller dt for the same
// 1% (with 1 to 6 rad/s the biped reaches 1.3% at dt = 1e-3 s). Contacts, terrain and
// the joint-limit penalty are off; gravity is the default (0, 0, -9.81). The error is the
// maximum over 200 evaluation times in [0.05 s, 3.05 s] and over all joints; the evaluation
// times are the same for every dt, so the errors at dt and dt/2 are compared point for point.
// Requirements: error at dt = 1e-3 s below 1% of the torque scale (max |tau| over the motion),
// and halving dt shrinks it by a factor in [1.7, 2.3] (first order).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <kdl/jntarray.hpp>
#include <kdl/tree.hpp>
#include <kdl/treeidsolver_recursive_newton_euler.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <random>
#include <sstream>

#include "core/dynamics/dynamics_residual.hpp"
#include "io/urdf_reader.hpp"
#include "kdl/kdl_joint_map.hpp"
#include "test_support.hpp"

namespace trajopt {
namespace {

using testing::RobotCase;

constexpr int kSines = 3;

// q_j(t) = c_j + sum_m A_jm sin(w_jm t + p_jm) and its exact time derivatives.
struct SmoothMotion {
  Eigen::VectorXd c;
  Eigen::MatrixXd A, w, p;  // n x kSines

  SmoothMotion(const RobotModel& m, unsigned seed) {
    const int n = m.num_coords();
    c.resize(n);
    A.resize(n, kSines);
    w.resize(n, kSines);
    p.resize(n, kSines);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    for (int j = 0; j < n; ++j) {
      const JointLimits& lim = m.limits[static_cast<size_t>(j)];
      double amplitude = 0.8;  // [rad] or [m] when unlimited (or a degenerate lower = upper)
      c(j) = 0.0;
      if (lim.limited && lim.upper > lim.lower) {
        const double half = 0.5 * (lim.upper - lim.lower);
        c(j) = 0.5 * (lim.lower + lim.upper);
        amplitude = std::min(0.8 * half, m.links[static_cast<size_t>(m.coord_link[static_cast<size_t>(j)])].prismatic ? 0.1 : 1.0);
      }
      // Weights summing to 1 keep |q - c| <= amplitude.
      double wsum = 0.0;
      Eigen::Vector3d wt;
      for (int s = 0; s < kSines; ++s) wsum += (wt(s) = 0.3 + u01(rng));
      for (int s = 0; s < kSines; ++s) {
        A(j, s) = amplitude * wt(s) / wsum;
        w(j, s) = 1.0 + 3.0 * u01(rng);          // [rad/s]
        p(j, s) = 2.0 * M_PI * u01(rng);
      }
    }
  }

  // d^order q / dt^order at t.
  [[nodiscard]] Eigen::VectorXd eval(double t, int order) const {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(c.size());
    if (order == 0) q = c;
    for (int j = 0; j < c.size(); ++j)
      for (int s = 0; s < kSines; ++s) {
        const double ph = w(j, s) * t + p(j, s), wk = std::pow(w(j, s), order);
        const double f = order % 4 == 0 ? std::sin(ph) : order % 4 == 1 ? std::cos(ph)
                                                     : order % 4 == 2 ? -std::sin(ph)
                                                                      : -std::cos(ph);
        q(j) += A(j, s) * wk * f;
      }
    return q;
  }
};

class KdlInverseDynamicsTest : public ::testing::TestWithParam<RobotCase> {};

TEST_P(KdlInverseDynamicsTest, ResidualConvergesToRneAtFirstOrder) {
  const RobotCase rc = GetParam();
  TRAJOPT_SKIP_IF_NO_SHARED(rc);
  UrdfOptions uo;
  uo.read_mesh_bounds = false;
  const RobotModel m = load_robot(rc.urdf, BaseType::Fixed, uo);
  const int n = m.num_coords();
  ASSERT_GT(n, 0);

  KDL::Tree tree;
  ASSERT_TRUE(kdl_parser::treeFromFile(rc.urdf, tree)) << rc.urdf;
  const Eigen::Vector3d& g = m.gravity;
  KDL::TreeIdSolver_RNE rne(tree, KDL::Vector(g.x(), g.y(), g.z()));
  // Mimic joints that trajopt froze stay at their value with zero velocity and acceleration.
  const testing::KdlJointMap map = testing::map_kdl_joints(m, tree);
  ASSERT_TRUE(map.error.empty()) << map.error;
  const std::vector<int>& kdl_index = map.index;
  const auto& frozen_q = map.frozen;

  const SmoothMotion motion(m, 1234u);
  constexpr int kEval = 200;
  std::vector<double> times(kEval);
  for (int e = 0; e < kEval; ++e) times[static_cast<size_t>(e)] = 0.05 + 3.0 * e / (kEval - 1);

  // Reference torques at the evaluation times, and the torque scale.
  const unsigned nj = tree.getNrOfJoints();
  Eigen::MatrixXd tau_ref(n, kEval);
  for (int e = 0; e < kEval; ++e) {
    const double t = times[static_cast<size_t>(e)];
    const Eigen::VectorXd q = motion.eval(t, 0), qd = motion.eval(t, 1), qdd = motion.eval(t, 2);
    KDL::JntArray kq(nj), kqd(nj), kqdd(nj), ktau(nj);
    for (int c = 0; c < n; ++c) {
      const auto k = static_cast<unsigned>(kdl_index[static_cast<size_t>(c)]);
      kq(k) = q(c);
      kqd(k) = qd(c);
      kqdd(k) = qdd(c);
    }
    for (const auto& [qi, value] : frozen_q) kq(qi) = value;
    ASSERT_GE(rne.CartToJnt(kq, kqd, kqdd, KDL::WrenchMap(), ktau), 0);
    for (int c = 0; c < n; ++c) tau_ref(c, e) = ktau(static_cast<unsigned>(kdl_index[static_cast<size_t>(c)]));
  }
  const double scale = tau_ref.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 0.0);

  // FD_i at every evaluation time t_i, from frames at t_i - 2 dt, t_i - dt, t_i.
  const auto residuals = [&](double dt) {
    DynamicsModel dm;
    dm.robot = &m;
    dm.terrain.enabled = false;
    dm.limits.enabled = false;
    dm.dt = dt;
    dm.finalize();
    Eigen::MatrixXd X(n, 3 * kEval);
    for (int e = 0; e < kEval; ++e)
      for (int s = 0; s < 3; ++s) X.col(3 * e + s) = motion.eval(times[static_cast<size_t>(e)] - (2 - s) * dt, 0);
    KinematicsBatch kin;
    forward_kinematics(m, X, kin, 1);
    DynamicsBatch out;
    out.resize(3 * kEval, n, 0, false);
    Eigen::MatrixXd FD(n, kEval);
    for (int e = 0; e < kEval; ++e) {
      dynamics_frame(dm, X, kin, 3 * e + 2, out, false);
      FD.col(e) = out.FD.col(3 * e + 2);
    }
    return FD;
  };

  const std::vector<double> dts = {4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4};
  std::vector<double> err;
  std::vector<Eigen::MatrixXd> fds;
  for (double dt : dts) {
    fds.push_back(residuals(dt));
    err.push_back((fds.back() - tau_ref).cwiseAbs().maxCoeff());
  }
  // Richardson extrapolation 2 FD(dt/2) - FD(dt) cancels the first-order term: what is left
  // shows that the O(1) part of FD_i is exactly KDL's inverse dynamics.
  const double richardson = (2.0 * fds[3] - fds[2] - tau_ref).cwiseAbs().maxCoeff();

  std::ostringstream os;
  os << std::setprecision(4);
  os << "[kdl-id] " << rc.name << ": n = " << n << ", links = " << m.num_links() << ", torque scale = " << scale
     << " N m\n";
  for (size_t k = 0; k < dts.size(); ++k) {
    os << "[kdl-id]   dt = " << std::setw(7) << dts[k] << " s: max |FD - tau_RNE| = " << std::setw(10) << err[k]
       << " N m (" << std::setw(8) << 100.0 * err[k] / scale << " % of scale)";
    if (k > 0) os << ", ratio err(" << dts[k - 1] << ")/err(" << dts[k] << ") = " << err[k - 1] / err[k];
    os << "\n";
  }
  os << "[kdl-id]   Richardson 2 FD(5e-4) - FD(1e-3): max error " << richardson << " N m ("
     << 100.0 * richardson / scale << " % of scale)\n";
  std::cout << os.str() << std::flush;
  RecordProperty("torque_scale", std::to_string(scale));
  RecordProperty("err_dt_1e-3", std::to_string(err[2]));
  RecordProperty("rel_err_dt_1e-3", std::to_string(err[2] / scale));
  RecordProperty("ratio_2e-3_1e-3", std::to_string(err[1] / err[2]));
  RecordProperty("ratio_1e-3_5e-4", std::to_string(err[2] / err[3]));
  RecordProperty("richardson_err", std::to_string(richardson));

  EXPECT_LT(err[2], 0.01 * scale) << rc.name << ": error at dt = 1e-3 s above 1% of the torque scale";
  for (size_t k : {size_t{2}, size_t{3}}) {
    const double ratio = err[k - 1] / err[k];
    EXPECT_GT(ratio, 1.7) << rc.name << ": halving dt from " << dts[k - 1] << " s: not first order";
    EXPECT_LT(ratio, 2.3) << rc.name << ": halving dt from " << dts[k - 1] << " s: not first order";
  }
  EXPECT_LT(richardson, 0.25 * err[3]) << rc.name << ": the first-order term does not explain the error";
}

std::vector<RobotCase> all_cases() {
  std::vector<RobotCase> c = {testing::shared_robot("ur5"), testing::shared_robot("double_pendulum")};
  for (const RobotCase& r : testing::own_robots()) c.push_back(r);
  return c;
}

INSTANTIATE_TEST_SUITE_P(Robots, KdlInverseDynamicsTest, ::testing::ValuesIn(all_cases()),
                         [](const ::testing::TestParamInfo<RobotCase>& param_info) { return param_info.param.name; });

}  // namespace
}  // namespace trajopt
