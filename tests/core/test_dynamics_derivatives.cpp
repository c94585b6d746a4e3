// Exact derivatives of the dynamics stage against central finite differences: the terrain
// distance, the contact force, the joint-limit penalty, the self-collision pair energy, and
// dFD_i/d(x_i, x_{i-1}, x_{i-2}) on every project robot and on solo12 and talos_reduced, in and
// out of contact, and with self-collision in overlapping poses.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/dynamics/dynamics_residual.hpp"
#include "core/dynamics/self_collision.hpp"
#include "io/task_setup.hpp"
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

TEST(SelfCollision, PairEnergyMatchesHandComputation) {
  SelfCollisionParams p;  // k_s = 1e3 N/m, eps = 5 mm
  // Two spheres of radii 0.05 and 0.04 m, centres 0.08 m apart: 1 cm of overlap.
  const Eigen::Vector3d d(0.048, 0.0, -0.064);  // |d| = 0.08
  const SelfCollisionTerm t = self_collision_pair(p, d, 0.09, true);
  ASSERT_TRUE(t.active);
  EXPECT_NEAR(t.overlap, 0.01, 1e-15);
  const double sp = 0.005 * std::log(1.0 + std::exp(2.0));  // eps softplus(z / eps), z / eps = 2
  EXPECT_NEAR(t.value, 0.5 * 1e3 * sp * sp, 1e-15);
  // The force pushes a away from b: -g = k sp logistic(2) d / |d|.
  const double mag = 1e3 * sp / (1.0 + std::exp(-2.0));
  EXPECT_LT((t.gradient + mag * d / 0.08).norm(), 1e-12);
  // Deep overlap: about k_s z (the smoothing no longer matters).
  const SelfCollisionTerm deep = self_collision_pair(p, Eigen::Vector3d(0.0, 0.0, 0.04), 0.09, false);
  EXPECT_NEAR(deep.gradient.z(), -1e3 * 0.05, 5e-3);
  EXPECT_NEAR(deep.value, 0.5 * 1e3 * 0.05 * 0.05, 2e-5);
}

TEST(SelfCollision, ZeroWhenFarApart) {
  SelfCollisionParams p;
  // 1 m apart (beyond the cutoff of 18 eps = 9 cm of clearance): exactly zero.
  const SelfCollisionTerm far = self_collision_pair(p, Eigen::Vector3d(0.6, 0.8, 0.0), 0.1, true);
  EXPECT_FALSE(far.active);
  EXPECT_EQ(far.value, 0.0);
  EXPECT_EQ(far.gradient.norm(), 0.0);
  EXPECT_EQ(far.hessian.norm(), 0.0);
  // Just inside the cutoff: active, and already negligible.
  const SelfCollisionTerm near = self_collision_pair(p, Eigen::Vector3d(0.0, 0.0, 0.1 + 0.085), 0.1, true);
  EXPECT_TRUE(near.active);
  EXPECT_LT(near.gradient.norm(), 1e-12);
}

TEST(SelfCollision, PairDerivativesMatchCentralDifferences) {
  SelfCollisionParams p;
  p.stiffness = 3e3;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d d = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized() * (0.07 + 0.03 * u(rng));
    const SelfCollisionTerm t = self_collision_pair(p, d, 0.08, true);
    const double h = 1e-7;
    for (int m = 0; m < 3; ++m) {
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(m) * h;
      const SelfCollisionTerm tp = self_collision_pair(p, d + e, 0.08, false), tm = self_collision_pair(p, d - e, 0.08, false);
      EXPECT_NEAR((tp.value - tm.value) / (2 * h), t.gradient(m), 1e-6 * std::max(1.0, t.gradient.norm()));
      EXPECT_LT(((tp.gradient - tm.gradient) / (2 * h) - t.hessian.col(m)).norm(), 1e-6 * std::max(1.0, t.hessian.norm()));
    }
  }
}

// Largest overlap r_a + r_b - |c_a - c_b| over the model's self-collision pairs at x [m].
double max_self_overlap(const DynamicsModel& dm, const Eigen::VectorXd& x) {
  const LinkPoses p = link_poses(*dm.robot, x);
  double worst = -1e300;
  for (const auto& [a, b] : dm.self_pairs) {
    const SelfCollisionSphere &A = dm.self_spheres[static_cast<size_t>(a)], &B = dm.self_spheres[static_cast<size_t>(b)];
    const Eigen::Vector3d ca = p.R[static_cast<size_t>(A.link)] * A.p + p.t[static_cast<size_t>(A.link)];
    const Eigen::Vector3d cb = p.R[static_cast<size_t>(B.link)] * B.p + p.t[static_cast<size_t>(B.link)];
    worst = std::max(worst, A.r + B.r - (ca - cb).norm());
  }
  return worst;
}

DynamicsModel self_collision_model(const RobotModel& m) {
  DynamicsModel dm;
  dm.robot = &m;
  dm.self_spheres = self_collision_spheres(m);
  dm.self_pairs = self_collision_pairs(m, dm.self_spheres);
  dm.self_collision.enabled = true;
  dm.finalize();
  return dm;
}

// The standing poses of robots/README.md: no sphere pair overlaps (the spheres are inscribed in
// geometry that the generator checks for interpenetration), and pairs exist on every robot.
TEST(SelfCollision, StandingPosesDoNotOverlap) {
  const std::vector<std::pair<std::string, std::vector<std::pair<std::string, double>>>> standing = {
      {"spider", {{"hip_pitch", -0.6}, {"knee", 1.7}}},
      {"quadruped", {{"hip_pitch", 0.8}, {"knee", -1.6}}},
      {"biped", {{"hip_pitch", -0.35}, {"knee", 0.7}, {"ankle_pitch", -0.35}}},
      {"hexapod", {{"hip_pitch", -0.4}, {"knee", 1.5}}},
      {"humanoid", {{"hip_pitch", -0.25}, {"knee", 0.5}, {"ankle_pitch", -0.25}, {"L_shoulder_roll", 0.15},
                    {"R_shoulder_roll", -0.15}, {"elbow", -0.4}}},
  };
  for (const auto& [name, joints] : standing) {
    const RobotModel m = load_robot(testing::source_dir() + "/robots/" + name + ".urdf", BaseType::Floating, {});
    const DynamicsModel dm = self_collision_model(m);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(m.num_coords());
    for (int j = m.num_root(); j < m.num_coords(); ++j)
      for (const auto& [suffix, value] : joints) {
        const std::string& c = m.coord_names[static_cast<size_t>(j)];
        if (c.size() >= suffix.size() && c.compare(c.size() - suffix.size(), suffix.size(), suffix) == 0) x(j) = value;
      }
    EXPECT_GT(dm.self_pairs.size(), 0u) << name;
    EXPECT_LT(max_self_overlap(dm, x), 0.0) << name;
  }
}

// TaskSetup::dynamics_model() fills the spheres and pairs when the task asks for them, without
// adjacent links and without the excluded pair (named by URDF link, here merged feet).
TEST(SelfCollision, TaskSetupBuildsPairsWithExclusions) {
  const std::string task = testing::source_dir() + "/configs/spider_walk.yaml";
  EXPECT_FALSE(load_task_setup(task).dynamics_model().self_collision.enabled);
  const TaskSetup s = load_task_setup(task, {"contacts.self_collision=true"});
  const DynamicsModel dm = s.dynamics_model();
  ASSERT_TRUE(dm.self_collision.enabled);
  const RobotModel& m = s.model;
  const auto has_link_pair = [&](const DynamicsModel& d, const std::string& a, const std::string& b) {
    const int la = m.frames[static_cast<size_t>(m.find_frame(a))].link, lb = m.frames[static_cast<size_t>(m.find_frame(b))].link;
    for (const auto& [p, q] : d.self_pairs) {
      const int x = d.self_spheres[static_cast<size_t>(p)].link, y = d.self_spheres[static_cast<size_t>(q)].link;
      if ((x == la && y == lb) || (x == lb && y == la)) return true;
    }
    return false;
  };
  EXPECT_FALSE(has_link_pair(dm, "body", "FL_coxa"));   // parent and child
  EXPECT_FALSE(has_link_pair(dm, "FL_femur", "FL_tibia"));
  EXPECT_TRUE(has_link_pair(dm, "body", "FL_femur"));
  EXPECT_TRUE(has_link_pair(dm, "FL_tibia", "FR_tibia"));
  EXPECT_TRUE(has_link_pair(dm, "battery", "RL_tibia"));  // battery is merged into body
  EXPECT_EQ(dm.self_link_pairs.back().end, static_cast<int>(dm.self_pairs.size()));
  const TaskSetup sx = load_task_setup(task, {"contacts.self_collision=true", "contacts.self_collision_exclude=[[FL_foot, FR_tibia]]"});
  const DynamicsModel dx = sx.dynamics_model();
  EXPECT_FALSE(has_link_pair(dx, "FL_tibia", "FR_tibia"));  // FL_foot is merged into FL_tibia
  EXPECT_TRUE(has_link_pair(dx, "FL_tibia", "RL_tibia"));
}

class DynamicsDerivativeTest : public ::testing::TestWithParam<RobotCase> {};

// Three consecutive frames around a random configuration, the root lowered by `drop` below the
// height where the lowest contact sphere touches the ground; joints drawn from the middle
// `spread` of their range either side (0.5: the whole range).
Eigen::MatrixXd three_frames(const RobotModel& m, const DynamicsModel& dm, std::mt19937& rng, double drop,
                             double spread = 0.3) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = m.num_coords();
  Eigen::VectorXd x(n);
  for (int j = 0; j < n; ++j) {
    const JointLimits& lim = m.limits[static_cast<size_t>(j)];
    x(j) = lim.limited ? 0.5 * (lim.lower + lim.upper) + spread * u(rng) * (lim.upper - lim.lower) : 0.3 * u(rng);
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

// The robot with a floating base, and the dynamics model both derivative tests start from: its
// leaf contact spheres on the rough terrain, with normal damping on (not finalized).
RobotModel load_floating(const RobotCase& rc) {
  UrdfOptions uo;
  uo.package_path = {testing::shared_robots_dir()};
  return load_robot(rc.urdf, BaseType::Floating, uo);
}

DynamicsModel contact_model(const RobotModel& m) {
  DynamicsModel dm;
  dm.robot = &m;
  dm.contacts = leaf_contact_spheres(m);
  dm.terrain = rough_terrain();
  dm.contact.damping = 0.3;
  dm.dt = 0.01;
  return dm;
}

TEST_P(DynamicsDerivativeTest, MatchCentralDifferencesInAndOutOfContact) {
  const RobotCase rc = GetParam();
  TRAJOPT_SKIP_IF_NO_SHARED(rc);
  const RobotModel m = load_floating(rc);
  DynamicsModel dm = contact_model(m);
  ASSERT_FALSE(dm.contacts.empty()) << rc.name << " has no contact spheres";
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

// Self-collision on: random poses over the whole joint range until some sphere pair overlaps by
// at least 5 mm (one eps), in light ground contact, with a stiff penalty so that its terms are
// well above the inertial ones' rounding. Both the whole D_{i,s} and the self-collision part
// alone (with and without it) must match central differences.
TEST_P(DynamicsDerivativeTest, SelfCollisionMatchesCentralDifferences) {
  const RobotCase rc = GetParam();
  TRAJOPT_SKIP_IF_NO_SHARED(rc);
  const RobotModel m = load_floating(rc);
  DynamicsModel dm = contact_model(m);
  dm.self_spheres = self_collision_spheres(m);
  dm.self_pairs = self_collision_pairs(m, dm.self_spheres);
  dm.self_collision.enabled = true;
  dm.self_collision.stiffness = 1e4;
  dm.finalize();
  ASSERT_FALSE(dm.self_pairs.empty()) << rc.name;
  DynamicsModel off = dm;
  off.self_collision.enabled = false;
  std::mt19937 rng(23);
  const int n = m.num_coords();
  Eigen::MatrixXd X;
  double overlap = -1e300;
  for (int draw = 0; draw < 5000 && overlap < 0.005; ++draw) {
    X = three_frames(m, dm, rng, 0.004, 0.5);
    overlap = max_self_overlap(dm, X.col(2));
  }
  ASSERT_GE(overlap, 0.005) << rc.name << ": no self-overlapping pose found";
  const auto eval = [&](const DynamicsModel& model, const Eigen::MatrixXd& Xe, DynamicsBatch& out, bool d) {
    KinematicsBatch kin;
    forward_kinematics(m, Xe, kin, 1);
    out.resize(3, n, static_cast<int>(model.contacts.size()), d);
    dynamics_frame(model, Xe, kin, 2, out, d);
  };
  DynamicsBatch ref, ref_off;
  eval(dm, X, ref, true);
  eval(off, X, ref_off, true);
  EXPECT_GT((ref.FD.col(2) - ref_off.FD.col(2)).norm(), 1.0) << rc.name << ": the overlap must push";
  const double h = 1e-6;
  for (int s = 0; s < 3; ++s) {
    const Eigen::MatrixXd D = ref.jac(2, s), Dself = D - ref_off.jac(2, s);
    Eigen::MatrixXd Dfd(n, n), Dfd_self(n, n);
    for (int l = 0; l < n; ++l) {
      Eigen::MatrixXd Xp = X, Xm = X;
      Xp(l, 2 - s) += h;
      Xm(l, 2 - s) -= h;
      DynamicsBatch bp, bm, bp_off, bm_off;
      eval(dm, Xp, bp, false);
      eval(dm, Xm, bm, false);
      eval(off, Xp, bp_off, false);
      eval(off, Xm, bm_off, false);
      Dfd.col(l) = (bp.FD.col(2) - bm.FD.col(2)) / (2 * h);
      Dfd_self.col(l) = (bp.FD.col(2) - bp_off.FD.col(2) - bm.FD.col(2) + bm_off.FD.col(2)) / (2 * h);
    }
    const double scale = std::max(1.0, D.cwiseAbs().maxCoeff());
    EXPECT_LT((D - Dfd).cwiseAbs().maxCoeff() / scale, 1e-6) << rc.name << " s=" << s;
    // For s > 0 the part is zero: its differences are the rounding of the whole D's.
    const double scale_self = s == 0 ? std::max(1.0, Dself.cwiseAbs().maxCoeff()) : scale;
    EXPECT_LT((Dself - Dfd_self).cwiseAbs().maxCoeff() / scale_self, 1e-6)
        << rc.name << " s=" << s << " self-collision part, max |D_self| " << Dself.cwiseAbs().maxCoeff();
    if (s == 0) {
      EXPECT_GT(Dself.cwiseAbs().maxCoeff(), 1.0) << rc.name;
    } else {
      EXPECT_EQ(Dself.cwiseAbs().maxCoeff(), 0.0) << rc.name << ": P_self depends on frame i only";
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
