#pragma once
// Shared by the device-dynamics tests (test_device_dynamics.cpp on the GPU, test_device_dynamics_host.cpp on the
// host): the task-like dynamics models (project robots, leaf contact spheres, flat / stairs / rough terrain,
// optionally self-collision), random motions pressing some spheres into the ground, and the element-wise
// comparison of a backend's outputs with the CPU's (core/kinematics/forward_kinematics, core/dynamics/
// dynamics_residual) to 1e-12 relative.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core/dynamics/dynamics_residual.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "io/urdf_reader.hpp"
#include "test_support.hpp"

namespace trajopt::dynamics_cases {

enum class Ground { Flat, Stairs, Rough };

inline const char* ground_name(Ground g) {
  return g == Ground::Flat ? "flat" : g == Ground::Stairs ? "stairs" : "rough";
}

// Flat: the default plane. Stairs: a tilted plane with three smoothed steps. Rough: that plus a yawed box and a
// Catmull-Rom height map over [-0.3, 0.3]^2 (some spheres lie outside it).
inline Terrain make_terrain(Ground kind) {
  Terrain t;
  if (kind == Ground::Flat) return t;
  t.ground_height = -0.01;
  t.slope = {0.05, -0.03};
  t.stairs.push_back({{0.02, -0.2}, Eigen::Vector2d(1, 0.3).normalized(), 0.03, 0.1, 0.02, 3});
  if (kind == Ground::Stairs) return t;
  t.boxes.push_back({{-0.1, 0.15}, std::cos(0.3), std::sin(0.3), {0.1, 0.08}, 0.03, 0.02});
  TerrainHeightMap hm;
  hm.origin = {-0.3, -0.3};
  hm.cell = 0.06;
  hm.nx = 11;
  hm.ny = 11;
  for (int y = 0; y < hm.ny; ++y)
    for (int x = 0; x < hm.nx; ++x) hm.z.push_back(0.01 * std::sin(1.3 * x) * std::cos(0.7 * y));
  t.height_maps.push_back(hm);
  return t;
}

inline RobotModel load(const testing::RobotCase& rc, BaseType base) {
  UrdfOptions uo;
  uo.package_path = {testing::shared_robots_dir()};
  return load_robot(rc.urdf, base, uo);
}

// A task-like dynamics model: the leaf contact spheres (feet), the terrain, normal damping on; finalized.
inline DynamicsModel task_model(const RobotModel& m, const Terrain& terrain) {
  DynamicsModel dm;
  dm.robot = &m;
  dm.contacts = leaf_contact_spheres(m);
  dm.terrain = terrain;
  dm.contact.damping = 0.3;
  dm.dt = 0.01;
  dm.finalize();
  return dm;
}

// The same with self-collision on, stiff (so that its terms stand well above rounding).
inline DynamicsModel self_collision_model(const RobotModel& m, const Terrain& terrain) {
  DynamicsModel dm = task_model(m, terrain);
  dm.self_spheres = self_collision_spheres(m);
  dm.self_pairs = self_collision_pairs(m, dm.self_spheres);
  dm.self_collision.enabled = true;
  dm.self_collision.stiffness = 1e4;
  dm.finalize();
  return dm;
}

// F frames of a random motion with constant velocity and acceleration about a random configuration, joints from
// the middle `spread` of their range either side (0.5: the whole range); for a floating base the root is lowered
// until at the middle frame the deepest sphere penetrates by `drop` [m].
inline Eigen::MatrixXd random_motion(const RobotModel& m, const DynamicsModel& dm, int F, std::mt19937& rng,
                                     double drop, double spread = 0.3) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = m.num_coords();
  Eigen::VectorXd x(n);
  for (int j = 0; j < n; ++j) {
    const JointLimits& lim = m.limits[static_cast<size_t>(j)];
    x(j) = lim.limited ? 0.5 * (lim.lower + lim.upper) + spread * u(rng) * (lim.upper - lim.lower) : 0.3 * u(rng);
  }
  if (m.base == BaseType::Floating) {
    x.segment<3>(3) *= 0.5;
    for (int pass = 0; pass < 4 && !dm.contacts.empty() && dm.terrain.enabled; ++pass) {
      const LinkPoses p = link_poses(m, x);
      double lowest = 1e9;
      for (const ContactSphere& c : dm.contacts) {
        const auto k = static_cast<size_t>(c.link);
        lowest = std::min(lowest, terrain_distance(dm.terrain, p.R[k] * c.p + p.t[k]).phi - c.radius);
      }
      x(2) -= lowest + drop;
    }
  }
  const Eigen::VectorXd vel = Eigen::VectorXd::NullaryExpr(n, [&] { return 0.5 * u(rng); });
  const Eigen::VectorXd acc = Eigen::VectorXd::NullaryExpr(n, [&] { return 5.0 * u(rng); });
  Eigen::MatrixXd X(n, F);
  for (int f = 0; f < F; ++f) {
    const double tau = (f - F / 2) * dm.dt;
    X.col(f) = x + tau * vel + 0.5 * tau * tau * acc;
  }
  return X;
}

// Largest overlap r_a + r_b - |c_a - c_b| over the model's self-collision pairs at x [m].
inline double max_self_overlap(const DynamicsModel& dm, const Eigen::VectorXd& x) {
  const LinkPoses p = link_poses(*dm.robot, x);
  double worst = -1e300;
  for (const auto& [qa, qb] : dm.self_pairs) {
    const SelfCollisionSphere &A = dm.self_spheres[static_cast<size_t>(qa)], &B = dm.self_spheres[static_cast<size_t>(qb)];
    const Eigen::Vector3d ca = p.R[static_cast<size_t>(A.link)] * A.p + p.t[static_cast<size_t>(A.link)];
    const Eigen::Vector3d cb = p.R[static_cast<size_t>(B.link)] * B.p + p.t[static_cast<size_t>(B.link)];
    worst = std::max(worst, A.r + B.r - (ca - cb).norm());
  }
  return worst;
}

// A motion of F frames over the whole joint range in light ground contact where some sphere pair overlaps by at
// least 5 mm at every frame that has a residual (empty when none was found).
inline Eigen::MatrixXd self_overlapping_motion(const RobotModel& m, const DynamicsModel& dm, int F, std::mt19937& rng) {
  for (int draw = 0; draw < 5000; ++draw) {
    const Eigen::MatrixXd X = random_motion(m, dm, F, rng, 0.004, 0.5);
    double overlap = 1e300;
    for (int f = 2; f < F; ++f) overlap = std::min(overlap, max_self_overlap(dm, X.col(f)));
    if (overlap >= 0.005) return X;
  }
  return {};
}

// The CPU's outputs for X.
struct CpuReference {
  KinematicsBatch kin;
  DynamicsBatch dyn;
  CpuReference(const DynamicsModel& dm, const Eigen::MatrixXd& X, bool derivatives) {
    forward_kinematics(*dm.robot, X, kin, 1);
    evaluate_dynamics(dm, X, kin, dyn, derivatives, 1);
  }
  // Deepest and shallowest penetration over frames 2..F-1 [m].
  [[nodiscard]] std::pair<double, double> penetration_range() const {
    double hi = -1e300, lo = 1e300;
    for (size_t e = 2 * static_cast<size_t>(dyn.contacts); e < dyn.penetration.size(); ++e) {
      hi = std::max(hi, dyn.penetration[e]);
      lo = std::min(lo, dyn.penetration[e]);
    }
    return {hi, lo};
  }
};

// A backend's outputs, on the host, in the layouts of KinematicsBatch and DynamicsBatch.
struct Outputs {
  std::vector<double> R, t, a, v, FD, D, force, penetration, position;
};

// max |got - cpu| / max |cpu| (absolute when the CPU's values are all zero); 1e300 on a size mismatch.
inline double relative_difference(const std::vector<double>& got, const double* cpu, size_t count) {
  if (got.size() != count) return 1e300;
  double diff = 0.0, scale = 0.0;
  for (size_t e = 0; e < count; ++e) {
    diff = std::max(diff, std::abs(got[e] - cpu[e]));
    scale = std::max(scale, std::abs(cpu[e]));
  }
  return scale > 0.0 ? diff / scale : diff;
}

inline void expect_equal(const Outputs& got, const CpuReference& ref, bool derivatives, const std::string& label) {
  const KinematicsBatch& kin = ref.kin;
  const DynamicsBatch& dyn = ref.dyn;
  constexpr double kTol = 1e-12;
  EXPECT_LT(relative_difference(got.R, kin.R.data()->data(), 9 * kin.R.size()), kTol) << label << " R";
  EXPECT_LT(relative_difference(got.t, kin.t.data()->data(), 3 * kin.t.size()), kTol) << label << " t";
  EXPECT_LT(relative_difference(got.a, kin.a.data()->data(), 3 * kin.a.size()), kTol) << label << " a";
  EXPECT_LT(relative_difference(got.v, kin.v.data()->data(), 3 * kin.v.size()), kTol) << label << " v";
  EXPECT_LT(relative_difference(got.FD, dyn.FD.data(), static_cast<size_t>(dyn.FD.size())), kTol) << label << " FD";
  if (derivatives) {
    EXPECT_LT(relative_difference(got.D, dyn.D.data(), dyn.D.size()), kTol) << label << " D";
  }
  if (dyn.contacts > 0) {
    EXPECT_LT(relative_difference(got.force, dyn.force.data()->data(), 3 * dyn.force.size()), kTol) << label << " force";
    EXPECT_LT(relative_difference(got.penetration, dyn.penetration.data(), dyn.penetration.size()), kTol)
        << label << " penetration";
    EXPECT_LT(relative_difference(got.position, dyn.position.data()->data(), 3 * dyn.position.size()), kTol)
        << label << " position";
  }
  // The comparison means something only where the case is what it claims: FD not all zero.
  EXPECT_GT(dyn.FD.cwiseAbs().maxCoeff(), 0.0) << label;
}

}  // namespace trajopt::dynamics_cases
