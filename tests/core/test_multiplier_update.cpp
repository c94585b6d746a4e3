// The method of multipliers on the limit objectives (core/optim/multiplier_update.hpp): the
// residual offset shifts the residuals and the objective but not the Jacobians; the next offset
// is the shifted residual of augmented rows, rescaled to keep the multipliers when the weight
// changes; the worst excess and the weight raise where it stalls.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <random>
#include <string>

#include "core/optim/multiplier_update.hpp"
#include "core/optim/problem_builder.hpp"
#include "core/optim/problem_evaluation.hpp"
#include "io/task_setup.hpp"
#include "test_support.hpp"

namespace trajopt {
namespace {

// tests/data/all_terms.yaml (every objective type; FL_hip_roll starts 0.05 rad past its upper
// limit, RR_knee 0.02 rad past its lower one) with joint_limit and torque_limit augmented.
struct Case {
  TaskSetup setup;
  TrajectoryProblem problem;
  Eigen::MatrixXd C;
};

// On the heap: the problem points into the setup's robot model.
std::unique_ptr<Case> make_case() {
  auto cp = std::make_unique<Case>(
      Case{load_task_setup(testing::source_dir() + "/tests/data/all_terms.yaml"), {}, {}});
  Case& c = *cp;
  for (ObjectiveSpec& o : c.setup.task.objectives)
    if (o.type == "joint_limit" || o.type == "torque_limit") o.augmented = true;
  c.problem = build_problem(c.setup.problem_inputs());
  c.C = c.problem.C0;
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 0.02);
  for (int j = 0; j < c.problem.num_control_points(); ++j)
    if (!c.problem.fixed[static_cast<size_t>(j)])
      for (int a = 0; a < c.problem.n(); ++a) c.C(a, j) += g(rng);
  return cp;
}

// The rows [first, first + rows) of the term of objective type `type`.
std::pair<int, int> rows_of(const TrajectoryProblem& p, const Task& task, const std::string& type) {
  int row = 0;
  for (size_t t = 0; t < p.terms.size(); ++t) {
    if (task.objectives[static_cast<size_t>(p.term_objective[t])].type == type) return {row, p.terms[t]->rows()};
    row += p.terms[t]->rows();
  }
  return {-1, 0};
}

TEST(ResidualOffset, ShiftsTheResidualsAndTheObjectiveButNotTheJacobians) {
  const auto cp = make_case();
  Case& c = *cp;
  ASSERT_EQ(c.problem.term_objective.size(), c.problem.terms.size());
  ProblemEvaluation plain, shifted;
  evaluate_problem(c.problem, c.C, plain, true);
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd O(plain.m, c.problem.num_frames());
  for (Eigen::Index k = 0; k < O.size(); ++k) O.data()[k] = g(rng);
  O.leftCols(2).setZero();  // frames 0 and 1 have no residual
  c.problem.residual_offset = O;
  evaluate_problem(c.problem, c.C, shifted, true);
  EXPECT_LE((shifted.r - (plain.r + O)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(shifted.Jr, plain.Jr);
  EXPECT_NEAR(shifted.f, 0.5 * (plain.r + O).squaredNorm(), 1e-9 * shifted.f);
  double sum = 0.0;
  for (double v : shifted.term_values) sum += v;
  EXPECT_NEAR(sum, shifted.f, 1e-9 * shifted.f);
}

TEST(ResidualOffset, ABuildWithAnOffsetOfTheWrongShapeIsAnError) {
  const auto cp = make_case();
  Case& c = *cp;
  ProblemInputs in = c.setup.problem_inputs();
  in.residual_offset = Eigen::MatrixXd::Zero(3, 4);
  EXPECT_THROW(build_problem(in), std::invalid_argument);
}

// o' = (r + o) sqrt(w / w') on the rows of augmented objectives, zero on every other row.
TEST(MultiplierUpdate, NextOffsetIsTheShiftedResidualOfAugmentedRowsRescaled) {
  const auto cp = make_case();
  Case& c = *cp;
  const Task& task = c.setup.task;
  ProblemEvaluation e;
  evaluate_problem(c.problem, c.C, e, false);
  Task next = task;
  for (ObjectiveSpec& o : next.objectives)
    if (o.type == "joint_limit") o.weight *= 4.0;
  const Eigen::MatrixXd O = next_residual_offset(c.problem, e, next);
  const auto [jl, jl_rows] = rows_of(c.problem, task, "joint_limit");
  const auto [tl, tl_rows] = rows_of(c.problem, task, "torque_limit");
  ASSERT_GE(jl, 0);
  ASSERT_GE(tl, 0);
  EXPECT_GT(e.r.middleRows(jl, jl_rows).cwiseAbs().maxCoeff(), 0.0) << "the start is past two joint limits";
  EXPECT_LE((O.middleRows(jl, jl_rows) - 0.5 * e.r.middleRows(jl, jl_rows)).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(O.middleRows(tl, tl_rows), e.r.middleRows(tl, tl_rows));
  Eigen::MatrixXd rest = O;
  rest.middleRows(jl, jl_rows).setZero();
  rest.middleRows(tl, tl_rows).setZero();
  EXPECT_EQ(rest.cwiseAbs().maxCoeff(), 0.0) << "objectives that are not augmented get no offset";

  // The multiplier lambda = sqrt(w) o is kept across the weight change, and a solve that did not
  // move (the same iterate) starts the next round from r + o.
  c.problem.residual_offset = O;
  ProblemEvaluation shifted;
  evaluate_problem(c.problem, c.C, shifted, false);
  const Eigen::MatrixXd O2 = next_residual_offset(c.problem, shifted, task);
  EXPECT_LE((O2.middleRows(tl, tl_rows) - 2.0 * e.r.middleRows(tl, tl_rows)).cwiseAbs().maxCoeff(),
            1e-12 * (1.0 + e.r.middleRows(tl, tl_rows).cwiseAbs().maxCoeff()));
}

// The worst excess is the unshifted residual over sqrt(w), in the term's units (here radians: the
// start pose is 0.05 rad past FL_hip_roll's upper limit), and the offset does not change it.
// A round that restarts from an earlier solve keeps the multipliers that solve had: its own
// offset, rescaled to the new weights; none where it had none, zero on rows not augmented.
TEST(MultiplierUpdate, RescaledOffsetKeepsTheProblemsOwnMultipliers) {
  const auto cp = make_case();
  Case& c = *cp;
  const Task& task = c.setup.task;
  Task next = task;
  for (ObjectiveSpec& o : next.objectives)
    if (o.type == "joint_limit") o.weight *= 100.0;
  EXPECT_EQ(rescaled_residual_offset(c.problem, next).size(), 0) << "a problem without an offset has no multipliers";

  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd O(c.problem.residual_rows(), c.problem.num_frames());
  for (Eigen::Index k = 0; k < O.size(); ++k) O.data()[k] = g(rng);
  c.problem.residual_offset = O;
  const Eigen::MatrixXd R = rescaled_residual_offset(c.problem, next);
  const auto [jl, jl_rows] = rows_of(c.problem, task, "joint_limit");
  const auto [tl, tl_rows] = rows_of(c.problem, task, "torque_limit");
  ASSERT_GE(jl, 0);
  ASSERT_GE(tl, 0);
  EXPECT_LE((R.middleRows(jl, jl_rows) - 0.1 * O.middleRows(jl, jl_rows)).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(R.middleRows(tl, tl_rows), O.middleRows(tl, tl_rows));
  Eigen::MatrixXd rest = R;
  rest.middleRows(jl, jl_rows).setZero();
  rest.middleRows(tl, tl_rows).setZero();
  EXPECT_EQ(rest.cwiseAbs().maxCoeff(), 0.0) << "objectives that are not augmented get no offset";

  c.problem.residual_offset = Eigen::MatrixXd::Zero(3, 3);
  EXPECT_THROW((void)rescaled_residual_offset(c.problem, next), std::invalid_argument);
}

TEST(MultiplierUpdate, WorstExcessIsTheUnshiftedResidualInTheTermsUnits) {
  const auto cp = make_case();
  Case& c = *cp;
  const Task& task = c.setup.task;
  ProblemEvaluation e;
  evaluate_problem(c.problem, c.problem.C0, e, false);
  const std::vector<double> excess = augmented_excess(c.problem, e, task);
  ASSERT_EQ(excess.size(), task.objectives.size());
  for (size_t k = 0; k < excess.size(); ++k) {
    if (task.objectives[k].type == "joint_limit") {
      EXPECT_NEAR(excess[k], 0.05, 0.005) << "smoothed over 5 mrad";
    } else if (task.objectives[k].type == "torque_limit") {
      EXPECT_GE(excess[k], 0.0);
    } else {
      EXPECT_EQ(excess[k], -1.0) << task.objectives[k].type << " is not augmented";
    }
  }
  c.problem.residual_offset = Eigen::MatrixXd::Constant(e.m, c.problem.num_frames(), 3.0);
  ProblemEvaluation shifted;
  evaluate_problem(c.problem, c.problem.C0, shifted, false);
  const std::vector<double> again = augmented_excess(c.problem, shifted, task);
  for (size_t k = 0; k < excess.size(); ++k) EXPECT_NEAR(again[k], excess[k], 1e-12) << task.objectives[k].type;
}

TEST(MultiplierUpdate, RaisesTheWeightOnlyWhereTheExcessStalled) {
  Task task;
  for (const char* type : {"torque_limit", "joint_limit", "speed_limit", "torque"}) {
    ObjectiveSpec o;
    o.type = type;
    o.weight = 2.0;
    o.augmented = std::string(type) != "torque";
    task.objectives.push_back(o);
  }
  EXPECT_EQ(raise_stalled_weights(task, {1.0, 1.0, 1.0, -1.0}, {}), 0) << "the first round has nothing to compare";
  // torque_limit fell fourfold (kept), joint_limit by half (raised), speed_limit grew (raised).
  EXPECT_EQ(raise_stalled_weights(task, {0.25, 0.5, 2.0, -1.0}, {1.0, 1.0, 1.0, -1.0}), 2);
  EXPECT_EQ(task.objectives[0].weight, 2.0);
  EXPECT_EQ(task.objectives[1].weight, 2.0 * kWeightRaise);
  EXPECT_EQ(task.objectives[2].weight, 2.0 * kWeightRaise);
  EXPECT_EQ(task.objectives[3].weight, 2.0);
  EXPECT_EQ(augmented_rounds(task), task.solver.augmented_rounds);
  for (ObjectiveSpec& o : task.objectives) o.augmented = false;
  EXPECT_EQ(augmented_rounds(task), 0) << "no augmented objective: no rounds";
  EXPECT_TRUE(augmentable("speed_limit"));
  EXPECT_TRUE(augmentable("slip_limit"));
  EXPECT_FALSE(augmentable("contact_slip"));
}

}  // namespace
}  // namespace trajopt
