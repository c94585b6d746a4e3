#pragma once
// A result.json turned back into what produced it, for `trajopt report`: the task setup rebuilt
// from the task file the result records (task.source), with the result's own contact spheres,
// contact model and time step (so that `--set` overrides given to `run` still hold), and the
// Trajectory recomputed from the result's configurations by make_trajectory.
#include <string>
#include <vector>

#include "core/trajectory/trajectory.hpp"
#include "io/task_setup.hpp"

namespace trajopt {

struct ResultSetup {
  TaskSetup setup;
  Eigen::MatrixXd X;  // n x F configurations of the result
};

// `path` is a result.json or the folder holding one. Throws InputError naming the file and key
// when the result is malformed, its task file is gone, or its robot no longer matches.
ResultSetup load_result_setup(const std::string& path, const std::vector<std::string>& package_path = {});

// The trajectory of the result (keep `rs` alive: the dynamics model points at its robot).
Trajectory result_trajectory(const ResultSetup& rs, int threads = 0);

}  // namespace trajopt
