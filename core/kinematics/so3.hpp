#pragma once
// Rotation helpers (method.md section 1): the exponential map of a rotation vector, its left
// Jacobian J_l(w) with d exp([w]x)/dw_m = [J_l(w) e_m]x exp([w]x), and the derivative of J_l
// that the second-order terms of the dynamics derivatives need. Below a small angle the
// coefficient functions switch to their Taylor series, so everything is smooth through w = 0.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace trajopt::so3 {

Eigen::Matrix3d skew(const Eigen::Vector3d& v);
// (S32, S13, S21) of a matrix: the inverse of skew on skew-symmetric matrices.
Eigen::Vector3d vee(const Eigen::Matrix3d& S);
Eigen::Matrix3d exp(const Eigen::Vector3d& w);
// Rotation vector of R with angle in [0, pi].
Eigen::Vector3d log(const Eigen::Matrix3d& R);
Eigen::Matrix3d left_jacobian(const Eigen::Vector3d& w);
// d J_l(w) / d w_n.
Eigen::Matrix3d left_jacobian_derivative(const Eigen::Vector3d& w, int n);
// Roll-pitch-yaw (URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll)).
Eigen::Matrix3d from_rpy(const Eigen::Vector3d& rpy);
Eigen::Vector3d to_rpy(const Eigen::Matrix3d& R);

}  // namespace trajopt::so3
