#include "core/model/build_model.hpp"

#include <cmath>
#include <functional>
#include <map>
#include <string>

namespace trajopt {

namespace {

bool finite(const Eigen::MatrixXd& m) { return m.allFinite(); }

void check_moments(const RobotDescription& desc, const LinkDescription& l) {
  const MassMoments& mm = l.moments;
  if (!std::isfinite(mm.m) || !finite(mm.s) || !finite(mm.M))
    throw ModelError(desc.source + ": link '" + l.name + "': non-finite mass or inertia");
  if (mm.m < 0.0) throw ModelError(desc.source + ": link '" + l.name + "': negative mass");
  // A second moment that is not positive semi-definite (the triangle inequality broken) occurs
  // in published models; the reader warns about it and the dynamics stay defined.
}

Geometry placed(Geometry g, const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  g.t = R * g.t + t;
  g.R = R * g.R;
  return g;
}

}  // namespace

RobotModel build_model(const RobotDescription& desc, BaseType base) {
  std::map<std::string, size_t> link_index;
  for (size_t i = 0; i < desc.links.size(); ++i) {
    if (!link_index.emplace(desc.links[i].name, i).second)
      throw ModelError(desc.source + ": link '" + desc.links[i].name + "' is defined twice");
    check_moments(desc, desc.links[i]);
  }
  if (desc.links.empty()) throw ModelError(desc.source + ": the robot has no links");

  // Children of each link, and the joint above each link; a second parent means a loop.
  std::vector<std::vector<size_t>> child_joints(desc.links.size());
  std::vector<int> parent_joint(desc.links.size(), -1);
  for (size_t j = 0; j < desc.joints.size(); ++j) {
    const JointDescription& jd = desc.joints[j];
    const auto p = link_index.find(jd.parent);
    const auto c = link_index.find(jd.child);
    if (p == link_index.end())
      throw ModelError(desc.source + ": joint '" + jd.name + "': unknown parent link '" + jd.parent + "'");
    if (c == link_index.end())
      throw ModelError(desc.source + ": joint '" + jd.name + "': unknown child link '" + jd.child + "'");
    if (parent_joint[c->second] >= 0)
      throw ModelError(desc.source + ": joint '" + jd.name + "': link '" + jd.child +
                       "' already has a parent joint ('" +
                       desc.joints[static_cast<size_t>(parent_joint[c->second])].name +
                       "'): kinematic loops are not supported");
    if (jd.kind != JointKind::Fixed && (!jd.axis.allFinite() || jd.axis.norm() < 1e-12))
      throw ModelError(desc.source + ": joint '" + jd.name + "': zero or non-finite axis");
    if (jd.has_limits && !(jd.lower <= jd.upper))
      throw ModelError(desc.source + ": joint '" + jd.name + "': lower limit above upper limit");
    parent_joint[c->second] = static_cast<int>(j);
    child_joints[p->second].push_back(j);
  }
  std::vector<size_t> roots;
  for (size_t i = 0; i < desc.links.size(); ++i)
    if (parent_joint[i] < 0) roots.push_back(i);
  if (roots.empty()) throw ModelError(desc.source + ": every link has a parent: the joints form a kinematic loop");
  if (roots.size() > 1)
    throw ModelError(desc.source + ": the links form " + std::to_string(roots.size()) +
                     " separate trees (roots '" + desc.links[roots[0]].name + "' and '" +
                     desc.links[roots[1]].name + "'); a robot must be one tree");

  RobotModel model;
  model.name = desc.name;
  model.source = desc.source;
  model.base = base;
  model.frozen_joints = desc.frozen_joints;
  if (base == BaseType::Floating) {
    model.coord_names = {"root_x", "root_y", "root_z", "root_rx", "root_ry", "root_rz"};
    model.coord_link.assign(6, 0);
    model.limits.assign(6, JointLimits{});
  }

  // Depth-first from the root: pre-order keeps parents before children. Each URDF link is
  // placed in the reduced link ("body") it belongs to, with its pose in that body's frame.
  std::vector<bool> visited(desc.links.size(), false);
  const std::function<void(size_t, int, const Eigen::Matrix3d&, const Eigen::Vector3d&)> visit =
      [&](size_t li, int body, const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
        visited[li] = true;
        const LinkDescription& ld = desc.links[li];
        Link& b = model.links[static_cast<size_t>(body)];
        b.moments += ld.moments.transformed(R, t);
        for (Geometry g : ld.collision) {
          g.owner = ld.name;
          b.collision.push_back(placed(g, R, t));
        }
        for (Geometry g : ld.visual) {
          g.owner = ld.name;
          b.visual.push_back(placed(g, R, t));
        }
        if (b.name != ld.name) b.merged.push_back(ld.name);
        model.frames.push_back(Frame{ld.name, body, R, t});
        for (size_t ji : child_joints[li]) {
          const JointDescription& jd = desc.joints[ji];
          const size_t ci = link_index.at(jd.child);
          const Eigen::Matrix3d Ro = R * jd.R_origin;
          const Eigen::Vector3d to = R * jd.t_origin + t;
          if (jd.kind == JointKind::Fixed) {
            visit(ci, body, Ro, to);
            continue;
          }
          Link nl;
          nl.name = jd.child;
          nl.parent = body;
          nl.joint_name = jd.name;
          nl.prismatic = jd.kind == JointKind::Prismatic;
          nl.R_origin = Ro;
          nl.t_origin = to;
          nl.axis = jd.axis.normalized();
          nl.coord = model.num_coords();
          JointLimits lim;
          lim.limited = jd.kind != JointKind::Continuous && jd.has_limits;
          lim.lower = jd.lower;
          lim.upper = jd.upper;
          lim.effort = jd.effort;
          lim.velocity = jd.velocity;
          model.coord_names.push_back(jd.name);
          model.limits.push_back(lim);
          const int idx = model.num_links();
          model.coord_link.push_back(idx);
          model.links.push_back(nl);
          visit(ci, idx, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
        }
      };
  Link root;
  root.name = desc.links[roots[0]].name;
  model.links.push_back(root);
  visit(roots[0], 0, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
  for (size_t i = 0; i < desc.links.size(); ++i)
    if (!visited[i])
      throw ModelError(desc.source + ": link '" + desc.links[i].name +
                       "' is not reachable from the root: the joints form a kinematic loop");
  if (model.num_coords() == 0)
    throw ModelError(desc.source + ": a fixed-base robot with no moving joint has nothing to optimize");
  return model;
}

}  // namespace trajopt
