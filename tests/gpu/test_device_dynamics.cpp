// The CUDA dynamics stage (gpu/dynamics/device_dynamics.hpp) against the CPU's (core/kinematics/forward_kinematics
// + core/dynamics/dynamics_residual): on every project robot with its leaf contact spheres, on flat ground, on
// tilted stairs and on rough terrain (tilt, stairs, a box and a height map), with random motions whose middle
// frames press some spheres into the ground, every output (R, t, a, v, FD, D, force, penetration, position) must
// equal the CPU's to 1e-12 relative (max abs difference over max abs value); also after the frame count grows,
// without derivatives, after set_contact_params, with self-collision in overlapping poses, for a fixed base and in
// free flight. Without a GPU only the CPU side runs (that each case is what it claims: contact, overlap), then the
// test skips; test_device_dynamics_host.cpp runs the kernels' work items on the host everywhere.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "core/kinematics/so3.hpp"
#include "dynamics_cases.hpp"
#include "gpu/device_info.hpp"
#include "gpu/dynamics/device_dynamics.hpp"
#include "gpu/util/device_buffer.hpp"
#include "skip_without_gpu.hpp"

namespace trajopt {
namespace {

using namespace dynamics_cases;
using testing::RobotCase;

std::vector<double> download(const double* d, size_t count) {
  std::vector<double> h(count);
  TRAJOPT_CUDA_CHECK(cudaMemcpy(h.data(), d, count * sizeof(double), cudaMemcpyDeviceToHost));
  return h;
}

gpu::DeviceBuffer<double> upload(const Eigen::MatrixXd& X) {
  gpu::DeviceBuffer<double> d;
  d.upload(X.data(), static_cast<size_t>(X.size()));
  return d;
}

// Evaluates X (uploaded to Xd) on the device and on the CPU, and compares every output.
void expect_equal_to_cpu(gpu::DeviceDynamics& dd, const DynamicsModel& dm, const Eigen::MatrixXd& X,
                         const gpu::DeviceBuffer<double>& Xd, bool derivatives, const std::string& label) {
  const int F = static_cast<int>(X.cols()), n = dm.robot->num_coords(), K = dm.robot->num_links();
  const int C = static_cast<int>(dm.contacts.size());
  dd.evaluate(Xd.data(), F, derivatives);
  TRAJOPT_CUDA_CHECK(cudaDeviceSynchronize());
  ASSERT_EQ(dd.frames(), F);
  ASSERT_EQ(dd.n(), n);
  ASSERT_EQ(dd.links(), K);
  ASSERT_EQ(dd.contacts(), C);
  const auto Fs = static_cast<size_t>(F), Ks = static_cast<size_t>(K), ns = static_cast<size_t>(n),
             Cs = static_cast<size_t>(C);
  Outputs got;
  got.R = download(dd.R(), Fs * Ks * 9);
  got.t = download(dd.t(), Fs * Ks * 3);
  got.a = download(dd.a(), Fs * ns * 3);
  got.v = download(dd.v(), Fs * ns * 3);
  got.FD = download(dd.FD(), Fs * ns);
  if (derivatives) got.D = download(dd.D(), Fs * 3 * ns * ns);
  got.force = download(dd.force(), Fs * Cs * 3);
  got.penetration = download(dd.penetration(), Fs * Cs);
  got.position = download(dd.position(), Fs * Cs * 3);
  expect_equal(got, CpuReference(dm, X, derivatives), derivatives, label);
}

class DeviceDynamicsTest : public ::testing::TestWithParam<std::tuple<RobotCase, Ground>> {};

TEST_P(DeviceDynamicsTest, MatchesCpu) {
  const auto& [rc, ground] = GetParam();
  const RobotModel m = load(rc, BaseType::Floating);
  DynamicsModel dm = task_model(m, make_terrain(ground));
  ASSERT_FALSE(dm.contacts.empty()) << rc.name;
  std::mt19937 rng(31);
  const Eigen::MatrixXd X = random_motion(m, dm, 9, rng, 0.006);
  const auto [deepest, shallowest] = CpuReference(dm, X, false).penetration_range();
  ASSERT_GT(deepest, 0.0) << rc.name << ": some sphere must be in contact";
  ASSERT_LT(shallowest, 0.0) << rc.name << ": some sphere must be clear";
  SKIP_WITHOUT_GPU();  // the case itself (above) is checked everywhere

  gpu::DeviceDynamics dd(dm);
  const gpu::DeviceBuffer<double> Xd = upload(X);
  const std::string label = rc.name + "/" + ground_name(ground);
  expect_equal_to_cpu(dd, dm, X, Xd, true, label);
  expect_equal_to_cpu(dd, dm, X, Xd, false, label + " (no derivatives)");

  // More frames (the buffers grow), then new contact parameters, no damping.
  const Eigen::MatrixXd X2 = random_motion(m, dm, 17, rng, 0.01);
  const gpu::DeviceBuffer<double> X2d = upload(X2);
  expect_equal_to_cpu(dd, dm, X2, X2d, true, label + " (17 frames)");
  dm.contact.stiffness = 5e4;
  dm.contact.friction = 0.4;
  dm.contact.friction_smoothing = 0.05;
  dm.contact.damping = 0.0;
  dd.set_contact_params(dm.contact);
  expect_equal_to_cpu(dd, dm, X2, X2d, true, label + " (new contact parameters)");
}

// Self-collision on, in motions where some sphere pair overlaps by at least 5 mm at every frame with a residual.
TEST_P(DeviceDynamicsTest, SelfCollisionMatchesCpu) {
  const auto& [rc, ground] = GetParam();
  const RobotModel m = load(rc, BaseType::Floating);
  const DynamicsModel dm = self_collision_model(m, make_terrain(ground));
  ASSERT_FALSE(dm.self_link_pairs.empty()) << rc.name;
  std::mt19937 rng(23);
  const Eigen::MatrixXd X = self_overlapping_motion(m, dm, 6, rng);
  ASSERT_GT(X.size(), 0) << rc.name << ": no self-overlapping motion found";
  DynamicsModel off = dm;
  off.self_collision.enabled = false;
  ASSERT_GT((CpuReference(dm, X, false).dyn.FD - CpuReference(off, X, false).dyn.FD).cwiseAbs().maxCoeff(), 1.0)
      << rc.name << ": the overlap must push";
  SKIP_WITHOUT_GPU();

  gpu::DeviceDynamics dd(dm);
  const gpu::DeviceBuffer<double> Xd = upload(X);
  const std::string label = rc.name + "/" + ground_name(ground) + " self-collision";
  expect_equal_to_cpu(dd, dm, X, Xd, true, label);
  expect_equal_to_cpu(dd, dm, X, Xd, false, label + " (no derivatives)");
}

INSTANTIATE_TEST_SUITE_P(Robots, DeviceDynamicsTest,
                         ::testing::Combine(::testing::ValuesIn(testing::own_robots()),
                                            ::testing::Values(Ground::Flat, Ground::Stairs, Ground::Rough)),
                         [](const ::testing::TestParamInfo<DeviceDynamicsTest::ParamType>& param_info) {
                           return std::get<0>(param_info.param).name + "_" + ground_name(std::get<1>(param_info.param));
                         });

// A fixed base placed off the origin (base_R, base_t), on rough ground.
TEST(DeviceDynamics, FixedBaseMatchesCpu) {
  SKIP_WITHOUT_GPU();
  RobotModel m = load(testing::own_robots()[1], BaseType::Fixed);
  m.base_R = so3::from_rpy(Eigen::Vector3d(0.1, -0.2, 0.3));
  m.base_t = Eigen::Vector3d(0.05, -0.02, 0.2);
  const DynamicsModel dm = task_model(m, make_terrain(Ground::Rough));
  std::mt19937 rng(7);
  const Eigen::MatrixXd X = random_motion(m, dm, 8, rng, 0.0);
  gpu::DeviceDynamics dd(dm);
  const gpu::DeviceBuffer<double> Xd = upload(X);
  expect_equal_to_cpu(dd, dm, X, Xd, true, "fixed base");
}

// No environment at all: contact forces and penetrations are zero, positions still reported.
TEST(DeviceDynamics, FreeFlightMatchesCpu) {
  SKIP_WITHOUT_GPU();
  const RobotModel m = load(testing::own_robots().back(), BaseType::Floating);
  Terrain none;
  none.enabled = false;
  const DynamicsModel dm = task_model(m, none);
  std::mt19937 rng(11);
  const Eigen::MatrixXd X = random_motion(m, dm, 6, rng, 0.0);
  gpu::DeviceDynamics dd(dm);
  const gpu::DeviceBuffer<double> Xd = upload(X);
  expect_equal_to_cpu(dd, dm, X, Xd, true, "free flight");
}

// Not a pass/fail test (disabled; run with --gtest_also_run_disabled_tests): the time of one evaluation for the
// humanoid over 401 frames on rough ground, device against the CPU on all its threads, without and with
// derivatives, and with self-collision.
TEST(DeviceDynamics, DISABLED_Timing) {
  SKIP_WITHOUT_GPU();
  const RobotModel m = load(testing::own_robots().back(), BaseType::Floating);
  for (const bool self : {false, true}) {
    const DynamicsModel dm = self ? self_collision_model(m, make_terrain(Ground::Rough))
                                  : task_model(m, make_terrain(Ground::Rough));
    std::mt19937 rng(3);
    const Eigen::MatrixXd X = random_motion(m, dm, 401, rng, 0.006);
    gpu::DeviceDynamics dd(dm);
    const gpu::DeviceBuffer<double> Xd = upload(X);
    expect_equal_to_cpu(dd, dm, X, Xd, true, self ? "timing case, self-collision" : "timing case");
    cudaEvent_t start, stop;
    TRAJOPT_CUDA_CHECK(cudaEventCreate(&start));
    TRAJOPT_CUDA_CHECK(cudaEventCreate(&stop));
    constexpr int kRepeats = 50;
    for (const bool derivatives : {false, true}) {
      dd.evaluate(Xd.data(), 401, derivatives);  // warm-up
      TRAJOPT_CUDA_CHECK(cudaEventRecord(start));
      for (int r = 0; r < kRepeats; ++r) dd.evaluate(Xd.data(), 401, derivatives);
      TRAJOPT_CUDA_CHECK(cudaEventRecord(stop));
      TRAJOPT_CUDA_CHECK(cudaEventSynchronize(stop));
      float ms = 0.0f;
      TRAJOPT_CUDA_CHECK(cudaEventElapsedTime(&ms, start, stop));
      KinematicsBatch kin;
      DynamicsBatch ref;
      const auto t0 = std::chrono::steady_clock::now();
      for (int r = 0; r < 5; ++r) {
        forward_kinematics(m, X, kin);
        evaluate_dynamics(dm, X, kin, ref, derivatives);
      }
      const double cpu_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / 5;
      std::printf("humanoid, 401 frames, self-collision %d, derivatives %d: device %.3f ms, CPU %.3f ms per evaluation\n",
                  self ? 1 : 0, derivatives ? 1 : 0, static_cast<double>(ms) / kRepeats, cpu_ms);
    }
    TRAJOPT_CUDA_CHECK(cudaEventDestroy(start));
    TRAJOPT_CUDA_CHECK(cudaEventDestroy(stop));
  }
}

}  // namespace
}  // namespace trajopt
