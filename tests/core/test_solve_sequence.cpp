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

// The largest difference over the free control points between a solve's start as built (before
// the continuation lifts it onto its contacts) and the end of the solve it continues, that end's
// lift undone (the builder shifts a warm start down to the unlifted start's height so that the
// continuation's lift does not raise it twice: problem_builder.cpp).
double carried_difference(const Eigen::MatrixXd& start, const std::vector<char>& fixed, Eigen::MatrixXd end) {
  end.row(2).array() -= end(2, 0) - start(2, 0);
  double d = 0.0;
  for (Eigen::Index j = 0; j < start.cols(); ++j)
    if (!fixed[static_cast<size_t>(j)]) d = std::max(d, (start.col(j) - end.col(j)).cwiseAbs().maxCoeff());
  return d;
}

TEST(SolveSequence, RunsTheScheduleThenTheRoundsEachFromTheLastSolvesFrames) {
  TaskSetup setup = make_setup(2);
  // Short solves do not meet the task's tolerance; this one makes the candidates feasible, so the
  // choice of the kept solve by excess is checked below.
  setup.task.solver.tol_constraint = 1e3;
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
  std::vector<Eigen::MatrixXd> stage_starts;  // the iterate each stage's SQP starts from (lifted)
  ev.on_stage = [&](int, int stages, const ContactParams&) {
    ++stages_seen;
    EXPECT_EQ(stages, started == 1 ? 2 : 1);  // the continuation runs in the first solve only
    stage_starts.push_back(rec.points());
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
    EXPECT_FALSE(s.message.empty()) << "each solve says how it ended";
  }
  EXPECT_EQ(r.result.iterations, iterations);
  // The history holds every solve's accepted iterations (a rejected step counts as an iteration).
  EXPECT_LE(static_cast<int>(r.result.history.size()), iterations);
  EXPECT_GE(static_cast<int>(r.result.history.size()), static_cast<int>(r.solves.size()));

  // Each solve after the first starts from the control points the one before ended with (the
  // warm start's least-squares fit of the same spline reproduces them), or a round restarting
  // from the kept solve from that one's, but for the pinned boundary ones: those hold the task's
  // start again (the continuation lifts them anew).
  ASSERT_TRUE(r.backend != nullptr && r.problem != nullptr);
  for (size_t k = 1; k < rec.start_points.size(); ++k) {
    const int from = r.solves[k].restarted_from >= 0 ? r.solves[k].restarted_from : static_cast<int>(k) - 1;
    ASSERT_LT(from, static_cast<int>(k));
    const Eigen::MatrixXd& end = end_points[static_cast<size_t>(from)];
    double moved = 0.0;
    for (Eigen::Index j = 0; j < rec.start_points[k].cols(); ++j)
      if (!rec.fixed[k][static_cast<size_t>(j)])
        moved = std::max(moved, (rec.start_points[k].col(j) - rec.start_points[0].col(j)).cwiseAbs().maxCoeff());
    EXPECT_LT(carried_difference(rec.start_points[k], rec.fixed[k], end), 1e-8) << "solve " << k + 1;
    EXPECT_GT(moved, 1e-6) << "solve " << k + 1 << " started cold";
    // Once the continuation has lifted the pinned start onto its contacts again, the whole
    // iterate is the last solve's end: the motion is not lifted a second time.
    const Eigen::MatrixXd& lifted = stage_starts.at(static_cast<size_t>(co.stages) + k - 1);  // one stage a later solve
    EXPECT_LT((lifted - end).cwiseAbs().maxCoeff(), 1e-8) << "solve " << k + 1 << " after the lift";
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
  ASSERT_TRUE(any_feasible);
  EXPECT_LE(r.solves[static_cast<size_t>(kept)].constraint_inf, tol);
  const double kept_score = excess_score({r.solves[static_cast<size_t>(kept)].excess[0].value}, reference);
  for (size_t k = 1; k < r.solves.size(); ++k)
    if (r.solves[k].constraint_inf <= tol) {
      EXPECT_LE(kept_score, excess_score({r.solves[k].excess[0].value}, reference));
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

// A CPU backend behind the interface, every call passed on; the test backends below change a few.
class CpuBackendWrapper : public SolverBackend {
 public:
  explicit CpuBackendWrapper(const TrajectoryProblem& p) : inner_(p) {}
  void set_iterate(const Eigen::MatrixXd& C) override { inner_.set_iterate(C); }
  [[nodiscard]] Eigen::MatrixXd iterate() const override { return inner_.iterate(); }
  PointValues evaluate() override { return inner_.evaluate(); }
  StepInfo compute_step(double gamma, double delta) override { return inner_.compute_step(gamma, delta); }
  PointValues trial(double alpha) override { return inner_.trial(alpha); }
  void accept(double alpha) override { inner_.accept(alpha); }
  std::optional<double> correct_step() override { return inner_.correct_step(); }
  void restore_step() override { inner_.restore_step(); }
  [[nodiscard]] NamedValues term_values() const override { return inner_.term_values(); }
  [[nodiscard]] BackendTimings timings() const override { return inner_.timings(); }
  void set_contact_params(const ContactParams& cp) override { inner_.set_contact_params(cp); }
  void set_refinement(const RefinementSettings& r) override { inner_.set_refinement(r); }

 protected:
  CpuBackend inner_;
};

// A CPU backend whose answer is spoiled: iterate() hands back its control points shifted, as a
// round that ends far worse than the one before would.
class SpoiledBackend final : public CpuBackendWrapper {
 public:
  SpoiledBackend(const TrajectoryProblem& p, double shift) : CpuBackendWrapper(p), shift_(shift) {}
  [[nodiscard]] std::string name() const override { return "spoiled"; }
  [[nodiscard]] Eigen::MatrixXd iterate() const override { return inner_.iterate().array() + shift_; }

 private:
  double shift_;
};

// A round that ends worse than the best solve so far is not built on: the next round starts
// again from the best solve's control points, with raised weights.
TEST(SolveSequence, ARoundAfterAWorseOneRestartsFromTheBestSolve) {
  TaskSetup setup = make_setup(3);
  setup.task.solver.tol_constraint = 1e3;  // every solve counts as feasible: the choice is by excess alone
  Recorder rec;
  int made = 0;
  const BackendFactory spoil_third = [&](const TrajectoryProblem& p) -> std::unique_ptr<SolverBackend> {
    rec.start_points.push_back(p.C0);
    rec.fixed.push_back(p.fixed);
    rec.problem = &p;
    if (made++ == 2) {  // the first multiplier round: every coordinate 0.5 (m, rad) off
      auto b = std::make_unique<SpoiledBackend>(p, 0.5);
      rec.backend = b.get();
      return b;
    }
    auto b = std::make_unique<CpuBackend>(p);
    rec.backend = b.get();
    return b;
  };
  std::vector<Eigen::MatrixXd> end_points;
  SolveSequenceEvents ev;
  ev.on_solve_end = [&](const SolveSummary&) { end_points.push_back(rec.points()); };
  const SolveSequenceResult r = solve_sequence(setup.task, setup.problem_inputs(), spoil_third, options(setup), {1, 1.0}, {}, ev);
  ASSERT_GE(r.solves.size(), 4u);
  const SolveSummary& spoiled = r.solves[2];
  const SolveSummary& after = r.solves[3];
  ASSERT_FALSE(spoiled.excess.empty());
  EXPECT_GT(spoiled.excess[0].value, r.solves[1].excess[0].value) << "the spoiled round is the worse one";
  EXPECT_EQ(spoiled.restarted_from, -1);
  EXPECT_EQ(after.restarted_from, 1) << "restarted from the schedule's last solve, the best so far";
  EXPECT_NE(r.kept_solve, 2);
  // It starts from solve 2's control points (free ones; pinned ones hold the task's start), not the spoiled ones.
  EXPECT_LT(carried_difference(rec.start_points[3], rec.fixed[3], end_points[1]), 1e-8);
  // Its weight is raised past the spoiled round's (the excess did not fall), its multipliers those
  // solve 2 was solved with.
  EXPECT_GT(after.weights.at(0).value, spoiled.weights.at(0).value);
  EXPECT_EQ(after.multipliers, r.solves[1].multipliers);
}

// A CPU backend whose every point but its start reports its largest constraint violation 1e6 N
// higher, as a round at too large weights whose steps leave the manifold: no iterate improves on
// the start, so its solve hands the start back and changes nothing. The l1 norm the merit reads
// is left alone, so the line search still takes the steps, as it does where the objective's
// decrease outweighs the merit's price of the violation.
class StrayingBackend final : public CpuBackendWrapper {
 public:
  explicit StrayingBackend(const TrajectoryProblem& p) : CpuBackendWrapper(p) {}
  [[nodiscard]] std::string name() const override { return "straying"; }
  void set_iterate(const Eigen::MatrixXd& C) override {
    inner_.set_iterate(C);
    moved_ = false;
  }
  PointValues evaluate() override { return stray(inner_.evaluate(), moved_); }
  PointValues trial(double alpha) override { return stray(inner_.trial(alpha), alpha > 0.0); }
  void accept(double alpha) override {
    inner_.accept(alpha);
    moved_ = moved_ || alpha > 0.0;
  }

 private:
  static PointValues stray(PointValues v, bool moved) {
    if (moved) v.c_inf += 1e6;
    return v;
  }
  bool moved_ = false;
};

// After a round that changed nothing, raising the weights again cannot help: the next round starts
// from the kept solve at that solve's weights with its own multiplier update, and when
// that changes nothing too the rounds end, short of the rounds asked for.
TEST(SolveSequence, AfterARoundThatChangedNothingTheNextTakesTheKeptSolvesWeightsThenTheRoundsEnd) {
  TaskSetup setup = make_setup(4);  // 2 solves of the schedule, up to 4 rounds
  setup.task.solver.tol_constraint = 1e3;  // every solve counts as feasible; a straying iterate does not
  Recorder rec;
  std::vector<Eigen::MatrixXd> offsets;
  int made = 0;
  const BackendFactory stray_late = [&](const TrajectoryProblem& p) -> std::unique_ptr<SolverBackend> {
    rec.start_points.push_back(p.C0);
    rec.fixed.push_back(p.fixed);
    offsets.push_back(p.residual_offset);
    rec.problem = &p;
    std::unique_ptr<SolverBackend> b;
    if (made++ >= 3)  // the second round on
      b = std::make_unique<StrayingBackend>(p);
    else
      b = std::make_unique<CpuBackend>(p);
    rec.backend = b.get();
    return b;
  };
  std::vector<Eigen::MatrixXd> end_points;
  bool ended = false;
  SolveSequenceEvents ev;
  ev.on_solve_end = [&](const SolveSummary&) { end_points.push_back(rec.points()); };
  ev.on_rounds_stalled = [&] { ended = true; };
  const SolveSequenceResult r = solve_sequence(setup.task, setup.problem_inputs(), stray_late, options(setup), {1, 1.0}, {}, ev);
  ASSERT_EQ(r.solves.size(), 5u) << "the fourth round is not run";
  EXPECT_TRUE(ended);
  const SolveSummary& nothing = r.solves[3];
  const SolveSummary& retry = r.solves[4];
  ASSERT_FALSE(r.solves[2].start_kept) << "the first round ran on an ordinary backend";
  EXPECT_TRUE(nothing.start_kept);
  EXPECT_FALSE(nothing.at_kept_weights);
  EXPECT_TRUE(retry.start_kept);
  ASSERT_TRUE(retry.at_kept_weights);
  const int kept = retry.restarted_from;
  ASSERT_GE(kept, 1);
  ASSERT_LE(kept, 2);
  EXPECT_EQ(r.kept_solve, kept) << "the rounds that changed nothing are not kept";
  const auto k = static_cast<size_t>(kept);
  // The kept solve's weight, below the one the round that changed nothing had raised it to.
  EXPECT_DOUBLE_EQ(retry.weights.at(0).value, r.solves[k].weights.at(0).value);
  EXPECT_LT(retry.weights.at(0).value, nothing.weights.at(0).value);
  // From the kept solve's frames, with multipliers updated from its end (not those it was solved with).
  EXPECT_LT(carried_difference(rec.start_points[4], rec.fixed[4], end_points[k]), 1e-8);
  for (const size_t j : {k, k + 1}) {
    ASSERT_EQ(offsets[4].rows(), offsets[j].rows());
    ASSERT_EQ(offsets[4].cols(), offsets[j].cols());
  }
  EXPECT_GT((offsets[4] - offsets[k]).cwiseAbs().maxCoeff(), 0.0);
  // The same update the round after the kept solve got, when that round's weights were the kept solve's.
  if (r.solves[k + 1].weights.at(0).value == r.solves[k].weights.at(0).value) {
    EXPECT_LT((offsets[4] - offsets[k + 1]).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + offsets[4].cwiseAbs().maxCoeff()));
  }
}

// Where only weights above the schedule's last make the solves stray, the round that raises them
// past it changes nothing, the one after it runs at the kept solve's weights and gets on, and the
// rounds go on to the number asked for (each round that raises the weights again changing nothing
// and followed by one at the kept solve's weights).
TEST(SolveSequence, ARoundAtTheKeptSolvesWeightsGetsOnAndTheRoundsGoOn) {
  TaskSetup setup = make_setup(4);
  setup.task.solver.tol_constraint = 1e3;
  size_t limit = 0;
  for (size_t k = 0; k < setup.task.objectives.size(); ++k)
    if (setup.task.objectives[k].type == "joint_limit") limit = k;
  const double cap = setup.task.objectives[limit].schedule.back();
  const Task& task = setup.task;  // the sequence sets the weights on it before it builds each problem
  const BackendFactory stray_above_cap = [&](const TrajectoryProblem& p) -> std::unique_ptr<SolverBackend> {
    if (task.objectives[limit].weight > cap) return std::make_unique<StrayingBackend>(p);
    return std::make_unique<CpuBackend>(p);
  };
  const SolveSequenceResult r = solve_sequence(setup.task, setup.problem_inputs(), stray_above_cap, options(setup), {1, 1.0});
  int first_nothing = -1;
  for (const SolveSummary& s : r.solves) {
    EXPECT_EQ(s.start_kept, s.weights.at(0).value > cap) << "solve " << s.index << ": only those above the cap stray";
    if (s.start_kept && first_nothing < 0) first_nothing = s.index;
    if (s.index > 0 && r.solves[static_cast<size_t>(s.index - 1)].start_kept) {
      EXPECT_TRUE(s.at_kept_weights) << "solve " << s.index;
      EXPECT_LE(s.weights.at(0).value, cap);
    }
  }
  ASSERT_GE(first_nothing, 3) << "a round raised the weight past the schedule's last";
  const bool settled = r.solves.back().excess.at(0).value < kExcessTolerance;
  if (!settled) {
    EXPECT_EQ(r.solves.size(), 6u) << "every round asked for is run";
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

// A perturbed start (--seed) perturbs the first solve only: the later ones continue the last
// solve's result, which noise added anew at every solve would throw away (each solve rebuilds the
// problem, and the builder adds the task's initial_noise).
TEST(SolveSequence, TheInitialNoisePerturbsTheFirstSolveOnly) {
  TaskSetup setup = make_setup(1);
  setup.task.solver.max_iterations = 4;
  Recorder plain;
  solve_sequence(setup.task, setup.problem_inputs(), plain.factory(), options(setup), {1, 1.0});
  TaskSetup noisy_setup = make_setup(1);
  noisy_setup.task.solver.max_iterations = 4;
  noisy_setup.task.solver.initial_noise = 0.01;
  noisy_setup.task.solver.seed = 3;
  Recorder noisy;
  std::vector<Eigen::MatrixXd> end_points;
  SolveSequenceEvents ev;
  ev.on_solve_end = [&](const SolveSummary&) { end_points.push_back(noisy.points()); };
  solve_sequence(noisy_setup.task, noisy_setup.problem_inputs(), noisy.factory(), options(noisy_setup), {1, 1.0}, {}, ev);
  ASSERT_GE(noisy.start_points.size(), 2u);
  ASSERT_EQ(plain.start_points.size(), noisy.start_points.size());
  EXPECT_GT((noisy.start_points[0] - plain.start_points[0]).cwiseAbs().maxCoeff(), 1e-3) << "the first start is perturbed";
  for (size_t k = 1; k < noisy.start_points.size(); ++k)
    EXPECT_LT(carried_difference(noisy.start_points[k], noisy.fixed[k], end_points[k - 1]), 1e-8)
        << "solve " << k + 1 << " starts where solve " << k << " ended";
}

}  // namespace
}  // namespace trajopt
