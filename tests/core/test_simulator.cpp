// The forward simulator (core/sim/simulator.hpp) as asserted demonstrations: a quadruped
// dropped onto the ground settles under a PD hold; a passive double pendulum keeps its energy
// to first order in dt; a quadruped on a 20 degree slope stays with friction 0.8 and slides
// with 0.2; a spider in free flight keeps its linear momentum exactly and its angular momentum
// to first order; and re-simulating with a trajectory's own torques reproduces it.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <cstdio>
#include <string>
#include <unistd.h>

#include "core/kinematics/forward_kinematics.hpp"
#include "core/kinematics/so3.hpp"
#include "core/sim/one_step_check.hpp"
#include "core/sim/simulator.hpp"
#include "io/task_setup.hpp"
#include "test_support.hpp"

namespace trajopt {
namespace {

namespace fs = std::filesystem;

constexpr double kQuadrupedStanding = 0.326550952;  // root height of robots/README.md [m]
const char* kQuadrupedJoints =
    "{FL_hip_roll: 0.0, FL_hip_pitch: 0.8, FL_knee: -1.6, FR_hip_roll: 0.0, FR_hip_pitch: 0.8, FR_knee: -1.6,"
    " RL_hip_roll: 0.0, RL_hip_pitch: 0.8, RL_knee: -1.6, RR_hip_roll: 0.0, RR_hip_pitch: 0.8, RR_knee: -1.6}";
const char* kSpiderJoints =
    "{FL_hip_yaw: 0.0, FL_hip_pitch: -0.6, FL_knee: 1.7, FR_hip_yaw: 0.0, FR_hip_pitch: -0.6, FR_knee: 1.7,"
    " RL_hip_yaw: 0.0, RL_hip_pitch: -0.6, RL_knee: 1.7, RR_hip_yaw: 0.0, RR_hip_pitch: -0.6, RR_knee: 1.7}";

// A scratch folder per test, removed afterwards.
class SimulatorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("trajopt_sim_" + std::to_string(getpid()) + "_" + info->test_suite_name() + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Writes a task file with `body` (YAML after schema_version) and loads it.
  TaskSetup load(const std::string& name, const std::string& body, const std::vector<std::string>& overrides = {}) {
    const fs::path p = dir_ / (name + ".yaml");
    std::ofstream(p) << "schema_version: 1\nname: " << name << "\n" << body << "output: {directory: " << (dir_ / "out").string()
                     << "}\n";
    return load_task_setup(p.string(), overrides);
  }

  // The quadruped on flat or tilted ground with its four foot spheres.
  TaskSetup quadruped(const std::string& name, double root_z, double pitch_deg, double tilt_deg, double friction,
                      double duration, double dt) {
    std::ostringstream os;
    os << "robot:\n  urdf: " << testing::source_dir() << "/robots/quadruped.urdf\n"
       << "  initial:\n    root_position: [0, 0, " << root_z << "]\n    root_rpy_deg: [0, " << pitch_deg
       << ", 0]\n    joints: " << kQuadrupedJoints << "\n"
       << "horizon: {duration: " << duration << ", dt: " << dt << "}\n"
       << "environment:\n  ground: {tilt_deg: " << tilt_deg << "}\n  contact: {friction: " << friction << "}\n"
       << "contacts:\n  links: [FL_foot, FR_foot, RL_foot, RR_foot]\n";
    return load(name, os.str());
  }

  fs::path dir_;
};

int frames_of(const TaskSetup& s) { return s.task.horizon.num_frames(); }

// A trajectory's joint torques as a table, every actuated joint by name.
TorqueTable torque_table_of(const RobotModel& model, const Trajectory& tr) {
  TorqueTable table;
  for (int j = model.num_root(); j < model.num_coords(); ++j) table.joints.push_back(model.coord_names[static_cast<size_t>(j)]);
  table.tau = tr.U.transpose();
  return table;
}

// ---- Whole-body quantities from link poses and mass moments (method.md section 1) ----------
// A link's points move as P = R p + t; with m = int rho, s = int rho p, M = int rho p p^T,
// every integral over the link is a closed form of (R, t) and (m, s, M). Velocities are the
// backward differences of the poses, (R_i - R_{i-1}) / dt and (t_i - t_{i-1}) / dt.

// Kinetic energy 1/2 int rho |dP/dt|^2 of one link [J].
double kinetic(const MassMoments& mm, const Eigen::Matrix3d& dR, const Eigen::Vector3d& dt_, double dt) {
  return 0.5 / (dt * dt) * (mm.m * dt_.squaredNorm() + 2.0 * dt_.dot(dR * mm.s) + (dR * mm.M * dR.transpose()).trace());
}
// Potential energy -g . int rho P of one link [J].
double potential(const MassMoments& mm, const Eigen::Matrix3d& R, const Eigen::Vector3d& t, const Eigen::Vector3d& g) {
  return -g.dot(R * mm.s + mm.m * t);
}
// Linear momentum int rho dP/dt [kg m/s].
Eigen::Vector3d linear_momentum(const MassMoments& mm, const Eigen::Matrix3d& dR, const Eigen::Vector3d& dt_, double dt) {
  return (mm.m * dt_ + dR * mm.s) / dt;
}
// Angular momentum about the world origin int rho P x dP/dt [kg m^2/s]: with [u x w]x = w u^T - u w^T,
// int rho (R p) x (dR p) = vee(dR M R^T - R M dR^T); the cross terms carry s, the last m.
Eigen::Vector3d angular_momentum(const MassMoments& mm, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                 const Eigen::Matrix3d& dR, const Eigen::Vector3d& dt_, double dt) {
  const Eigen::Vector3d rot = so3::vee(dR * mm.M * R.transpose() - R * mm.M * dR.transpose());
  return (rot + (R * mm.s).cross(dt_) + t.cross(dR * mm.s) + mm.m * t.cross(dt_)) / dt;
}

struct BodyState {
  std::vector<double> energy;            // per frame i >= 1 (kinetic + potential at the midpoint) [J]
  std::vector<Eigen::Vector3d> p, L;     // per frame i >= 1
};

BodyState body_state(const RobotModel& model, const Trajectory& tr) {
  KinematicsBatch kin;
  forward_kinematics(model, tr.X, kin, 1);
  BodyState out;
  for (int i = 1; i < tr.num_frames(); ++i) {
    double e = 0.0;
    Eigen::Vector3d p = Eigen::Vector3d::Zero(), L = Eigen::Vector3d::Zero();
    for (int k = 0; k < model.num_links(); ++k) {
      const MassMoments& mm = model.links[static_cast<size_t>(k)].moments;
      const Eigen::Matrix3d dR = kin.rot(i, k) - kin.rot(i - 1, k);
      const Eigen::Vector3d dt_ = kin.pos(i, k) - kin.pos(i - 1, k);
      // Potential at the midpoint of the interval the velocity belongs to: no O(dt) offset.
      e += kinetic(mm, dR, dt_, tr.dt) +
           0.5 * (potential(mm, kin.rot(i, k), kin.pos(i, k), model.gravity) +
                  potential(mm, kin.rot(i - 1, k), kin.pos(i - 1, k), model.gravity));
      p += linear_momentum(mm, dR, dt_, tr.dt);
      L += angular_momentum(mm, kin.rot(i, k), kin.pos(i, k), dR, dt_, tr.dt);
    }
    out.energy.push_back(e);
    out.p.push_back(p);
    out.L.push_back(L);
  }
  return out;
}

TEST(BodyIntegrals, MomentFormulasMatchAPointCloudBody) {
  // A rigid body of point masses: its moments, then energy and momenta both ways.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector3d> pts;
  std::vector<double> ms;
  MassMoments mm;
  for (int j = 0; j < 25; ++j) {
    const Eigen::Vector3d p(0.3 * u(rng) + 0.1, 0.2 * u(rng), 0.1 * u(rng) - 0.05);
    const double m = 0.5 + 0.4 * u(rng);
    pts.push_back(p);
    ms.push_back(m);
    mm.m += m;
    mm.s += m * p;
    mm.M += m * p * p.transpose();
  }
  const Eigen::Matrix3d R0 = so3::exp(Eigen::Vector3d(0.3, -0.7, 1.1)), R1 = so3::exp(Eigen::Vector3d(0.35, -0.62, 1.04));
  const Eigen::Vector3d t0(0.4, -0.2, 1.3), t1(0.43, -0.18, 1.27);
  const double dt = 0.01;
  const Eigen::Vector3d g(0.1, -0.2, -9.81);
  double ke = 0.0, pe = 0.0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), L = Eigen::Vector3d::Zero();
  for (size_t j = 0; j < pts.size(); ++j) {
    const Eigen::Vector3d P = R1 * pts[j] + t1, v = (P - (R0 * pts[j] + t0)) / dt;
    ke += 0.5 * ms[j] * v.squaredNorm();
    pe -= ms[j] * g.dot(P);
    p += ms[j] * v;
    L += ms[j] * P.cross(v);
  }
  EXPECT_NEAR(kinetic(mm, R1 - R0, t1 - t0, dt), ke, 1e-10 * ke);
  EXPECT_NEAR(potential(mm, R1, t1, g), pe, 1e-10 * std::abs(pe));
  EXPECT_LT((linear_momentum(mm, R1 - R0, t1 - t0, dt) - p).norm(), 1e-10 * p.norm());
  EXPECT_LT((angular_momentum(mm, R1, t1, R1 - R0, t1 - t0, dt) - L).norm(), 1e-10 * L.norm());
}

// ---- (a) a quadruped dropped 0.3 m under a PD hold settles on its feet ---------------------
TEST_F(SimulatorTest, QuadrupedDropSettlesUnderPdHold) {
  const TaskSetup s = quadruped("drop", kQuadrupedStanding + 0.3, 0.0, 0.0, 0.8, 2.0, 0.005);
  const DynamicsModel dm = s.dynamics_model();
  const Simulation sim = simulate(dm, s.x_initial, frames_of(s), TorqueSource::pd_hold(s.x_initial));
  const Trajectory& tr = sim.trajectory;
  const int F = tr.num_frames(), C = tr.contacts;
  ASSERT_EQ(F, 401);
  ASSERT_EQ(C, 4);
  double max_pen = 0.0, max_speed_end = 0.0;
  for (double p : tr.penetration) max_pen = std::max(max_pen, p);
  for (int i = F - 1 - static_cast<int>(std::lround(0.2 / tr.dt)); i < F; ++i)
    max_speed_end = std::max(max_speed_end, tr.V.col(i).head<3>().norm());
  const double z_end = tr.X(2, F - 1);
  std::printf("drop: max penetration %.2f mm, final root height %.4f m (standing %.4f), root speed over the last 0.2 s"
              " <= %.2e m/s, Newton %ld iterations (%.2f per frame, max %d), max residual %.1e, wall %.3f s\n",
              1e3 * max_pen, z_end, kQuadrupedStanding, max_speed_end, sim.stats.total_iterations,
              static_cast<double>(sim.stats.total_iterations) / sim.stats.frames, sim.stats.max_iterations,
              sim.stats.max_residual, sim.stats.wall_time);
  EXPECT_LT(max_speed_end, 0.05) << "at rest over the last 0.2 s";
  EXPECT_NEAR(z_end, kQuadrupedStanding, 0.05);
  EXPECT_LT(max_pen, 0.02);
  // Feet on the ground, together carrying the weight.
  const double weight = s.model.total_mass() * 9.81;
  double fz = 0.0;
  for (int c = 0; c < C; ++c) {
    const auto slot = static_cast<size_t>(F - 1) * static_cast<size_t>(C) + static_cast<size_t>(c);
    // The softplus force is already k eps ln 2 at zero penetration (69 N with eps = 5 mm, more
    // than a foot's 34 N share of the weight), so a foot may rest short of touching: within
    // 2 eps of it counts as on the ground.
    EXPECT_GT(tr.penetration[slot], -2.0 * dm.contact.smoothing) << "foot " << c << " is off the ground";
    EXPECT_GT(tr.contact_force[slot].z(), 0.1 * weight / C) << "foot " << c << " carries almost nothing";
    fz += tr.contact_force[slot].z();
  }
  EXPECT_NEAR(fz, weight, 0.02 * weight);
  // Dynamically consistent: the root rows of FD vanish along the whole motion.
  EXPECT_LT(tr.root_residual.cwiseAbs().maxCoeff(), 1e-6 * weight);
  EXPECT_LT(sim.stats.wall_time, 5.0) << "a 2 s simulation at dt = 0.005 s should take well under a few seconds";
}

// ---- (b) a passive double pendulum keeps its energy to first order in dt -------------------
TEST_F(SimulatorTest, DoublePendulumEnergyDriftShrinksWithDt) {
  const testing::RobotCase rc = testing::shared_robot("double_pendulum");
  if (!testing::have_shared())
    GTEST_SKIP() << TRAJOPT_SHARED_DIR << "/robots/example-robot-data is absent: skipping the double pendulum";
  double drift[2] = {0.0, 0.0}, swing = 0.0;
  const double dts[2] = {0.001, 0.0005};
  double gain = 0.0;
  for (int r = 0; r < 2; ++r) {
    std::ostringstream os;
    os << "robot:\n  urdf: " << rc.urdf << "\n  package_paths: [" << testing::shared_robots_dir() << "]\n"
       << "  base: fixed\n  initial: {joints: {joint1: 2.5, joint2: 0.4}}\n"
       << "horizon: {duration: 2.0, dt: " << dts[r] << "}\n"
       << "environment: {ground: {enabled: false}}\n";
    const TaskSetup s = load("pendulum", os.str());
    ASSERT_TRUE(s.contacts.empty());
    DynamicsModel dm = s.dynamics_model();
    // The URDF gives both revolute joints lower = upper = 0 (an exporter placeholder): as limits
    // they would lock the pendulum, so the penalty is off for this passive swing.
    dm.limits.enabled = false;
    const Simulation sim = simulate(dm, s.x_initial, frames_of(s), TorqueSource::zero());
    const BodyState b = body_state(s.model, sim.trajectory);
    const double e0 = b.energy.front();
    for (double e : b.energy) {
      drift[r] = std::max(drift[r], std::abs(e - e0));
      gain = std::max(gain, e - e0);
    }
    // Energy scale: the potential energy released between the start and hanging straight down.
    double emin = e0;
    for (double e : b.energy) emin = std::min(emin, e);
    Eigen::VectorXd down = Eigen::VectorXd::Zero(2);
    down(0) = std::numbers::pi;
    const LinkPoses lp0 = link_poses(s.model, s.x_initial), lpd = link_poses(s.model, down);
    double pe0 = 0.0, ped = 0.0;
    for (int k = 0; k < s.model.num_links(); ++k) {
      const MassMoments& mm = s.model.links[static_cast<size_t>(k)].moments;
      pe0 += potential(mm, lp0.R[static_cast<size_t>(k)], lp0.t[static_cast<size_t>(k)], s.model.gravity);
      ped += potential(mm, lpd.R[static_cast<size_t>(k)], lpd.t[static_cast<size_t>(k)], s.model.gravity);
    }
    swing = pe0 - ped;
    std::printf("double pendulum dt = %g s: energy drift over 2 s %.3e J (%.2f%% of the %.4f J swing energy), "
                "Newton %.2f iterations per frame\n",
                dts[r], drift[r], 100.0 * drift[r] / swing, swing,
                static_cast<double>(sim.stats.total_iterations) / sim.stats.frames);
  }
  ASSERT_GT(swing, 0.0);
  std::printf("double pendulum: largest energy gain over the start %.2e J\n", gain);
  // The implicit force evaluation damps an oscillation of frequency w by about (w dt)^2 / 2 of its
  // energy per step: for this 0.1 m pendulum (w ~ 10 rad/s) 2 s at dt = 1 ms lose about 15%.
  EXPECT_LT(drift[0], 0.25 * swing) << "energy within 25% of the swing energy over 2 s at dt = 1 ms";
  EXPECT_LT(gain, 1e-3 * swing) << "the scheme dissipates; it does not create energy";
  EXPECT_LT(drift[1], 0.75 * drift[0]) << "the drift shrinks with dt (first-order scheme)";
}

// ---- (c) a robot on a 20 degree slope: stays with friction 0.8, slides with 0.2 ------------
// The spider (sphere feet, centre of mass 0.09 m high and 0.19 m inside its feet) under a PD
// hold of its standing pose, trunk parallel to the slope. (The quadruped is a poor subject: its
// centre of mass is 0.30 m high, so on 20 degrees its rear feet carry 86% of the weight, the
// compliant legs let it pitch back and the front feet lift off: it stays, but rocking.)
TEST_F(SimulatorTest, SpiderOnSlopeStaysOrSlidesWithFriction) {
  const double tilt = 20.0 * std::numbers::pi / 180.0;
  const double h = 0.077658358;  // standing root height (robots/README.md) [m]
  const Eigen::Vector3d uphill(std::cos(tilt), 0.0, std::sin(tilt));
  double along[2] = {0.0, 0.0};
  const double mus[2] = {0.8, 0.2};
  for (int r = 0; r < 2; ++r) {
    std::ostringstream os;
    os << "robot:\n  urdf: " << testing::source_dir() << "/robots/spider.urdf\n"
       << "  initial:\n    root_position: [0, 0, ROOT_Z]\n    root_rpy_deg: [0, -20, 0]\n    joints: " << kSpiderJoints
       << "\nhorizon: {duration: 1.0, dt: 0.005}\n"
       << "environment:\n  ground: {tilt_deg: 20}\n  contact: {friction: " << mus[r] << "}\n"
       << "contacts:\n  links: [FL_foot, FR_foot, RL_foot, RR_foot]\n";
    // Start where the smooth contact carries the weight: each foot's normal load N needs a
    // penetration d = eps ln(exp(N / (k eps)) - 1) (negative: clearance when k eps ln 2 > N). For
    // the 1.85 kg spider (N = 4.3 N) that is -1.4 mm with k = 2e4 N/m, eps = 1 mm, and -16 mm
    // with eps = 5 mm, where touching (d = 0) would push with 69 N per foot and throw it up.
    std::string body = os.str();
    const TaskSetup probe = load("slope_probe", body.replace(body.find("ROOT_Z"), 6, std::to_string(h)));
    const ContactModelSpec& c = probe.task.environment.contact;
    const double N = probe.model.total_mass() * 9.81 * std::cos(tilt) / 4.0;
    const double d_eq = c.smoothing * std::log(std::expm1(N / (c.stiffness * c.smoothing)));
    // Trunk parallel to the slope through the origin: the root at normal distance h - d_eq.
    const std::string root_z = std::to_string((h - d_eq) / std::cos(tilt));
    body = os.str();
    const TaskSetup s = load("slope", body.replace(body.find("ROOT_Z"), 6, root_z));
    const DynamicsModel dm = s.dynamics_model();
    const Simulation sim = simulate(dm, s.x_initial, frames_of(s), TorqueSource::pd_hold(s.x_initial));
    const Trajectory& tr = sim.trajectory;
    const Eigen::Vector3d d = tr.X.col(tr.num_frames() - 1).head<3>() - tr.X.col(0).head<3>();
    along[r] = uphill.dot(d);
    double max_pen = -1.0;
    for (size_t k = 2 * static_cast<size_t>(tr.contacts); k < tr.penetration.size(); ++k)
      max_pen = std::max(max_pen, tr.penetration[k]);
    std::printf("spider on 20 deg, friction %.1f (start at d_eq = %.1f mm): root moved %+.4f m along the slope (uphill +)"
                " in 1 s, deepest penetration %.1f mm\n",
                mus[r], 1e3 * d_eq, along[r], 1e3 * max_pen);
  }
  EXPECT_LT(std::abs(along[0]), 0.03) << "friction 0.8 > tan 20 deg = 0.36: it stays (creeping at the smoothing speed)";
  EXPECT_LT(along[1], -0.10) << "friction 0.2 < tan 20 deg: it slides down";
}

// ---- (d) free flight: momentum conservation ------------------------------------------------
TEST_F(SimulatorTest, FreeFlightConservesMomentum) {
  std::ostringstream os;
  os << "robot:\n  urdf: " << testing::source_dir() << "/robots/spider.urdf\n"
     << "  initial:\n    root_position: [0.1, -0.2, 1.0]\n    root_rpy: [0.2, -0.1, 0.3]\n    joints: " << kSpiderJoints
     << "\nhorizon: {duration: 1.0, dt: 0.01}\n"
     << "environment: {ground: {enabled: false}, gravity: [0, 0, 0]}\n";
  double drift_L[2] = {0.0, 0.0};
  const double dts[2] = {0.004, 0.002};
  for (int r = 0; r < 2; ++r) {
    const TaskSetup s = load("flight", os.str(), {"horizon.dt=" + std::to_string(dts[r])});
    const DynamicsModel dm = s.dynamics_model();
    const int n = s.model.num_coords();
    Eigen::VectorXd v0(n);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int j = 0; j < n; ++j) v0(j) = u(rng);
    v0.head<3>() << 0.3, -0.2, 0.1;      // [m/s]
    v0.segment<3>(3) << 0.6, -0.4, 0.9;  // rotation-vector rate [rad/s]
    const Eigen::VectorXd x1 = s.x_initial + dm.dt * v0;
    const Simulation sim = simulate(dm, s.x_initial, x1, frames_of(s), TorqueSource::zero());
    const BodyState b = body_state(s.model, sim.trajectory);
    double dp = 0.0;
    for (size_t i = 0; i < b.p.size(); ++i) {
      dp = std::max(dp, (b.p[i] - b.p.front()).norm());
      drift_L[r] = std::max(drift_L[r], (b.L[i] - b.L.front()).norm());
    }
    const double p0 = b.p.front().norm(), L0 = b.L.front().norm();
    drift_L[r] /= L0;
    std::printf("free flight dt = %g s: |p| = %.4f kg m/s, relative drift %.1e; |L| = %.4f kg m^2/s, relative drift "
                "over 1 s %.3e\n",
                dts[r], p0, dp / p0, L0, drift_L[r]);
    EXPECT_LT(dp / p0, 1e-7) << "linear momentum is conserved exactly by the scheme";
  }
  EXPECT_LT(drift_L[0], 0.02) << "angular momentum drifts at O(dt)";
  EXPECT_LT(drift_L[1], 0.75 * drift_L[0]) << "and the drift shrinks with dt";
}

// ---- closing the loop: the torques of a simulated motion reproduce it ----------------------
TEST_F(SimulatorTest, ResimulatingWithItsOwnTorquesReproducesTheMotion) {
  const TaskSetup s = quadruped("loop", kQuadrupedStanding + 0.1, 0.0, 0.0, 0.8, 1.0, 0.005);
  const DynamicsModel dm = s.dynamics_model();
  const Simulation a = simulate(dm, s.x_initial, frames_of(s), TorqueSource::pd_hold(s.x_initial));
  const TorqueTable table = torque_table_of(s.model, a.trajectory);
  const Simulation b = simulate(dm, s.x_initial, frames_of(s), TorqueSource::from_table(table));
  const double diff = (a.trajectory.X - b.trajectory.X).cwiseAbs().maxCoeff();
  std::printf("closed loop: max |X_pd - X_table| = %.2e over %d frames\n", diff, a.trajectory.num_frames());
  EXPECT_LT(diff, 1e-6);
}

// ---- tracking: a table of torques plus PD feedback towards a reference ------------------------
// Tracking a simulated motion with its own torques reproduces it with no feedback at all; with
// zero feed-forward the feedback alone holds the dropped quadruped near the reference, where the
// same zero torques open loop let it collapse.
TEST_F(SimulatorTest, TrackingReproducesAMotionAndItsFeedbackCorrectsAWrongFeedForward) {
  const TaskSetup s = quadruped("track", kQuadrupedStanding + 0.05, 0.0, 0.0, 0.8, 0.5, 0.01);
  const DynamicsModel dm = s.dynamics_model();
  const int F = frames_of(s);
  const Simulation a = simulate(dm, s.x_initial, F, TorqueSource::pd_hold(s.x_initial));
  const TorqueTable table = torque_table_of(s.model, a.trajectory);
  const Eigen::MatrixXd& X = a.trajectory.X;
  const Simulation b = simulate(dm, s.x_initial, F, TorqueSource::tracking(table, X));
  EXPECT_LT((b.trajectory.X - X).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LT((b.trajectory.U - a.trajectory.U).cwiseAbs().maxCoeff(), 1e-5) << "no feedback where nothing drifts";

  TorqueTable zero = table;
  zero.tau.setZero();
  const Simulation open = simulate(dm, s.x_initial, F, TorqueSource::from_table(zero));
  const Simulation fed = simulate(dm, s.x_initial, F, TorqueSource::tracking(zero, X));
  const double h_ref = X(2, F - 1), h_open = open.trajectory.X(2, F - 1), h_fed = fed.trajectory.X(2, F - 1);
  std::printf("tracking with zero feed-forward: final root height %.4f m (reference %.4f, open loop %.4f)\n", h_fed,
              h_ref, h_open);
  EXPECT_LT(std::abs(h_fed - h_ref), 0.3 * std::abs(h_open - h_ref));
  EXPECT_GT((fed.trajectory.U).cwiseAbs().maxCoeff(), 1.0) << "the feedback carried the weight";

  EXPECT_THROW(Simulator(dm, TorqueSource::tracking(table, X.topRows(3))), std::invalid_argument);
  EXPECT_THROW(Simulator(dm, TorqueSource::tracking(table, X.leftCols(1))), std::invalid_argument);
}

// ---- the one-step check: a step from a motion's own history lands on its next frame --------
// A simulated motion (the dropped quadruped under a PD hold, replayed as a table of its torques)
// is reproduced frame by frame; a frame moved by 1 mrad is found at that frame and not before.
TEST_F(SimulatorTest, OneStepCheckReproducesASimulatedMotionAndFindsAMovedFrame) {
  const TaskSetup s = quadruped("one_step", kQuadrupedStanding + 0.05, 0.0, 0.0, 0.8, 0.3, 0.01);
  const DynamicsModel dm = s.dynamics_model();
  const Simulation a = simulate(dm, s.x_initial, frames_of(s), TorqueSource::pd_hold(s.x_initial));
  const TorqueTable table = torque_table_of(s.model, a.trajectory);
  Simulator sim(dm, TorqueSource::from_table(table));
  const Eigen::MatrixXd& X = a.trajectory.X;
  const std::vector<OneStepError> same = one_step_errors(sim, X, s.model.num_root());
  ASSERT_EQ(static_cast<int>(same.size()), X.cols() - 2);
  double worst = 0.0;
  for (const OneStepError& e : same) {
    EXPECT_TRUE(e.solved) << "frame " << e.frame << ": " << e.message;
    worst = std::max({worst, e.root_distance, e.joint_error});
  }
  std::printf("one-step check of a simulated motion: worst error %.2e over %zu frames\n", worst, same.size());
  EXPECT_LT(worst, 1e-7);

  const int k = 15, knee = s.model.find_coord("FL_knee");
  Eigen::MatrixXd moved = X;
  moved(knee, k) += 1e-3;
  const std::vector<OneStepError> found = one_step_errors(sim, moved, s.model.num_root());
  for (const OneStepError& e : found) {
    if (e.frame < k) {
      EXPECT_LT(std::max(e.root_distance, e.joint_error), 1e-7) << "frame " << e.frame;
    }
  }
  const OneStepError& at = found[static_cast<size_t>(k - 2)];
  ASSERT_EQ(at.frame, k);
  EXPECT_EQ(at.joint, knee);
  EXPECT_NEAR(at.joint_error, 1e-3, 1e-4);
  EXPECT_THROW(one_step_errors(sim, X.leftCols(2), s.model.num_root()), std::invalid_argument);
}

// ---- robustness: a collapse with zero torques ---------------------------------------------
// The spider of configs/default.yaml with zero torques folds up and its body drops through the
// ground (only the feet have contact spheres) while the feet stay on it. Around t = 0.26 s
// plain Newton stalls in a local minimum of |residual| (implicit friction); the fallbacks
// (restart, continuation) must carry it through, every frame to the full tolerance.
TEST_F(SimulatorTest, ZeroTorqueCollapseIsCarriedThroughByTheFallbacks) {
  const TaskSetup s = load_task_setup(testing::source_dir() + "/configs/default.yaml", {"horizon.duration=1.0"});
  const DynamicsModel dm = s.dynamics_model();
  SimulatorOptions opt;
  const Simulation sim = simulate(dm, s.x_initial, frames_of(s), TorqueSource::zero(), opt);
  std::printf("zero-torque collapse: %zu of %d frames needed a fallback, max relative residual %.1e\n",
              sim.stats.rescued.size(), sim.stats.frames, sim.stats.max_residual);
  EXPECT_EQ(sim.trajectory.num_frames(), 101);
  EXPECT_LT(sim.stats.max_residual, opt.tolerance);
  EXPECT_LT(sim.trajectory.root_residual.cwiseAbs().maxCoeff(), 1e-6 * sim.stats.weight_scale);
}

// ---- API behaviour ---------------------------------------------------------------------------
TEST_F(SimulatorTest, StepMatchesRunAndTableHoldsItsLastRow) {
  const TaskSetup s = quadruped("api", kQuadrupedStanding, 0.0, 0.0, 0.8, 0.1, 0.01);
  const DynamicsModel dm = s.dynamics_model();
  TorqueTable table;
  table.joints = {"FL_knee", "RR_hip_pitch"};
  table.tau.resize(3, 2);
  table.tau << 0.0, 0.0, 0.0, 0.0, 1.5, -0.5;  // rows 0, 1 unused; frames >= 2 hold row 2
  Simulator sim(dm, TorqueSource::from_table(table));
  const Simulation run = sim.run(s.x_initial, s.x_initial, frames_of(s));
  const Trajectory& tr = run.trajectory;
  const int knee = s.model.find_coord("FL_knee") - s.model.num_root();
  const int hip = s.model.find_coord("RR_hip_pitch") - s.model.num_root();
  for (int i = 2; i < tr.num_frames(); ++i) {
    EXPECT_NEAR(tr.U(knee, i), 1.5, 1e-6);
    EXPECT_NEAR(tr.U(hip, i), -0.5, 1e-6);
    EXPECT_NEAR(tr.U(0, i), 0.0, 1e-6);
  }
  // One step from the same window lands on the same frame.
  Simulator again(dm, TorqueSource::from_table(table));
  const Eigen::VectorXd x5 = again.step(5, tr.X.col(4), tr.X.col(3));
  EXPECT_LT((x5 - tr.X.col(5)).cwiseAbs().maxCoeff(), 1e-9);
  // Bad torque sources are rejected up front.
  table.joints = {"root_x", "FL_knee"};
  EXPECT_THROW(Simulator(dm, TorqueSource::from_table(table)), std::invalid_argument);
  EXPECT_THROW(Simulator(dm, TorqueSource::pd_hold(Eigen::VectorXd::Zero(3))), std::invalid_argument);
}

TEST_F(SimulatorTest, AFailedStepNamesItsFrameAndTime) {
  const TaskSetup s = quadruped("fail", kQuadrupedStanding, 0.0, 0.0, 0.8, 0.1, 0.01);
  const DynamicsModel dm = s.dynamics_model();
  SimulatorOptions opt;
  opt.max_iterations = 0;  // no Newton step allowed: the first frame that is not already solved fails
  try {
    (void)simulate(dm, s.x_initial, frames_of(s), TorqueSource::zero(), opt);
    FAIL() << "expected a SimulationError";
  } catch (const SimulationError& e) {
    EXPECT_EQ(e.frame(), 2);
    EXPECT_NEAR(e.time(), 0.02, 1e-12);
    EXPECT_NE(std::string(e.what()).find("frame 2 (t = 0.02 s)"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace trajopt
