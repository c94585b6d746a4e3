#include "io/render/camera.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace trajopt::render {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kSmoothingSigma = 0.5;                       // [s] of the Gaussian on the COM
constexpr double kFollowAzimuth = -60.0 * kPi / 180.0;        // camera direction seen from the target
constexpr double kFollowElevation = 20.0 * kPi / 180.0;
constexpr double kSideElevation = 6.0 * kPi / 180.0;
constexpr double kRobotFraction = 0.5;                        // of the image height the robot spans

Eigen::Vector3d direction(double azimuth, double elevation) {
  return {std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth), std::sin(elevation)};
}

}  // namespace

CameraMode parse_camera_mode(const std::string& name) {
  if (name == "follow") return CameraMode::Follow;
  if (name == "fixed") return CameraMode::Fixed;
  if (name == "side") return CameraMode::Side;
  if (name == "top") return CameraMode::Top;
  throw std::invalid_argument("unknown camera '" + name + "': expected follow, fixed, side or top");
}

const char* to_string(CameraMode mode) {
  switch (mode) {
    case CameraMode::Follow: return "follow";
    case CameraMode::Fixed: return "fixed";
    case CameraMode::Side: return "side";
    case CameraMode::Top: return "top";
  }
  return "?";
}

Eigen::Matrix4f CameraPose::view() const {
  const Eigen::Vector3d f = (target - eye).normalized();
  Eigen::Vector3d s = f.cross(up);
  if (s.norm() < 1e-9) s = f.cross(Eigen::Vector3d::UnitY());  // looking along up: any side will do
  s.normalize();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d V = Eigen::Matrix4d::Identity();
  V.block<1, 3>(0, 0) = s.transpose();
  V.block<1, 3>(1, 0) = u.transpose();
  V.block<1, 3>(2, 0) = -f.transpose();
  V(0, 3) = -s.dot(eye);
  V(1, 3) = -u.dot(eye);
  V(2, 3) = f.dot(eye);
  return V.cast<float>();
}

Eigen::Matrix4f CameraPose::projection(double aspect) const {
  // Near and far planes from the distance to the target: depth precision where it matters.
  const double dist = (target - eye).norm();
  const double n = std::max(0.01, 0.02 * dist), f = std::max(100.0, 50.0 * dist);
  const double t = 1.0 / std::tan(0.5 * fov_y);
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = t / aspect;
  P(1, 1) = t;
  P(2, 2) = -(f + n) / (f - n);
  P(2, 3) = -2.0 * f * n / (f - n);
  P(3, 2) = -1.0;
  return P.cast<float>();
}

bool CameraPose::project(const Eigen::Vector3d& p, int width, int height, Eigen::Vector2d& pixel) const {
  const Eigen::Vector4f c = view_projection(static_cast<double>(width) / height) * Eigen::Vector4f(
                                                                                       static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()), 1.0f);
  if (c.w() <= 0.0f) return false;
  const double x = c.x() / c.w(), y = c.y() / c.w();
  pixel = {(x * 0.5 + 0.5) * width, (0.5 - y * 0.5) * height};
  return true;
}

CameraTrack::CameraTrack(const Motion& motion, CameraMode mode, double robot_size, double aspect)
    : motion_(&motion), mode_(mode), size_(std::max(robot_size, 0.05)), aspect_(aspect) {
  const size_t F = motion.frames.size();
  if (F == 0) throw std::invalid_argument("CameraTrack: the motion has no frames");
  // Gaussian smoothing of the COM with weights renormalized at the ends (no pull towards 0).
  const double sigma_frames = kSmoothingSigma / motion.dt;
  const auto half = static_cast<long>(std::ceil(3.0 * sigma_frames));
  smooth_.resize(F);
  for (size_t i = 0; i < F; ++i) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double wsum = 0.0;
    const long lo = std::max(0L, static_cast<long>(i) - half), hi = std::min(static_cast<long>(F) - 1, static_cast<long>(i) + half);
    for (long j = lo; j <= hi; ++j) {
      const double d = static_cast<double>(j - static_cast<long>(i)) / sigma_frames;
      const double w = std::exp(-0.5 * d * d);
      sum += w * motion.frames[static_cast<size_t>(j)].com;
      wsum += w;
    }
    smooth_[i] = sum / wsum;
  }
  // Fixed: aim at the middle of everything the robot covers, far enough to frame it all.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e30), hi = Eigen::Vector3d::Constant(-1e30);
  for (const MotionFrame& f : motion.frames)
    for (const Eigen::Vector3d& p : f.link_p) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  lo.array() -= 0.5 * size_;
  hi.array() += 0.5 * size_;
  const double radius = 0.5 * (hi - lo).norm();
  const double half_fov = 0.5 * std::min(fixed_.fov_y, 2.0 * std::atan(std::tan(0.5 * fixed_.fov_y) * aspect_));
  fixed_.target = 0.5 * (lo + hi);
  fixed_.eye = fixed_.target + radius / std::sin(half_fov) * direction(kFollowAzimuth, kFollowElevation);
}

Eigen::Vector3d CameraTrack::smoothed_com(double t) const {
  const double u = std::clamp(t / motion_->dt, 0.0, static_cast<double>(smooth_.size() - 1));
  const auto i = std::min(static_cast<size_t>(u), smooth_.size() - 1);
  const size_t j = std::min(i + 1, smooth_.size() - 1);
  const double w = u - static_cast<double>(i);
  return (1.0 - w) * smooth_[i] + w * smooth_[j];
}

CameraPose CameraTrack::at(double t) const {
  if (mode_ == CameraMode::Fixed) return fixed_;
  CameraPose c;
  c.target = smoothed_com(t);
  // Far enough that the robot spans kRobotFraction of the image height (or width if narrower).
  const double half_fov = 0.5 * std::min(c.fov_y, 2.0 * std::atan(std::tan(0.5 * c.fov_y) * aspect_));
  const double dist = size_ / (kRobotFraction * 2.0 * std::tan(half_fov));
  switch (mode_) {
    case CameraMode::Follow: c.eye = c.target + dist * direction(kFollowAzimuth, kFollowElevation); break;
    case CameraMode::Side: c.eye = c.target + dist * direction(-0.5 * kPi, kSideElevation); break;
    case CameraMode::Top:
      c.eye = c.target + dist * Eigen::Vector3d::UnitZ();
      c.up = Eigen::Vector3d::UnitY();
      break;
    case CameraMode::Fixed: break;
  }
  return c;
}

}  // namespace trajopt::render
