// The device evaluation (gpu/optim/device_evaluation.hpp) against the CPU's evaluate_problem on
// real problems: every shipped config (those needing ../shared only when it is present) and two
// test tasks (tests/data/all_terms.yaml, fixed_base_terms.yaml) that between them use every term
// type, floating and fixed base; and contact_slip on curved ground at a continuation stage's
// contact smoothing. The control points are perturbed randomly, the CPU evaluates
// kinematics, dynamics and residuals; the device gets C, the CPU kinematics and dynamics, and
// must reproduce X, r, Jr, Cg, f, c_inf, c_l1 and the per-term values to 1e-12 relative.
// Without a GPU the device test skips; the host test runs the ported term code of
// gpu/optim/device_terms.cuh (compiled as plain C++, one thread per frame) against the same
// CPU results, so the port is checked on every machine; contact_slip's device Jacobian is also
// checked against central differences of its device values there.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/kinematics/forward_kinematics.hpp"
#include "core/optim/problem_builder.hpp"
#include "core/optim/problem_evaluation.hpp"
#include "gpu/device_info.hpp"
#include "gpu/model/device_model.hpp"
#include "gpu/optim/device_evaluation.hpp"
#include "gpu/optim/device_term_table.hpp"
#include "gpu/util/device_buffer.hpp"
#include "io/task_setup.hpp"
#include "test_support.hpp"

namespace trajopt {
namespace {

static_assert(sizeof(Eigen::Matrix3d) == 9 * sizeof(double) && sizeof(Eigen::Vector3d) == 3 * sizeof(double),
              "the batches' std::vector<Matrix3d / Vector3d> must be plain arrays of doubles");

constexpr double kTol = 1e-12;

struct Case {
  std::string name;
  std::unique_ptr<TaskSetup> setup;  // the problem's robot points into it
  TrajectoryProblem problem;
  Eigen::MatrixXd C;                 // the perturbed control points
  ProblemEvaluation cpu;             // the CPU evaluation at C, with derivatives
};

bool needs_shared(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str().find("shared/robots") != std::string::npos;
}

// edit changes the task before the problem is built; smoothing_scale multiplies the problem's
// contact smoothing afterwards, as a continuation stage sets it (solve_with_continuation).
std::unique_ptr<Case> make_case(const std::string& path, const std::vector<std::string>& overrides = {},
                                const std::function<void(TaskSetup&)>& edit = {}, double smoothing_scale = 1.0) {
  auto c = std::make_unique<Case>();
  c->name = std::filesystem::path(path).stem().string();
  c->setup = std::make_unique<TaskSetup>(load_task_setup(path, overrides));
  TaskSetup& s = *c->setup;
  if (edit) edit(s);
  if (c->name == "all_terms") {
    // What the task format cannot say: a heading that turns (the term supports it), and one
    // joint without an effort limit (torque_limit then leaves it alone).
    for (ObjectiveSpec& o : s.task.objectives)
      if (o.type == "heading") {
        o.has_yaw_rate = true;
        o.yaw_rate = 0.2;
      }
    s.model.limits[static_cast<size_t>(s.model.num_root() + 1)].effort = 0.0;
  }
  c->problem = build_problem(s.problem_inputs());
  c->problem.dynamics.contact.smoothing *= smoothing_scale;
  const TrajectoryProblem& p = c->problem;
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 0.02);
  c->C = p.C0;
  for (int j = 0; j < p.num_control_points(); ++j)
    if (!p.fixed[static_cast<size_t>(j)])
      for (int a = 0; a < p.n(); ++a) c->C(a, j) += g(rng);
  evaluate_problem(p, c->C, c->cpu, true);
  return c;
}

// Built once for both tests (the CPU evaluations dominate the run time).
const std::vector<std::unique_ptr<Case>>& cases() {
  static const std::vector<std::unique_ptr<Case>> all = [] {
    std::vector<std::string> files;
    for (const auto& f : std::filesystem::directory_iterator(testing::source_dir() + "/configs"))
      if (f.path().extension() == ".yaml") files.push_back(f.path().string());
    std::sort(files.begin(), files.end());
    files.push_back(testing::source_dir() + "/tests/data/all_terms.yaml");
    files.push_back(testing::source_dir() + "/tests/data/fixed_base_terms.yaml");
    std::vector<std::unique_ptr<Case>> out;
    for (const std::string& f : files) {
      if (needs_shared(f) && !testing::have_shared()) {
        std::cout << "[ note ] " << f << " needs ../shared, which is absent: not used\n";
        continue;
      }
      out.push_back(make_case(f));
    }
    return out;
  }();
  return all;
}

// max |a - b| / max |b| over count entries taken by index (0 when both are all zero).
template <class A, class B>
double rel_diff(size_t count, A a, B b) {
  double d = 0.0, scale = 0.0;
  for (size_t k = 0; k < count; ++k) {
    d = std::max(d, std::abs(a(k) - b(k)));
    scale = std::max(scale, std::abs(b(k)));
  }
  return d == 0.0 ? 0.0 : d / scale;
}

double rel_scalar(double a, double b) { return a == b ? 0.0 : std::abs(a - b) / std::abs(b); }

// r (m x F) and Jr (F m 3n) against the CPU's, term by term (each term's rows over all frames
// scaled by that term's largest entry).
void expect_residuals_match(const Case& c, const std::vector<double>& r, const std::vector<double>* Jr,
                            const std::string& what) {
  const TrajectoryProblem& p = c.problem;
  const ProblemEvaluation& e = c.cpu;
  const int m = e.m, F = p.num_frames(), n = p.n();
  int row0 = 0;
  for (const auto& term : p.terms) {
    const int rows = term->rows();
    const size_t cells = static_cast<size_t>(rows) * F;
    const auto at = [&](size_t k) { return static_cast<size_t>(k / rows) * m + row0 + k % rows; };
    EXPECT_LE(rel_diff(cells, [&](size_t k) { return r[at(k)]; }, [&](size_t k) { return e.r.data()[at(k)]; }), kTol)
        << what << ": " << c.name << ", r of " << term->name();
    if (Jr) {
      // Entry k: frame, column, row within the term.
      const size_t per_frame = static_cast<size_t>(rows) * 3 * n;
      const auto jat = [&](size_t k) {
        const size_t i = k / per_frame, rest = k % per_frame;
        return i * static_cast<size_t>(m) * 3 * n + (rest / rows) * m + row0 + rest % rows;
      };
      EXPECT_LE(rel_diff(per_frame * F, [&](size_t k) { return (*Jr)[jat(k)]; },
                         [&](size_t k) { return e.Jr[jat(k)]; }),
                kTol)
          << what << ": " << c.name << ", Jr of " << term->name();
    }
    row0 += rows;
  }
}

void expect_term_values_match(const Case& c, const std::vector<double>& tv, const std::string& what) {
  ASSERT_EQ(tv.size(), c.cpu.term_values.size()) << what << ": " << c.name;
  for (size_t t = 0; t < tv.size(); ++t)
    EXPECT_LE(rel_scalar(tv[t], c.cpu.term_values[t]), kTol) << what << ": " << c.name << ", value of " << c.problem.terms[t]->name();
}

// The dynamics model packed into host memory, as DeviceEvaluation uploads it for the terms that
// read it (FrameData::model: contact_slip).
struct HostModel {
  gpu::PackedModel packed;
  gpu::DeviceModelView view;
  explicit HostModel(const DynamicsModel& dm)
      : packed(gpu::pack_model(dm)),
        view(packed.view(packed.ints.data(), packed.doubles.data(), packed.stairs.data(), packed.boxes.data(),
                         packed.maps.data())) {}
};

// FrameData over the CPU's batches X, kin, dyn (host memory), with the model and the problem's
// current contact smoothing, as DeviceEvaluation::evaluate fills it.
gpu::FrameData host_frame(const gpu::TermTable& table, const TrajectoryProblem& p, const HostModel& model,
                          const Eigen::MatrixXd& X, const KinematicsBatch& kin, const DynamicsBatch& dyn) {
  gpu::FrameData fd = gpu::host_frame_data(table);
  fd.X = X.data();
  fd.R = kin.R.data()->data();
  fd.t = kin.t.data()->data();
  fd.a = kin.a.data()->data();
  fd.v = kin.v.data()->data();
  fd.FD = dyn.FD.data();
  fd.D = dyn.D.data();
  fd.model = &model.view;
  fd.contact_smoothing = p.dynamics.contact.smoothing;
  fd.contact_stiffness = p.dynamics.contact.stiffness;
  return fd;
}

// The kernel's phases for frame i, one thread: r_i (m) and, when Ji is given, its m x 3n Jacobian.
void host_frame_terms(const gpu::TermTable& table, gpu::FrameData fd, int i, std::vector<double>& scratch, double* ri,
                      double* Ji) {
  fd.i = i;
  scratch.assign(static_cast<size_t>(table.scratch), 0.0);
  gpu::frame_prework(fd, table.terms.data(), table.tasks.data(), static_cast<int>(table.tasks.size() / 2), scratch.data(),
                     0, 1);
  gpu::frame_values(fd, table.terms.data(), table.row_term.data(), table.m, scratch.data(), ri, 0, 1);
  if (Ji) gpu::frame_jacobian(fd, table.terms.data(), table.row_term.data(), table.m, scratch.data(), Ji, 0, 1);
}

// Every frame of a case on the host: r (m x F), Jr (F m 3n) and the per-term values. The model is
// packed from packed_from when given (the problem's dynamics as DeviceEvaluation uploaded them at
// construction, before the continuation changed the contact parameters), else from the problem's.
void host_run(const Case& c, std::vector<double>& r, std::vector<double>& Jr, std::vector<double>& tv,
              const DynamicsModel* packed_from = nullptr) {
  const TrajectoryProblem& p = c.problem;
  const ProblemEvaluation& e = c.cpu;
  const int n = p.n(), F = p.num_frames(), m = e.m;
  const gpu::TermTable table = gpu::build_term_table(p);
  ASSERT_EQ(table.m, m);
  const HostModel model(packed_from ? *packed_from : p.dynamics);
  const gpu::FrameData fd = host_frame(table, p, model, e.X, e.kin, e.dyn);
  const size_t jsize = static_cast<size_t>(m) * 3 * n;
  r.assign(static_cast<size_t>(m) * F, 0.0);
  Jr.assign(jsize * F, 0.0);
  tv.assign(p.terms.size(), 0.0);
  std::vector<double> scratch;
  for (int i = 2; i < F; ++i) {
    double* ri = r.data() + static_cast<size_t>(i) * m;
    host_frame_terms(table, fd, i, scratch, ri, Jr.data() + i * jsize);
    for (size_t t = 0; t < table.terms.size(); ++t) {
      double s = 0.0;
      for (int k = 0; k < table.terms[t].rows; ++k) s += ri[table.terms[t].row0 + k] * ri[table.terms[t].row0 + k];
      tv[t] += 0.5 * s;
    }
  }
}

// contact_slip on curved ground (the quadruped of the locomotion suite on rough_2cm's height map,
// where the normal and its derivative vary with the point), at ten times the task's contact
// smoothing, as an early continuation stage leaves it in problem.dynamics.contact: the term table
// takes the term, the device term follows that smoothing (FrameData::contact_smoothing, not the
// packed model's, which holds the task's) and agrees with the CPU term (and every other term with
// theirs) to 1e-12; and its Jacobian matches central differences of its own values at frames 2,
// 10 and F-1 (x_i, x_{i-1} and x_{i-2} perturbed, the kinematics redone).
TEST(DeviceTermsOnHost, ContactSlipMatchesTheCpuTermAndCentralDifferences) {
  const auto c = make_case(
      testing::source_dir() + "/configs/suite/quadruped_rough.yaml", {"horizon.duration=0.6"},
      [](TaskSetup& s) {
        ObjectiveSpec slip;
        slip.type = "contact_slip";
        slip.weight = 1e3;
        s.task.objectives.push_back(slip);
      },
      10.0);
  const TrajectoryProblem& p = c->problem;
  const ProblemEvaluation& e = c->cpu;
  const int n = p.n(), F = p.num_frames(), m = e.m;
  ASSERT_FALSE(p.dynamics.terrain.height_maps.empty());
  int row0 = 0, rows = 0;
  for (const auto& t : p.terms) {
    if (t->spec().type == TermType::ContactSlip) rows = t->rows();
    if (!rows) row0 += t->rows();
  }
  ASSERT_EQ(rows, 3 * static_cast<int>(p.dynamics.contacts.size()));

  DynamicsModel at_build = p.dynamics;  // the model as packed before the continuation's change
  at_build.contact.smoothing /= 10.0;
  std::vector<double> r, Jr, tv;
  host_run(*c, r, Jr, tv, &at_build);
  if (HasFatalFailure()) return;
  expect_residuals_match(*c, r, &Jr, "host");
  expect_term_values_match(*c, tv, "host");
  // The slip is not zero everywhere (or the comparison above proves little): the perturbed feet move.
  double slip = 0.0;
  for (int i = 2; i < F; ++i)
    for (int k = 0; k < rows; ++k) slip = std::max(slip, std::abs(r[static_cast<size_t>(i) * m + row0 + k]));
  EXPECT_GT(slip, 1.0);

  const gpu::TermTable table = gpu::build_term_table(p);
  const HostModel model(at_build);
  std::vector<double> scratch, rp(static_cast<size_t>(m)), rm(static_cast<size_t>(m));
  const auto values_at = [&](const Eigen::MatrixXd& X, int i, std::vector<double>& out) {
    KinematicsBatch kin;
    forward_kinematics(*p.dynamics.robot, X, kin, 1);
    host_frame_terms(table, host_frame(table, p, model, X, kin, e.dyn), i, scratch, out.data(), nullptr);
  };
  const double h = 1e-6;
  const size_t jsize = static_cast<size_t>(m) * 3 * n;
  for (int i : {2, 10, F - 1}) {
    const double* Ji = Jr.data() + i * jsize;
    double worst = 0.0, scale = 1.0;
    for (int s = 0; s < 3; ++s)
      for (int l = 0; l < n; ++l) {
        Eigen::MatrixXd Xp = e.X, Xm = e.X;
        Xp(l, i - s) += h;
        Xm(l, i - s) -= h;
        values_at(Xp, i, rp);
        values_at(Xm, i, rm);
        const int col = s * n + l;
        for (int k = row0; k < row0 + rows; ++k) {
          const double fd = (rp[static_cast<size_t>(k)] - rm[static_cast<size_t>(k)]) / (2 * h);
          worst = std::max(worst, std::abs(Ji[static_cast<size_t>(col) * m + k] - fd));
          scale = std::max(scale, std::abs(fd));
        }
      }
    EXPECT_LT(worst / scale, 1e-6) << "contact_slip at frame " << i;
  }
}

TEST(DeviceTermsOnHost, PortedTermsMatchTheCpuTermsOnEveryTask) {
  std::set<TermType> seen;
  bool fixed_base = false;
  for (const auto& cp : cases()) {
    const Case& c = *cp;
    const TrajectoryProblem& p = c.problem;
    for (const auto& t : p.terms) seen.insert(t->spec().type);
    fixed_base = fixed_base || p.nc() == 0;
    std::vector<double> r, Jr, tv;
    host_run(c, r, Jr, tv);
    if (HasFatalFailure()) return;
    expect_residuals_match(c, r, &Jr, "host");
    expect_term_values_match(c, tv, "host");
  }
  // The tasks above must exercise every term type and a fixed base, or this test proves less.
  EXPECT_EQ(seen.size(), static_cast<size_t>(TermType::SlipLimit) + 1) << "every TermType, SlipLimit the last";
  EXPECT_TRUE(fixed_base);
}

// The device evaluation of c.C, given the CPU's kinematics and dynamics, against the CPU's.
void expect_device_matches(const Case& c, gpu::DeviceEvaluation& de) {
  const TrajectoryProblem& p = c.problem;
  const ProblemEvaluation& e = c.cpu;
  const int n = p.n(), F = p.num_frames(), Z = p.num_control_points(), nc = p.nc(), m = e.m;
  ASSERT_EQ(de.m(), m);

  gpu::DeviceBuffer<double> C;
  C.upload(c.C.data(), static_cast<size_t>(c.C.size()));
  const double* dX = de.spline(C.data());
  std::vector<double> X(static_cast<size_t>(n) * F);
  TRAJOPT_CUDA_CHECK(cudaMemcpy(X.data(), dX, X.size() * sizeof(double), cudaMemcpyDeviceToHost));
  EXPECT_LE(rel_diff(X.size(), [&](size_t k) { return X[k]; }, [&](size_t k) { return e.X.data()[k]; }), kTol)
      << c.name << ": X";

  // The CPU's kinematics and dynamics of X, as G1a's device stages would leave them.
  gpu::DeviceBuffer<double> R, t, a, v, FD, D, force, pen, pos;
  R.upload(e.kin.R.data()->data(), 9 * e.kin.R.size());
  t.upload(e.kin.t.data()->data(), 3 * e.kin.t.size());
  a.upload(e.kin.a.data()->data(), 3 * e.kin.a.size());
  v.upload(e.kin.v.data()->data(), 3 * e.kin.v.size());
  FD.upload(e.dyn.FD.data(), static_cast<size_t>(e.dyn.FD.size()));
  D.upload(e.dyn.D.data(), e.dyn.D.size());
  if (!e.dyn.force.empty()) force.upload(e.dyn.force.data()->data(), 3 * e.dyn.force.size());
  pen.upload(e.dyn.penetration.data(), e.dyn.penetration.size());
  if (!e.dyn.position.empty()) pos.upload(e.dyn.position.data()->data(), 3 * e.dyn.position.size());
  const gpu::DeviceKinematicsView kin{R.data(), t.data(), a.data(), v.data()};
  const gpu::DeviceDynamicsView dyn{FD.data(), D.data(), force.data(), pen.data(), pos.data()};

  for (const bool derivatives : {true, false}) {
    const std::string what = derivatives ? "device" : "device (no derivatives)";
    de.evaluate(kin, dyn, derivatives);
    std::vector<double> r(static_cast<size_t>(m) * F), Jr;
    TRAJOPT_CUDA_CHECK(cudaMemcpy(r.data(), de.r(), r.size() * sizeof(double), cudaMemcpyDeviceToHost));
    if (derivatives) {
      Jr.resize(static_cast<size_t>(F) * m * 3 * n);
      TRAJOPT_CUDA_CHECK(cudaMemcpy(Jr.data(), de.Jr(), Jr.size() * sizeof(double), cudaMemcpyDeviceToHost));
    }
    expect_residuals_match(c, r, derivatives ? &Jr : nullptr, what);
    expect_term_values_match(c, de.term_values(), what);
    EXPECT_LE(rel_scalar(de.f(), e.f), kTol) << what << ": " << c.name << ": f";
    EXPECT_LE(rel_scalar(de.c_inf(), e.c_inf), kTol) << what << ": " << c.name << ": c_inf";
    EXPECT_LE(rel_scalar(de.c_l1(), e.c_l1), kTol) << what << ": " << c.name << ": c_l1";
    std::vector<double> Cg(static_cast<size_t>(nc) * Z);
    if (!Cg.empty())
      TRAJOPT_CUDA_CHECK(cudaMemcpy(Cg.data(), de.Cg(), Cg.size() * sizeof(double), cudaMemcpyDeviceToHost));
    EXPECT_LE(rel_diff(Cg.size(), [&](size_t k) { return Cg[k]; }, [&](size_t k) { return e.Cg.data()[k]; }), kTol)
        << what << ": " << c.name << ": Cg";
  }
}

TEST(DeviceEvaluation, MatchesTheCpuEvaluationOnEveryTask) {
  std::string why;
  if (gpu::list_devices(&why).empty()) GTEST_SKIP() << "no CUDA device: " << why;
  for (const auto& cp : cases()) {
    gpu::DeviceEvaluation de(cp->problem);
    expect_device_matches(*cp, de);
  }
}

// The continuation changes problem.dynamics.contact after the backend (and its DeviceEvaluation)
// was built: contact_slip on the device reads the smoothing at each evaluate, as the CPU term
// does. Built at the task's smoothing, evaluated after the problem's was scaled by 10, the device
// matches the CPU at the scaled smoothing.
TEST(DeviceEvaluation, ContactSlipFollowsTheProblemsContactSmoothing) {
  std::string why;
  if (gpu::list_devices(&why).empty()) GTEST_SKIP() << "no CUDA device: " << why;
  const auto c = make_case(testing::source_dir() + "/configs/suite/quadruped_rough.yaml", {"horizon.duration=0.6"},
                           [](TaskSetup& s) {
                             ObjectiveSpec slip;
                             slip.type = "contact_slip";
                             slip.weight = 1e3;
                             s.task.objectives.push_back(slip);
                           });
  gpu::DeviceEvaluation de(c->problem);
  c->problem.dynamics.contact.smoothing *= 10.0;
  evaluate_problem(c->problem, c->C, c->cpu, true);
  expect_device_matches(*c, de);
}

// The residual offset of augmented objectives (core/optim/multiplier_update.hpp) shifts the
// device's residuals and term values as the CPU's, and leaves the Jacobians alone.
TEST(DeviceEvaluation, ResidualOffsetShiftsTheResidualsAsOnTheCpu) {
  std::string why;
  if (gpu::list_devices(&why).empty()) GTEST_SKIP() << "no CUDA device: " << why;
  const auto c = make_case(testing::source_dir() + "/tests/data/all_terms.yaml");
  const int m = c->cpu.m, F = c->problem.num_frames();
  std::mt19937 rng(13);
  std::normal_distribution<double> g(0.0, 1.0);
  c->problem.residual_offset.resize(m, F);
  for (Eigen::Index k = 0; k < c->problem.residual_offset.size(); ++k) c->problem.residual_offset.data()[k] = g(rng);
  c->problem.residual_offset.leftCols(2).setZero();  // frames 0 and 1 have no residual
  evaluate_problem(c->problem, c->C, c->cpu, true);
  gpu::DeviceEvaluation de(c->problem);
  expect_device_matches(*c, de);
}

TEST(DeviceEvaluation, EvaluateBeforeSplineIsAnError) {
  std::string why;
  if (gpu::list_devices(&why).empty()) GTEST_SKIP() << "no CUDA device: " << why;
  const Case& c = *cases().back();
  gpu::DeviceEvaluation de(c.problem);
  const gpu::DeviceKinematicsView kin{nullptr, nullptr, nullptr, nullptr};
  const gpu::DeviceDynamicsView dyn{nullptr, nullptr, nullptr, nullptr, nullptr};
  EXPECT_THROW(de.evaluate(kin, dyn, true), std::logic_error);
}

}  // namespace
}  // namespace trajopt
