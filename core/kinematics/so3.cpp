#include "core/kinematics/so3.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace trajopt::so3 {

namespace {
// Below this angle the closed forms lose digits to cancellation (th - sin th ~ th^3/6) and the
// series, truncated after th^4 (next term ~ th^6/40320), are exact to double precision.
constexpr double kSmallAngle = 1e-2;

// alpha = (1 - cos th)/th^2, beta = (th - sin th)/th^3, and (d alpha/d th)/th, (d beta/d th)/th.
struct Coefficients {
  double alpha, beta, dalpha_over_th, dbeta_over_th;
};

Coefficients coefficients(double th) {
  const double th2 = th * th;
  if (th < kSmallAngle) {
    return {0.5 - th2 / 24.0 + th2 * th2 / 720.0, 1.0 / 6.0 - th2 / 120.0 + th2 * th2 / 5040.0,
            -1.0 / 12.0 + th2 / 180.0, -1.0 / 60.0 + th2 / 1260.0};
  }
  const double s = std::sin(th), c = std::cos(th);
  const double alpha = (1.0 - c) / th2;
  const double beta = (th - s) / (th2 * th);
  const double dalpha = (s * th - 2.0 * (1.0 - c)) / (th2 * th);          // d alpha / d th
  const double dbeta = ((1.0 - c) * th - 3.0 * (th - s)) / (th2 * th2);   // d beta / d th
  return {alpha, beta, dalpha / th, dbeta / th};
}
}  // namespace

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

Eigen::Vector3d vee(const Eigen::Matrix3d& S) { return {S(2, 1), S(0, 2), S(1, 0)}; }

Eigen::Matrix3d exp(const Eigen::Vector3d& w) {
  const double th = w.norm();
  const Eigen::Matrix3d W = skew(w);
  double a, b;  // sin(th)/th, (1 - cos th)/th^2
  if (th < kSmallAngle) {
    const double th2 = th * th;
    a = 1.0 - th2 / 6.0 + th2 * th2 / 120.0;
    b = 0.5 - th2 / 24.0 + th2 * th2 / 720.0;
  } else {
    a = std::sin(th) / th;
    b = (1.0 - std::cos(th)) / (th * th);
  }
  return Eigen::Matrix3d::Identity() + a * W + b * W * W;
}

Eigen::Vector3d log(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Eigen::Matrix3d left_jacobian(const Eigen::Vector3d& w) {
  const Coefficients c = coefficients(w.norm());
  const Eigen::Matrix3d W = skew(w);
  return Eigen::Matrix3d::Identity() + c.alpha * W + c.beta * W * W;
}

Eigen::Matrix3d left_jacobian_derivative(const Eigen::Vector3d& w, int n) {
  const Coefficients c = coefficients(w.norm());
  const Eigen::Matrix3d W = skew(w);
  const Eigen::Matrix3d E = skew(Eigen::Vector3d::Unit(n));
  // d th / d w_n = w_n / th, so d f(th)/d w_n = (f'(th)/th) w_n.
  return c.dalpha_over_th * w(n) * W + c.alpha * E + c.dbeta_over_th * w(n) * W * W +
         c.beta * (E * W + W * E);
}

Eigen::Matrix3d from_rpy(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d to_rpy(const Eigen::Matrix3d& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return {roll, pitch, yaw};
}

}  // namespace trajopt::so3
