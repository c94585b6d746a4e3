#include "core/sim/one_step_check.hpp"

#include <stdexcept>

namespace trajopt {

std::vector<OneStepError> one_step_errors(Simulator& simulator, const Eigen::MatrixXd& X_ref, int num_root) {
  if (X_ref.cols() < 3) throw std::invalid_argument("one_step_errors: the reference needs at least 3 frames");
  if (num_root < 0 || num_root > X_ref.rows())
    throw std::invalid_argument("one_step_errors: root coordinates out of range");
  std::vector<OneStepError> out;
  out.reserve(static_cast<size_t>(X_ref.cols() - 2));
  const Eigen::Index n = X_ref.rows(), nj = n - num_root;
  for (int i = 2; i < X_ref.cols(); ++i) {
    OneStepError e;
    e.frame = i;
    try {
      const Eigen::VectorXd x = simulator.step(i, X_ref.col(i - 1), X_ref.col(i - 2), &e.iterations);
      const Eigen::VectorXd d = x - X_ref.col(i);
      if (num_root >= 3) e.root_distance = d.head<3>().norm();
      if (nj > 0) {
        Eigen::Index j = 0;
        e.joint_error = d.tail(nj).cwiseAbs().maxCoeff(&j);
        e.joint = static_cast<int>(num_root + j);
      }
    } catch (const SimulationError& err) {
      e.solved = false;
      e.message = err.what();
    }
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace trajopt
