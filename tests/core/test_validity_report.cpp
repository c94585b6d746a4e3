// The validity report (core/report) on hand-made trajectories whose figures are known by
// construction: residual, penetration, slip, torque and speed against limits, joint-limit
// excursion, energy, self-penetration and the gait diagram, each with its worst frame; and the
// threshold checks passing and failing as they should.
#include <gtest/gtest.h>

#include <cmath>

#include "core/report/validity_report.hpp"
#include "core/report/validity_thresholds.hpp"

namespace trajopt {
namespace {

constexpr int kF = 20;
constexpr double kDt = 0.01;

// A floating trunk (10 kg) with a thigh (hip, about y) and a shin 0.3 m further (knee), 1 kg each.
RobotModel two_joint_robot() {
  RobotModel r;
  r.name = "test";
  r.coord_names = {"root_x", "root_y", "root_z", "root_rx", "root_ry", "root_rz", "hip", "knee"};
  r.coord_link = {0, 0, 0, 0, 0, 0, 1, 2};
  r.limits.resize(8);
  r.limits[6] = {true, -1.0, 1.0, 10.0, 5.0};
  r.limits[7] = {true, 0.0, 2.0, 20.0, 4.0};
  Link trunk, thigh, shin;
  trunk.name = "trunk";
  trunk.moments.m = 10.0;
  thigh.name = "thigh";
  thigh.parent = 0;
  thigh.joint_name = "hip";
  thigh.axis = Eigen::Vector3d::UnitY();
  thigh.coord = 6;
  thigh.moments.m = 1.0;
  shin.name = "shin";
  shin.parent = 1;
  shin.joint_name = "knee";
  shin.axis = Eigen::Vector3d::UnitY();
  shin.t_origin = Eigen::Vector3d(0.3, 0.0, 0.0);
  shin.coord = 7;
  shin.moments.m = 1.0;
  r.links = {trunk, thigh, shin};
  return r;
}

DynamicsModel model_of(const RobotModel& robot) {
  DynamicsModel m;
  m.robot = &robot;
  m.dt = kDt;
  m.contacts = {{"shin/0", 2, Eigen::Vector3d::Zero(), 0.02}, {"thigh/0", 1, Eigen::Vector3d::Zero(), 0.02}};
  return m;
}

// What the trajectory is made of; the defaults give a motion that fails every threshold.
struct Spec {
  double residual_force = 5.0;     // [N] at frame 9
  double residual_torque = 2.0;    // [N m] at frame 11
  double penetration_peak = 0.008; // [m] sphere 0 at frame 10 (0.004 at frames 5..14 otherwise)
  double slip_step = 0.0008;       // [m] extra x step of sphere 0 into frame 8
  double knee_torque = 30.0;       // [N m] at frame 12
  double knee_speed = 6.0;         // [rad/s] at frame 7
  double knee_peak = 2.05;         // [rad] at frame 15
};

const double kLoad = 50.0;  // [N] normal force of a loaded sphere (body weight 117.72 N)
bool loaded0(int i) { return i >= 5 && i <= 14; }
bool loaded1(int i) { return (i >= 3 && i <= 6) || (i >= 10 && i <= 12); }

Trajectory make(const Spec& s) {
  Trajectory tr;
  tr.dt = kDt;
  tr.X = Eigen::MatrixXd::Zero(8, kF);
  tr.X.row(6).setConstant(0.2);
  tr.X.row(7).setConstant(1.0);
  tr.X(7, 15) = s.knee_peak;
  tr.V = Eigen::MatrixXd::Zero(8, kF);
  tr.V.block(6, 1, 1, kF - 1).setConstant(0.5);  // hip: 0.5 rad/s from frame 1 on
  tr.V(7, 7) = s.knee_speed;
  tr.U = Eigen::MatrixXd::Zero(2, kF);
  tr.U.row(0).setConstant(2.0);                  // hip: 2 N m throughout
  tr.U(1, 12) = s.knee_torque;
  tr.root_residual = Eigen::MatrixXd::Zero(6, kF);
  tr.root_residual(0, 0) = 100.0;                // frames 0, 1 have no FD of their own: ignored
  tr.root_residual(0, 9) = 0.6 * s.residual_force;
  tr.root_residual(1, 9) = 0.8 * s.residual_force;
  tr.root_residual(5, 11) = s.residual_torque;
  tr.com = Eigen::Matrix3Xd::Zero(3, kF);
  tr.com.row(2).setConstant(0.5);                // lever arm 0.5 m
  tr.contacts = 2;
  double x0 = 0.0, x1 = 0.0;
  for (int i = 0; i < kF; ++i) {
    x0 += 0.0002 + (i == 8 ? s.slip_step : 0.0);  // 0.02 m/s (0.1 m/s into frame 8 by default)
    x1 += loaded1(i) ? 0.0 : 0.01;                // 1 m/s, but only while unloaded
    const double z0 = i == 8 ? 0.0005 : 0.0;      // a normal velocity: not slip
    tr.contact_position.emplace_back(x0, 0.0, z0);
    tr.contact_position.emplace_back(x1, 0.5, 0.0);
    tr.contact_force.emplace_back(1.0, 0.0, loaded0(i) ? kLoad : 0.0);
    tr.contact_force.emplace_back(0.0, 0.0, loaded1(i) ? kLoad : (i == 16 ? 5.0 : 0.0));  // 5 N: below 5%
    tr.penetration.push_back(i == 10 ? s.penetration_peak : loaded0(i) ? 0.004 : -0.01);
    tr.penetration.push_back(-0.02);
  }
  return tr;
}

class ValidityReportTest : public ::testing::Test {
 protected:
  RobotModel robot = two_joint_robot();
  DynamicsModel model = model_of(robot);
  const double weight = 12.0 * 9.81;
};

TEST_F(ValidityReportTest, BodyWeightLeverArmAndDuration) {
  const ValidityReport r = validity_report(model, make({}));
  EXPECT_NEAR(r.body_weight, weight, 1e-12);
  EXPECT_NEAR(r.load_threshold, 0.05 * weight, 1e-12);
  EXPECT_NEAR(r.lever_arm, 0.5, 1e-12);
  EXPECT_EQ(r.frames, kF);
  EXPECT_NEAR(r.duration, (kF - 1) * kDt, 1e-12);
  EXPECT_TRUE(r.floating_base);
}

TEST_F(ValidityReportTest, RootResidualForceAndTorqueRowsSeparately) {
  const ValidityReport r = validity_report(model, make({}));
  EXPECT_NEAR(r.root_force_residual.value, 5.0 / weight, 1e-12);
  EXPECT_EQ(r.root_force_residual.frame, 9) << "frame 0 (no FD of its own) is ignored";
  EXPECT_NEAR(r.root_force_residual.time, 0.09, 1e-12);
  EXPECT_NEAR(r.root_force_residual_abs.value, 5.0, 1e-12);
  EXPECT_NEAR(r.root_torque_residual.value, 2.0 / (weight * 0.5), 1e-12);
  EXPECT_EQ(r.root_torque_residual.frame, 11);
  EXPECT_NEAR(r.root_torque_residual_abs.value, 2.0, 1e-12);
}

TEST_F(ValidityReportTest, PenetrationMaxAndMean) {
  const ValidityReport r = validity_report(model, make({}));
  EXPECT_NEAR(r.max_penetration.value, 0.008, 1e-15);
  EXPECT_EQ(r.max_penetration.frame, 10);
  EXPECT_NEAR(r.mean_penetration, (9 * 0.004 + 0.008) / 10.0, 1e-15);
}

TEST_F(ValidityReportTest, SlipCountsTangentialSpeedOfLoadedSpheresOnly) {
  const ValidityReport r = validity_report(model, make({}));
  EXPECT_NEAR(r.max_slip.value, 0.1, 1e-9) << "not the 1 m/s of the unloaded sphere, nor the normal 0.05 m/s";
  EXPECT_EQ(r.max_slip.frame, 8);
  EXPECT_EQ(r.slip_contact, "shin/0");
  const ValidityReport low = validity_report(model, make({.slip_step = 0.0}));
  EXPECT_NEAR(low.max_slip.value, 0.02, 1e-9);
}

TEST_F(ValidityReportTest, TorqueAndSpeedAgainstLimitsWithJointName) {
  const ValidityReport r = validity_report(model, make({}));
  EXPECT_EQ(r.peak_torque.joint, "knee");
  EXPECT_NEAR(r.peak_torque.value, 30.0, 1e-12);
  EXPECT_NEAR(r.peak_torque.limit, 20.0, 1e-12);
  EXPECT_NEAR(r.peak_torque.ratio, 1.5, 1e-12);
  EXPECT_EQ(r.peak_torque.frame, 12);
  EXPECT_EQ(r.peak_speed.joint, "knee");
  EXPECT_NEAR(r.peak_speed.ratio, 6.0 / 4.0, 1e-12);
  EXPECT_EQ(r.peak_speed.frame, 7);
  // A smaller knee torque: the hip's 2 N m of 10 (ratio 0.2) is the worst, at the first frame counted.
  const ValidityReport hip = validity_report(model, make({.knee_torque = 3.0}));
  EXPECT_EQ(hip.peak_torque.joint, "hip");
  EXPECT_NEAR(hip.peak_torque.ratio, 0.2, 1e-12);
  EXPECT_EQ(hip.peak_torque.frame, 2);
}

TEST_F(ValidityReportTest, WithoutLimitsThePeakIsTheLargestValue) {
  for (JointLimits& l : robot.limits) l = {};
  const ValidityReport r = validity_report(model, make({}));
  EXPECT_EQ(r.peak_torque.joint, "knee");
  EXPECT_NEAR(r.peak_torque.value, 30.0, 1e-12);
  EXPECT_EQ(r.peak_torque.ratio, 0.0);
  EXPECT_EQ(r.joint_limit_excursion.value, 0.0);
}

TEST_F(ValidityReportTest, JointLimitExcursion) {
  const ValidityReport r = validity_report(model, make({}));
  EXPECT_NEAR(r.joint_limit_excursion.value, 0.05, 1e-12);
  EXPECT_EQ(r.joint_limit_excursion.joint, "knee");
  EXPECT_EQ(r.joint_limit_excursion.frame, 15);
  const ValidityReport below = validity_report(model, make({.knee_peak = -0.03}));
  EXPECT_NEAR(below.joint_limit_excursion.value, 0.03, 1e-12) << "below the lower limit 0";
}

TEST_F(ValidityReportTest, EnergyIsTheIntegralOfTorqueTimesSpeed) {
  const ValidityReport r = validity_report(model, make({}));
  // 2 N m x 0.5 rad/s over frames 1..F-1; the knee's torque and speed peaks are at different frames.
  EXPECT_NEAR(r.energy, 2.0 * 0.5 * (kF - 1) * kDt, 1e-12);
  Trajectory tr = make({});
  tr.U.row(0) *= -1.0;  // negative work counts too (|torque x speed|)
  EXPECT_NEAR(validity_report(model, tr).energy, r.energy, 1e-12);
}

TEST_F(ValidityReportTest, GaitDiagramDutyFactorAndTouchdowns) {
  const ValidityReport r = validity_report(model, make({}));
  ASSERT_EQ(r.gait.size(), 2u);
  EXPECT_EQ(r.gait[0].contact, "shin/0");
  EXPECT_EQ(r.gait[0].link, "shin");
  EXPECT_EQ(r.gait[1].link, "thigh");
  for (int i = 0; i < kF; ++i) {
    EXPECT_EQ(r.gait[0].loaded[static_cast<size_t>(i)] != 0, loaded0(i)) << i;
    EXPECT_EQ(r.gait[1].loaded[static_cast<size_t>(i)] != 0, loaded1(i)) << i << " (5 N at frame 16 is below 5%)";
  }
  EXPECT_NEAR(r.gait[0].duty_factor, 10.0 / (kF - 2), 1e-12);
  EXPECT_NEAR(r.gait[1].duty_factor, 7.0 / (kF - 2), 1e-12);
  EXPECT_EQ(r.gait[0].touchdowns, 1);
  EXPECT_EQ(r.gait[1].touchdowns, 2);
}

TEST_F(ValidityReportTest, SelfPenetrationOffAndOn) {
  EXPECT_EQ(validity_report(model, make({})).self_penetration.value, 0.0);
  model.self_collision.enabled = true;
  // A sphere on the trunk at the knee's origin and one on the shin 5 cm past it: 0.05 m apart at
  // zero joint angles (overlap 0.1 - 0.05), far apart with the hip at 1 rad.
  model.self_spheres = {{0, Eigen::Vector3d(0.3, 0.0, 0.0), 0.05}, {2, Eigen::Vector3d(0.05, 0.0, 0.0), 0.05}};
  model.self_pairs = {{0, 1}};
  Trajectory tr = make({});
  tr.X.row(6).setConstant(1.0);
  tr.X(6, 13) = 0.0;
  tr.X(7, 13) = 0.0;
  const ValidityReport r = validity_report(model, tr);
  EXPECT_TRUE(r.self_collision);
  EXPECT_NEAR(r.self_penetration.value, 0.05, 1e-12);
  EXPECT_EQ(r.self_penetration.frame, 13);
}

TEST_F(ValidityReportTest, ThresholdChecksFailAndPass) {
  const auto bad = threshold_checks(validity_report(model, make({})));
  ASSERT_EQ(bad.size(), 6u);
  const auto find = [](const std::vector<ThresholdCheck>& cs, const std::string& name) {
    for (const ThresholdCheck& c : cs)
      if (c.name == name) return c;
    ADD_FAILURE() << "no check " << name;
    return ThresholdCheck{};
  };
  EXPECT_FALSE(find(bad, "root_force_residual").pass);
  EXPECT_NEAR(find(bad, "root_force_residual").measured, 5.0 / weight, 1e-12);
  EXPECT_NEAR(find(bad, "root_force_residual").threshold, 0.01, 1e-15);
  EXPECT_FALSE(find(bad, "root_torque_residual").pass);
  EXPECT_TRUE(find(bad, "max_penetration").pass) << "8 mm < 1 cm";
  EXPECT_FALSE(find(bad, "max_slip").pass);
  EXPECT_FALSE(find(bad, "peak_torque_ratio").pass);
  EXPECT_FALSE(find(bad, "joint_limit_excursion").pass);
  EXPECT_FALSE(all_pass(bad));

  const Spec good{.residual_force = 0.5, .residual_torque = 0.2, .penetration_peak = 0.006, .slip_step = 0.0,
                  .knee_torque = 15.0, .knee_speed = 3.0, .knee_peak = 2.01};
  const auto ok = threshold_checks(validity_report(model, make(good)));
  for (const ThresholdCheck& c : ok) EXPECT_TRUE(c.pass) << c.name << " " << c.measured << " vs " << c.threshold;
  EXPECT_TRUE(all_pass(ok));
  const auto deep = threshold_checks(validity_report(model, make({.residual_force = 0.5, .penetration_peak = 0.012})));
  EXPECT_FALSE(find(deep, "max_penetration").pass);
  EXPECT_TRUE(find(deep, "root_force_residual").pass);
}

}  // namespace
}  // namespace trajopt
