#include "core/optim/multiplier_update.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace trajopt {

namespace {

// Calls f(term index, first row, rows, objective) for every term of an augmented objective.
template <class F>
void for_augmented_terms(const TrajectoryProblem& p, const Task& task, F&& f) {
  if (p.term_objective.size() != p.terms.size()) throw std::invalid_argument("multiplier update: terms without their objectives");
  int row = 0;
  for (size_t t = 0; t < p.terms.size(); ++t) {
    const int rows = p.terms[t]->rows();
    const auto oi = static_cast<size_t>(p.term_objective[t]);
    if (task.objectives.at(oi).augmented) f(t, row, rows, oi);
    row += rows;
  }
}

void check_sizes(const TrajectoryProblem& p, const ProblemEvaluation& e) {
  if (e.r.rows() != p.residual_rows() || e.r.cols() != p.num_frames())
    throw std::invalid_argument("multiplier update: the evaluation is of another problem");
}

// The rows of augmented objectives' terms of `source` (m x F), each scaled by sqrt(w / w_next) (w
// the problem's weight, w_next the task's), so that the multipliers sqrt(w) o carry over; zero
// elsewhere and where either weight is 0.
Eigen::MatrixXd rescaled_rows(const TrajectoryProblem& p, const Eigen::MatrixXd& source, const Task& next) {
  Eigen::MatrixXd offset = Eigen::MatrixXd::Zero(p.residual_rows(), p.num_frames());
  for_augmented_terms(p, next, [&](size_t t, int row, int rows, size_t oi) {
    const double w = p.terms[t]->spec().weight, w_next = next.objectives[oi].weight;
    if (w > 0.0 && w_next > 0.0) offset.middleRows(row, rows) = source.middleRows(row, rows) * std::sqrt(w / w_next);
  });
  return offset;
}

}  // namespace

bool augmentable(const std::string& type) {
  return type == "torque_limit" || type == "joint_limit" || type == "speed_limit" || type == "slip_limit";
}

int augmented_rounds(const Task& task) {
  for (const ObjectiveSpec& o : task.objectives)
    if (o.augmented) return task.solver.augmented_rounds;
  return 0;
}

std::vector<double> augmented_excess(const TrajectoryProblem& p, const ProblemEvaluation& e, const Task& task) {
  check_sizes(p, e);
  std::vector<double> excess(task.objectives.size(), -1.0);
  const bool shifted = p.residual_offset.size() > 0;
  const int F = p.num_frames();
  if (F <= 2) return excess;  // frames 0 and 1 have no residual
  for_augmented_terms(p, task, [&](size_t t, int row, int rows, size_t oi) {
    const double w = p.terms[t]->spec().weight;
    if (!(w > 0.0)) return;
    Eigen::MatrixXd g = e.r.block(row, 2, rows, F - 2);  // frames 0 and 1 have no residual (nor offset)
    if (shifted) g -= p.residual_offset.block(row, 2, rows, F - 2);
    excess[oi] = g.cwiseAbs().maxCoeff() / std::sqrt(w);
  });
  return excess;
}

int raise_stalled_weights(Task& task, const std::vector<double>& now, const std::vector<double>& before) {
  if (before.empty()) return 0;
  if (now.size() != task.objectives.size() || before.size() != now.size())
    throw std::invalid_argument("raise_stalled_weights: one excess per objective expected");
  int raised = 0;
  for (size_t k = 0; k < now.size(); ++k) {
    ObjectiveSpec& o = task.objectives[k];
    if (!o.augmented || now[k] < 0.0 || before[k] < 0.0 || now[k] <= kStallFactor * before[k]) continue;
    o.weight *= kWeightRaise;
    ++raised;
  }
  return raised;
}

bool excess_settled(const std::vector<double>& excess) {
  for (double e : excess)
    if (e >= kExcessTolerance) return false;
  return true;
}

double excess_score(const std::vector<double>& excess, const std::vector<double>& reference) {
  if (reference.size() != excess.size()) throw std::invalid_argument("excess_score: one excess per objective expected");
  double score = 0.0;
  for (size_t k = 0; k < excess.size(); ++k)
    if (excess[k] >= 0.0) score = std::max(score, excess[k] / std::max(reference[k], kExcessTolerance));
  return score;
}

Eigen::MatrixXd next_residual_offset(const TrajectoryProblem& p, const ProblemEvaluation& e, const Task& next) {
  check_sizes(p, e);
  return rescaled_rows(p, e.r, next);
}

Eigen::MatrixXd rescaled_residual_offset(const TrajectoryProblem& p, const Task& next) {
  if (p.residual_offset.size() == 0) return {};
  if (p.residual_offset.rows() != p.residual_rows() || p.residual_offset.cols() != p.num_frames())
    throw std::invalid_argument("rescaled_residual_offset: the offset does not fit the problem");
  return rescaled_rows(p, p.residual_offset, next);
}

}  // namespace trajopt
