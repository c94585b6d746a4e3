// Forward kinematics: exact first derivatives against central finite differences, on every
// project robot and on real robots from ../shared; mass moments against a direct URDF sum.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "core/kinematics/forward_kinematics.hpp"
#include "core/kinematics/so3.hpp"
#include "io/urdf_reader.hpp"
#include "test_support.hpp"

namespace trajopt {
namespace {

using testing::RobotCase;

UrdfOptions shared_options() {
  UrdfOptions o;
  o.package_path = {testing::shared_robots_dir()};
  o.read_mesh_bounds = false;
  return o;
}

Eigen::VectorXd random_configuration(const RobotModel& m, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd x(m.num_coords());
  for (int j = 0; j < m.num_coords(); ++j) {
    const JointLimits& lim = m.limits[static_cast<size_t>(j)];
    x(j) = lim.limited ? lim.lower + 0.5 * (u(rng) + 1.0) * (lim.upper - lim.lower) : 1.5 * u(rng);
  }
  return x;
}

class KinematicsTest : public ::testing::TestWithParam<RobotCase> {};

TEST_P(KinematicsTest, TwistDerivativesMatchCentralDifferences) {
  const RobotCase rc = GetParam();
  TRAJOPT_SKIP_IF_NO_SHARED(rc);
  for (BaseType base : {BaseType::Floating, BaseType::Fixed}) {
    const RobotModel m = load_robot(rc.urdf, base, shared_options());
    std::mt19937 rng(7);
    const int K = m.num_links(), n = m.num_coords();
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::VectorXd x = random_configuration(m, rng);
      const LinkPoses p0 = link_poses(m, x);
      std::vector<Eigen::Matrix3d> R(static_cast<size_t>(K));
      std::vector<Eigen::Vector3d> t(static_cast<size_t>(K)), a(static_cast<size_t>(n)), v(static_cast<size_t>(n));
      forward_kinematics_frame(m, x, R.data(), t.data(), a.data(), v.data());
      const double h = 1e-6;
      double max_err = 0.0, scale = 1.0;
      for (int j = 0; j < n; ++j) {
        Eigen::VectorXd xp = x, xm = x;
        xp(j) += h;
        xm(j) -= h;
        const LinkPoses pp = link_poses(m, xp), pm = link_poses(m, xm);
        const int lj = m.coord_link[static_cast<size_t>(j)];
        for (int k = 0; k < K; ++k) {
          const auto ks = static_cast<size_t>(k);
          const Eigen::Matrix3d dR_fd = (pp.R[ks] - pm.R[ks]) / (2 * h);
          const Eigen::Vector3d dt_fd = (pp.t[ks] - pm.t[ks]) / (2 * h);
          Eigen::Matrix3d dR = Eigen::Matrix3d::Zero();
          Eigen::Vector3d dt = Eigen::Vector3d::Zero();
          if (m.is_ancestor_or_self(lj, k)) {
            const auto js = static_cast<size_t>(j);
            dR = so3::skew(a[js]) * R[ks];
            dt = a[js].cross(t[ks]) + v[js];
          }
          max_err = std::max({max_err, (dR - dR_fd).cwiseAbs().maxCoeff(), (dt - dt_fd).cwiseAbs().maxCoeff()});
          scale = std::max(scale, dt.cwiseAbs().maxCoeff());
        }
      }
      EXPECT_LT(max_err / scale, 1e-7) << rc.name << " trial " << trial;
    }
  }
}

TEST_P(KinematicsTest, TotalMassAndComMatchDirectSum) {
  const RobotCase rc = GetParam();
  TRAJOPT_SKIP_IF_NO_SHARED(rc);
  const RobotDescription d = read_urdf(rc.urdf, shared_options());
  const RobotModel m = load_robot(rc.urdf, BaseType::Fixed, shared_options());
  // Direct sum over the URDF's own links, placed by composing joint origins at q = 0.
  double mass = 0.0;
  for (const LinkDescription& l : d.links) mass += l.moments.m;
  EXPECT_NEAR(m.total_mass(), mass, 1e-12 * std::max(1.0, mass));
  const LinkPoses p = link_poses(m, Eigen::VectorXd::Zero(m.num_coords()));
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (const LinkDescription& l : d.links) {
    const int f = m.find_frame(l.name);
    ASSERT_GE(f, 0);
    const Frame& fr = m.frames[static_cast<size_t>(f)];
    const auto k = static_cast<size_t>(fr.link);
    // World pose of the URDF link frame, then its centre of mass.
    const Eigen::Matrix3d Rw = p.R[k] * fr.R;
    const Eigen::Vector3d tw = p.R[k] * fr.t + p.t[k];
    s += Rw * l.moments.s + l.moments.m * tw;
  }
  const Eigen::Vector3d com = center_of_mass(m, p);
  if (mass > 0) {
    EXPECT_LT((com - s / mass).norm(), 1e-12);
  }
}

std::vector<RobotCase> all_cases() {
  std::vector<RobotCase> c = testing::own_robots();
  for (const char* n : {"solo12", "hyq", "talos_reduced", "ur5"}) c.push_back(testing::shared_robot(n));
  return c;
}

INSTANTIATE_TEST_SUITE_P(Robots, KinematicsTest, ::testing::ValuesIn(all_cases()),
                         [](const ::testing::TestParamInfo<RobotCase>& param_info) { return param_info.param.name; });

TEST(So3, LeftJacobianIsTheDerivativeOfExp) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  for (double scale : {1e-5, 1e-3, 5e-3, 0.02, 0.5, 2.0, 3.0}) {
    const Eigen::Vector3d w = scale * Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const Eigen::Matrix3d R = so3::exp(w), Jl = so3::left_jacobian(w);
    for (int m = 0; m < 3; ++m) {
      const double h = 1e-6;
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(m) * h;
      const Eigen::Matrix3d fd = (so3::exp(w + e) - so3::exp(w - e)) / (2 * h);
      EXPECT_LT((fd - so3::skew(Jl.col(m)) * R).norm(), 1e-8) << "scale " << scale;
      const Eigen::Matrix3d dJ = (so3::left_jacobian(w + e) - so3::left_jacobian(w - e)) / (2 * h);
      EXPECT_LT((dJ - so3::left_jacobian_derivative(w, m)).norm(), 1e-7) << "scale " << scale;
    }
  }
}

TEST(So3, LogInvertsExpAndRpyRoundTrips) {
  const Eigen::Vector3d w(0.3, -0.7, 1.1);
  EXPECT_LT((so3::log(so3::exp(w)) - w).norm(), 1e-12);
  const Eigen::Vector3d rpy(0.2, -0.4, 2.5);
  EXPECT_LT((so3::to_rpy(so3::from_rpy(rpy)) - rpy).norm(), 1e-12);
}

}  // namespace
}  // namespace trajopt
