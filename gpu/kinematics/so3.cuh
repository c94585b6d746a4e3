#pragma once
// Device rotation helpers, mirroring core/kinematics/so3.cpp: exp of a rotation vector, its left Jacobian J_l
// and d J_l / d w_n, with the same small-angle series below the same threshold, and the rotation of Eigen's
// AngleAxis (forward kinematics of a revolute joint). Reads and writes only their arguments.
#include <cmath>

#include "gpu/kinematics/mat3.cuh"

namespace trajopt::gpu::so3 {

// As core: below this angle the closed forms lose digits and the series are exact to double precision.
constexpr double kSmallAngle = 1e-2;

struct Coefficients {
  double alpha, beta, dalpha_over_th, dbeta_over_th;
};

TRAJOPT_HD Coefficients coefficients(double th) {
  const double th2 = th * th;
  if (th < kSmallAngle) {
    return {0.5 - th2 / 24.0 + th2 * th2 / 720.0, 1.0 / 6.0 - th2 / 120.0 + th2 * th2 / 5040.0,
            -1.0 / 12.0 + th2 / 180.0, -1.0 / 60.0 + th2 / 1260.0};
  }
  const double s = sin(th), c = cos(th);
  const double alpha = (1.0 - c) / th2;
  const double beta = (th - s) / (th2 * th);
  const double dalpha = (s * th - 2.0 * (1.0 - c)) / (th2 * th);
  const double dbeta = ((1.0 - c) * th - 3.0 * (th - s)) / (th2 * th2);
  return {alpha, beta, dalpha / th, dbeta / th};
}

TRAJOPT_HD double norm(const V3& w) { return sqrt(squared_norm(w)); }

TRAJOPT_HD M3 exp(const V3& w) {
  const double th = norm(w);
  const M3 W = skew(w);
  double a, b;  // sin(th)/th, (1 - cos th)/th^2
  if (th < kSmallAngle) {
    const double th2 = th * th;
    a = 1.0 - th2 / 6.0 + th2 * th2 / 120.0;
    b = 0.5 - th2 / 24.0 + th2 * th2 / 720.0;
  } else {
    a = sin(th) / th;
    b = (1.0 - cos(th)) / (th * th);
  }
  return identity33() + a * W + (b * W) * W;
}

TRAJOPT_HD M3 left_jacobian(const V3& w) {
  const Coefficients c = coefficients(norm(w));
  const M3 W = skew(w);
  return identity33() + c.alpha * W + (c.beta * W) * W;
}

// d J_l(w) / d w_n.
TRAJOPT_HD M3 left_jacobian_derivative(const V3& w, int n) {
  const Coefficients c = coefficients(norm(w));
  const M3 W = skew(w);
  const M3 E = skew(unit3(n));
  return (c.dalpha_over_th * w[n]) * W + c.alpha * E + ((c.dbeta_over_th * w[n]) * W) * W + c.beta * (E * W + W * E);
}

// Eigen::AngleAxisd(angle, axis).toRotationMatrix(), term for term.
TRAJOPT_HD M3 angle_axis(double angle, const V3& axis) {
  const V3 sin_axis = sin(angle) * axis;
  const double c = cos(angle);
  const V3 cos1_axis = (1.0 - c) * axis;
  M3 R;
  double tmp = cos1_axis[0] * axis[1];
  R(0, 1) = tmp - sin_axis[2];
  R(1, 0) = tmp + sin_axis[2];
  tmp = cos1_axis[0] * axis[2];
  R(0, 2) = tmp + sin_axis[1];
  R(2, 0) = tmp - sin_axis[1];
  tmp = cos1_axis[1] * axis[2];
  R(1, 2) = tmp - sin_axis[0];
  R(2, 1) = tmp + sin_axis[0];
  R(0, 0) = cos1_axis[0] * axis[0] + c;
  R(1, 1) = cos1_axis[1] * axis[1] + c;
  R(2, 2) = cos1_axis[2] * axis[2] + c;
  return R;
}

}  // namespace trajopt::gpu::so3
