#pragma once
// A flat device copy of DynamicsModel (core/dynamics/dynamics_model.hpp with the RobotModel of
// core/model/robot_model.hpp), uploaded once per task. Kernels take a DeviceModelView by value: plain
// pointers into device memory plus the scalars, so that no kernel touches a host structure.
// The contact-force parameters live in the view itself and can be changed at any time
// (set_contact_params); everything else is fixed after construction.
//
// Reads: DynamicsModel (host). Writes: device arrays owned by DeviceModel.
// Plain C++ (no CUDA syntax): the device pointers are ordinary pointers.
#include <cstddef>
#include <utility>
#include <vector>

#include "core/dynamics/dynamics_model.hpp"
#include "gpu/util/device_buffer.hpp"

namespace trajopt::gpu {

// Terrain pieces of core/dynamics/terrain.hpp, as plain arrays.
struct DeviceStairs {
  double start[2], dir[2];
  double height, depth, smoothing;
  int steps;
};
struct DeviceBox {
  double center[2];
  double cos_yaw, sin_yaw;
  double half[2];
  double top, smoothing;
};
struct DeviceHeightMap {
  double origin[2];
  double cell;
  int nx, ny;
  long long offset;  // index of sample (0, 0) in DeviceModelView::map_z
};

// core/dynamics/contact_force.hpp ContactParams.
struct DeviceContactParams {
  double stiffness, smoothing, friction, friction_smoothing, damping, damping_smoothing;
};

struct DeviceModelView {
  // Sizes: links K, coordinates n, root coordinates nr (6 floating, 0 fixed), contact spheres C.
  int K = 0, n = 0, nr = 0, C = 0;
  int max_depth = 0;                    // deepest link's depth (root 0)
  // Per link k (topological order): parent (-1 root), coordinate (-1 root), prismatic flag, depth.
  const int* parent = nullptr;
  const int* coord = nullptr;
  const int* prismatic = nullptr;
  // Links sorted by depth: level_links[level_begin[d] .. level_begin[d+1]) have depth d (sized max_depth + 2).
  const int* level_begin = nullptr;
  const int* level_links = nullptr;
  // Children of link k, in decreasing index order (the CPU's subtree-sum order): children[child_begin[k] ..
  // child_begin[k+1]).
  const int* child_begin = nullptr;
  const int* children = nullptr;
  // Joint geometry (column-major 3x3 per link, 3-vectors per link).
  const double* R_origin = nullptr;     // [9K]
  const double* t_origin = nullptr;     // [3K] [m]
  const double* axis = nullptr;         // [3K] unit, joint frame
  // Mass moments per link, in the link frame: m [kg], s [kg m], M [kg m^2] (column-major).
  const double* mass = nullptr;         // [K]
  const double* first = nullptr;        // [3K]
  const double* second = nullptr;       // [9K]
  // ancestor[a * K + b] = 1 when link a is b or an ancestor of b.
  const int* ancestor = nullptr;
  // Per coordinate: its link; joint limits (limited flag, lower, upper).
  const int* coord_link = nullptr;      // [n]
  const int* limited = nullptr;         // [n]
  const double* lower = nullptr;        // [n]
  const double* upper = nullptr;        // [n]
  // Contact spheres: link, centre in the link frame [m], radius [m]; and per link the spheres on it, in
  // increasing index order (the CPU's accumulation order): link_contacts[link_contact_begin[k] .. [k+1]).
  const int* contact_link = nullptr;    // [C]
  const double* contact_p = nullptr;    // [3C]
  const double* contact_radius = nullptr;  // [C]
  const int* link_contact_begin = nullptr; // [K + 1]
  const int* link_contacts = nullptr;      // [C]
  // Terrain.
  int terrain_enabled = 1;
  double ground_height = 0.0;           // [m]
  double slope[2] = {0.0, 0.0};
  int num_stairs = 0, num_boxes = 0, num_maps = 0;
  const DeviceStairs* stairs = nullptr;
  const DeviceBox* boxes = nullptr;
  const DeviceHeightMap* maps = nullptr;
  const double* map_z = nullptr;        // all height maps' samples, row-major each [m]
  // Self-collision (P_self, core/dynamics/self_collision.hpp), when self_enabled: spheres S (link, centre in the
  // link frame [m], radius [m]); sphere pairs (sphere indices, grouped by link pair as DynamicsModel::finalize()
  // orders them); link pairs E (links a < b, their sphere pairs [begin, end)); per link its bounding sphere (radius 0:
  // none) and the link pairs it belongs to, ascending: link_pairs[link_pair_begin[k] .. [k+1]).
  int self_enabled = 0;
  int num_self_spheres = 0, num_link_pairs = 0;
  const int* self_link = nullptr;          // [S]
  const double* self_p = nullptr;          // [3S]
  const double* self_r = nullptr;          // [S]
  const int* pair_a = nullptr;             // [pairs]
  const int* pair_b = nullptr;             // [pairs]
  const int* lp_a = nullptr;               // [E]
  const int* lp_b = nullptr;               // [E]
  const int* lp_begin = nullptr;           // [E]
  const int* lp_end = nullptr;             // [E]
  const double* bound_center = nullptr;    // [3K] [m]
  const double* bound_radius = nullptr;    // [K] [m]
  const int* link_pair_begin = nullptr;    // [K + 1]
  const int* link_pairs = nullptr;         // [2E]
  double self_stiffness = 0.0, self_smoothing = 1.0, self_cutoff = 0.0;
  // Parameters.
  DeviceContactParams contact{};
  double limit_stiffness = 0.0, limit_smoothing = 1.0;
  int limits_enabled = 0;
  double gravity[3] = {0.0, 0.0, 0.0};  // [m/s^2]
  double base_R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};  // fixed base pose, column-major
  double base_t[3] = {0.0, 0.0, 0.0};   // [m]
  double dt = 0.01;                     // [s]
};

// The model as flat host arrays, and the view onto wherever they were copied (device or, in tests, host memory).
struct PackedModel {
  std::vector<int> ints;
  std::vector<double> doubles;
  std::vector<DeviceStairs> stairs;
  std::vector<DeviceBox> boxes;
  std::vector<DeviceHeightMap> maps;
  DeviceModelView scalars;  // sizes and parameters; no pointers set
  std::vector<std::pair<const int* DeviceModelView::*, size_t>> int_fields;        // field, offset in ints
  std::vector<std::pair<const double* DeviceModelView::*, size_t>> double_fields;  // field, offset in doubles

  [[nodiscard]] DeviceModelView view(const int* int_base, const double* double_base, const DeviceStairs* stairs_base,
                                     const DeviceBox* boxes_base, const DeviceHeightMap* maps_base) const;
};

// Throws std::invalid_argument on an inconsistent model (self-collision on without finalize(), say).
PackedModel pack_model(const DynamicsModel& model);

class DeviceModel {
 public:
  // Uploads the model (blocking copies). With self-collision on, the model must have been finalize()d.
  explicit DeviceModel(const DynamicsModel& model);
  void set_contact_params(const ContactParams& p);
  [[nodiscard]] const DeviceModelView& view() const { return view_; }

 private:
  DeviceModelView view_;
  DeviceBuffer<int> ints_;
  DeviceBuffer<double> doubles_;
  DeviceBuffer<DeviceStairs> stairs_;
  DeviceBuffer<DeviceBox> boxes_;
  DeviceBuffer<DeviceHeightMap> maps_;
};

}  // namespace trajopt::gpu
