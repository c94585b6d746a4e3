// DeviceKkt against the CPU: on real problems (the shipped configs that need no ../shared, and a
// small fixed-base one for nc = 0 with a final state) at a perturbed iterate, the CPU's
// evaluation is uploaded and the device's K, rhs, gradient and damping are compared with
// assemble_kkt, then with redamp_kkt and reregularize_kkt, and finish_step on the CPU's KKT solution with
// split_kkt_solution and CpuBackend's StepInfo. Every tolerance is 1e-12 relative to the
// rounding scale of the quantity (stated where it is computed).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/dynamics/contact_spheres.hpp"
#include "core/linalg/block_cyclic_reduction.hpp"
#include "core/linalg/iterative_refinement.hpp"
#include "core/optim/cpu_backend.hpp"
#include "core/optim/kkt_assembly.hpp"
#include "core/optim/problem_builder.hpp"
#include "core/optim/problem_evaluation.hpp"
#include "gpu/device_info.hpp"
#include "gpu/optim/device_kkt.hpp"
#include "gpu/util/device_buffer.hpp"
#include "io/task_setup.hpp"
#include "io/urdf_reader.hpp"
#include "test_support.hpp"

namespace trajopt {
namespace {

constexpr double kTol = 1e-12;

using testing::own_configs;

// A problem and what it points at (kept alive and unmoved), at a perturbed iterate C.
struct Case {
  std::unique_ptr<TaskSetup> setup;  // configs
  RobotModel robot;                  // the fixed-base case
  Task task;
  TrajectoryProblem problem;
  Eigen::MatrixXd C;
};

void perturb(Case& c) {
  const TrajectoryProblem& p = c.problem;
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 0.02);
  c.C = p.C0;
  for (int j = 0; j < p.num_control_points(); ++j)
    if (!p.fixed[static_cast<size_t>(j)])
      for (int a = 0; a < p.n(); ++a) c.C(a, j) += g(rng);
}

// NAME, or NAME_galerkin: that task with the Galerkin form of the constraints.
std::unique_ptr<Case> config_case(std::string name) {
  auto c = std::make_unique<Case>();
  const std::string suffix = "_galerkin";
  const bool galerkin = name.size() > suffix.size() && name.ends_with(suffix);
  if (galerkin) name.resize(name.size() - suffix.size());
  c->setup = std::make_unique<TaskSetup>(load_task_setup(testing::source_dir() + "/configs/" + name + ".yaml"));
  if (galerkin) c->setup->task.solver.dynamics_constraint = ConstraintForm::Galerkin;
  c->problem = build_problem(c->setup->problem_inputs());
  perturb(*c);
  return c;
}

// The spider bolted to the world (no root wrench constraints), with a final pose: 51 frames,
// 19 control points (one padding point), the last two pinned too.
std::unique_ptr<Case> fixed_base_case() {
  auto c = std::make_unique<Case>();
  c->robot = load_robot(testing::source_dir() + "/robots/spider.urdf", BaseType::Fixed);
  Task& t = c->task;
  t.horizon.duration = 0.5;
  t.horizon.dt = 0.01;
  t.horizon.frames_per_span = 3;
  const auto add = [&](const std::string& type, double w) -> ObjectiveSpec& {
    ObjectiveSpec o;
    o.type = type;
    o.weight = w;
    t.objectives.push_back(o);
    return t.objectives.back();
  };
  add("torque", 1e-2);
  add("torque_limit", 1.0);
  add("nominal_pose", 0.5);
  add("smoothness", 1e-5);
  add("frame_target", 5.0).frame = "FL_foot";
  t.objectives.back().waypoints = {{0.25, {0.2, 0.15, 0.0}}};
  ProblemInputs in;
  in.task = &t;
  in.dynamics.robot = &c->robot;
  in.dynamics.dt = t.horizon.dt;
  const int n = c->robot.num_coords();
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < n; j += 3) {
    x0(j + 1) = -0.6;
    x0(j + 2) = 1.7;
  }
  in.x_initial = x0;
  Eigen::VectorXd xf = x0;
  xf(1) = -0.3;
  in.x_final = xf;
  c->problem = build_problem(in);
  perturb(*c);
  return c;
}

template <class V>
gpu::DeviceBuffer<double> upload(const V& v, size_t n) {
  gpu::DeviceBuffer<double> d(std::max<size_t>(n, 1));
  d.upload(v, n);
  return d;
}

std::vector<double> download(const double* device, size_t n) {
  std::vector<double> h(n);
  if (n) TRAJOPT_CUDA_CHECK(cudaMemcpy(h.data(), device, n * sizeof(double), cudaMemcpyDeviceToHost));
  return h;
}

// Worst errors of the device K against the CPU's, per sub-block of a control point pair (p, q):
//  dc-dc: relative to sqrt(max diag H_pp * max diag H_qq), the Cauchy-Schwarz bound of a Gram
//         block and so the scale of its rounding (0 for pinned points: exact there);
//  lambda-dc, dc-lambda: relative to the sub-block's own largest entry;
//  lambda-lambda: exact (-delta, -1 or 0).
struct KError {
  double h = 0.0, a = 0.0, lam = 0.0;
};

KError compare_k(const TrajectoryProblem& p, const KktSystem& cpu, const std::vector<double>& gpu) {
  const int n = p.n(), nc = p.nc(), b = p.point_block(), B = p.kkt_block(), D = p.kkt_blocks(), Z = p.num_control_points();
  EXPECT_EQ(gpu.size(), cpu.K.data_size());
  const auto diag_scale = [&](int point) {
    if (point >= Z || p.fixed[static_cast<size_t>(point)]) return 0.0;
    return cpu.damping.segment(static_cast<Eigen::Index>(point) * n, n).maxCoeff();
  };
  const auto rel = [](double diff, double scale) {
    return diff == 0.0 ? 0.0 : (scale > 0.0 ? diff / scale : std::numeric_limits<double>::infinity());
  };
  KError err;
  for (int blk = 0; blk < 2 * D - 1; ++blk) {
    const int row_block = blk < D ? blk : blk - D + 1, col_block = blk < D ? blk : blk - D;
    const Eigen::Map<const Eigen::MatrixXd> c(cpu.K.data() + static_cast<size_t>(blk) * B * B, B, B);
    const Eigen::Map<const Eigen::MatrixXd> g(gpu.data() + static_cast<size_t>(blk) * B * B, B, B);
    for (int ps = 0; ps < 4; ++ps)
      for (int qs = 0; qs < 4; ++qs) {
        const int pp = 4 * row_block + ps, qq = 4 * col_block + qs;
        const auto region = [&](int r0, int c0, int rows, int cols) {
          const auto cb = c.block(ps * b + r0, qs * b + c0, rows, cols);
          const auto gb = g.block(ps * b + r0, qs * b + c0, rows, cols);
          return std::pair<double, double>{(cb - gb).cwiseAbs().maxCoeff(), cb.cwiseAbs().maxCoeff()};
        };
        const auto [dh, hmax] = region(0, 0, n, n);
        (void)hmax;
        err.h = std::max(err.h, rel(dh, std::sqrt(diag_scale(pp) * diag_scale(qq))));
        if (nc == 0) continue;
        const auto [da1, amax1] = region(n, 0, nc, n);
        const auto [da2, amax2] = region(0, n, n, nc);
        err.a = std::max({err.a, rel(da1, amax1), rel(da2, amax2)});
        const auto [dl, lmax] = region(n, n, nc, nc);
        (void)lmax;
        err.lam = std::max(err.lam, rel(dl, 0.0));
      }
  }
  return err;
}

double max_abs(const Eigen::Ref<const Eigen::VectorXd>& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }

class DeviceKktTest : public ::testing::TestWithParam<std::string> {};

TEST_P(DeviceKktTest, MatchesCpuAssemblyRedampingAndStep) {
  std::string why;
  if (gpu::list_devices(&why).empty()) GTEST_SKIP() << "no CUDA device: " << why;
  const std::unique_ptr<Case> cs = GetParam() == "fixed_base_spider" ? fixed_base_case() : config_case(GetParam());
  const TrajectoryProblem& p = cs->problem;
  const int n = p.n(), nc = p.nc(), Z = p.num_control_points(), F = p.num_frames(), b = p.point_block();
  if (GetParam() == "fixed_base_spider") {
    ASSERT_EQ(nc, 0);
    ASSERT_TRUE(p.fixed.back());
  }
  const double gamma1 = 1e-3, gamma2 = 0.37, delta = 1e-8;

  // The CPU's evaluation, uploaded in the contract's layouts.
  ProblemEvaluation e;
  evaluate_problem(p, cs->C, e, true);
  const int m = e.m;
  auto r = upload(e.r.data(), static_cast<size_t>(e.r.size()));
  auto Jr = upload(e.Jr.data(), e.Jr.size());
  auto Dd = upload(e.dyn.D.data(), e.dyn.D.size());
  auto Cg = upload(e.Cg.data(), static_cast<size_t>(e.Cg.size()));

  KktSystem cpu;
  assemble_kkt(p, e, gamma1, delta, cpu);
  gpu::DeviceKkt dk(p);
  ASSERT_EQ(dk.blocks(), p.kkt_blocks());
  ASSERT_EQ(dk.block_size(), p.kkt_block());
  dk.assemble(r.data(), Jr.data(), m, Dd.data(), nc > 0 ? Cg.data() : nullptr, gamma1, delta);

  const auto nZ = static_cast<size_t>(n) * Z;
  const Eigen::VectorXd g_gpu = Eigen::Map<const Eigen::VectorXd>(download(dk.gradient(), nZ).data(), static_cast<Eigen::Index>(nZ));
  const Eigen::VectorXd d_gpu = Eigen::Map<const Eigen::VectorXd>(download(dk.damping(), nZ).data(), static_cast<Eigen::Index>(nZ));
  const auto rhs_size = static_cast<size_t>(cpu.rhs.size());
  const Eigen::VectorXd rhs_gpu = Eigen::Map<const Eigen::VectorXd>(download(dk.rhs(), rhs_size).data(), cpu.rhs.size());

  const KError k1 = compare_k(p, cpu, download(dk.K(), cpu.K.data_size()));
  // The gradient: relative to its largest entry. The damping: entry by entry (diagonals of Gram
  // matrices are sums of squares, without cancellation), pinned points exactly 0.
  const double g_err = (g_gpu - cpu.gradient).cwiseAbs().maxCoeff() / max_abs(cpu.gradient);
  double d_err = 0.0;
  for (Eigen::Index k = 0; k < d_gpu.size(); ++k) {
    const double c = cpu.damping(k), diff = std::abs(d_gpu(k) - c);
    d_err = std::max(d_err, diff == 0.0 ? 0.0 : diff / std::abs(c));
  }
  // rhs: -gradient on the free points (as the device's own gradient), -Cg on the multipliers and
  // 0 elsewhere, exactly.
  Eigen::VectorXd rhs_expected = Eigen::VectorXd::Zero(cpu.rhs.size());
  for (int j = 0; j < Z; ++j) {
    const Eigen::Index o = static_cast<Eigen::Index>(j) * b;
    if (!p.fixed[static_cast<size_t>(j)]) rhs_expected.segment(o, n) = -g_gpu.segment(static_cast<Eigen::Index>(j) * n, n);
    if (nc > 0) rhs_expected.segment(o + n, nc) = cpu.rhs.segment(o + n, nc);
  }
  std::cout << GetParam() << ": n " << n << ", nc " << nc << ", m " << m << ", F " << F << ", Z " << Z << ", blocks "
            << p.kkt_blocks() << " of " << p.kkt_block() << "; assembled: H " << k1.h << ", A " << k1.a << ", lambda "
            << k1.lam << ", gradient " << g_err << ", damping " << d_err << "\n";
  EXPECT_LE(k1.h, kTol);
  EXPECT_LE(k1.a, kTol);
  EXPECT_EQ(k1.lam, 0.0);
  EXPECT_LE(g_err, kTol);
  EXPECT_LE(d_err, kTol);
  EXPECT_EQ((rhs_gpu - rhs_expected).cwiseAbs().maxCoeff(), 0.0);

  // Re-damping, both sides.
  redamp_kkt(p, gamma1, gamma2, cpu);
  dk.redamp(gamma1, gamma2);
  const KError k2 = compare_k(p, cpu, download(dk.K(), cpu.K.data_size()));
  std::cout << GetParam() << ": redamped: H " << k2.h << ", A " << k2.a << ", lambda " << k2.lam << "\n";
  EXPECT_LE(k2.h, kTol);
  EXPECT_LE(k2.a, kTol);
  EXPECT_EQ(k2.lam, 0.0);

  // A new multiplier regularization, both sides (a re-solve at a new delta between two
  // evaluations), and back.
  for (const double d : {0.37 * delta, delta}) {
    reregularize_kkt(p, d, cpu);
    dk.reregularize(d);
    const KError k3 = compare_k(p, cpu, download(dk.K(), cpu.K.data_size()));
    std::cout << GetParam() << ": reregularized at " << d << ": H " << k3.h << ", A " << k3.a << ", lambda " << k3.lam << "\n";
    EXPECT_LE(k3.h, kTol);
    EXPECT_LE(k3.a, kTol);
    EXPECT_EQ(k3.lam, 0.0);
  }

  // The step: CpuBackend at gamma2 (it assembles afresh), and the same solve here for its solution.
  CpuBackend backend(p);
  backend.set_iterate(cs->C);
  backend.evaluate();
  const StepInfo info = backend.compute_step(gamma2, delta);
  ASSERT_TRUE(info.ok) << info.failure;
  KktSystem k_step;
  assemble_kkt(p, e, gamma2, delta, k_step);
  BcrOptions bo;
  bo.threads = p.threads;
  bo.min_rcond = 0.0;  // as CpuBackend
  BlockCyclicReduction bcr(bo);
  bcr.factorize(k_step.K);
  const Eigen::VectorXd sol = solve_refined(bcr, k_step.K, k_step.rhs).x;
  Eigen::MatrixXd dC_cpu, lambda_cpu;
  split_kkt_solution(p, sol, dC_cpu, lambda_cpu);

  TRAJOPT_CUDA_CHECK(cudaMemcpy(dk.rhs(), sol.data(), rhs_size * sizeof(double), cudaMemcpyHostToDevice));
  dk.finish_step(gamma2);
  EXPECT_TRUE(dk.solution_finite());
  const Eigen::MatrixXd dC_gpu = Eigen::Map<const Eigen::MatrixXd>(download(dk.dC(), nZ).data(), n, Z);
  EXPECT_EQ((dC_gpu - dC_cpu).cwiseAbs().maxCoeff(), 0.0);
  if (nc > 0) {
    const auto ncZ = static_cast<size_t>(nc) * Z;
    const Eigen::MatrixXd l_gpu = Eigen::Map<const Eigen::MatrixXd>(download(dk.lambda(), ncZ).data(), nc, Z);
    EXPECT_EQ((l_gpu - lambda_cpu).cwiseAbs().maxCoeff(), 0.0);
  } else {
    EXPECT_EQ(dk.lambda(), nullptr);
  }
  // This solve is CpuBackend's: its accepted full step is C + dC.
  backend.accept(1.0);
  EXPECT_LE((backend.iterate() - (cs->C + dC_gpu)).cwiseAbs().maxCoeff(), kTol * max_abs(Eigen::Map<const Eigen::VectorXd>(dC_cpu.data(), dC_cpu.size())));

  // Rounding scales of the summaries: b^T dc to |b|_inf |dc|_1; a row of (H + gamma D) dc to
  // sqrt(D_row) sum_col sqrt(D_col) |dc_col| + gamma D_row |dc_row| (Cauchy-Schwarz on H).
  const Eigen::Map<const Eigen::VectorXd> dc(dC_cpu.data(), dC_cpu.size());
  double col_sum = 0.0;
  for (Eigen::Index k = 0; k < dc.size(); ++k) col_sum += std::sqrt(k_step.damping(k)) * std::abs(dc(k));
  double stat_scale = 0.0, quad_scale = 0.0;
  for (Eigen::Index k = 0; k < dc.size(); ++k) {
    const double row = std::sqrt(k_step.damping(k)) * col_sum + gamma2 * k_step.damping(k) * std::abs(dc(k));
    stat_scale = std::max(stat_scale, row);
    quad_scale += std::abs(dc(k)) * row;
  }
  const double gd_scale = max_abs(k_step.gradient) * dc.cwiseAbs().sum();
  std::cout << GetParam() << ": step: b.dc " << dk.grad_dot_step() << " (cpu " << info.grad_dot_step << "), |dc| "
            << dk.step_inf() << " (" << info.step_inf << "), |lambda| " << dk.lambda_inf() << " (" << info.lambda_inf
            << "), stationarity " << dk.stationarity() << " (" << info.stationarity << "), model decrease "
            << dk.model_decrease() << " (" << info.model_decrease << ")\n";
  EXPECT_NEAR(dk.grad_dot_step(), info.grad_dot_step, kTol * gd_scale);
  EXPECT_NEAR(dk.step_inf(), info.step_inf, kTol * info.step_inf);
  EXPECT_NEAR(dk.lambda_inf(), info.lambda_inf, kTol * info.lambda_inf);
  EXPECT_NEAR(dk.stationarity(), info.stationarity, kTol * stat_scale);
  EXPECT_NEAR(dk.model_decrease(), info.model_decrease, kTol * (gd_scale + 0.5 * quad_scale));
  EXPECT_GT(info.step_inf, 0.0);

  // A non-finite solution is reported.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  TRAJOPT_CUDA_CHECK(cudaMemcpy(dk.rhs() + rhs_size - 1, &nan, sizeof(double), cudaMemcpyHostToDevice));
  dk.finish_step(gamma2);
  EXPECT_FALSE(dk.solution_finite());
}

std::vector<std::string> cases() {
  std::vector<std::string> out = own_configs();
  out.push_back("fixed_base_spider");
  out.push_back("spider_walk_galerkin");
  return out;
}

INSTANTIATE_TEST_SUITE_P(Problems, DeviceKktTest, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<std::string>& pi) { return pi.param; });

}  // namespace
}  // namespace trajopt
