#pragma once
// Whether a result reached what its task expects (the task's `expect` section, ExpectSpec in
// core/task/task.hpp; docs/task-format.md): distance covered, final heading, height gained,
// jump apex and flight, landing spot. One check per given expectation, in the form of the
// validity thresholds (core/report/validity_thresholds.hpp), so that `trajopt report` and the
// locomotion suite treat both alike. Floating base only: a fixed base has no root to measure
// (its expectations are reported as failed with that reason in the name).
// Reads a Trajectory (root coordinates x_0..x_5 per frame) and the ValidityReport's gait.
#include <vector>

#include "core/report/validity_report.hpp"
#include "core/report/validity_thresholds.hpp"
#include "core/task/task.hpp"
#include "core/trajectory/trajectory.hpp"

namespace trajopt {

std::vector<ThresholdCheck> outcome_checks(const ExpectSpec& expect, const Trajectory& tr, const ValidityReport& report);

}  // namespace trajopt
