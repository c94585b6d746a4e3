#include "core/report/validity_thresholds.hpp"

#include <algorithm>

namespace trajopt {

std::vector<ThresholdCheck> threshold_checks(const ValidityReport& r, const ValidityThresholds& t) {
  std::vector<ThresholdCheck> out;
  const auto below = [&out](const char* name, double v, double limit, const char* unit) {
    out.push_back({name, v, limit, unit, v < limit});
  };
  const auto at_most = [&out](const char* name, double v, double limit, const char* unit) {
    out.push_back({name, v, limit, unit, v <= limit, "<="});
  };
  below("root_force_residual", r.root_force_residual.value, t.root_residual, "body weight");
  below("root_torque_residual", r.root_torque_residual.value, t.root_residual, "body weight x lever arm");
  below("max_penetration", r.max_penetration.value, t.penetration, "m");
  below("max_slip", r.max_slip.value, t.slip, "m/s");
  // Without any effort limit in the URDF there is nothing to exceed.
  at_most("peak_torque_ratio", r.peak_torque.ratio, t.torque_ratio, "effort limit");
  at_most("joint_limit_excursion", r.joint_limit_excursion.value, t.joint_limit_excursion, "rad");
  return out;
}

bool all_pass(const std::vector<ThresholdCheck>& checks) {
  return std::all_of(checks.begin(), checks.end(), [](const ThresholdCheck& c) { return c.pass; });
}

}  // namespace trajopt
