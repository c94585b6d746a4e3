// The stepping initial guess (core/optim/stepping_guess.cpp) on the spider walking and turning:
// the root follows the plan, a stance foot does not move, every foot steps, at most half the
// feet are in the air, and the feet stay on the ground between steps.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "core/dynamics/contact_spheres.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "core/kinematics/so3.hpp"
#include "core/optim/stepping_guess.hpp"
#include "io/urdf_reader.hpp"
#include "test_support.hpp"

namespace trajopt {
namespace {

class SteppingGuess : public ::testing::TestWithParam<double> {};  // yaw rate [rad/s]

TEST_P(SteppingGuess, PlantsStanceFeetAndStepsEveryFoot) {
  const RobotModel robot = load_robot(testing::source_dir() + "/robots/spider.urdf", BaseType::Floating);
  std::vector<ContactSphere> contacts;
  for (const char* foot : {"FL_foot", "FR_foot", "RL_foot", "RR_foot"})
    for (const ContactSphere& c : spheres_from_collision(robot, foot)) contacts.push_back(c);
  ASSERT_EQ(contacts.size(), 4u);
  const int n = robot.num_coords(), F = 151;
  const double dt = 0.01, speed = 0.3, yaw_rate = GetParam();
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(n);
  x0(2) = 0.0777;
  for (int j = 6; j < n; j += 3) {
    x0(j + 1) = -0.6;
    x0(j + 2) = 1.7;
  }
  Eigen::MatrixXd root(6, F);
  for (int i = 0; i < F; ++i) {
    const double t = i * dt;
    root.col(i) << speed * t, 0.0, x0(2), so3::log(Eigen::AngleAxisd(yaw_rate * t, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  }
  Terrain flat;
  const Eigen::MatrixXd X = stepping_guess(robot, contacts, flat, x0, root, dt);
  ASSERT_EQ(X.rows(), n);
  ASSERT_EQ(X.cols(), F);
  EXPECT_EQ(X.topRows(6), root);

  const auto foot = [&](int i, size_t c) {
    const LinkPoses p = link_poses(robot, X.col(i));
    return Eigen::Vector3d(p.R[static_cast<size_t>(contacts[c].link)] * contacts[c].p + p.t[static_cast<size_t>(contacts[c].link)]);
  };
  std::vector<double> z0(contacts.size());
  for (size_t c = 0; c < contacts.size(); ++c) z0[c] = foot(0, c).z();
  std::vector<int> steps(contacts.size(), 0);
  std::vector<bool> was_up(contacts.size(), false);
  std::vector<Eigen::Vector3d> prev(contacts.size());
  for (size_t c = 0; c < contacts.size(); ++c) prev[c] = foot(0, c);
  for (int i = 1; i < F; ++i) {
    int up = 0;
    for (size_t c = 0; c < contacts.size(); ++c) {
      const Eigen::Vector3d P = foot(i, c);
      const bool is_up = P.z() > z0[c] + 1e-4;
      up += is_up ? 1 : 0;
      if (!is_up && !was_up[c]) {
        EXPECT_LT((P - prev[c]).norm(), 1e-4) << "stance foot " << c << " moved at frame " << i;
      }
      if (is_up && !was_up[c]) ++steps[c];
      EXPECT_GT(P.z(), z0[c] - 1e-4) << "foot " << c << " below its start height at frame " << i;
      was_up[c] = is_up;
      prev[c] = P;
    }
    EXPECT_LE(2 * up, static_cast<int>(contacts.size())) << "more than half the feet in the air at frame " << i;
  }
  for (size_t c = 0; c < contacts.size(); ++c) EXPECT_GE(steps[c], 2) << "foot " << c << " (" << contacts[c].name << ")";
}

INSTANTIATE_TEST_SUITE_P(Walks, SteppingGuess, ::testing::Values(0.0, 0.8),
                         [](const ::testing::TestParamInfo<double>& p) { return p.param == 0.0 ? "Straight" : "Turning"; });

}  // namespace
}  // namespace trajopt
