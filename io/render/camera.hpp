#pragma once
// Where the camera is at each moment of a video, and the matrices that project the world onto
// the image. Modes:
//   follow  the default: a three-quarter view from the front right that tracks the centre of
//           mass smoothly (Gaussian-smoothed over a second, so gait bobbing does not shake it);
//   fixed   one camera for the whole video, framing the robot's whole path;
//   side    a nearly level view from the right side (-y), tracking as follow does;
//   top     looking straight down, tracking as follow does.
// World frame z up, metres; the camera looks along -z of its own frame (OpenGL conventions).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "io/render/motion.hpp"

namespace trajopt::render {

enum class CameraMode { Follow, Fixed, Side, Top };

// "follow", "fixed", "side" or "top"; anything else is an std::invalid_argument naming the choices.
CameraMode parse_camera_mode(const std::string& name);
const char* to_string(CameraMode mode);
// The accepted names, for messages and option checks.
inline std::vector<std::string> camera_mode_names() { return {"follow", "fixed", "side", "top"}; }

struct CameraPose {
  Eigen::Vector3d eye = Eigen::Vector3d(3, -3, 2);
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  double fov_y = 0.6981317;  // vertical field of view [rad] (40 degrees)

  // World -> clip space for an image of aspect ratio width / height.
  [[nodiscard]] Eigen::Matrix4f view() const;
  [[nodiscard]] Eigen::Matrix4f projection(double aspect) const;
  [[nodiscard]] Eigen::Matrix4f view_projection(double aspect) const { return projection(aspect) * view(); }
  // Pixel coordinates (x right, y down, origin top-left) of world point p; false when behind.
  bool project(const Eigen::Vector3d& p, int width, int height, Eigen::Vector2d& pixel) const;
};

class CameraTrack {
 public:
  // `robot_size` [m] is the robot's largest extent; `aspect` the image width / height.
  CameraTrack(const Motion& motion, CameraMode mode, double robot_size, double aspect);
  [[nodiscard]] CameraPose at(double t) const;
  // The smoothed centre of mass the tracking modes aim at, at time t.
  [[nodiscard]] Eigen::Vector3d smoothed_com(double t) const;

 private:
  const Motion* motion_;
  CameraMode mode_;
  double size_, aspect_;
  std::vector<Eigen::Vector3d> smooth_;   // per source frame
  CameraPose fixed_;
};

}  // namespace trajopt::render
