// The CUDA dynamics kernels' work items (gpu/kinematics/forward_kinematics_frame.cuh, gpu/dynamics/dynamics_frame.cuh,
// both __host__ __device__), run on the host in the kernels' phase order over a packed model (gpu/model/
// device_model.hpp pack_model) in host memory, against the CPU backend, to 1e-12 relative: every project robot on
// flat, stairs and rough ground with and without self-collision, a fixed base and free flight. Needs no GPU: it
// checks the port's arithmetic and indexing everywhere; test_device_dynamics.cpp checks the kernels on a GPU.
#define __host__
#define __device__
#define __forceinline__ inline
#include "gpu/dynamics/dynamics_frame.cuh"
#include "gpu/kinematics/forward_kinematics_frame.cuh"
#undef __host__
#undef __device__
#undef __forceinline__

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "core/kinematics/so3.hpp"
#include "dynamics_cases.hpp"
#include "gpu/model/device_model.hpp"

namespace trajopt {
namespace {

using namespace dynamics_cases;
using testing::RobotCase;

// What launch_forward_kinematics then launch_dynamics compute, with each thread loop run in order on the host.
Outputs emulate(const DynamicsModel& dm, const Eigen::MatrixXd& X, bool derivatives) {
  const gpu::PackedModel pm = gpu::pack_model(dm);
  const gpu::DeviceModelView m =
      pm.view(pm.ints.data(), pm.doubles.data(), pm.stairs.data(), pm.boxes.data(), pm.maps.data());
  const int F = static_cast<int>(X.cols()), K = m.K, n = m.n, C = m.C;
  const auto Fs = static_cast<size_t>(F), Ks = static_cast<size_t>(K), ns = static_cast<size_t>(n),
             Cs = static_cast<size_t>(C), nn = ns * ns;
  Outputs o;
  o.R.assign(Fs * Ks * 9, 0.0);
  o.t.assign(Fs * Ks * 3, 0.0);
  o.a.assign(Fs * ns * 3, 0.0);
  o.v.assign(Fs * ns * 3, 0.0);
  for (int f = 0; f < F; ++f) {
    const double* x = X.col(f).data();
    double *R = &o.R[static_cast<size_t>(f) * Ks * 9], *t = &o.t[static_cast<size_t>(f) * Ks * 3];
    double *a = &o.a[static_cast<size_t>(f) * ns * 3], *v = &o.v[static_cast<size_t>(f) * ns * 3];
    gpu::fk_root(m, x, R, t, a, v);
    for (int d = 1; d <= m.max_depth; ++d)
      for (int q = m.level_begin[d]; q < m.level_begin[d + 1]; ++q) gpu::fk_link(m, x, m.level_links[q], R, t, a, v);
  }
  o.FD.assign(Fs * ns, 0.0);
  if (derivatives) o.D.assign(Fs * 3 * nn, 0.0);
  o.force.assign(Fs * Cs * 3, 0.0);
  o.penetration.assign(Fs * Cs, 0.0);
  o.position.assign(Fs * Cs * 3, 0.0);
  const size_t psi_stride = static_cast<size_t>(m.self_enabled ? m.num_link_pairs : 0) * 36;
  std::vector<double> psi(Fs * psi_stride, 0.0);
  const gpu::FrameLayout L(m, derivatives);
  std::vector<double> scratch(L.bytes / sizeof(double) + 1);
  for (int i = 2; i < F; ++i) {
    const gpu::FrameScratch f(i, scratch.data(), L, psi.data() + static_cast<size_t>(i) * psi_stride);
    for (int item = 0; item < gpu::load_items(m); ++item)
      gpu::load_item(m, f, item, o.R.data(), o.t.data(), o.a.data(), o.v.data());
    for (int item = 0; item < gpu::phase1_items(m); ++item)
      gpu::phase1_item(m, f, item, derivatives, o.force.data(), o.penetration.data(), o.position.data());
    for (int item = 0; item < gpu::phase2_items(m, derivatives); ++item) gpu::phase2_item(m, f, item);
    if (m.self_enabled) {
      for (int k = 0; k < K; ++k) gpu::self_collision_link(m, f, k, derivatives);
      if (derivatives) gpu::active_pairs(m, f);
    }
    for (int level = m.max_depth - 1; level >= 0; --level)
      for (int item = 0; item < gpu::subtree_items(m, level, derivatives); ++item)
        gpu::subtree_item(m, f, level, item, derivatives);
    const double* x = X.col(i).data();
    for (int j = 0; j < n; ++j) o.FD[static_cast<size_t>(i) * ns + j] = gpu::fd_entry(m, f, x, j);
    if (derivatives)
      for (size_t item = 0; item < 3 * nn; ++item) o.D[static_cast<size_t>(i) * 3 * nn + item] = gpu::d_entry(m, f, x, item);
  }
  return o;
}

void expect_emulation_equal(const DynamicsModel& dm, const Eigen::MatrixXd& X, const std::string& label) {
  for (const bool derivatives : {true, false})
    expect_equal(emulate(dm, X, derivatives), CpuReference(dm, X, derivatives), derivatives,
                 label + (derivatives ? "" : " (no derivatives)"));
}

class DeviceDynamicsHostTest : public ::testing::TestWithParam<std::tuple<RobotCase, Ground>> {};

TEST_P(DeviceDynamicsHostTest, KernelItemsMatchCpu) {
  const auto& [rc, ground] = GetParam();
  const RobotModel m = load(rc, BaseType::Floating);
  DynamicsModel dm = task_model(m, make_terrain(ground));
  std::mt19937 rng(31);
  const Eigen::MatrixXd X = random_motion(m, dm, 9, rng, 0.006);
  const auto [deepest, shallowest] = CpuReference(dm, X, false).penetration_range();
  ASSERT_GT(deepest, 0.0) << rc.name << ": some sphere must be in contact";
  ASSERT_LT(shallowest, 0.0) << rc.name << ": some sphere must be clear";
  const std::string label = rc.name + "/" + ground_name(ground);
  expect_emulation_equal(dm, X, label);
  dm.contact.damping = 0.0;  // the other branch of the normal damping
  dm.contact.friction = 0.4;
  expect_emulation_equal(dm, X, label + " (no damping)");
}

TEST_P(DeviceDynamicsHostTest, SelfCollisionKernelItemsMatchCpu) {
  const auto& [rc, ground] = GetParam();
  const RobotModel m = load(rc, BaseType::Floating);
  const DynamicsModel dm = self_collision_model(m, make_terrain(ground));
  std::mt19937 rng(23);
  const Eigen::MatrixXd X = self_overlapping_motion(m, dm, 6, rng);
  ASSERT_GT(X.size(), 0) << rc.name << ": no self-overlapping motion found";
  DynamicsModel off = dm;
  off.self_collision.enabled = false;
  const CpuReference on_ref(dm, X, true), off_ref(off, X, true);
  ASSERT_GT((on_ref.dyn.FD - off_ref.dyn.FD).cwiseAbs().maxCoeff(), 1.0) << rc.name << ": the overlap must push";
  // The self-collision part of D alone must match too, not only the whole (it could hide below the inertial terms).
  const Outputs got = emulate(dm, X, true);
  double diff = 0.0, scale = 0.0;
  for (size_t e = 0; e < got.D.size(); ++e) {
    const double part = on_ref.dyn.D[e] - off_ref.dyn.D[e];
    diff = std::max(diff, std::abs(got.D[e] - off_ref.dyn.D[e] - part));
    scale = std::max(scale, std::abs(part));
  }
  ASSERT_GT(scale, 1.0) << rc.name;
  EXPECT_LT(diff / scale, 1e-9) << rc.name << " self-collision part of D";
  expect_emulation_equal(dm, X, rc.name + "/" + ground_name(ground) + " self-collision");
}

INSTANTIATE_TEST_SUITE_P(Robots, DeviceDynamicsHostTest,
                         ::testing::Combine(::testing::ValuesIn(testing::own_robots()),
                                            ::testing::Values(Ground::Flat, Ground::Stairs, Ground::Rough)),
                         [](const ::testing::TestParamInfo<DeviceDynamicsHostTest::ParamType>& param_info) {
                           return std::get<0>(param_info.param).name + "_" + ground_name(std::get<1>(param_info.param));
                         });

TEST(DeviceDynamicsHost, FixedBaseMatchesCpu) {
  RobotModel m = load(testing::own_robots()[1], BaseType::Fixed);
  m.base_R = so3::from_rpy(Eigen::Vector3d(0.1, -0.2, 0.3));
  m.base_t = Eigen::Vector3d(0.05, -0.02, 0.2);
  const DynamicsModel dm = task_model(m, make_terrain(Ground::Rough));
  std::mt19937 rng(7);
  expect_emulation_equal(dm, random_motion(m, dm, 8, rng, 0.0), "fixed base");
}

TEST(DeviceDynamicsHost, FreeFlightMatchesCpu) {
  const RobotModel m = load(testing::own_robots().back(), BaseType::Floating);
  Terrain none;
  none.enabled = false;
  const DynamicsModel dm = task_model(m, none);
  std::mt19937 rng(11);
  expect_emulation_equal(dm, random_motion(m, dm, 6, rng, 0.0), "free flight");
}

// A self-collision model that was not finalize()d is refused with a clear message, before any device work.
TEST(DeviceDynamicsHost, RefusesUnfinalizedSelfCollision) {
  const RobotModel m = load(testing::own_robots().front(), BaseType::Floating);
  DynamicsModel dm = task_model(m, make_terrain(Ground::Flat));
  dm.self_spheres = self_collision_spheres(m);
  dm.self_pairs = self_collision_pairs(m, dm.self_spheres);
  dm.self_collision.enabled = true;
  try {
    (void)gpu::pack_model(dm);
    FAIL() << "an unfinalized self-collision model must be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("finalize"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace trajopt
