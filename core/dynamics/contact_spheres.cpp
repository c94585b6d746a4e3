#include "core/dynamics/contact_spheres.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace trajopt {

namespace {

void add_box(std::vector<ContactSphere>& out, const ContactSphere& proto, const Geometry& g, const Eigen::Vector3d& center,
             const Eigen::Vector3d& half) {
  const double r = 0.5 * half.minCoeff();
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d s((c & 1) ? 1.0 : -1.0, (c & 2) ? 1.0 : -1.0, (c & 4) ? 1.0 : -1.0);
    ContactSphere cs = proto;
    cs.p = g.R * (center + s.cwiseProduct(half - Eigen::Vector3d::Constant(r))) + g.t;
    cs.radius = r;
    out.push_back(cs);
  }
}

}  // namespace

std::vector<ContactSphere> spheres_from_collision(const RobotModel& model, const std::string& name) {
  std::vector<ContactSphere> out;
  for (int k = 0; k < model.num_links(); ++k) {
    for (const Geometry& g : model.links[static_cast<size_t>(k)].collision) {
      if (g.owner != name) continue;
      ContactSphere proto;
      proto.link = k;
      const size_t first = out.size();
      switch (g.kind) {
        case Geometry::Kind::Sphere:
          proto.p = g.t;
          proto.radius = g.size.x();
          out.push_back(proto);
          break;
        case Geometry::Kind::Box:
          add_box(out, proto, g, Eigen::Vector3d::Zero(), 0.5 * g.size);
          break;
        case Geometry::Kind::Cylinder: {
          const double r = std::max(1e-3, 0.25 * std::min(g.size.x(), 0.5 * g.size.y()));
          for (int end = -1; end <= 1; end += 2)
            for (int q = 0; q < 4; ++q) {
              const double ang = q * std::numbers::pi / 2.0;
              ContactSphere cs = proto;
              const Eigen::Vector3d local((g.size.x() - r) * std::cos(ang), (g.size.x() - r) * std::sin(ang),
                                          end * (0.5 * g.size.y() - r));
              cs.p = g.R * local + g.t;
              cs.radius = r;
              out.push_back(cs);
            }
          break;
        }
        case Geometry::Kind::Mesh:
          if (g.bounds_valid) {
            const Eigen::Vector3d lo = g.bounds_min.cwiseProduct(g.scale), hi = g.bounds_max.cwiseProduct(g.scale);
            add_box(out, proto, g, 0.5 * (lo + hi), 0.5 * (hi - lo).cwiseAbs());
          }
          break;
      }
      for (size_t i = first; i < out.size(); ++i) out[i].name = name + "/" + std::to_string(i);
    }
  }
  return out;
}

std::vector<ContactSphere> leaf_contact_spheres(const RobotModel& model) {
  std::vector<bool> has_child(static_cast<size_t>(model.num_links()), false);
  for (const Link& l : model.links)
    if (l.parent >= 0) has_child[static_cast<size_t>(l.parent)] = true;
  std::vector<ContactSphere> out;
  for (const Frame& f : model.frames) {
    if (has_child[static_cast<size_t>(f.link)] || f.link == 0) continue;
    auto s = spheres_from_collision(model, f.name);
    out.insert(out.end(), s.begin(), s.end());
  }
  return out;
}

}  // namespace trajopt
