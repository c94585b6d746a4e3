// Exact derivatives of the dynamics stage against central finite differences: the terrain
// distance, the contact force, the joint-limit penalty, and dFD_i/d(x_i, x_{i-1}, x_{i-2}) on
// every project robot and on solo12 and talos_reduced, in and out of contact.
#include <gtest/gtest.h>

#include <random>

#include "core/dynamics/dynamics_residual.hpp"
#include "io/urdf_reader.hpp"
#include "test_support.hpp"

namespace trajopt {
namespace {

using testing::RobotCase;

Terrain rough_terrain() {
  Terrain t;
  t.ground_height = -0.01;
  t.slope = {0.05, -0.03};
  t.stairs.push_back({{0.05, -0.2}, Eigen::Vector2d(1, 0.3).normalized(), 0.04, 0.12, 0.02, 3});
  t.boxes.push_back({{-0.1, 0.15}, std::cos(0.3), std::sin(0.3), {0.1, 0.08}, 0.03, 0.02});
  TerrainHeightMap hm;
  hm.origin = {-0.5, -0.5};
  hm.cell = 0.1;
  hm.nx = 11;
  hm.ny = 11;
  for (int y = 0; y < hm.ny; ++y)
    for (int x = 0; x < hm.nx; ++x) hm.z.push_back(0.01 * std::sin(1.3 * x) * std::cos(0.7 * y));
  t.height_maps.push_back(hm);
  return t;
}

TEST(Terrain, DistanceDerivativesMatchCentralDifferences) {
  const Terrain t = rough_terrain();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d P(u(rng), u(rng), 0.1 * u(rng));
    const DistanceSample d = terrain_distance(t, P);
    const double h = 1e-6;
    for (int m = 0; m < 3; ++m) {
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(m) * h;
      const DistanceSample dp = terrain_distance(t, P + e), dm = terrain_distance(t, P - e);
      EXPECT_NEAR((dp.phi - dm.phi) / (2 * h), d.dphi(m), 1e-7);
      EXPECT_LT(((dp.n - dm.n) / (2 * h) - d.dn.col(m)).norm(), 1e-6);
    }
    EXPECT_NEAR(d.n.norm(), 1.0, 1e-12);
  }
}

TEST(Terrain, PlaneDistanceIsExact) {
  Terrain t;
  t.ground_height = 0.2;
  t.slope = {std::tan(0.3), 0.0};
  const Eigen::Vector3d n(-std::sin(0.3), 0.0, std::cos(0.3));
  const Eigen::Vector3d P(0.7, -0.4, 1.1);
  const double exact = n.dot(P - Eigen::Vector3d(0, 0, 0.2));
  EXPECT_NEAR(terrain_distance(t, P).phi, exact, 1e-14);
  EXPECT_LT((terrain_distance(t, P).n - n).norm(), 1e-14);
}

TEST(ContactForce, JacobiansMatchCentralDifferences) {
  const Terrain t = rough_terrain();
  ContactParams c;
  c.damping = 0.5;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const double r = 0.02, dt = 0.01;
    const Eigen::Vector3d P(0.3 * u(rng), 0.3 * u(rng), 0.015 * u(rng));
    const Eigen::Vector3d Pp = P - dt * Eigen::Vector3d(0.3 * u(rng), 0.3 * u(rng), 0.2 * u(rng));
    const ContactForce f = contact_force(t, c, r, P, Pp, dt, true);
    const double h = 1e-7;
    const double scale = std::max(1.0, f.dP.cwiseAbs().maxCoeff());
    for (int m = 0; m < 3; ++m) {
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(m) * h;
      const Eigen::Vector3d fdP =
          (contact_force(t, c, r, P + e, Pp, dt, false).f - contact_force(t, c, r, P - e, Pp, dt, false).f) / (2 * h);
      const Eigen::Vector3d fdPp =
          (contact_force(t, c, r, P, Pp + e, dt, false).f - contact_force(t, c, r, P, Pp - e, dt, false).f) / (2 * h);
      EXPECT_LT((fdP - f.dP.col(m)).norm() / scale, 1e-6) << "trial " << trial;
      EXPECT_LT((fdPp - f.dPp.col(m)).norm() / scale, 1e-6) << "trial " << trial;
    }
    // Smoothed Coulomb: the tangential force never leaves the cone.
    const double fn = f.f.dot(terrain_distance(t, P).n);
    EXPECT_LE((f.f - fn * terrain_distance(t, P).n).norm(), c.friction * fn + 1e-12);
  }
}

TEST(JointLimitPenalty, DerivativesMatchCentralDifferences) {
  JointLimits lim;
  lim.limited = true;
  lim.lower = -0.5;
  lim.upper = 0.8;
  const JointLimitParams p;
  for (double q : {-0.7, -0.52, -0.3, 0.0, 0.79, 0.81, 1.0}) {
    const double h = 1e-6;
    const JointLimitTerm t = joint_limit_penalty(lim, p, q);
    EXPECT_NEAR((joint_limit_penalty(lim, p, q + h).value - joint_limit_penalty(lim, p, q - h).value) / (2 * h),
                t.gradient, 1e-6);
    EXPECT_NEAR((joint_limit_penalty(lim, p, q + h).gradient - joint_limit_penalty(lim, p, q - h).gradient) / (2 * h),
                t.hessian, 1e-5);
  }
}

class DynamicsDerivativeTest : public ::testing::TestWithParam<RobotCase> {};

// Three consecutive frames around a random configuration, the root lowered by `drop` below the
// height where the lowest contact sphere touches the ground.
Eigen::MatrixXd three_frames(const RobotModel& m, const DynamicsModel& dm, std::mt19937& rng, double drop) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = m.num_coords();
  Eigen::VectorXd x(n);
  for (int j = 0; j < n; ++j) {
    const JointLimits& lim = m.limits[static_cast<size_t>(j)];
    x(j) = lim.limited ? 0.5 * (lim.lower + lim.upper) + 0.3 * u(rng) * (lim.upper - lim.lower) : 0.3 * u(rng);
  }
  if (m.base == BaseType::Floating) {
    x.segment<3>(3) *= 0.5;
    // Lower the root until the deepest sphere's clearance is -drop (a few passes: phi is not
    // exactly vertical distance on the rough terrain).
    for (int pass = 0; pass < 4 && !dm.contacts.empty(); ++pass) {
      const LinkPoses p = link_poses(m, x);
      double lowest = 1e9;
      for (const ContactSphere& c : dm.contacts) {
        const auto k = static_cast<size_t>(c.link);
        lowest = std::min(lowest, terrain_distance(dm.terrain, p.R[k] * c.p + p.t[k]).phi - c.radius);
      }
      x(2) -= lowest + drop;
    }
  }
  Eigen::MatrixXd X(n, 3);
  const Eigen::VectorXd vel = Eigen::VectorXd::NullaryExpr(n, [&] { return 0.5 * u(rng); });
  const Eigen::VectorXd acc = Eigen::VectorXd::NullaryExpr(n, [&] { return 5.0 * u(rng); });
  X.col(2) = x;
  X.col(1) = x - dm.dt * vel;
  X.col(0) = x - 2 * dm.dt * vel + dm.dt * dm.dt * acc;
  return X;
}

TEST_P(DynamicsDerivativeTest, MatchCentralDifferencesInAndOutOfContact) {
  const RobotCase rc = GetParam();
  TRAJOPT_SKIP_IF_NO_SHARED(rc);
  UrdfOptions uo;
  uo.package_path = {testing::shared_robots_dir()};
  const RobotModel m = load_robot(rc.urdf, BaseType::Floating, uo);
  DynamicsModel dm;
  dm.robot = &m;
  dm.contacts = leaf_contact_spheres(m);
  ASSERT_FALSE(dm.contacts.empty()) << rc.name << " has no contact spheres";
  dm.terrain = rough_terrain();
  dm.contact.damping = 0.3;
  dm.dt = 0.01;
  dm.finalize();
  std::mt19937 rng(17);
  const int n = m.num_coords();
  for (double drop : {-0.05, 0.004, 0.012}) {  // clear of the ground, light and firm contact
    const Eigen::MatrixXd X = three_frames(m, dm, rng, drop);
    const auto eval = [&](const Eigen::MatrixXd& Xe, DynamicsBatch& out, bool d) {
      KinematicsBatch kin;
      forward_kinematics(m, Xe, kin, 1);
      out.resize(3, n, static_cast<int>(dm.contacts.size()), d);
      dynamics_frame(dm, Xe, kin, 2, out, d);
    };
    DynamicsBatch ref;
    eval(X, ref, true);
    double max_pen = -1e9;
    for (int c = 0; c < ref.contacts; ++c) max_pen = std::max(max_pen, ref.penetration[static_cast<size_t>(2 * ref.contacts + c)]);
    if (drop > 0) {
      EXPECT_GT(max_pen, 0.0) << "the in-contact case must penetrate";
    } else {
      EXPECT_LT(max_pen, 0.0);
    }
    const double h = 1e-6;
    for (int s = 0; s < 3; ++s) {
      const Eigen::MatrixXd D = ref.jac(2, s);
      Eigen::MatrixXd Dfd(n, n);
      for (int l = 0; l < n; ++l) {
        Eigen::MatrixXd Xp = X, Xm = X;
        Xp(l, 2 - s) += h;
        Xm(l, 2 - s) -= h;
        DynamicsBatch bp, bm;
        eval(Xp, bp, false);
        eval(Xm, bm, false);
        Dfd.col(l) = (bp.FD.col(2) - bm.FD.col(2)) / (2 * h);
      }
      const double scale = std::max(1.0, D.cwiseAbs().maxCoeff());
      const double err = (D - Dfd).cwiseAbs().maxCoeff() / scale;
      EXPECT_LT(err, 1e-6) << rc.name << " s=" << s << " drop=" << drop;
    }
  }
}

std::vector<RobotCase> all_cases() {
  std::vector<RobotCase> c = testing::own_robots();
  for (const char* n : {"solo12", "talos_reduced"}) c.push_back(testing::shared_robot(n));
  return c;
}

INSTANTIATE_TEST_SUITE_P(Robots, DynamicsDerivativeTest, ::testing::ValuesIn(all_cases()),
                         [](const ::testing::TestParamInfo<RobotCase>& param_info) { return param_info.param.name; });

}  // namespace
}  // namespace trajopt
