#pragma once
// The validity thresholds every shipped task's result must meet (issue 7 item 5), checked
// against a ValidityReport: each check with its measured value, its threshold and its unit.
#include <string>
#include <vector>

#include "core/report/validity_report.hpp"

namespace trajopt {

struct ValidityThresholds {
  double root_residual = 0.01;         // of the body weight (torque rows: of body weight x lever arm) [-]
  double penetration = 0.01;           // [m]
  double slip = 0.05;                  // [m/s], while loaded
  double torque_ratio = 1.0;           // |torque| / URDF effort limit [-]
  double joint_limit_excursion = 0.02; // [rad or m]
};

struct ThresholdCheck {
  std::string name;       // "root_force_residual", "root_torque_residual", "max_penetration",
                          // "max_slip", "peak_torque_ratio", "joint_limit_excursion"
  double measured = 0.0;
  double threshold = 0.0;
  std::string unit;
  bool pass = false;      // measured < threshold (<= for the torque ratio and the excursion)
  std::string relation = "<";  // what passing means: "<", "<=" or ">=" (measured against threshold)
};

std::vector<ThresholdCheck> threshold_checks(const ValidityReport& report, const ValidityThresholds& t = {});

// True when every check passes.
bool all_pass(const std::vector<ThresholdCheck>& checks);

}  // namespace trajopt
