#pragma once
// The start-up ramp of a velocity target. Every task starts at rest, so a target velocity (or
// turning rate) held from t = 0 asks for an infinite acceleration: the optimizer paid for it
// with a kick in the first frames (the shipped quadruped trot: the root at 1.1 m/s after 20 ms,
// the knees at 85 rad/s and the peak torque, speed and penetration of the whole motion in
// frames 1-2). The target is therefore scaled by s(t), rising smoothly from 0 to 1 over the ramp
// duration T (smoothstep 3u^2 - 2u^3, u = t / T: zero acceleration at both ends, peak 1.5 v / T),
// and a target heading turns by rate x D(t), D the integral of s. T = 0: the full target from t = 0.
// Mirrored on the device in gpu/optim/device_terms.cuh.
#include <algorithm>

namespace trajopt {

// s(t) [-] for a ramp of duration T [s].
inline double ramp_factor(double t, double T) {
  if (!(T > 0.0) || t >= T) return 1.0;
  const double u = std::max(0.0, t / T);
  return u * u * (3.0 - 2.0 * u);
}

// D(t) = integral of s from 0 to t [s]: the time the full target would take to cover the same ground.
inline double ramp_distance(double t, double T) {
  if (!(T > 0.0)) return t;
  if (t >= T) return t - 0.5 * T;
  const double u = std::max(0.0, t / T);
  return T * u * u * u * (1.0 - 0.5 * u);
}

}  // namespace trajopt
