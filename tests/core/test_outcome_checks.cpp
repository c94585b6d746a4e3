// The expected-outcome checks (core/report/outcome_checks) on hand-made root paths whose figures
// are known by construction: distance, a 270-degree turn (unwrapped, not -90), height gain,
// apex, flight frames from the gait, landing spot; each passing and failing at its threshold.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/report/outcome_checks.hpp"

namespace trajopt {
namespace {

constexpr int kF = 101;

// A root that moves from (0, 0, 0.3) to (1.2, 0.5, 0.4) (distance 1.3 m), rises to 0.6 m at the
// middle frame, and turns about z by `turn` [rad] in total, evenly.
Trajectory path(double turn) {
  Trajectory tr;
  tr.X = Eigen::MatrixXd::Zero(7, kF);
  for (int i = 0; i < kF; ++i) {
    const double s = static_cast<double>(i) / (kF - 1);
    tr.X(0, i) = 1.2 * s;
    tr.X(1, i) = 0.5 * s;
    tr.X(2, i) = 0.3 + 0.1 * s + (i == kF / 2 ? 0.2 : 0.0);
    // A rotation vector about z of angle a is (0, 0, a), continued past pi.
    tr.X(5, i) = turn * s;
  }
  return tr;
}

// Two contacts, both unloaded on frames 40..44 only (5 flight frames).
ValidityReport gait(bool with_flight) {
  ValidityReport r;
  r.floating_base = true;
  for (int c = 0; c < 2; ++c) {
    GaitRow g;
    g.loaded.assign(kF, 1);
    if (with_flight)
      for (int i = 40; i < 45; ++i) g.loaded[static_cast<size_t>(i)] = 0;
    else if (c == 0)
      for (int i = 40; i < 45; ++i) g.loaded[static_cast<size_t>(i)] = 0;  // one foot still down
    r.gait.push_back(g);
  }
  return r;
}

const ThresholdCheck& find(const std::vector<ThresholdCheck>& cs, const std::string& name) {
  for (const ThresholdCheck& c : cs)
    if (c.name == name) return c;
  throw std::runtime_error("no check " + name);
}

TEST(OutcomeChecks, NoExpectationsNoChecks) {
  EXPECT_TRUE(outcome_checks(ExpectSpec{}, path(0.0), gait(true)).empty());
}

TEST(OutcomeChecks, DistanceHeightApexAndLanding) {
  ExpectSpec x;
  x.min_distance = 1.25;
  x.max_distance = 1.35;
  x.min_height_gain = 0.1 - 1e-9;
  x.min_apex = 0.55;
  x.final_position = Eigen::Vector3d(1.2, 0.5, 0.43);
  x.position_tolerance = 0.04;
  const auto cs = outcome_checks(x, path(0.0), gait(true));
  ASSERT_EQ(cs.size(), 5u);
  EXPECT_NEAR(find(cs, "expect_min_distance").measured, 1.3, 1e-12);
  EXPECT_TRUE(find(cs, "expect_min_distance").pass);
  EXPECT_EQ(find(cs, "expect_min_distance").relation, ">=");
  EXPECT_TRUE(find(cs, "expect_max_distance").pass);
  EXPECT_NEAR(find(cs, "expect_min_height_gain").measured, 0.1, 1e-12);
  EXPECT_TRUE(find(cs, "expect_min_height_gain").pass);
  EXPECT_NEAR(find(cs, "expect_min_apex").measured, 0.3 + 0.1 * 0.5 + 0.2, 1e-12);
  EXPECT_TRUE(find(cs, "expect_min_apex").pass);
  EXPECT_NEAR(find(cs, "expect_final_position_error").measured, 0.03, 1e-12);
  EXPECT_TRUE(find(cs, "expect_final_position_error").pass);

  x.min_distance = 1.31;
  x.max_distance = 1.29;
  x.min_apex = 0.56;
  x.position_tolerance = 0.02;
  const auto bad = outcome_checks(x, path(0.0), gait(true));
  EXPECT_FALSE(find(bad, "expect_min_distance").pass);
  EXPECT_FALSE(find(bad, "expect_max_distance").pass);
  EXPECT_FALSE(find(bad, "expect_min_apex").pass);
  EXPECT_FALSE(find(bad, "expect_final_position_error").pass);
}

TEST(OutcomeChecks, YawIsUnwrappedAlongThePath) {
  ExpectSpec x;
  x.final_yaw = 1.5 * M_PI;  // 270 degrees counter-clockwise
  x.yaw_tolerance = 0.05;
  auto cs = outcome_checks(x, path(1.5 * M_PI + 0.03), gait(true));
  EXPECT_NEAR(find(cs, "expect_final_yaw_error").measured, 0.03, 1e-9);
  EXPECT_TRUE(find(cs, "expect_final_yaw_error").pass);
  // Wrapped, 270 degrees would read as -90 and fail by 2 pi; a 90-degree turn is 180 degrees off.
  cs = outcome_checks(x, path(0.5 * M_PI), gait(true));
  EXPECT_NEAR(find(cs, "expect_final_yaw_error").measured, M_PI, 1e-9);
  EXPECT_FALSE(find(cs, "expect_final_yaw_error").pass);
}

TEST(OutcomeChecks, FlightNeedsEveryContactUnloaded) {
  ExpectSpec x;
  x.flight = true;
  auto cs = outcome_checks(x, path(0.0), gait(true));
  EXPECT_EQ(find(cs, "expect_flight_frames").measured, 5.0);
  EXPECT_TRUE(find(cs, "expect_flight_frames").pass);
  cs = outcome_checks(x, path(0.0), gait(false));
  EXPECT_EQ(find(cs, "expect_flight_frames").measured, 0.0);
  EXPECT_FALSE(find(cs, "expect_flight_frames").pass);
  x.flight = false;  // "never airborne" (a walk)
  EXPECT_TRUE(find(outcome_checks(x, path(0.0), gait(false)), "expect_flight_frames").pass);
  EXPECT_FALSE(find(outcome_checks(x, path(0.0), gait(true)), "expect_flight_frames").pass);
}

TEST(OutcomeChecks, FixedBaseHasNoRootToMeasure) {
  ExpectSpec x;
  x.min_distance = 1.0;
  ValidityReport r = gait(true);
  r.floating_base = false;
  const auto cs = outcome_checks(x, path(0.0), r);
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_FALSE(cs[0].pass);
}

}  // namespace
}  // namespace trajopt
