#pragma once
// A motion as the renderer needs it: per source frame the world pose of every reduced link,
// the centre of mass and the contact spheres' positions, forces and penetrations, plus what the
// overlays scale by. Sampled at any time by interpolation, so frames can be rendered at any
// frame rate (positions linearly, orientations by slerp).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace trajopt::render {

struct MotionFrame {
  double time = 0.0;                        // [s]
  std::vector<Eigen::Vector3d> link_p;      // world link origins [m], model link order
  std::vector<Eigen::Quaterniond> link_q;   // world link orientations
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  // [m]
  std::vector<Eigen::Vector3d> contact_p;   // sphere centres [m]
  std::vector<Eigen::Vector3d> contact_f;   // forces on the robot [N]
  std::vector<double> penetration;          // [m], negative = clearance
};

struct Motion {
  std::string name;                         // the task's name, for captions
  double dt = 0.01;                         // source frame spacing [s]
  std::vector<MotionFrame> frames;          // at t_i = i dt
  std::vector<double> contact_radius;       // [m], per sphere
  double weight = 0.0;                      // m |g| [N]: force arrows are scaled by it

  [[nodiscard]] double duration() const { return frames.empty() ? 0.0 : dt * static_cast<double>(frames.size() - 1); }
  // The state at time t [s] (clamped to the motion), interpolated between source frames.
  [[nodiscard]] MotionFrame sample(double t) const;
};

// The times of the frames of a video at `fps`: k / fps for k = 0 .. floor(duration fps).
std::vector<double> video_times(double duration, double fps);

}  // namespace trajopt::render
