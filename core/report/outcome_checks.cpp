#include "core/report/outcome_checks.hpp"

#include <algorithm>
#include <cmath>

#include "core/kinematics/so3.hpp"

namespace trajopt {

namespace {

double wrapped(double a) { return std::remainder(a, 2.0 * M_PI); }  // to [-pi, pi]

}  // namespace

std::vector<ThresholdCheck> outcome_checks(const ExpectSpec& x, const Trajectory& tr, const ValidityReport& report) {
  std::vector<ThresholdCheck> out;
  if (x.empty()) return out;
  const auto at_least = [&out](const char* name, double v, double limit, const char* unit) {
    out.push_back({name, v, limit, unit, v >= limit, ">="});
  };
  const auto at_most = [&out](const char* name, double v, double limit, const char* unit) {
    out.push_back({name, v, limit, unit, v <= limit, "<="});
  };
  const int F = tr.num_frames();
  if (!report.floating_base || F < 1 || tr.X.rows() < 6) {
    out.push_back({"expect_needs_a_floating_base", 0.0, 0.0, "-", false, ">="});
    return out;
  }
  const Eigen::Vector3d p0 = tr.X.col(0).head<3>(), p1 = tr.X.col(F - 1).head<3>();
  const double distance = std::hypot(p1.x() - p0.x(), p1.y() - p0.y());
  if (x.min_distance) at_least("expect_min_distance", distance, *x.min_distance, "m");
  if (x.max_distance) at_most("expect_max_distance", distance, *x.max_distance, "m");
  if (x.final_yaw) {
    // The yaw turned through, unwrapped frame by frame, so that a 270-degree turn is not -90.
    double yaw = so3::to_rpy(so3::exp(tr.X.col(0).segment<3>(3))).z(), prev = yaw;
    for (int i = 1; i < F; ++i) {
      const double y = so3::to_rpy(so3::exp(tr.X.col(i).segment<3>(3))).z();
      yaw += wrapped(y - prev);
      prev = y;
    }
    at_most("expect_final_yaw_error", std::abs(yaw - *x.final_yaw), x.yaw_tolerance, "rad");
  }
  if (x.min_height_gain) at_least("expect_min_height_gain", p1.z() - p0.z(), *x.min_height_gain, "m");
  if (x.min_apex) at_least("expect_min_apex", tr.X.row(2).maxCoeff(), *x.min_apex, "m");
  if (x.flight) {
    // Frames (from the first with forces on) where no contact sphere is loaded.
    int unloaded = 0;
    const int first = std::min(2, F);
    for (int i = first; i < F; ++i) {
      const bool any = std::any_of(report.gait.begin(), report.gait.end(), [i](const GaitRow& g) {
        return i < static_cast<int>(g.loaded.size()) && g.loaded[static_cast<size_t>(i)];
      });
      if (!any) ++unloaded;
    }
    if (*x.flight)
      at_least("expect_flight_frames", unloaded, 1.0, "frames");
    else
      at_most("expect_flight_frames", unloaded, 0.0, "frames");
  }
  if (x.final_position) at_most("expect_final_position_error", (p1 - *x.final_position).norm(), x.position_tolerance, "m");
  return out;
}

}  // namespace trajopt
