#pragma once
// A short, human-readable statement of the problem a task defines (sizes of the unknowns,
// constraints and the KKT system), shared by `validate` and `run`.
#include <string>

#include "io/task_setup.hpp"

namespace trajopt::app {

std::string problem_summary(const TaskSetup& setup);

}  // namespace trajopt::app
