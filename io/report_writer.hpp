#pragma once
// The validity report (core/report) as JSON and as text, for `trajopt report` and for
// result.json's "validity" section (docs/report.md gives every key and unit).
#include <nlohmann/json.hpp>
#include <string>

#include "core/report/validity_report.hpp"
#include "core/report/validity_thresholds.hpp"
#include "core/trajectory/trajectory.hpp"
#include "io/task_setup.hpp"

namespace trajopt {

// The report and its threshold checks as one JSON document.
// `expectations`: the task's expected outcome checked (core/report/outcome_checks.hpp).
nlohmann::json report_json(const ValidityReport& report, const std::vector<ThresholdCheck>& checks,
                           const std::vector<ThresholdCheck>& expectations = {});

// The same computed from a setup and a trajectory of it (for `run` to store in result.json).
nlohmann::json validity_report_json(const TaskSetup& setup, const Trajectory& trajectory);

// A table of the figures, the gait diagram (one row per contact, '#' loaded, '.' not,
// resampled to at most `gait_columns` columns) and the threshold checks.
std::string report_text(const ValidityReport& report, const std::vector<ThresholdCheck>& checks, int gait_columns = 100,
                        const std::vector<ThresholdCheck>& expectations = {});

// A gait row resampled to at most `columns` characters: a column is '#' when the contact is
// loaded in at least half of the frames it covers.
std::string gait_row_text(const std::vector<char>& loaded, int columns);

}  // namespace trajopt
