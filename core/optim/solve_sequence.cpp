#include "core/optim/solve_sequence.hpp"

#include <limits>

#include "core/optim/multiplier_update.hpp"
#include "core/optim/problem_evaluation.hpp"
#include "core/optim/weight_schedule.hpp"

namespace trajopt {

namespace {

// The scheduled and augmented objectives' current weights.
void describe_weights(const Task& task, SolveSummary& s) {
  for (size_t k = 0; k < task.objectives.size(); ++k) {
    const ObjectiveSpec& o = task.objectives[k];
    if (!o.schedule.empty() || o.augmented) s.weights.push_back({static_cast<int>(k), o.type, o.weight});
  }
}

// The solve kept as the answer of multiplier rounds, with what a round restarting from it needs.
struct Kept {
  int solve = -1;
  double score = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd X;
  NamedValues terms;
  SqpResult final;
  std::vector<double> excess;
  std::vector<double> weights;                 // every objective's weight in that solve
  ProblemEvaluation at;                        // its end, evaluated (for its multiplier update)
  std::unique_ptr<TrajectoryProblem> problem;  // the problem it solved (its weights and offsets)
};

std::vector<double> objective_weights(const Task& task) {
  std::vector<double> w;
  for (const ObjectiveSpec& o : task.objectives) w.push_back(o.weight);
  return w;
}

}  // namespace

SolveSequenceResult solve_sequence(Task& task, ProblemInputs in, const BackendFactory& make_backend, SqpOptions so,
                                   const ContinuationOptions& continuation, const SqpCallbacks& cb,
                                   const SolveSequenceEvents& events) {
  SolveSequenceResult out;
  in.task = &task;
  out.weight_solves = weight_stages(task);
  const int solves = out.weight_solves + augmented_rounds(task);
  const bool augmenting = solves > out.weight_solves;
  set_weight_stage(task, 0);
  out.problem = std::make_unique<TrajectoryProblem>(build_problem(in));
  out.backend = make_backend(*out.problem);
  so.body_weight = out.problem->body_weight();

  ContinuationOptions co = continuation;
  SqpResult& res = out.result;
  ProblemEvaluation at;                                  // the last solve's result, evaluated
  std::vector<double> excess_now, excess_before, excess_reference;
  Kept kept;
  int last_solve = 0, restart_from = -1;
  bool retry = false;  // this round is the kept solve's plain multiplier step, after one that changed nothing
  for (int w = 0; w < solves; ++w) {
    if (w > 0) {
      // A round that changed nothing handed back its start: its weights were too high for its
      // first steps to stay near the constraint manifold. The next round takes the step the
      // raise skipped, the kept solve's own multiplier update at the kept solve's weights; when
      // that changes nothing too, the rounds end.
      const bool nothing = augmenting && out.solves.back().round && out.solves.back().start_kept;
      if (nothing && retry) {
        if (events.on_rounds_stalled) events.on_rounds_stalled();
        break;
      }
      // The same problem with the next weights and residual offsets, on a fresh backend from the
      // last solve's iterate. The contact smoothing is at its final value already.
      out.timings += out.backend->timings();
      if (w < out.weight_solves) set_weight_stage(task, w);
      in.add_initial_noise = false;  // the perturbed start was the first solve's; this one continues it
      // A round after one that ended worse than the kept solve (or infeasible) restarts from it.
      const bool restart = augmenting && w > out.weight_solves && kept.solve >= 0 && kept.solve != w - 1;
      restart_from = restart ? kept.solve : -1;
      retry = restart && nothing;
      if (restart) {
        if (retry) {
          // At the kept solve's weights, with the multiplier update of its own end.
          for (size_t k = 0; k < task.objectives.size(); ++k) task.objectives[k].weight = kept.weights[k];
          in.residual_offset = next_residual_offset(*kept.problem, kept.at, task);
        } else {
          // With the multipliers it was solved with, the weights of the objectives whose excess
          // did not fall raised (the augmented-Lagrangian rule when the violation does not
          // decrease: keep the multipliers, raise the penalty), judged against it.
          raise_stalled_weights(task, excess_now, kept.excess);
          in.residual_offset = rescaled_residual_offset(*kept.problem, task);
        }
        in.warm_start_frames = kept.X;  // back to that solve's motion
        excess_now = kept.excess;
      } else {
        in.warm_start_frames = out.problem->spline.evaluate(out.backend->iterate());
        if (augmenting) {
          if (w > out.weight_solves) raise_stalled_weights(task, excess_now, excess_before);
          in.residual_offset = next_residual_offset(*out.problem, at, task);
        }
      }
      auto next = std::make_unique<TrajectoryProblem>(build_problem(in));
      auto next_backend = make_backend(*next);
      out.backend = std::move(next_backend);  // the old backend goes before the problem it reads
      if (kept.solve == w - 1) kept.problem = std::move(out.problem);
      out.problem = std::move(next);
      co.stages = 1;
    }
    SolveSummary summary;
    summary.index = w;
    summary.round = w >= out.weight_solves;
    summary.multipliers = in.residual_offset.size() > 0;
    summary.restarted_from = restart_from;
    summary.at_kept_weights = retry;
    describe_weights(task, summary);
    if (events.on_solve_start) events.on_solve_start(summary, solves, out.weight_solves);

    const ContinuationResult cr = solve_with_continuation(*out.problem, *out.backend, so, co, cb, [&](int s, const ContactParams& cp) {
      if (events.on_stage) events.on_stage(s, co.stages, cp);
    });
    const int before = res.iterations;
    const double seconds = res.seconds;
    std::vector<IterationRecord> history = std::move(res.history);
    res = cr.final;
    res.iterations = before + cr.total_iterations;
    res.seconds = seconds + cr.seconds;
    res.history = std::move(history);  // the whole convergence history, stage after stage
    for (const SqpResult& st : cr.stages) res.history.insert(res.history.end(), st.history.begin(), st.history.end());
    summary.status = cr.final.status;
    summary.message = cr.final.message;
    summary.start_kept = cr.final.start_kept;
    summary.iterations = cr.total_iterations;
    summary.objective = 2.0 * cr.final.f;
    summary.constraint_inf = cr.final.c_inf;
    last_solve = w;
    const bool stop = cr.final.status == SqpStatus::Interrupted || cr.final.status == SqpStatus::Failed;
    bool settled = false;
    if (augmenting && !stop) {
      // This solve's multipliers and excess (one CPU evaluation a solve, on either device).
      evaluate_problem(*out.problem, out.backend->iterate(), at, false);
      excess_before = std::move(excess_now);
      excess_now = augmented_excess(*out.problem, at, task);
      for (size_t k = 0; k < excess_now.size(); ++k)
        if (excess_now[k] >= 0.0) summary.excess.push_back({static_cast<int>(k), task.objectives[k].type, excess_now[k]});
      if (w + 1 >= out.weight_solves) {  // the schedule's last solve and every round are candidates
        if (excess_reference.empty()) excess_reference = excess_now;
        const double score = excess_score(excess_now, excess_reference);
        // A solve that handed back its start is the motion it started from, no new candidate.
        const bool new_motion = kept.solve < 0 || !cr.final.start_kept;
        if (new_motion && cr.final.c_inf <= so.tol_constraint * so.body_weight && score < kept.score) {
          kept.solve = w;
          kept.score = score;
          kept.X = out.problem->spline.evaluate(out.backend->iterate());
          kept.terms = out.backend->term_values();
          kept.final = cr.final;
          kept.excess = excess_now;
          kept.weights = objective_weights(task);
          kept.at = at;
          kept.problem.reset();  // taken over when the next solve replaces the problem
        }
        settled = excess_settled(excess_now);
      }
    }
    out.solves.push_back(summary);
    if (events.on_solve_end) events.on_solve_end(summary);
    if (stop) break;
    if (settled) {
      if (events.on_settled) events.on_settled();
      break;
    }
  }
  out.timings += out.backend->timings();

  const bool keep_earlier = kept.solve >= 0 && kept.solve != last_solve && res.status != SqpStatus::Interrupted;
  out.kept_solve = keep_earlier ? kept.solve : last_solve;
  if (keep_earlier) {
    if (events.on_keep_earlier) events.on_keep_earlier(kept.solve, last_solve);
    res.status = kept.final.status;
    res.message = kept.final.message;
    res.f = kept.final.f;
    res.c_inf = kept.final.c_inf;
    out.X = std::move(kept.X);
    out.terms = std::move(kept.terms);
  } else {
    out.X = out.problem->spline.evaluate(out.backend->iterate());
    out.terms = out.backend->term_values();
  }
  return out;
}

}  // namespace trajopt
