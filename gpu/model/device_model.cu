// Packing of a DynamicsModel into flat arrays and their upload to the device (device_model.hpp): the robot's
// per-link and per-coordinate arrays, the contact spheres, the terrain, the self-collision spheres and pairs and
// the parameters, in one int and one double array.
//
// Reads: DynamicsModel and its RobotModel (host). Writes: PackedModel (host); DeviceModel's buffers and view.
#include <algorithm>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>

#include "gpu/model/device_model.hpp"

namespace trajopt::gpu {

namespace {

DeviceContactParams to_device(const ContactParams& p) {
  return {p.stiffness, p.smoothing, p.friction, p.friction_smoothing, p.damping, p.damping_smoothing};
}

}  // namespace

PackedModel pack_model(const DynamicsModel& model) {
  if (!model.robot) throw std::invalid_argument("DeviceModel: DynamicsModel::robot is null");
  const RobotModel& robot = *model.robot;
  const int K = robot.num_links(), n = robot.num_coords(), C = static_cast<int>(model.contacts.size());
  const auto Ks = static_cast<size_t>(K);

  // Depths, levels and children (in decreasing index order: the CPU sums children from the last).
  std::vector<int> parent(Ks), coord(Ks), prismatic(Ks), depth(Ks, 0);
  std::vector<double> R_origin, t_origin, axis, mass, first, second;
  for (int k = 0; k < K; ++k) {
    const Link& l = robot.links[static_cast<size_t>(k)];
    if (k > 0 && (l.parent < 0 || l.parent >= k))
      throw std::invalid_argument("DeviceModel: link " + l.name + " is not in topological order");
    parent[static_cast<size_t>(k)] = l.parent;
    coord[static_cast<size_t>(k)] = l.coord;
    prismatic[static_cast<size_t>(k)] = l.prismatic ? 1 : 0;
    if (k > 0) depth[static_cast<size_t>(k)] = depth[static_cast<size_t>(l.parent)] + 1;
    R_origin.insert(R_origin.end(), l.R_origin.data(), l.R_origin.data() + 9);
    t_origin.insert(t_origin.end(), l.t_origin.data(), l.t_origin.data() + 3);
    axis.insert(axis.end(), l.axis.data(), l.axis.data() + 3);
    mass.push_back(l.moments.m);
    first.insert(first.end(), l.moments.s.data(), l.moments.s.data() + 3);
    second.insert(second.end(), l.moments.M.data(), l.moments.M.data() + 9);
  }
  const int max_depth = K > 0 ? *std::max_element(depth.begin(), depth.end()) : 0;
  std::vector<int> level_begin(static_cast<size_t>(max_depth) + 2, 0), level_links;
  for (int d = 0; d <= max_depth; ++d) {
    level_begin[static_cast<size_t>(d)] = static_cast<int>(level_links.size());
    for (int k = 0; k < K; ++k)
      if (depth[static_cast<size_t>(k)] == d) level_links.push_back(k);
  }
  level_begin[static_cast<size_t>(max_depth) + 1] = static_cast<int>(level_links.size());
  std::vector<int> child_begin(Ks + 1, 0), children;
  for (int k = 0; k < K; ++k) {
    child_begin[static_cast<size_t>(k)] = static_cast<int>(children.size());
    for (int c = K - 1; c > k; --c)
      if (parent[static_cast<size_t>(c)] == k) children.push_back(c);
  }
  child_begin[Ks] = static_cast<int>(children.size());
  std::vector<int> ancestor(Ks * Ks);
  for (int a = 0; a < K; ++a)
    for (int b = 0; b < K; ++b)
      ancestor[static_cast<size_t>(a) * Ks + static_cast<size_t>(b)] = robot.is_ancestor_or_self(a, b) ? 1 : 0;

  // Coordinates.
  if (static_cast<int>(robot.coord_link.size()) != n || static_cast<int>(robot.limits.size()) != n)
    throw std::invalid_argument("DeviceModel: coord_link / limits do not have one entry per coordinate");
  std::vector<int> limited;
  std::vector<double> lower, upper;
  for (const JointLimits& lim : robot.limits) {
    limited.push_back(lim.limited ? 1 : 0);
    lower.push_back(lim.lower);
    upper.push_back(lim.upper);
  }

  // Contact spheres, and per link the spheres on it in increasing index order.
  std::vector<int> contact_link;
  std::vector<double> contact_p, contact_radius;
  for (const ContactSphere& c : model.contacts) {
    if (c.link < 0 || c.link >= K) throw std::invalid_argument("DeviceModel: contact sphere " + c.name + " has no link");
    contact_link.push_back(c.link);
    contact_p.insert(contact_p.end(), c.p.data(), c.p.data() + 3);
    contact_radius.push_back(c.radius);
  }
  std::vector<int> link_contact_begin(Ks + 1, 0), link_contacts;
  for (int k = 0; k < K; ++k) {
    link_contact_begin[static_cast<size_t>(k)] = static_cast<int>(link_contacts.size());
    for (int c = 0; c < C; ++c)
      if (contact_link[static_cast<size_t>(c)] == k) link_contacts.push_back(c);
  }
  link_contact_begin[Ks] = static_cast<int>(link_contacts.size());

  // Terrain.
  const Terrain& tr = model.terrain;
  std::vector<DeviceStairs> stairs;
  for (const TerrainStairs& s : tr.stairs)
    stairs.push_back({{s.start.x(), s.start.y()}, {s.dir.x(), s.dir.y()}, s.height, s.depth, s.smoothing, s.steps});
  std::vector<DeviceBox> boxes;
  for (const TerrainBox& b : tr.boxes)
    boxes.push_back({{b.center.x(), b.center.y()}, b.cos_yaw, b.sin_yaw, {b.half.x(), b.half.y()}, b.top, b.smoothing});
  std::vector<DeviceHeightMap> maps;
  std::vector<double> map_z;
  for (const TerrainHeightMap& m : tr.height_maps) {
    if (m.nx < 1 || m.ny < 1 || m.z.size() != static_cast<size_t>(m.nx) * static_cast<size_t>(m.ny))
      throw std::invalid_argument("DeviceModel: a height map's samples do not match its nx x ny");
    maps.push_back({{m.origin.x(), m.origin.y()}, m.cell, m.nx, m.ny, static_cast<long long>(map_z.size())});
    map_z.insert(map_z.end(), m.z.begin(), m.z.end());
  }

  // Self-collision: the finalized pairs, link pairs and bounds, and per link its link pairs in ascending order.
  const SelfCollisionParams& sc = model.self_collision;
  const int S = static_cast<int>(model.self_spheres.size()), E = static_cast<int>(model.self_link_pairs.size());
  std::vector<int> self_link, pair_a, pair_b, lp_a, lp_b, lp_begin, lp_end, link_pair_begin(Ks + 1, 0), link_pairs;
  std::vector<double> self_p, self_r, bound_center, bound_radius;
  if (sc.enabled) {
    if (!model.self_pairs.empty() && (model.self_link_pairs.empty() || model.self_bound_radius.size() != Ks))
      throw std::invalid_argument("DeviceModel: self-collision is on but the DynamicsModel was not finalize()d");
    for (const SelfCollisionSphere& sp : model.self_spheres) {
      if (sp.link < 0 || sp.link >= K) throw std::invalid_argument("DeviceModel: a self-collision sphere has no link");
      self_link.push_back(sp.link);
      self_p.insert(self_p.end(), sp.p.data(), sp.p.data() + 3);
      self_r.push_back(sp.r);
    }
    for (const auto& [qa, qb] : model.self_pairs) {
      if (qa < 0 || qa >= S || qb < 0 || qb >= S)
        throw std::invalid_argument("DeviceModel: a self-collision pair names a sphere that does not exist");
      pair_a.push_back(qa);
      pair_b.push_back(qb);
    }
    for (const SelfCollisionLinkPair& lp : model.self_link_pairs) {
      lp_a.push_back(lp.a);
      lp_b.push_back(lp.b);
      lp_begin.push_back(lp.begin);
      lp_end.push_back(lp.end);
    }
    for (int k = 0; k < K; ++k) {
      link_pair_begin[static_cast<size_t>(k)] = static_cast<int>(link_pairs.size());
      for (int e = 0; e < E; ++e)
        if (lp_a[static_cast<size_t>(e)] == k || lp_b[static_cast<size_t>(e)] == k) link_pairs.push_back(e);
    }
    link_pair_begin[Ks] = static_cast<int>(link_pairs.size());
    for (int k = 0; k < K; ++k) {
      const Eigen::Vector3d& c = model.self_bound_center[static_cast<size_t>(k)];
      bound_center.insert(bound_center.end(), c.data(), c.data() + 3);
      bound_radius.push_back(model.self_bound_radius[static_cast<size_t>(k)]);
    }
  }

  // Pack: every array goes into one int or one double array, its view field remembered with its offset.
  PackedModel pm;
  const auto ints = [&](const int* DeviceModelView::*field, const std::vector<int>& v) {
    pm.int_fields.emplace_back(field, pm.ints.size());
    pm.ints.insert(pm.ints.end(), v.begin(), v.end());
  };
  const auto doubles = [&](const double* DeviceModelView::*field, const std::vector<double>& v) {
    pm.double_fields.emplace_back(field, pm.doubles.size());
    pm.doubles.insert(pm.doubles.end(), v.begin(), v.end());
  };
  using V = DeviceModelView;
  ints(&V::parent, parent);
  ints(&V::coord, coord);
  ints(&V::prismatic, prismatic);
  ints(&V::level_begin, level_begin);
  ints(&V::level_links, level_links);
  ints(&V::child_begin, child_begin);
  ints(&V::children, children);
  ints(&V::ancestor, ancestor);
  ints(&V::coord_link, robot.coord_link);
  ints(&V::limited, limited);
  ints(&V::contact_link, contact_link);
  ints(&V::link_contact_begin, link_contact_begin);
  ints(&V::link_contacts, link_contacts);
  ints(&V::self_link, self_link);
  ints(&V::pair_a, pair_a);
  ints(&V::pair_b, pair_b);
  ints(&V::lp_a, lp_a);
  ints(&V::lp_b, lp_b);
  ints(&V::lp_begin, lp_begin);
  ints(&V::lp_end, lp_end);
  ints(&V::link_pair_begin, link_pair_begin);
  ints(&V::link_pairs, link_pairs);
  doubles(&V::R_origin, R_origin);
  doubles(&V::t_origin, t_origin);
  doubles(&V::axis, axis);
  doubles(&V::mass, mass);
  doubles(&V::first, first);
  doubles(&V::second, second);
  doubles(&V::lower, lower);
  doubles(&V::upper, upper);
  doubles(&V::contact_p, contact_p);
  doubles(&V::contact_radius, contact_radius);
  doubles(&V::map_z, map_z);
  doubles(&V::self_p, self_p);
  doubles(&V::self_r, self_r);
  doubles(&V::bound_center, bound_center);
  doubles(&V::bound_radius, bound_radius);
  pm.stairs = std::move(stairs);
  pm.boxes = std::move(boxes);
  pm.maps = std::move(maps);

  DeviceModelView& v = pm.scalars;
  v.K = K;
  v.n = n;
  v.nr = robot.num_root();
  v.C = C;
  v.max_depth = max_depth;
  v.terrain_enabled = tr.enabled ? 1 : 0;
  v.ground_height = tr.ground_height;
  v.slope[0] = tr.slope.x();
  v.slope[1] = tr.slope.y();
  v.num_stairs = static_cast<int>(pm.stairs.size());
  v.num_boxes = static_cast<int>(pm.boxes.size());
  v.num_maps = static_cast<int>(pm.maps.size());
  v.self_enabled = sc.enabled ? 1 : 0;
  v.num_self_spheres = sc.enabled ? S : 0;
  v.num_link_pairs = sc.enabled ? E : 0;
  v.self_stiffness = sc.stiffness;
  v.self_smoothing = sc.smoothing;
  v.self_cutoff = sc.cutoff;
  v.contact = to_device(model.contact);
  v.limit_stiffness = model.limits.stiffness;
  v.limit_smoothing = model.limits.smoothing;
  v.limits_enabled = model.limits.enabled ? 1 : 0;
  for (int r = 0; r < 3; ++r) {
    v.gravity[r] = robot.gravity(r);
    v.base_t[r] = robot.base_t(r);
  }
  for (int e = 0; e < 9; ++e) v.base_R[e] = robot.base_R.data()[e];
  v.dt = model.dt;
  return pm;
}

DeviceModelView PackedModel::view(const int* int_base, const double* double_base, const DeviceStairs* stairs_base,
                                  const DeviceBox* boxes_base, const DeviceHeightMap* maps_base) const {
  DeviceModelView v = scalars;
  for (const auto& [field, offset] : int_fields) v.*field = int_base + offset;
  for (const auto& [field, offset] : double_fields) v.*field = double_base + offset;
  v.stairs = stairs_base;
  v.boxes = boxes_base;
  v.maps = maps_base;
  return v;
}

DeviceModel::DeviceModel(const DynamicsModel& model) {
  const PackedModel pm = pack_model(model);
  ints_.upload(pm.ints.data(), pm.ints.size());
  doubles_.upload(pm.doubles.data(), pm.doubles.size());
  stairs_.upload(pm.stairs.data(), pm.stairs.size());
  boxes_.upload(pm.boxes.data(), pm.boxes.size());
  maps_.upload(pm.maps.data(), pm.maps.size());
  view_ = pm.view(ints_.data(), doubles_.data(), stairs_.data(), boxes_.data(), maps_.data());
}

void DeviceModel::set_contact_params(const ContactParams& p) { view_.contact = to_device(p); }

}  // namespace trajopt::gpu
