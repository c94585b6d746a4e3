#pragma once
// The robot exactly as a description file states it (every link and joint, fixed joints
// included), before reduction. io/urdf_reader.cpp fills it; core/model/build_model.cpp reduces
// it to a RobotModel. Plain data, no behaviour.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/model/geometry.hpp"
#include "core/model/mass_moments.hpp"

namespace trajopt {

enum class JointKind { Revolute, Continuous, Prismatic, Fixed };

struct LinkDescription {
  std::string name;
  MassMoments moments;               // in the link frame (inertial origin rotation applied)
  std::vector<Geometry> collision;   // in the link frame
  std::vector<Geometry> visual;      // in the link frame
};

struct JointDescription {
  std::string name;
  JointKind kind = JointKind::Fixed;
  std::string parent, child;         // link names
  Eigen::Matrix3d R_origin = Eigen::Matrix3d::Identity();  // child joint frame in the parent link frame
  Eigen::Vector3d t_origin = Eigen::Vector3d::Zero();      // [m]
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();         // unit axis in the joint frame
  bool has_limits = false;           // position limits (revolute, prismatic)
  double lower = 0.0, upper = 0.0;   // [rad] or [m]
  double effort = 0.0;               // [N m] or [N]; 0 = not given
  double velocity = 0.0;             // [rad/s] or [m/s]; 0 = not given
};

struct RobotDescription {
  std::string name;
  std::string source;                // the file it was read from, for messages
  std::string root_link;
  std::vector<LinkDescription> links;
  std::vector<JointDescription> joints;
  // Joints the reader turned into fixed ones (mimic joints), with the value they were frozen at.
  std::vector<std::pair<std::string, double>> frozen_joints;
};

}  // namespace trajopt
