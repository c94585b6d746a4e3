// The optimizer's derivatives and linear algebra on a real (small) problem: every objective
// term's Jacobian, the projected gradient b = S^T J^T r, H = S^T J^T J S and the constraint
// Jacobian A of the assembled KKT system against central differences, and BCR on that KKT
// system against a dense LU.
#include <gtest/gtest.h>

#include <algorithm>

#include <Eigen/Dense>
#include <random>
#include <set>
#include <string>
#include <tuple>

#include "core/linalg/block_cyclic_reduction.hpp"
#include "core/linalg/iterative_refinement.hpp"
#include "core/optim/cpu_backend.hpp"
#include "core/optim/kkt_assembly.hpp"
#include "core/optim/problem_builder.hpp"
#include "core/optim/problem_evaluation.hpp"
#include "core/optim/solver_backend.hpp"
#include "core/optim/sqp_solver.hpp"
#include "core/optim/velocity_ramp.hpp"
#include "core/util/parallel.hpp"
#include "io/urdf_reader.hpp"
#include "test_support.hpp"

namespace trajopt {
namespace {

struct SmallProblem {
  RobotModel robot;
  Task task;
  TrajectoryProblem problem;
  Eigen::MatrixXd C;  // a perturbed iterate
};

// with_final: the end pose pinned too. rough: the spider stands on a bicubic height map (curved:
// the contact terms' normals vary with the point) instead of flat ground.
std::unique_ptr<SmallProblem> make_small_problem(bool with_final, bool rough = false,
                                                ConstraintForm form = ConstraintForm::PerFrame) {
  auto sp = std::make_unique<SmallProblem>();
  sp->robot = load_robot(testing::source_dir() + "/robots/spider.urdf", BaseType::Floating);
  Task& t = sp->task;
  t.solver.dynamics_constraint = form;
  t.horizon.duration = 0.2;
  t.horizon.dt = 0.01;
  t.horizon.frames_per_span = 2;
  const auto add = [&](const std::string& type, double w) -> ObjectiveSpec& {
    ObjectiveSpec o;
    o.type = type;
    o.weight = w;
    t.objectives.push_back(o);
    return t.objectives.back();
  };
  add("torque", 1e-2);
  add("torque_limit", 1.0);
  add("root_wrench", 1e-3);
  auto& rv = add("root_velocity", 3.0);
  rv.velocity = {0.4, 0.1, 0.0};
  rv.has_yaw_rate = true;
  rv.yaw_rate = 0.3;
  add("com_velocity", 2.0).velocity = {0.3, 0.0, 0.0};
  add("root_height", 10.0).height = 0.08;
  add("upright", 4.0);
  auto& hd = add("heading", 2.0);
  hd.yaw = 0.1;
  hd.has_yaw_rate = true;
  hd.yaw_rate = 0.2;
  auto& ft = add("frame_target", 5.0);
  ft.frame = "FL_foot";
  ft.waypoints = {{0.1, {0.2, 0.15, 0.0}}, {0.18, {0.25, 0.15, 0.02}}};
  add("nominal_pose", 0.5);
  add("smoothness", 1e-5);
  add("joint_limit", 30.0);
  add("contact_slip", 0.3);
  add("speed_limit", 2.0);
  add("slip_limit", 1.0);

  ProblemInputs in;
  in.task = &t;
  in.dynamics.robot = &sp->robot;
  in.dynamics.contacts = leaf_contact_spheres(sp->robot);
  in.dynamics.dt = t.horizon.dt;
  in.dynamics.contact.damping = 0.2;
  if (rough) {
    TerrainHeightMap m;
    m.origin = {-0.3, -0.3};
    m.cell = 0.05;
    m.nx = m.ny = 13;
    for (int iy = 0; iy < m.ny; ++iy)
      for (int ix = 0; ix < m.nx; ++ix) m.z.push_back(0.004 * std::sin(1.3 * ix) * std::cos(0.9 * iy + 0.4));
    in.dynamics.terrain.height_maps.push_back(m);
  }
  const int n = sp->robot.num_coords();
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(n);
  x0(2) = 0.07;
  for (int j = 6; j < n; j += 3) {
    x0(j + 1) = -0.6;
    x0(j + 2) = 1.7;
  }
  in.x_initial = x0;
  if (with_final) {
    Eigen::VectorXd xf = x0;
    xf(0) = 0.05;
    in.x_final = xf;
  }
  sp->problem = build_problem(in);
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 0.02);
  sp->C = sp->problem.C0;
  for (int j = 0; j < sp->problem.num_control_points(); ++j)
    if (!sp->problem.fixed[static_cast<size_t>(j)])
      for (int a = 0; a < n; ++a) sp->C(a, j) += g(rng);
  return sp;
}

// All residuals stacked (frames 2..F-1) and the Galerkin constraints, as functions of C.
Eigen::VectorXd stacked_residual(const TrajectoryProblem& p, const Eigen::MatrixXd& C, Eigen::VectorXd* Cg) {
  ProblemEvaluation e;
  evaluate_problem(p, C, e, false);
  if (Cg) *Cg = Eigen::Map<const Eigen::VectorXd>(e.Cg.data(), e.Cg.size());
  return Eigen::Map<const Eigen::VectorXd>(e.r.data(), e.r.size());
}

class TermJacobians : public ::testing::TestWithParam<bool> {};

TEST_P(TermJacobians, EveryTermMatchesCentralDifferences) {
  auto sp = make_small_problem(false, GetParam());
  const TrajectoryProblem& p = sp->problem;
  const int n = p.n(), F = p.num_frames();
  ProblemEvaluation e;
  evaluate_problem(p, sp->C, e, true);
  const Eigen::MatrixXd X = e.X;
  // Perturb frames directly: a term at frame i depends on x_i, x_{i-1}, x_{i-2}.
  const auto residual_at = [&](const Eigen::MatrixXd& Xp, int i) {
    KinematicsBatch kin;
    forward_kinematics(*p.dynamics.robot, Xp, kin, 1);
    DynamicsBatch dyn;
    evaluate_dynamics(p.dynamics, Xp, kin, dyn, false, 1);
    FrameContext ctx{p.dynamics, Xp, kin, dyn, i};
    Eigen::VectorXd r(e.m);
    int row = 0;
    Eigen::MatrixXd scratch;
    for (const auto& term : p.terms) {
      scratch.resize(term->rows(), 3 * n);
      term->evaluate(ctx, r.segment(row, term->rows()), scratch, false);
      row += term->rows();
    }
    return r;
  };
  const double h = 1e-6;
  for (int i : {2, 10, F - 1}) {
    const Eigen::MatrixXd J = e.jac(i, n);
    Eigen::MatrixXd Jfd(e.m, 3 * n);
    for (int s = 0; s < 3; ++s)
      for (int l = 0; l < n; ++l) {
        Eigen::MatrixXd Xp = X, Xm = X;
        Xp(l, i - s) += h;
        Xm(l, i - s) -= h;
        Jfd.col(s * n + l) = (residual_at(Xp, i) - residual_at(Xm, i)) / (2 * h);
      }
    int row = 0;
    for (const auto& term : p.terms) {
      const Eigen::MatrixXd a = J.middleRows(row, term->rows()), b = Jfd.middleRows(row, term->rows());
      const double scale = std::max(1.0, b.cwiseAbs().maxCoeff());
      EXPECT_LT((a - b).cwiseAbs().maxCoeff() / scale, 1e-6) << term->name() << " at frame " << i;
      row += term->rows();
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Terrain, TermJacobians, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& p) { return p.param ? "HeightMap" : "Flat"; });

// Per-frame constraints: every frame from 2 on has its root rows in exactly one slot of one
// control point, within reach of the KKT's block-tridiagonal band; the rest of Cg is zero.
// The joint_limit objective on the spider's joints placed past, at and inside their URDF limits
// (hip yaw +-0.8, hip pitch +-1.6, knee -0.6..2.6 rad): far past a limit the row is sqrt(w) times
// the excursion, inside it vanishes, and its Jacobian matches central differences everywhere
// (the spider walk's frames in the generic test keep every joint inside).
TEST(JointLimitTerm, PricesTheExcursionAndMatchesCentralDifferences) {
  const RobotModel robot = load_robot(testing::source_dir() + "/robots/spider.urdf", BaseType::Floating);
  DynamicsModel dm;
  dm.robot = &robot;
  dm.dt = 0.01;
  const int n = robot.num_coords(), nr = robot.num_root();
  const double w = 400.0;
  const auto term = make_joint_limit_term(w, robot);
  ASSERT_EQ(term->rows(), n - nr);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  // FL: yaw 0.1 past its upper limit, pitch at its lower limit, knee well inside; FR: yaw 1 mrad
  // inside, pitch 0.3 past the lower one, knee 0.05 past the upper one; the rest at zero.
  const double q[6] = {0.9, -1.6, 1.0, 0.799, -1.9, 2.65};
  for (int k = 0; k < 6; ++k) x(nr + k) = q[k];
  Eigen::MatrixXd X = x.replicate(1, 3);
  KinematicsBatch kin;
  DynamicsBatch dyn;
  Eigen::VectorXd r(term->rows());
  Eigen::MatrixXd J(term->rows(), 3 * n);
  term->evaluate(FrameContext{dm, X, kin, dyn, 2}, r, J, true);
  const double sw = std::sqrt(w);
  EXPECT_NEAR(r(0), sw * 0.1, sw * 1e-6) << "0.1 rad past the upper limit";
  EXPECT_NEAR(r(1), -sw * 0.005 * std::log(2.0), 1e-9) << "at the lower limit: eps ln 2, pushing up";
  EXPECT_NEAR(r(2), 0.0, 1e-12) << "inside";
  EXPECT_GT(r(3), 0.0);
  EXPECT_LT(r(3), sw * 0.005 * std::log(2.0)) << "1 mrad inside: less than at the limit";
  EXPECT_NEAR(r(4), -sw * 0.3, sw * 1e-6);
  EXPECT_NEAR(r(5), sw * 0.05, sw * 1e-4);
  EXPECT_NEAR(r(6), 0.0, 1e-12) << "zero is inside every range";
  const double h = 1e-7;
  Eigen::VectorXd rp(term->rows()), rm(term->rows());
  Eigen::MatrixXd unused(term->rows(), 3 * n);
  for (int s = 0; s < 3; ++s)
    for (int l = 0; l < n; ++l) {
      Eigen::MatrixXd Xp = X, Xm = X;
      Xp(l, 2 - s) += h;
      Xm(l, 2 - s) -= h;
      term->evaluate(FrameContext{dm, Xp, kin, dyn, 2}, rp, unused, false);
      term->evaluate(FrameContext{dm, Xm, kin, dyn, 2}, rm, unused, false);
      const Eigen::VectorXd fd = (rp - rm) / (2 * h);
      EXPECT_LT((J.col(s * n + l) - fd).cwiseAbs().maxCoeff(), 1e-6 * sw) << "column " << s * n + l;
    }
  EXPECT_EQ(term->spec().type, TermType::JointLimit);
  EXPECT_EQ(term->spec().limited.size(), static_cast<size_t>(n - nr));
}

// The speed_limit objective on the spider (URDF velocity limit 6 rad/s on every joint): a joint
// moving 0.2 rad in one 10 ms frame (20 rad/s) is priced at its excess 14 rad/s, one within the
// limit next to nothing (sw eps e^{-(s - v) / eps}); frame 1's speeds are priced at frame 2 only; the Jacobian matches central
// differences at frame 2 (both row blocks) and at frame 3.
TEST(SpeedLimitTerm, PricesTheExcessSpeedAndMatchesCentralDifferences) {
  const RobotModel robot = load_robot(testing::source_dir() + "/robots/spider.urdf", BaseType::Floating);
  DynamicsModel dm;
  dm.robot = &robot;
  dm.dt = 0.01;
  const int n = robot.num_coords(), nr = robot.num_root(), na = n - nr;
  const double w = 9.0, sw = 3.0, s = robot.limits[static_cast<size_t>(nr)].velocity;
  ASSERT_NEAR(s, 6.0, 1e-12) << "the test assumes the spider's 6 rad/s limit";
  const auto term = make_speed_limit_term(w, robot);
  ASSERT_EQ(term->rows(), 2 * na);
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(n, 4);
  X(nr + 0, 2) = 0.2;    // joint 0: 20 rad/s from frame 1 to 2
  X(nr + 1, 2) = 0.01;   // joint 1: 1 rad/s, inside
  X(nr + 2, 1) = -0.3;   // joint 2: -30 rad/s from frame 0 to 1, then +30 from 1 to 2
  X(nr + 3, 3) = 0.15;   // joint 3: 15 rad/s from frame 2 to 3
  KinematicsBatch kin;
  DynamicsBatch dyn;
  Eigen::VectorXd r(term->rows());
  Eigen::MatrixXd J(term->rows(), 3 * n);
  term->evaluate(FrameContext{dm, X, kin, dyn, 2}, r, J, true);
  EXPECT_NEAR(r(0), sw * 14.0, sw * 1e-6) << "20 rad/s against 6";
  EXPECT_NEAR(r(1), 0.0, 1e-6) << "1 rad/s is inside";
  EXPECT_NEAR(r(2), sw * 24.0, sw * 1e-6) << "+30 rad/s";
  EXPECT_NEAR(r(na + 2), -sw * 24.0, sw * 1e-6) << "frame 1's -30 rad/s, priced at frame 2";
  EXPECT_NEAR(r(na + 0), 0.0, 1e-9) << "joint 0 still at frame 1";
  const double h = 1e-7;
  for (int i : {2, 3}) {
    term->evaluate(FrameContext{dm, X, kin, dyn, i}, r, J, true);
    if (i == 3) {
      EXPECT_EQ(r.tail(na).cwiseAbs().maxCoeff(), 0.0) << "frame i-1's rows are zero after frame 2";
    }
    Eigen::VectorXd rp(term->rows()), rm(term->rows());
    Eigen::MatrixXd unused(term->rows(), 3 * n);
    for (int b = 0; b < 3; ++b)
      for (int l = 0; l < n; ++l) {
        Eigen::MatrixXd Xp = X, Xm = X;
        Xp(l, i - b) += h;
        Xm(l, i - b) -= h;
        term->evaluate(FrameContext{dm, Xp, kin, dyn, i}, rp, unused, false);
        term->evaluate(FrameContext{dm, Xm, kin, dyn, i}, rm, unused, false);
        const Eigen::VectorXd fd = (rp - rm) / (2 * h);
        EXPECT_LT((J.col(b * n + l) - fd).cwiseAbs().maxCoeff(), 1e-5 * sw) << "frame " << i << ", column " << b * n + l;
      }
  }
  EXPECT_EQ(term->spec().type, TermType::SpeedLimit);
  EXPECT_EQ(term->spec().speed.size(), static_cast<size_t>(na));
}

// The slip_limit objective on the spider's four feet (flat ground, the default contact model:
// k = 2e4 N/m, eps = 5 mm; load scale L = 0.9 N, allowed speed s = 0.025 m/s), the whole body
// translated along x between frames 1 and 2: pressed 7.7 mm into the ground (lambda ~ 174 N, g ~ 1)
// and sliding at 0.3 m/s, each foot is priced at sqrt(w) (0.3 - s); sliding at 0.01 m/s, or at
// 0.3 m/s 7 cm above the ground (g ~ 6e-5), next to nothing; the row is never negative. Its
// Jacobian matches central differences where both the excess and the load gate are in their
// smooth transitions (speed near s, the feet 2 mm above the ground, the body turning).
TEST(SlipLimitTerm, PricesTheSpeedBeyondTheAllowanceOfLoadedFeetAndMatchesCentralDifferences) {
  const RobotModel robot = load_robot(testing::source_dir() + "/robots/spider.urdf", BaseType::Floating);
  DynamicsModel dm;
  dm.robot = &robot;
  dm.dt = 0.01;
  for (const char* foot : {"FL_foot", "FR_foot", "RL_foot", "RR_foot"})
    for (const ContactSphere& c : spheres_from_collision(robot, foot)) dm.contacts.push_back(c);
  const int n = robot.num_coords(), spheres = static_cast<int>(dm.contacts.size());
  ASSERT_EQ(spheres, 4) << "one sphere per foot";
  const double w = 16.0, sw = 4.0, s = 0.025;
  const auto term = make_slip_limit_term(w, spheres, 0.9, s);
  ASSERT_EQ(term->rows(), spheres);
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(n);
  for (int j = 6; j < n; j += 3) {
    x0(j + 1) = -0.6;
    x0(j + 2) = 1.7;
  }
  const auto frames = [&](double z, double dx, double dyaw) {
    Eigen::MatrixXd X = x0.replicate(1, 3);
    X.row(2).setConstant(z);
    X(0, 2) = dx;
    X(5, 2) = dyaw;
    return X;
  };
  KinematicsBatch kin;
  DynamicsBatch dyn;
  Eigen::VectorXd r(spheres);
  Eigen::MatrixXd J(spheres, 3 * n);
  const auto eval = [&](const Eigen::MatrixXd& X, bool derivatives) {
    forward_kinematics(robot, X, kin, 1);
    term->evaluate(FrameContext{dm, X, kin, dyn, 2}, r, J, derivatives);
    return r;
  };
  const Eigen::VectorXd loaded_fast = eval(frames(0.07, 0.003, 0.0), false);
  for (int k = 0; k < spheres; ++k) EXPECT_NEAR(loaded_fast(k), sw * (0.3 - s), sw * 1e-4) << "sphere " << k;
  const Eigen::VectorXd loaded_slow = eval(frames(0.07, 0.0001, 0.0), false);
  EXPECT_LT(loaded_slow.cwiseAbs().maxCoeff(), sw * 1e-6) << "0.01 m/s is within the allowance";
  EXPECT_GE(loaded_slow.minCoeff(), 0.0);
  const Eigen::VectorXd swinging = eval(frames(0.15, 0.003, 0.0), false);
  EXPECT_LT(swinging.cwiseAbs().maxCoeff(), sw * 0.3 * 1e-3) << "a foot in the air slides freely";
  EXPECT_GE(swinging.minCoeff(), 0.0);

  const Eigen::MatrixXd X = frames(0.0797, 0.0002, 0.004);
  eval(X, true);
  const Eigen::MatrixXd Ja = J;
  EXPECT_GT(r.maxCoeff(), 1e-3 * sw) << "the state must sit in the transitions, or the check proves little";
  const double h = 1e-7;
  for (int b = 0; b < 3; ++b)
    for (int l = 0; l < n; ++l) {
      Eigen::MatrixXd Xp = X, Xm = X;
      Xp(l, 2 - b) += h;
      Xm(l, 2 - b) -= h;
      const Eigen::VectorXd fd = (eval(Xp, false) - eval(Xm, false)) / (2 * h);
      EXPECT_LT((Ja.col(b * n + l) - fd).cwiseAbs().maxCoeff(), 1e-5 * sw) << "column " << b * n + l;
    }
  EXPECT_EQ(term->spec().type, TermType::SlipLimit);
  EXPECT_EQ(term->spec().slip_speed, s);
}

// The start-up ramp: s rises from 0 to 1 over T with zero slope at both ends, D is its
// integral (central differences of D give s), and T = 0 is no ramp.
TEST(VelocityRamp, RisesSmoothlyAndItsIntegralIsTheDistance) {
  const double T = 0.5;
  EXPECT_EQ(ramp_factor(0.0, T), 0.0);
  EXPECT_NEAR(ramp_factor(0.25, T), 0.5, 1e-15);
  EXPECT_EQ(ramp_factor(T, T), 1.0);
  EXPECT_EQ(ramp_factor(2.0, T), 1.0);
  EXPECT_EQ(ramp_factor(-0.1, T), 0.0) << "before the start";
  EXPECT_NEAR(ramp_distance(T, T), 0.5 * T, 1e-15);
  EXPECT_NEAR(ramp_distance(3.0, T), 3.0 - 0.5 * T, 1e-15);
  EXPECT_EQ(ramp_factor(0.1, 0.0), 1.0);
  EXPECT_EQ(ramp_distance(0.1, 0.0), 0.1);
  const double h = 1e-6;
  double prev = -1.0;
  for (double t = 0.01; t < 0.8; t += 0.01) {
    EXPECT_NEAR((ramp_distance(t + h, T) - ramp_distance(t - h, T)) / (2 * h), ramp_factor(t, T), 1e-8) << "t = " << t;
    EXPECT_GE(ramp_factor(t, T), prev) << "monotone at t = " << t;
    prev = ramp_factor(t, T);
  }
  EXPECT_NEAR((ramp_factor(h, T) - ramp_factor(0.0, T)) / h, 0.0, 1e-4) << "zero slope at the start";
  EXPECT_NEAR((ramp_factor(T, T) - ramp_factor(T - h, T)) / h, 0.0, 1e-4) << "zero slope at the end";
}

// root_velocity and com_velocity with a ramp: a root (and a centre of mass) moving at exactly
// s(t_i) v over frame i leaves no residual, inside the ramp and after it; the yaw-rate row
// compares against s(t_i) rate, and the heading frame has turned by rate D(t_i).
TEST(VelocityRamp, VelocityTargetsFollowTheRamp) {
  const RobotModel robot = load_robot(testing::source_dir() + "/robots/spider.urdf", BaseType::Floating);
  DynamicsModel dm;
  dm.robot = &robot;
  dm.dt = 0.01;
  const int n = robot.num_coords();
  const double T = 0.5, rate = 0.4;
  const Eigen::Vector3d v(0.6, 0.0, 0.0);
  const auto root = make_root_velocity_term(1.0, v, true, rate, 0.0, T);
  const auto com = make_com_velocity_term(1.0, v, T);
  const auto plain = make_root_velocity_term(1.0, v, false, 0.0, 0.0, T);
  for (int i : {10, 30, 70}) {
    const double t = i * dm.dt, s = ramp_factor(t, T), psi = rate * ramp_distance(t, T);
    Eigen::MatrixXd X = Eigen::MatrixXd::Zero(n, i + 1);
    // Frames i-1 and i: translated by s v dt (in the heading frame psi for the turning term's
    // check below), turned about z by s rate dt.
    const Eigen::Vector3d step = Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()) * (s * v * dm.dt);
    X.col(i).head<3>() = step;
    X(5, i - 1) = psi - s * rate * dm.dt;
    X(5, i) = psi;
    KinematicsBatch kin;
    DynamicsBatch dyn;
    forward_kinematics(robot, X, kin, 1);
    Eigen::VectorXd r(4);
    Eigen::MatrixXd J(4, 3 * n);
    root->evaluate(FrameContext{dm, X, kin, dyn, i}, r, J, false);
    EXPECT_LT(r.head<3>().cwiseAbs().maxCoeff(), 1e-12) << "turning root_velocity at t = " << t << ": " << r.transpose();
    // The term's yaw rate is that of R_i R_{i-1}^T's skew part, sin(dpsi) / dt.
    EXPECT_NEAR(r(3), std::sin(s * rate * dm.dt) / dm.dt - s * rate, 1e-12) << "yaw-rate row at t = " << t;
    Eigen::VectorXd r3(3);
    Eigen::MatrixXd J3(3, 3 * n);
    Eigen::MatrixXd Xs = Eigen::MatrixXd::Zero(n, i + 1);  // no turn: a pure translation by s v dt
    Xs.col(i).head<3>() = s * v * dm.dt;
    forward_kinematics(robot, Xs, kin, 1);
    plain->evaluate(FrameContext{dm, Xs, kin, dyn, i}, r3, J3, false);
    EXPECT_LT(r3.cwiseAbs().maxCoeff(), 1e-12) << "root_velocity at t = " << t;
    com->evaluate(FrameContext{dm, Xs, kin, dyn, i}, r3, J3, false);
    EXPECT_LT(r3.cwiseAbs().maxCoeff(), 1e-9) << "com_velocity at t = " << t << " (a rigid translation moves the com alike)";
  }
}

// A task's thread budget bounds OpenMP (and so Eigen) on the calling thread while the guard
// lives, nests, restores the previous count, and leaves it alone for 0 ("all cores").
TEST(ThreadBudget, BoundsOpenMpOnTheCallingThreadAndRestoresIt) {
  const int before = omp_get_max_threads();
  {
    const ThreadBudget one(1);
    EXPECT_EQ(omp_get_max_threads(), 1);
    {
      const ThreadBudget three(3);
      EXPECT_EQ(omp_get_max_threads(), 3);
    }
    EXPECT_EQ(omp_get_max_threads(), 1);
    const ThreadBudget all(0);
    EXPECT_EQ(omp_get_max_threads(), 1) << "0 leaves the count as it is";
  }
  EXPECT_EQ(omp_get_max_threads(), before);
}

// A backend scripted to fail its KKT solve on chosen calls, on f(c) = (c - 1)^2 / 2 (no
// constraints): the SQP driver's status when the last iteration ends on such a failure. With
// off_manifold, a "constraint" that only the start c = 3 meets (violation |c - 3| N, multipliers
// 0): every step lowers the merit, so the line search takes it, and every later iterate is
// infeasible.
class ScriptedBackend final : public SolverBackend {
 public:
  explicit ScriptedBackend(std::set<int> fail_on, bool off_manifold = false)
      : fail_on_(std::move(fail_on)), off_manifold_(off_manifold) {}
  std::string name() const override { return "scripted"; }
  void set_iterate(const Eigen::MatrixXd& C) override { c_ = C(0, 0); }
  Eigen::MatrixXd iterate() const override { return Eigen::MatrixXd::Constant(1, 1, c_); }
  PointValues evaluate() override { return at(c_); }
  StepInfo compute_step(double gamma, double) override {
    StepInfo s;
    if (fail_on_.count(++calls_)) {
      s.failure = "scripted singular block";
      return s;
    }
    s.ok = true;
    dc_ = -(c_ - 1.0) / (1.0 + gamma);
    s.grad_dot_step = (c_ - 1.0) * dc_;
    s.step_inf = std::abs(dc_);
    s.stationarity = std::abs(c_ - 1.0);
    s.model_decrease = -(s.grad_dot_step + 0.5 * dc_ * dc_);
    return s;
  }
  PointValues trial(double alpha) override { return at(c_ + alpha * dc_); }
  void accept(double alpha) override { c_ += alpha * dc_; }
  std::optional<double> correct_step() override { return std::nullopt; }
  void restore_step() override {}
  std::vector<std::pair<std::string, double>> term_values() const override { return {}; }
  BackendTimings timings() const override { return {}; }
  void set_contact_params(const ContactParams&) override {}
  void set_refinement(const RefinementSettings& s) override { refinement = s; }
  RefinementSettings refinement;  // what the driver handed over

 private:
  [[nodiscard]] PointValues at(double c) const {
    const double v = off_manifold_ ? std::abs(c - 3.0) : 0.0;
    return {0.5 * (c - 1.0) * (c - 1.0), v, v, true};
  }
  std::set<int> fail_on_;
  bool off_manifold_;
  int calls_ = 0;
  double c_ = 3.0, dc_ = 0.0;
};

// Found on the GPU machine (2026-12-15): a solve whose last allowed iteration was a rejected
// KKT solve came back as "failed" with no message. It is the iteration limit, and says why.
TEST(SqpDriver, ARejectedLastStepIsTheIterationLimitWithItsReason) {
  SqpOptions o;
  o.max_iterations = 3;
  o.tol_relative_decrease = 0.0;
  o.tol_stationarity = 0.0;
  ScriptedBackend last_fails({3});
  const SqpResult r = solve_sqp(last_fails, o, {});
  EXPECT_EQ(r.status, SqpStatus::IterationLimit) << r.message;
  EXPECT_NE(r.message.find("scripted singular block"), std::string::npos) << r.message;
  EXPECT_LT(r.f, 0.5 * 2.0 * 2.0) << "the two accepted steps are kept";

  ScriptedBackend always_fails({1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12});
  o.max_iterations = 20;
  const SqpResult f = solve_sqp(always_fails, o, {});
  EXPECT_EQ(f.status, SqpStatus::Failed) << "a solve that never steps is a failure";
  EXPECT_NE(f.message.find("more damping did not help"), std::string::npos) << f.message;
}

// Options that run a solve to its iteration limit (no stationarity or decrease test ends it).
SqpOptions run_to_the_limit(int max_iterations) {
  SqpOptions o;
  o.max_iterations = max_iterations;
  o.body_weight = 1.0;
  o.tol_relative_decrease = 0.0;
  o.tol_stationarity = 0.0;
  return o;
}

// Every iterate after the start off the manifold: at the iteration limit the driver hands back
// the start, the best point it saw (feasible first), and its message says so rather than only
// describing the last iterate.
TEST(SqpDriver, SaysWhenNoIterateImprovedOnTheStart) {
  SqpOptions o = run_to_the_limit(4);
  ScriptedBackend b({}, true);
  const SqpResult r = solve_sqp(b, o, {});
  EXPECT_EQ(r.status, SqpStatus::IterationLimit) << r.message;
  EXPECT_GE(r.history.size(), 2u) << "steps were taken";
  EXPECT_EQ(b.iterate()(0, 0), 3.0) << "the start is handed back";
  EXPECT_EQ(r.f, 2.0);
  EXPECT_NE(r.message.find("no iterate improved on the start, which is kept"), std::string::npos) << r.message;
  EXPECT_TRUE(r.start_kept);

  ScriptedBackend improves({3});  // two accepted steps, then a rejected one: the best is the last accepted
  o.max_iterations = 3;
  const SqpResult s = solve_sqp(improves, o, {});
  EXPECT_EQ(s.message.find("no iterate improved"), std::string::npos) << s.message;
  EXPECT_FALSE(s.start_kept);
}

TEST(SqpDriver, HandsItsRefinementSettingsToTheBackend) {
  SqpOptions o;
  o.max_iterations = 2;
  o.refinement.max_steps = 5;
  o.refinement.tolerance = 3e-12;
  ScriptedBackend b({});
  solve_sqp(b, o, {});
  EXPECT_EQ(b.refinement.max_steps, 5);
  EXPECT_EQ(b.refinement.tolerance, 3e-12);
}

// min 1/2 w (x - a)^2 subject to x = b, with the KKT system the backends solve,
// [(1 + gamma) w, 1; 1, -delta] [dx; lambda] = [-w (x - a); -(x - b)]: the multiplier is
// w (a - b), so with a large weight the regularization's bias delta lambda is large too.
class HeavyConstrainedBackend final : public SolverBackend {
 public:
  explicit HeavyConstrainedBackend(double w) : w_(w) {}
  std::string name() const override { return "heavy"; }
  void set_iterate(const Eigen::MatrixXd& C) override { x_ = C(0, 0); }
  Eigen::MatrixXd iterate() const override { return Eigen::MatrixXd::Constant(1, 1, x_); }
  PointValues evaluate() override { return at(x_); }
  StepInfo compute_step(double gamma, double delta) override {
    deltas.push_back(delta);
    const double h = (1.0 + gamma) * w_, g = w_ * (x_ - kA), c = x_ - kB;
    // Eliminate dx: (1/h + delta) lambda = c - g / h.
    const double lambda = (c - g / h) / (1.0 / h + delta);
    dx_ = -(g + lambda) / h;
    StepInfo s;
    s.ok = true;
    s.grad_dot_step = g * dx_;
    s.step_inf = std::abs(dx_);
    s.lambda_inf = s.lambda_l1 = std::abs(lambda);
    s.stationarity = std::abs(h * dx_);
    s.model_decrease = -(g * dx_ + 0.5 * w_ * dx_ * dx_);
    return s;
  }
  PointValues trial(double alpha) override { return at(x_ + alpha * dx_); }
  void accept(double alpha) override { x_ += alpha * dx_; }
  std::optional<double> correct_step() override { return std::nullopt; }
  void restore_step() override {}
  std::vector<std::pair<std::string, double>> term_values() const override { return {}; }
  BackendTimings timings() const override { return {}; }
  void set_contact_params(const ContactParams&) override {}
  void set_refinement(const RefinementSettings&) override {}
  std::vector<double> deltas;  // what the driver asked for

 private:
  static constexpr double kA = 1.0, kB = 0.0;
  PointValues at(double x) const {
    return {0.5 * w_ * (x - kA) * (x - kA), std::abs(x - kB), std::abs(x - kB), std::isfinite(x)};
  }
  double w_, x_ = 0.5, dx_ = 0.0;
};

// The multiplier regularization shrinks where the multipliers are large, so that its bias does
// not hold the constraint off: with delta fixed at 1e-9 and |lambda| = 1e10 the solve cannot get
// within the tolerance (the constraint is ten times weaker than the objective); with it shrunk, it
// converges feasible.
TEST(SqpDriver, ShrinksTheRegularizationWhereTheMultipliersAreLarge) {
  SqpOptions o;
  o.max_iterations = 60;
  o.body_weight = 1.0;
  o.tol_constraint = 1e-3;
  HeavyConstrainedBackend fixed(1e10);
  SqpOptions no_shrink = o;
  no_shrink.min_delta = no_shrink.delta;
  const SqpResult stuck = solve_sqp(fixed, no_shrink, {});
  EXPECT_GT(stuck.c_inf, 0.1) << to_string(stuck.status) << ": " << stuck.message;
  for (double d : fixed.deltas) EXPECT_EQ(d, 1e-9);

  HeavyConstrainedBackend adaptive(1e10);
  const SqpResult r = solve_sqp(adaptive, o, {});
  EXPECT_LE(r.c_inf, o.tol_constraint) << to_string(r.status) << ": " << r.message;
  EXPECT_EQ(adaptive.deltas.front(), o.delta) << "the first step knows no multipliers yet";
  EXPECT_LT(adaptive.deltas.back(), 1e-12);
  EXPECT_GE(*std::min_element(adaptive.deltas.begin(), adaptive.deltas.end()), o.min_delta);
}

// The iteration record splits the merit's decrease into its objective and constraint parts,
// actual and predicted. On a quadratic objective with a linear constraint the Gauss-Newton model
// is exact, so each part's actual decrease is its prediction, and the ratio is their quotient.
TEST(SqpDriver, RecordsTheMeritDecreaseByPartActualAndPredicted) {
  const SqpOptions o = run_to_the_limit(8);
  HeavyConstrainedBackend b(100.0);
  const SqpResult r = solve_sqp(b, o, {});
  ASSERT_GE(r.history.size(), 2u) << r.message;
  bool constraint_part_seen = false;
  for (const IterationRecord& it : r.history) {
    const double scale = 1e-9 * (1.0 + std::abs(it.objective_model) + std::abs(it.constraints_model));
    EXPECT_NEAR(it.objective_actual, it.objective_model, scale) << "iteration " << it.iteration;
    EXPECT_NEAR(it.constraints_actual, it.constraints_model, scale) << "iteration " << it.iteration;
    const double predicted = it.objective_model + it.constraints_model;
    EXPECT_NEAR(it.ratio, (it.objective_actual + it.constraints_actual) / predicted, 1e-12) << "iteration " << it.iteration;
    constraint_part_seen = constraint_part_seen || it.constraints_model > 0.0;
  }
  EXPECT_TRUE(constraint_part_seen) << "the start is off the constraint: the first step removes it";
}

// min 1/2 w (x - a)^2 + 1/2 (y - c)^4 subject to x = b: x is held by a large multiplier w (a - b)
// and its constraint is met up to the regularization's bias delta lambda; y is free and its
// Gauss-Newton steps halve y - c (the residual (y - c)^2 is not linear). The KKT system is
// [h_x, 0, 1; 0, h_y, 0; 1, 0, -delta] [dx; dy; lambda] = [-g_x; -g_y; -(x - b)], h = (1 + gamma) H.
class BiasedConstraintBackend final : public SolverBackend {
 public:
  std::string name() const override { return "biased"; }
  void set_iterate(const Eigen::MatrixXd& C) override { x_ = C(0, 0), y_ = C(1, 0); }
  Eigen::MatrixXd iterate() const override { return Eigen::Vector2d(x_, y_); }
  PointValues evaluate() override { return at(x_, y_); }
  StepInfo compute_step(double gamma, double delta) override {
    const double hx = kW, hy = 4.0 * (y_ - kC) * (y_ - kC);
    const double gx = kW * (x_ - kA), gy = 2.0 * std::pow(y_ - kC, 3), c = x_ - kB;
    const double lambda = (c - gx / ((1.0 + gamma) * hx)) / (1.0 / ((1.0 + gamma) * hx) + delta);
    dx_ = -(gx + lambda) / ((1.0 + gamma) * hx);
    dy_ = hy > 0.0 ? -gy / ((1.0 + gamma) * hy) : 0.0;
    StepInfo s;
    s.ok = true;
    s.grad_dot_step = gx * dx_ + gy * dy_;
    s.step_inf = std::max(std::abs(dx_), std::abs(dy_));
    s.lambda_inf = s.lambda_l1 = std::abs(lambda);
    s.stationarity = std::max(std::abs((1.0 + gamma) * hx * dx_), std::abs((1.0 + gamma) * hy * dy_));
    s.model_decrease = -(s.grad_dot_step + 0.5 * (hx * dx_ * dx_ + hy * dy_ * dy_));
    return s;
  }
  PointValues trial(double alpha) override { return at(x_ + alpha * dx_, y_ + alpha * dy_); }
  void accept(double alpha) override { x_ += alpha * dx_, y_ += alpha * dy_; }
  std::optional<double> correct_step() override { return std::nullopt; }
  void restore_step() override {}
  std::vector<std::pair<std::string, double>> term_values() const override { return {}; }
  BackendTimings timings() const override { return {}; }
  void set_contact_params(const ContactParams&) override {}
  void set_refinement(const RefinementSettings&) override {}
  [[nodiscard]] double y_error() const { return std::abs(y_ - kC); }

 private:
  static constexpr double kW = 1e6, kA = 1.0, kB = 0.0, kC = 2.0;
  // Where x rests under delta = 1e-11: x = delta w (a - x), a constraint violation of 1e-5.
  static constexpr double kBiased = 1e-11 * kW * kA / (1.0 + 1e-11 * kW);
  static PointValues at(double x, double y) {
    const double f = 0.5 * kW * (x - kA) * (x - kA) + 0.5 * std::pow(y - kC, 4);
    return {f, std::abs(x - kB), std::abs(x - kB), std::isfinite(f)};
  }
  double x_ = kBiased, y_ = 3.0, dx_ = 0.0, dy_ = 0.0;
};

// Near the constraint manifold |c| is the bias delta |lambda| that no step removes; a merit model
// that promises to remove all of |c|_1 judges every step poor, raises the damping until the steps
// vanish and leaves y unconverged. Counting only |c|_1 - delta |lambda|_1 as removable, y converges.
// Started where x rests under a fixed delta of 1e-11 (feasible: 1e-5 against the tolerance 1e-3).
TEST(SqpDriver, DoesNotCountTheRegularizationsBiasAsRemovableViolation) {
  SqpOptions o;
  o.delta = o.min_delta = 1e-11;
  o.max_iterations = 60;
  o.body_weight = 1.0;
  o.tol_constraint = 1e-3;
  o.tol_stationarity = 0.0;       // run until the model predicts nothing more
  o.tol_relative_decrease = 0.0;
  BiasedConstraintBackend b;
  const SqpResult r = solve_sqp(b, o, {});
  EXPECT_LE(r.c_inf, o.tol_constraint) << to_string(r.status) << ": " << r.message;
  // y - c gets to about 1e-3, where 1/2 (y - c)^4 drops below the resolution of f (5e5); the old
  // model stopped at 0.13.
  EXPECT_LT(b.y_error(), 1e-2) << to_string(r.status) << " after " << r.iterations << " iterations: " << r.message;
}

// Nocedal & Wright's example 15.4 of the Maratos effect: min f = 2 (x^2 + y^2 - 1) - x + 2
// subject to c = x^2 + y^2 - 1 = 0, solution (1, 0) with multiplier 3/2, where the Lagrangian's
// Hessian is I. The backend solves [(1 + gamma) I, A^T; A, -delta] [d; lambda] = [-g; -c] with
// A = 2 [x, y]: from a point on the circle the full step converges, yet raises both f and |c|
// (it leaves the circle by |d|^2), so an l1 merit rejects it; its second-order correction,
// which pulls it back onto the circle, is accepted.
class CircleBackend final : public SolverBackend {
 public:
  explicit CircleBackend(double theta) : z_(std::cos(theta), std::sin(theta)) {}
  std::string name() const override { return "circle"; }
  void set_iterate(const Eigen::MatrixXd& C) override { z_ = C.col(0); }
  Eigen::MatrixXd iterate() const override { return z_; }
  PointValues evaluate() override { return at(z_); }
  StepInfo compute_step(double gamma, double delta) override {
    K_.setZero();
    K_.topLeftCorner<2, 2>() = (1.0 + gamma) * Eigen::Matrix2d::Identity();
    K_.block<1, 2>(2, 0) = 2.0 * z_.transpose();
    K_.block<2, 1>(0, 2) = 2.0 * z_;
    K_(2, 2) = -delta;
    const Eigen::Vector2d g(4.0 * z_(0) - 1.0, 4.0 * z_(1));
    rhs_ << -g, -constraint(z_);
    const Eigen::Vector3d sol = K_.partialPivLu().solve(rhs_);
    d_ = sol.head<2>();
    StepInfo s;
    s.ok = true;
    s.grad_dot_step = g.dot(d_);
    s.step_inf = d_.cwiseAbs().maxCoeff();
    s.lambda_inf = s.lambda_l1 = std::abs(sol(2));
    s.stationarity = ((1.0 + gamma) * d_).cwiseAbs().maxCoeff();
    s.model_decrease = -(s.grad_dot_step + 0.5 * d_.squaredNorm());
    return s;
  }
  PointValues trial(double alpha) override {
    last_trial_ = z_ + alpha * d_;
    return at(last_trial_);
  }
  void accept(double alpha) override {
    z_ += alpha * d_;
    taken.push_back(alpha * d_.cwiseAbs().maxCoeff());
  }
  std::optional<double> correct_step() override {
    ++corrections;
    saved_ = d_;
    Eigen::Vector3d rhs = rhs_;
    rhs(2) = K_.row(2).head<2>().dot(d_) - constraint(last_trial_);
    d_ = K_.partialPivLu().solve(rhs).head<2>();
    return d_.cwiseAbs().maxCoeff();
  }
  void restore_step() override { d_ = saved_; }
  std::vector<std::pair<std::string, double>> term_values() const override { return {}; }
  BackendTimings timings() const override { return {}; }
  void set_contact_params(const ContactParams&) override {}
  void set_refinement(const RefinementSettings&) override {}
  int corrections = 0;
  std::vector<double> taken;  // alpha |dc|_inf of each accepted step

 private:
  static double constraint(const Eigen::Vector2d& z) { return z.squaredNorm() - 1.0; }
  static PointValues at(const Eigen::Vector2d& z) {
    const double c = std::abs(constraint(z));
    return {2.0 * constraint(z) - z(0) + 2.0, c, c, z.allFinite()};
  }
  Eigen::Vector2d z_, d_{0.0, 0.0}, saved_{0.0, 0.0}, last_trial_{0.0, 0.0};
  Eigen::Matrix3d K_ = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs_ = Eigen::Vector3d::Zero();
};

// Started on the circle, the plain driver cuts full steps; with the correction it takes them,
// records which were corrected, and reaches the solution in fewer iterations.
TEST(SqpDriver, SecondOrderCorrectionTakesFullStepsAlongACurvedConstraint) {
  SqpOptions o;
  o.max_iterations = 100;
  o.body_weight = 1.0;
  o.tol_constraint = 1e-10;
  o.tol_stationarity = 1e-9;
  o.tol_relative_decrease = 0.0;
  o.initial_damping = o.min_damping = 1e-12;
  CircleBackend plain(0.8), corrected(0.8);
  o.second_order_correction = false;
  const SqpResult a = solve_sqp(plain, o, {});
  o.second_order_correction = true;
  const SqpResult c = solve_sqp(corrected, o, {});
  EXPECT_EQ(plain.corrections, 0) << "correct_step() called with the option off";
  EXPECT_EQ(c.status, SqpStatus::Converged) << c.message;
  const auto cut = [](const SqpResult& r) {
    return std::count_if(r.history.begin(), r.history.end(), [](const IterationRecord& it) { return it.alpha < 1.0; });
  };
  const auto with_correction = std::count_if(c.history.begin(), c.history.end(), [](const IterationRecord& it) { return it.corrected; });
  EXPECT_GT(cut(a), 0) << "no full step was cut: nothing for the correction to repair";
  EXPECT_GT(with_correction, 0);
  EXPECT_LT(cut(c), cut(a));
  EXPECT_LT(c.iterations, a.iterations) << a.message;
  EXPECT_NEAR(corrected.iterate()(0, 0), 1.0, 1e-6) << c.message;
  EXPECT_NEAR(corrected.iterate()(1, 0), 0.0, 1e-6) << c.message;
  // Each record's |dc|_inf is the step taken, the corrected one where it was corrected.
  ASSERT_EQ(corrected.taken.size(), c.history.size());
  for (size_t k = 0; k < c.history.size(); ++k) EXPECT_DOUBLE_EQ(c.history[k].step_inf, corrected.taken[k]) << "iteration " << k;
}

TEST(PerFrameConstraints, HoldEveryFramesRootWrenchExactlyOnce) {
  auto sp = make_small_problem(true);
  const TrajectoryProblem& p = sp->problem;
  const int nr = p.wrench_rows(), F = p.num_frames();
  ASSERT_EQ(p.layout.form, ConstraintForm::PerFrame);
  EXPECT_EQ(p.layout.slots, 2);  // 2 frames per knot span
  ProblemEvaluation e;
  evaluate_problem(p, sp->C, e, false);
  Eigen::MatrixXd seen = Eigen::MatrixXd::Zero(e.Cg.rows(), e.Cg.cols());
  for (int i = 2; i < F; ++i) {
    const int j = p.layout.owner[static_cast<size_t>(i)], q = p.layout.slot[static_cast<size_t>(i)];
    ASSERT_GE(j, 0);
    EXPECT_LE(j - p.spline.first(i - 2), 4) << "frame " << i;
    EXPECT_LE(p.spline.first(i) + 3 - j, 4) << "frame " << i;
    EXPECT_EQ(e.Cg.col(j).segment(q * nr, nr), e.dyn.FD.col(i).head(nr)) << "frame " << i;
    EXPECT_EQ(p.layout.first_owned[static_cast<size_t>(j)] + q, i) << "frame " << i << " out of its owner's run";
    EXPECT_LT(q, p.layout.owned[static_cast<size_t>(j)]) << "frame " << i;
    EXPECT_EQ(seen.col(j).segment(q * nr, nr).sum(), 0.0) << "frame " << i << " shares a slot";
    seen.col(j).segment(q * nr, nr).setOnes();
  }
  EXPECT_EQ(((seen.array() == 0.0).cast<double>() * e.Cg.array().abs()).maxCoeff(), 0.0) << "an empty slot is not 0";
  EXPECT_DOUBLE_EQ(e.c_inf, e.dyn.FD.topRows(nr).rightCols(F - 2).cwiseAbs().maxCoeff());
}

// The Galerkin form: C_j = sum_i S_ij FD_i[root rows], checked against the dense basis.
TEST(GalerkinConstraints, AreTheBasisProjectionOfTheRootWrench) {
  auto sp = make_small_problem(false, false, ConstraintForm::Galerkin);
  const TrajectoryProblem& p = sp->problem;
  const int nr = p.wrench_rows(), F = p.num_frames();
  EXPECT_EQ(p.nc(), nr);
  ProblemEvaluation e;
  evaluate_problem(p, sp->C, e, false);
  Eigen::MatrixXd S = p.spline.dense();
  S.topRows(2).setZero();  // frames 0 and 1 have no residual
  const Eigen::MatrixXd ref = e.dyn.FD.topRows(nr).leftCols(F) * S;
  EXPECT_LT((e.Cg - ref).cwiseAbs().maxCoeff(), 1e-12 * std::max(1.0, ref.cwiseAbs().maxCoeff()));
}

class KktTest : public ::testing::TestWithParam<std::tuple<bool, ConstraintForm>> {};

Eigen::MatrixXd assemble_dense(const TrajectoryProblem& p, const ProblemEvaluation& e, double gamma, double delta) {
  KktSystem k;
  assemble_kkt(p, e, gamma, delta, k);
  return k.K.to_dense();
}

TEST_P(KktTest, AssembledBlocksMatchFiniteDifferencesAndBcrMatchesDenseLu) {
  auto sp = make_small_problem(std::get<0>(GetParam()), false, std::get<1>(GetParam()));
  const TrajectoryProblem& p = sp->problem;
  const int n = p.n(), nc = p.nc(), Z = p.num_control_points(), b = p.point_block();
  ProblemEvaluation e;
  evaluate_problem(p, sp->C, e, true);
  KktSystem kkt;
  assemble_kkt(p, e, 0.0, 0.0, kkt);
  const Eigen::MatrixXd K = kkt.K.to_dense();

  // Numerical Jacobians of the stacked residual and of the constraints w.r.t. free control points.
  const Eigen::VectorXd r0 = stacked_residual(p, sp->C, nullptr);
  std::vector<int> free_vars;
  for (int j = 0; j < Z; ++j)
    if (!p.fixed[static_cast<size_t>(j)])
      for (int a = 0; a < n; ++a) free_vars.push_back(j * n + a);
  const auto nf = static_cast<Eigen::Index>(free_vars.size());
  Eigen::MatrixXd Jr(r0.size(), nf), Jc(nc * Z, nf);
  const double h = 1e-6;
  for (Eigen::Index v = 0; v < nf; ++v) {
    Eigen::MatrixXd Cp = sp->C, Cm = sp->C;
    Cp(free_vars[static_cast<size_t>(v)] % n, free_vars[static_cast<size_t>(v)] / n) += h;
    Cm(free_vars[static_cast<size_t>(v)] % n, free_vars[static_cast<size_t>(v)] / n) -= h;
    Eigen::VectorXd cp, cm;
    Jr.col(v) = (stacked_residual(p, Cp, &cp) - stacked_residual(p, Cm, &cm)) / (2 * h);
    Jc.col(v) = (cp - cm) / (2 * h);
  }
  const Eigen::MatrixXd H_ref = Jr.transpose() * Jr;
  const Eigen::VectorXd b_ref = Jr.transpose() * r0;
  const auto dc_index = [&](int var) { return (var / n) * b + var % n; };
  Eigen::MatrixXd H(nf, nf);
  Eigen::VectorXd g(nf);
  for (Eigen::Index u = 0; u < nf; ++u) {
    g(u) = kkt.gradient(free_vars[static_cast<size_t>(u)]);
    for (Eigen::Index v = 0; v < nf; ++v) H(u, v) = K(dc_index(free_vars[static_cast<size_t>(u)]), dc_index(free_vars[static_cast<size_t>(v)]));
  }
  EXPECT_LT((H - H_ref).cwiseAbs().maxCoeff() / H_ref.cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((g - b_ref).cwiseAbs().maxCoeff() / b_ref.cwiseAbs().maxCoeff(), 1e-6);
  Eigen::MatrixXd A(nc * Z, nf);
  for (int j = 0; j < Z; ++j)
    for (int a = 0; a < nc; ++a)
      for (Eigen::Index v = 0; v < nf; ++v) A(j * nc + a, v) = K(j * b + n + a, dc_index(free_vars[static_cast<size_t>(v)]));
  EXPECT_LT((A - Jc).cwiseAbs().maxCoeff() / Jc.cwiseAbs().maxCoeff(), 1e-6);

  // The damped, regularized system: BCR against a dense LU.
  assemble_kkt(p, e, 1e-3, 1e-8, kkt);
  BcrOptions bo;
  bo.min_rcond = 0.0;  // as the CPU backend: quasi-definite blocks are legitimately ill-conditioned
  BlockCyclicReduction bcr(bo);
  bcr.factorize(kkt.K);
  const Eigen::VectorXd x = solve_refined(bcr, kkt.K, kkt.rhs).x;
  const Eigen::MatrixXd Kd = kkt.K.to_dense();
  const Eigen::VectorXd x_ref = Kd.partialPivLu().solve(kkt.rhs);
  EXPECT_LT((Kd * x - kkt.rhs).norm() / kkt.rhs.norm(), 1e-10);
  EXPECT_LT((x - x_ref).norm() / x_ref.norm(), 1e-8);

  // The refinement honours its settings: no steps when none are allowed; otherwise it stops at
  // the tolerance or the step limit (or where a step stops helping), and never ends worse.
  RefinementSettings none;
  none.max_steps = 0;
  none.tolerance = 0.0;  // any residual would call for a step, were steps allowed
  const RefinedSolve unrefined = solve_refined(bcr, kkt.K, kkt.rhs, none);
  EXPECT_EQ(unrefined.steps, 0);
  for (const double tol : {1e-11, 1e-14}) {
    RefinementSettings s;
    s.tolerance = tol;
    const RefinedSolve r = solve_refined(bcr, kkt.K, kkt.rhs, s);
    EXPECT_LE(r.steps, s.max_steps);
    EXPECT_LE(r.relative_residual, unrefined.relative_residual);
    EXPECT_NEAR(r.relative_residual, (Kd * r.x - kkt.rhs).norm() / kkt.rhs.norm(), 1e-3 * r.relative_residual + 1e-14)
        << "the reported residual is the solution's (to rounding, 1e-14)";
    if (unrefined.relative_residual <= tol) {
      EXPECT_EQ(r.steps, 0) << "refined a solve already within " << tol;
    }
  }
}

// An assembled system re-damped and given a new multiplier regularization in place is, entry for
// entry, the system assembled at the new damping and regularization; and CpuBackend asked for a
// second step at a new delta between two evaluations solves that system, not the first one's
// (until 2026-12-18 a re-solve only re-damped, and kept the first call's delta).
TEST_P(KktTest, RedampedAndReregularizedInPlaceIsTheSystemAssembledSo) {
  auto sp = make_small_problem(std::get<0>(GetParam()), false, std::get<1>(GetParam()));
  const TrajectoryProblem& p = sp->problem;
  ASSERT_GT(p.nc(), 0);
  ProblemEvaluation e;
  evaluate_problem(p, sp->C, e, true);
  KktSystem in_place, fresh;
  assemble_kkt(p, e, 1e-3, 1e-9, in_place);
  redamp_kkt(p, 1e-3, 4e-3, in_place);
  reregularize_kkt(p, 2.5e-14, in_place);
  assemble_kkt(p, e, 4e-3, 2.5e-14, fresh);
  const Eigen::MatrixXd Ki = in_place.K.to_dense(), Kf = fresh.K.to_dense();
  EXPECT_LE((Ki - Kf).cwiseAbs().maxCoeff(), 1e-14 * Kf.cwiseAbs().maxCoeff());
  EXPECT_NE((Ki - assemble_dense(p, e, 4e-3, 1e-9)).cwiseAbs().maxCoeff(), 0.0) << "delta changes nothing: the test shows nothing";
  EXPECT_EQ(in_place.rhs, fresh.rhs);

  CpuBackend twice(p), once(p);
  twice.set_iterate(sp->C);
  once.set_iterate(sp->C);
  twice.evaluate();
  once.evaluate();
  ASSERT_TRUE(twice.compute_step(1e-3, 1e-6).ok);
  const StepInfo a = twice.compute_step(1e-3, 1e-12), b = once.compute_step(1e-3, 1e-12);
  ASSERT_TRUE(a.ok && b.ok);
  EXPECT_NEAR(a.lambda_inf, b.lambda_inf, 1e-9 * b.lambda_inf);
  EXPECT_LE((twice.step() - once.step()).cwiseAbs().maxCoeff(), 1e-9 * once.step().cwiseAbs().maxCoeff());

  // The backend's timings keep the residual its solve ended with: that of the same system solved
  // and refined here (bench's "resid" and result.json's worst_kkt_residual read it).
  BcrOptions bo;
  bo.min_rcond = 0.0;
  BlockCyclicReduction bcr(bo);
  assemble_kkt(p, e, 1e-3, 1e-12, fresh);
  bcr.factorize(fresh.K);
  const RefinedSolve r = solve_refined(bcr, fresh.K, fresh.rhs);
  ASSERT_GT(r.relative_residual, 0.0);
  EXPECT_NEAR(once.timings().worst_kkt_residual, r.relative_residual, 1e-3 * r.relative_residual);
  EXPECT_GE(twice.timings().worst_kkt_residual, r.relative_residual * (1.0 - 1e-3)) << "the largest of its two solves";
}

// The second-order correction is the factorized system solved again with its constraint rows
// asking A dc' = A dc - C(x + dc) (the trial's constraints): checked against a dense LU of the same
// system; and restore_step() brings the step it replaced back.
TEST_P(KktTest, SecondOrderCorrectionSolvesTheSystemWithTheTrialsConstraints) {
  auto sp = make_small_problem(std::get<0>(GetParam()), false, std::get<1>(GetParam()));
  const TrajectoryProblem& p = sp->problem;
  const int n = p.n(), nc = p.nc(), Z = p.num_control_points(), b = p.point_block();
  ASSERT_GT(nc, 0);
  const double gamma = 1e-3, delta = 1e-9;
  CpuBackend be(p);
  be.set_iterate(sp->C);
  be.evaluate();
  ASSERT_TRUE(be.compute_step(gamma, delta).ok);
  const Eigen::MatrixXd dc = be.step();
  be.trial(1.0);
  ProblemEvaluation et;
  evaluate_problem(p, sp->C + dc, et, false);
  ASSERT_GT(et.c_inf, 0.0) << "the full step leaves no violation: nothing to correct";
  const std::optional<double> corrected_inf = be.correct_step();
  ASSERT_TRUE(corrected_inf.has_value());
  const Eigen::MatrixXd corrected = be.step();
  EXPECT_EQ(*corrected_inf, corrected.cwiseAbs().maxCoeff()) << "the norm returned is not the corrected step's";

  ProblemEvaluation e;
  evaluate_problem(p, sp->C, e, true);
  KktSystem kkt;
  assemble_kkt(p, e, gamma, delta, kkt);
  const Eigen::MatrixXd K = kkt.K.to_dense();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(kkt.rhs.size());
  for (int j = 0; j < Z; ++j) x.segment(j * b, n) = dc.col(j);
  const Eigen::VectorXd Adc = K * x;
  Eigen::VectorXd rhs = kkt.rhs;
  for (int j = 0; j < Z; ++j) rhs.segment(j * b + n, nc) = Adc.segment(j * b + n, nc) - et.Cg.col(j);
  const Eigen::VectorXd ref = K.partialPivLu().solve(rhs);
  Eigen::MatrixXd expected(n, Z);
  for (int j = 0; j < Z; ++j) expected.col(j) = ref.segment(j * b, n);
  EXPECT_LE((corrected - expected).cwiseAbs().maxCoeff(), 1e-8 * expected.cwiseAbs().maxCoeff());
  EXPECT_GT((corrected - dc).cwiseAbs().maxCoeff(), 1e-6 * dc.cwiseAbs().maxCoeff()) << "the correction changed nothing";
  be.restore_step();
  EXPECT_EQ(be.step(), dc);
}

INSTANTIATE_TEST_SUITE_P(Forms, KktTest,
                         ::testing::Combine(::testing::Bool(), ::testing::Values(ConstraintForm::PerFrame, ConstraintForm::Galerkin)),
                         [](const ::testing::TestParamInfo<KktTest::ParamType>& i) {
                           return std::string(std::get<0>(i.param) ? "FinalState" : "FreeEnd") +
                                  (std::get<1>(i.param) == ConstraintForm::PerFrame ? "PerFrame" : "Galerkin");
                         });

// fit() solves the least-squares problem min |S C^T - X^T| (against a dense QR of S), recovers the
// control points of frames that a spline generated, and handles one span (fewer frames than
// control points) too.
TEST(Spline, FitIsTheLeastSquaresControlPoints) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  for (const auto& [frames, spans] : {std::pair{401, 200}, std::pair{121, 30}, std::pair{3, 1}}) {
    const CubicBSpline sp(frames, spans);
    const int Z = sp.num_control_points();
    Eigen::MatrixXd C(3, Z), X(3, frames);
    for (int k = 0; k < C.size(); ++k) C.data()[k] = g(rng);
    for (int k = 0; k < X.size(); ++k) X.data()[k] = g(rng);
    const Eigen::MatrixXd S = sp.dense();
    const Eigen::MatrixXd ref = S.colPivHouseholderQr().solve(X.transpose()).transpose();
    const Eigen::MatrixXd fit = sp.fit(X);
    SCOPED_TRACE(std::to_string(frames) + " frames, " + std::to_string(spans) + " spans");
    EXPECT_LT((S * fit.transpose() - X.transpose()).norm(), (S * ref.transpose() - X.transpose()).norm() * (1 + 1e-9) + 1e-12);
    if (frames >= Z) {
      EXPECT_LT((fit - ref).cwiseAbs().maxCoeff(), 1e-9 * ref.cwiseAbs().maxCoeff());
      EXPECT_LT((sp.fit(sp.evaluate(C)) - C).cwiseAbs().maxCoeff(), 1e-10 * C.cwiseAbs().maxCoeff());
    }
  }
}

TEST(Spline, BasisIsAPartitionOfUnityAndClamped) {
  for (int frames : {9, 21, 401}) {
    const CubicBSpline s(frames, CubicBSpline::spans_for(frames, 4));
    const Eigen::MatrixXd S = s.dense();
    EXPECT_LT((S.rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-14);
    EXPECT_DOUBLE_EQ(S(0, 0), 1.0);
    EXPECT_DOUBLE_EQ(S(frames - 1, s.num_control_points() - 1), 1.0);
    // A straight line of control points gives a straight line of frames (linear precision).
    Eigen::MatrixXd C(1, s.num_control_points());
    for (int j = 0; j < C.cols(); ++j) C(0, j) = s.greville(j);
    const Eigen::MatrixXd X = s.evaluate(C);
    for (int i = 0; i < frames; ++i) EXPECT_NEAR(X(0, i), static_cast<double>(i) / (frames - 1), 1e-12);
  }
  EXPECT_THROW(CubicBSpline(5, 3), std::invalid_argument);  // fewer than 2 frames per span
}

}  // namespace
}  // namespace trajopt
