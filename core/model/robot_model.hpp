#pragma once
// The reduced robot the computations use (method.md section 1): fixed joints merged into their
// parents, so every link but the root has exactly one moving joint, and links are stored in
// topological order (parent index < child index). Plain data shared by every backend.
//
// Coordinates x in R^n: for a floating base the first 6 are the root translation [m] and the
// root rotation vector [rad] (R_root = exp([w]x)); then one coordinate per moving joint, in link
// order. A fixed base has no root coordinates.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/model/geometry.hpp"
#include "core/model/mass_moments.hpp"

namespace trajopt {

enum class BaseType { Floating, Fixed };

struct Link {
  std::string name;
  int parent = -1;                   // index of the parent link, -1 for the root
  // Joint to the parent (absent for the root): its URDF name, kind (Revolute, Continuous or
  // Prismatic), its origin in the parent link frame and its unit axis in the joint frame.
  std::string joint_name;
  bool prismatic = false;
  Eigen::Matrix3d R_origin = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  int coord = -1;                    // index of the joint coordinate in x, -1 for the root
  MassMoments moments;               // merged, in the link frame
  std::vector<Geometry> collision;   // merged, in the link frame
  std::vector<Geometry> visual;
  std::vector<std::string> merged;   // names of the URDF links merged into this one
};

// A named frame rigidly attached to a link: every URDF link, merged ones included, so that a
// task can name a foot or a tool frame that a fixed joint hangs off.
struct Frame {
  std::string name;
  int link = 0;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

struct JointLimits {
  bool limited = false;
  double lower = 0.0, upper = 0.0;   // [rad] or [m]
  double effort = 0.0;               // [N m] or [N], 0 = unlimited / not given
  double velocity = 0.0;             // [rad/s] or [m/s], 0 = not given
};

struct RobotModel {
  std::string name;
  std::string source;
  BaseType base = BaseType::Floating;
  std::vector<Link> links;           // topological order, links[0] is the root
  std::vector<Frame> frames;
  // Per coordinate: its name ("root_x", ..., "root_rz", then joint names), its link, limits.
  std::vector<std::string> coord_names;
  std::vector<int> coord_link;
  std::vector<JointLimits> limits;
  std::vector<std::pair<std::string, double>> frozen_joints;  // see RobotDescription
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.81);  // [m/s^2]
  // Pose of the root link in the world for a fixed base (identity unless the task places it).
  Eigen::Matrix3d base_R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d base_t = Eigen::Vector3d::Zero();

  [[nodiscard]] int num_coords() const { return static_cast<int>(coord_names.size()); }
  [[nodiscard]] int num_root() const { return base == BaseType::Floating ? 6 : 0; }
  [[nodiscard]] int num_actuated() const { return num_coords() - num_root(); }
  [[nodiscard]] int num_links() const { return static_cast<int>(links.size()); }
  [[nodiscard]] double total_mass() const;
  [[nodiscard]] int find_link(const std::string& name) const;   // -1 when absent
  [[nodiscard]] int find_frame(const std::string& name) const;  // -1 when absent
  [[nodiscard]] int find_coord(const std::string& name) const;  // -1 when absent
  // True when link a is b or an ancestor of b.
  [[nodiscard]] bool is_ancestor_or_self(int a, int b) const;
};

}  // namespace trajopt
