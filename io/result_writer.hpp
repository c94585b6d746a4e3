#pragma once
// Writes a motion (a Trajectory, from the optimizer or the simulator) and its context into an
// output directory: trajectory.csv (one row per frame, for plotting) and result.json (the whole
// result with robot, task and solver context; what solver.warm_start reads back). Both formats
// are specified column by column and key by key in docs/output-format.md.
//
// Each file is written to `<file>.tmp` in the same directory and renamed over the final name
// when complete, so a reader never sees a half-written file (rename is atomic on POSIX; no
// fsync: this protects against a crash of trajopt, not of the machine).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/trajectory/trajectory.hpp"
#include "io/task_setup.hpp"

namespace trajopt {

inline constexpr int kResultSchemaVersion = 1;

// Writes `dir`/trajectory.csv when `csv` and `dir`/result.json when `json`, creating `dir` (and
// its parents) when needed. `solver_info` goes verbatim under "solver" (statistics, convergence
// history, settings). Throws InputError when the directory cannot be created or a file cannot
// be opened there, std::runtime_error when writing fails midway.
void write_result(const std::string& dir, const TaskSetup& setup, const Trajectory& trajectory,
                  const nlohmann::json& solver_info, bool csv = true, bool json = true);

// The header of trajectory.csv for this setup, in column order.
std::vector<std::string> trajectory_csv_columns(const TaskSetup& setup);

// The JSON documents, for callers that embed them elsewhere.
nlohmann::json task_json(const Task& task);
nlohmann::json robot_json(const RobotModel& model, const std::vector<ContactSphere>& contacts);

// Writes `text` to `path` atomically (`path`.tmp, then rename). Throws as write_result does.
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace trajopt
