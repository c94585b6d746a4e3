// The solve sequence (core/optim/solve_sequence.hpp): one backend per solve, the weights of the
// schedule then multiplier rounds, each solve starting where the last ended, the history and
// iterations of every solve in the result, the kept solve the feasible one whose limits are met
// best, and a stop that ends the sequence at once.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <memory>
#include <vector>

#include "core/optim/cpu_backend.hpp"
#include "core/optim/multiplier_update.hpp"
#include "core/optim/solve_sequence.hpp"
#include "io/task_setup.hpp"
#include "test_support.hpp"

namespace trajopt {
namespace {

// tests/data/all_terms.yaml with joint_limit scheduled 10 -> 100 and augmented (its start is past
// two joint limits), two multiplier rounds, short solves on one thread.
TaskSetup make_setup(int rounds) {
  TaskSetup setup = load_task_setup(testing::source_dir() + "/tests/data/all_terms.yaml");
  for (ObjectiveSpec& o : setup.task.objectives)
    if (o.type == "joint_limit") {
      o.schedule = {10.0, 100.0};
      o.augmented = true;
    }
  setup.task.solver.augmented_rounds = rounds;
  setup.task.solver.max_iterations = 12;
  setup.task.solver.threads = 1;
  return setup;
}

SqpOptions options(const TaskSetup& setup) {
  SqpOptions so;
  so.max_iterations = setup.task.solver.max_iterations;
  so.tol_constraint = setup.task.solver.tol_constraint;
  return so;
}

// Every backend the sequence makes, with the control points it starts from; the current one's.
struct Recorder {
  std::vector<Eigen::MatrixXd> start_points;
  std::vector<std::vector<char>> fixed;
  const TrajectoryProblem* problem = nullptr;
  const SolverBackend* backend = nullptr;
  BackendFactory factory() {
    return [this](const TrajectoryProblem& p) {
      auto b = std::make_unique<CpuBackend>(p);
      start_points.push_back(p.C0);
      fixed.push_back(p.fixed);
      problem = &p;
      backend = b.get();
      return b;
    };
  }
  [[nodiscard]] Eigen::MatrixXd points() const { return backend->iterate(); }
};

TEST(SolveSequence, RunsTheScheduleThenTheRoundsEachFromTheLastSolvesFrames) {
  TaskSetup setup = make_setup(2);
  Recorder rec;
  std::vector<Eigen::MatrixXd> end_points;
  SolveSequenceEvents ev;
  int started = 0, ended = 0;
  ev.on_solve_start = [&](const SolveSummary& s, int solves, int weight_solves) {
    EXPECT_EQ(s.index, started++);
    EXPECT_EQ(solves, 4);
    EXPECT_EQ(weight_solves, 2);
  };
  ev.on_solve_end = [&](const SolveSummary&) {
    ++ended;
    end_points.push_back(rec.points());
  };
  ContinuationOptions co;
  co.stages = 2;
  int stages_seen = 0;
  ev.on_stage = [&](int, int stages, const ContactParams&) {
    ++stages_seen;
    EXPECT_EQ(stages, started == 1 ? 2 : 1);  // the continuation runs in the first solve only
  };
  const SolveSequenceResult r = solve_sequence(setup.task, setup.problem_inputs(), rec.factory(), options(setup), co, {}, ev);

  ASSERT_EQ(r.weight_solves, 2);
  ASSERT_EQ(r.solves.size(), static_cast<size_t>(ended));
  ASSERT_GE(r.solves.size(), 2u);
  EXPECT_EQ(rec.start_points.size(), r.solves.size());
  EXPECT_EQ(stages_seen, 2 + static_cast<int>(r.solves.size()) - 1);
  // The schedule's weights, then rounds at (or, where the excess stalls, above) the last weight.
  EXPECT_FALSE(r.solves[0].round);
  EXPECT_FALSE(r.solves[0].multipliers);
  EXPECT_DOUBLE_EQ(r.solves[0].weights.at(0).value, 10.0);
  EXPECT_DOUBLE_EQ(r.solves[1].weights.at(0).value, 100.0);
  for (size_t k = 2; k < r.solves.size(); ++k) {
    EXPECT_TRUE(r.solves[k].round);
    EXPECT_TRUE(r.solves[k].multipliers);
    EXPECT_GE(r.solves[k].weights.at(0).value, 100.0);
  }
  int iterations = 0;
  for (const SolveSummary& s : r.solves) {
    iterations += s.iterations;
    ASSERT_EQ(s.excess.size(), 1u);  // joint_limit, the one augmented objective
    EXPECT_EQ(s.excess[0].type, "joint_limit");
    EXPECT_GE(s.excess[0].value, 0.0);
  }
  EXPECT_EQ(r.result.iterations, iterations);
  EXPECT_EQ(static_cast<int>(r.result.history.size()), iterations);

  // Each solve after the first starts from the control points the one before ended with (the
  // warm start's least-squares fit of the same spline reproduces them), but for the pinned
  // boundary ones: those hold the task's start again (the continuation lifts them anew).
  ASSERT_TRUE(r.backend != nullptr && r.problem != nullptr);
  for (size_t k = 1; k < rec.start_points.size(); ++k) {
    double carried = 0.0, moved = 0.0;
    for (Eigen::Index j = 0; j < rec.start_points[k].cols(); ++j)
      if (!rec.fixed[k][static_cast<size_t>(j)]) {
        carried = std::max(carried, (rec.start_points[k].col(j) - end_points[k - 1].col(j)).cwiseAbs().maxCoeff());
        moved = std::max(moved, (rec.start_points[k].col(j) - rec.start_points[0].col(j)).cwiseAbs().maxCoeff());
      }
    EXPECT_LT(carried, 1e-8) << "solve " << k + 1;
    EXPECT_GT(moved, 1e-6) << "solve " << k + 1 << " started cold";
  }

  // The kept solve: a candidate (the schedule's last or a round), feasible where any is, with the
  // lowest excess score among the feasible candidates; its frames are the answer.
  const int kept = r.kept_solve;
  ASSERT_GE(kept, 1);
  ASSERT_LT(kept, static_cast<int>(r.solves.size()));
  const double tol = setup.task.solver.tol_constraint * r.problem->body_weight();
  const std::vector<double> reference{r.solves[1].excess[0].value};
  bool any_feasible = false;
  for (size_t k = 1; k < r.solves.size(); ++k) any_feasible = any_feasible || r.solves[k].constraint_inf <= tol;
  if (any_feasible) {
    EXPECT_LE(r.solves[static_cast<size_t>(kept)].constraint_inf, tol);
    const double kept_score = excess_score({r.solves[static_cast<size_t>(kept)].excess[0].value}, reference);
    for (size_t k = 1; k < r.solves.size(); ++k)
      if (r.solves[k].constraint_inf <= tol) {
        EXPECT_LE(kept_score, excess_score({r.solves[k].excess[0].value}, reference));
      }
  }
  EXPECT_NEAR(2.0 * r.result.f, r.solves[static_cast<size_t>(kept)].objective, 1e-9 * (1.0 + 2.0 * r.result.f));
  double terms = 0.0;
  for (const auto& t : r.terms) terms += t.second;
  EXPECT_NEAR(terms, r.result.f, 1e-6 * (1.0 + r.result.f));
  // The task is left at the last solve's weights.
  for (const ObjectiveSpec& o : setup.task.objectives)
    if (o.type == "joint_limit") {
      EXPECT_DOUBLE_EQ(o.weight, r.solves.back().weights.at(0).value);
    }
}

TEST(SolveSequence, WithoutScheduleOrRoundsIsOneSolve) {
  TaskSetup setup = make_setup(0);
  for (ObjectiveSpec& o : setup.task.objectives) {
    o.schedule.clear();
    o.augmented = false;
  }
  Recorder rec;
  const SolveSequenceResult r = solve_sequence(setup.task, setup.problem_inputs(), rec.factory(), options(setup), {1, 1.0});
  ASSERT_EQ(r.solves.size(), 1u);
  EXPECT_EQ(rec.start_points.size(), 1u);
  EXPECT_EQ(r.kept_solve, 0);
  EXPECT_TRUE(r.solves[0].weights.empty());
  EXPECT_TRUE(r.solves[0].excess.empty());
  EXPECT_TRUE(r.X.isApprox(r.problem->spline.evaluate(r.backend->iterate())));
}

TEST(SolveSequence, AStopEndsItAfterTheSolveItInterrupts) {
  TaskSetup setup = make_setup(2);
  std::atomic<bool> stop{false};
  SqpCallbacks cb;
  cb.stop = &stop;
  cb.on_iteration = [&](const IterationRecord& it) {
    if (it.iteration >= 3) stop.store(true);
  };
  Recorder rec;
  const SolveSequenceResult r = solve_sequence(setup.task, setup.problem_inputs(), rec.factory(), options(setup), {1, 1.0}, cb);
  ASSERT_EQ(r.solves.size(), 1u);
  EXPECT_EQ(r.solves[0].status, SqpStatus::Interrupted);
  EXPECT_EQ(r.result.status, SqpStatus::Interrupted);
  EXPECT_EQ(r.kept_solve, 0);
  EXPECT_TRUE(r.solves[0].excess.empty());  // not evaluated: the sequence ends at once
}

}  // namespace
}  // namespace trajopt
