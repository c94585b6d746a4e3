#include "io/render/robot_scene.hpp"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <map>

#include "io/render/primitive_meshes.hpp"

namespace trajopt::render {

namespace {

Eigen::Matrix4f placement(const Geometry& g, const Eigen::Vector3d& scale = Eigen::Vector3d::Ones()) {
  Eigen::Matrix4f T = Eigen::Matrix4f::Identity();
  T.topLeftCorner<3, 3>() = (g.R * scale.asDiagonal()).cast<float>();
  T.topRightCorner<3, 1>() = g.t.cast<float>();
  return T;
}

Eigen::Vector4f color_of(const Geometry& g) { return g.has_rgba ? Eigen::Vector4f(g.rgba.cast<float>()) : default_robot_color(); }

class Builder {
 public:
  Builder(const RobotModel& model, MeshCache& cache) : model_(model), cache_(cache) {}

  RobotScene take() { return std::move(scene_); }

  // Adds geometry `g` of link `link` tinted `tint`; false when it is a mesh that cannot be drawn.
  bool add(int link, const Geometry& g, const Eigen::Vector4f& tint, bool placeholder) {
    RobotPart part;
    part.link = link;
    part.placeholder = placeholder;
    const Eigen::Vector4f white(1, 1, 1, 1);
    switch (g.kind) {
      case Geometry::Kind::Box:
        part.mesh = add_mesh(box_mesh(g.size.cast<float>(), white));
        break;
      case Geometry::Kind::Cylinder:
        part.mesh = add_mesh(cylinder_mesh(static_cast<float>(g.size.x()), static_cast<float>(g.size.y()), white));
        break;
      case Geometry::Kind::Sphere:
        part.mesh = add_mesh(sphere_mesh(static_cast<float>(g.size.x()), white));
        break;
      case Geometry::Kind::Mesh: {
        if (g.mesh_path.empty()) return false;  // not found: the URDF reader said so
        const MeshCache::Entry e = cache_.get(g.mesh_path);
        if (!e.mesh) {
          if (e.first_failure) failed_files_[g.mesh_path] = e.error;
          return false;
        }
        const auto [it, fresh] = file_mesh_.try_emplace(g.mesh_path, -1);
        if (fresh) {
          it->second = static_cast<int>(scene_.meshes.size());
          scene_.meshes.push_back(std::shared_ptr<const TriangleMesh>(e.mesh, &e.mesh->mesh));
        }
        part.mesh = it->second;
        part.local = placement(g, g.scale);
        part.tint = e.mesh->has_materials ? white : tint;
        scene_.parts.push_back(part);
        return true;
      }
    }
    part.local = placement(g);
    part.tint = tint;
    scene_.parts.push_back(part);
    return true;
  }

  // A visual mesh that cannot be drawn: the same URDF link's collision geometry, else the
  // mesh's bounding box, else a small cube at its origin. Returns what was drawn, for the log.
  std::string add_fallback(int link, const Geometry& g) {
    const Eigen::Vector4f tint = color_of(g);
    bool any = false;
    for (const Geometry& c : model_.links[static_cast<size_t>(link)].collision)
      if (c.owner == g.owner) any = add(link, c, tint, true) || any;
    if (any) return "its collision geometry";
    Geometry box = g;
    box.kind = Geometry::Kind::Box;
    if (g.bounds_valid) {
      const Eigen::Vector3d lo = g.bounds_min.cwiseProduct(g.scale), hi = g.bounds_max.cwiseProduct(g.scale);
      box.size = (hi - lo).cwiseAbs();
      box.t = g.t + g.R * (0.5 * (lo + hi));
      add(link, box, tint, true);
      return "its bounding box";
    }
    box.size = Eigen::Vector3d::Constant(kPlaceholderSize);
    add(link, box, tint, true);
    return "a 4 cm cube";
  }

  void report() const {
    for (const auto& [path, error] : failed_files_)
      spdlog::warn("{}: mesh could not be read ({}); drawn as its link's collision geometry or a box instead", path, error);
  }

 private:
  static constexpr double kPlaceholderSize = 0.04;  // [m]

  int add_mesh(TriangleMesh m) {
    scene_.meshes.push_back(std::make_shared<const TriangleMesh>(std::move(m)));
    return static_cast<int>(scene_.meshes.size()) - 1;
  }

  const RobotModel& model_;
  MeshCache& cache_;
  RobotScene scene_;
  std::map<std::string, int> file_mesh_;
  std::map<std::string, std::string> failed_files_;
};

}  // namespace

int RobotScene::num_placeholders() const {
  int n = 0;
  for (const RobotPart& p : parts) n += p.placeholder ? 1 : 0;
  return n;
}

RobotScene build_robot_scene(const RobotModel& model, MeshCache& cache) {
  Builder b(model, cache);
  bool any_visual = false;
  for (const Link& l : model.links) any_visual = any_visual || !l.visual.empty();
  for (int k = 0; k < model.num_links(); ++k) {
    const Link& link = model.links[static_cast<size_t>(k)];
    // A robot without any visual geometry is drawn from its collision geometry.
    const std::vector<Geometry>& shapes = any_visual ? link.visual : link.collision;
    for (const Geometry& g : shapes) {
      if (b.add(k, g, color_of(g), false)) continue;
      const std::string what = b.add_fallback(k, g);
      spdlog::debug("link '{}': mesh '{}' drawn as {}", link.name, g.mesh_uri, what);
    }
  }
  b.report();
  return b.take();
}

}  // namespace trajopt::render
