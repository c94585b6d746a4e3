#pragma once
// Reading and strict validation of task files (schema version 1, docs/task-format.md) into the
// plain Task of core/task/task.hpp. Every mistake is an InputError that names file:line:column
// and the key path, so that the user can go straight to it.
#include <string>
#include <vector>

#include "core/model/robot_model.hpp"
#include "core/task/task.hpp"

namespace trajopt {

// Reads the YAML task file at `path`, applies the overrides in order, validates every key and
// value, converts to SI units and radians (keys ending in _deg are degrees), resolves relative
// paths against the task file's folder, applies the documented defaults and records in
// task.locations where each key was written. Each override is "key.path=VALUE" with VALUE
// parsed as YAML (the `--set` option); it sets or adds that key before validation, sequence
// entries addressed by index. Throws InputError for any mistake in the file or an override
// (an override's errors name the file "--set").
[[nodiscard]] Task read_task(const std::string& path, const std::vector<std::string>& overrides = {});

// Checks the names the task uses against the loaded robot: joints of the initial and final
// poses and of nominal_pose objectives must be moving joints; contact links, listed spheres'
// links, self-collision exclusions and frame_target frames must be links or frames. Throws
// InputError at the offending key's location (task.locations) with the valid names.
// Implemented in io/task_validation.cpp.
void validate_task_names(const Task& task, const RobotModel& model);

}  // namespace trajopt
