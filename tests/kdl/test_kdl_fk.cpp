// Link poses against KDL's tree forward kinematics (an independent implementation) at 100
// random configurations per robot: positions below 1e-12 m, rotations below 1e-12 rad.
#include <gtest/gtest.h>

#include <kdl/jntarray.hpp>
#include <kdl/tree.hpp>
#include <kdl/treefksolverpos_recursive.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <random>

#include "core/kinematics/forward_kinematics.hpp"
#include "core/kinematics/so3.hpp"
#include "io/urdf_reader.hpp"
#include "kdl/kdl_joint_map.hpp"
#include "test_support.hpp"

namespace trajopt {
namespace {

using testing::RobotCase;

class KdlFkTest : public ::testing::TestWithParam<RobotCase> {};

TEST_P(KdlFkTest, LinkPosesMatchKdl) {
  const RobotCase rc = GetParam();
  TRAJOPT_SKIP_IF_NO_SHARED(rc);
  UrdfOptions uo;
  uo.read_mesh_bounds = false;
  const RobotModel m = load_robot(rc.urdf, BaseType::Fixed, uo);
  KDL::Tree tree;
  ASSERT_TRUE(kdl_parser::treeFromFile(rc.urdf, tree)) << rc.urdf;
  KDL::TreeFkSolverPos_recursive fk(tree);
  const testing::KdlJointMap map = testing::map_kdl_joints(m, tree);
  ASSERT_TRUE(map.error.empty()) << map.error;
  const std::vector<int>& kdl_index = map.index;
  const auto& frozen_q = map.frozen;

  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  double worst_t = 0.0, worst_r = 0.0;
  for (int trial = 0; trial < 100; ++trial) {
    Eigen::VectorXd x(m.num_coords());
    KDL::JntArray q(tree.getNrOfJoints());
    for (int c = 0; c < m.num_coords(); ++c) {
      x(c) = u(rng);
      q(static_cast<unsigned>(kdl_index[static_cast<size_t>(c)])) = x(c);
    }
    for (const auto& [qi, value] : frozen_q) q(qi) = value;
    const LinkPoses p = link_poses(m, x);
    for (const Frame& fr : m.frames) {
      KDL::Frame F;
      ASSERT_GE(fk.JntToCart(q, F, fr.name), 0) << fr.name;
      const auto k = static_cast<size_t>(fr.link);
      const Eigen::Matrix3d R = p.R[k] * fr.R;
      const Eigen::Vector3d t = p.R[k] * fr.t + p.t[k];
      Eigen::Matrix3d Rk;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) Rk(r, c) = F.M(static_cast<unsigned>(r), static_cast<unsigned>(c));
      const Eigen::Vector3d tk(F.p.x(), F.p.y(), F.p.z());
      worst_t = std::max(worst_t, (t - tk).norm());
      worst_r = std::max(worst_r, so3::log(R.transpose() * Rk).norm());
    }
  }
  EXPECT_LT(worst_t, 1e-12) << rc.name;
  EXPECT_LT(worst_r, 1e-12) << rc.name;
}

std::vector<RobotCase> all_cases() {
  std::vector<RobotCase> c = testing::own_robots();
  for (const char* n : {"solo12", "hyq", "talos_reduced", "ur5"}) c.push_back(testing::shared_robot(n));
  return c;
}

INSTANTIATE_TEST_SUITE_P(Robots, KdlFkTest, ::testing::ValuesIn(all_cases()),
                         [](const ::testing::TestParamInfo<RobotCase>& param_info) { return param_info.param.name; });

}  // namespace
}  // namespace trajopt
