#include "core/dynamics/self_collision.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>


namespace trajopt {

namespace {

constexpr double kMaxSpacing = 1.5;  // neighbouring centres at most 1.5 radii apart...
constexpr int kMaxOnAxis = 8;        // ...but at most 8 on a rod's axis
constexpr int kMaxPerAxis = 4;       // and 4 along each axis of a box

// Evenly spaced centres on [-span, span], at most spacing apart (at most max_count).
std::vector<double> spread(double span, double spacing, int max_count = kMaxPerAxis) {
  const int count = span <= 0.0 ? 1 : std::min(max_count, 1 + static_cast<int>(std::ceil(2.0 * span / spacing - 1e-9)));
  std::vector<double> out;
  for (int c = 0; c < count; ++c) out.push_back(count == 1 ? 0.0 : -span + 2.0 * span * c / (count - 1));
  return out;
}

// Grid of spheres of radius min(half) inscribed in a box (centre, half extents in the
// geometry frame g).
void add_box(std::vector<SelfCollisionSphere>& out, int link, const Geometry& g, const Eigen::Vector3d& center,
             const Eigen::Vector3d& half) {
  const double r = half.minCoeff();
  if (r <= 0.0) return;
  const std::vector<double> x = spread(half.x() - r, kMaxSpacing * r), y = spread(half.y() - r, kMaxSpacing * r),
                            z = spread(half.z() - r, kMaxSpacing * r);
  for (double px : x)
    for (double py : y)
      for (double pz : z) out.push_back({link, g.R * (center + Eigen::Vector3d(px, py, pz)) + g.t, r});
}

void add_cylinder(std::vector<SelfCollisionSphere>& out, int link, const Geometry& g) {
  const double R = g.size.x(), half_length = 0.5 * g.size.y();
  if (R <= 0.0 || half_length <= 0.0) return;
  if (half_length >= R) {  // a rod: a chain on the axis
    for (double z : spread(half_length - R, kMaxSpacing * R, kMaxOnAxis)) out.push_back({link, g.R * Eigen::Vector3d(0, 0, z) + g.t, R});
    return;
  }
  // A disc: rings of spheres of radius L/2 from the rim inwards, then one at the centre.
  const double r = half_length, s = kMaxSpacing * r;
  for (double rho = R - r; rho > 0.5 * s; rho -= s) {
    const int count = std::max(3, static_cast<int>(std::ceil(2.0 * std::numbers::pi * rho / s - 1e-9)));
    for (int c = 0; c < count; ++c) {
      const double ang = 2.0 * std::numbers::pi * c / count;
      out.push_back({link, g.R * Eigen::Vector3d(rho * std::cos(ang), rho * std::sin(ang), 0.0) + g.t, r});
    }
  }
  out.push_back({link, g.t, r});
}

}  // namespace

SelfCollisionTerm self_collision_pair(const SelfCollisionParams& p, const Eigen::Vector3d& d, double rsum,
                                      bool derivatives) {
  SelfCollisionTerm t;
  const double rho = d.norm();
  t.overlap = rsum - rho;
  if (t.overlap < -p.cutoff * p.smoothing || rho < 1e-12) return t;
  t.active = true;
  // softplus and logistic (contact_force.hpp) sharing one exponential.
  const double u = t.overlap / p.smoothing, e = std::exp(-std::abs(u));
  const double sp = p.smoothing * (std::max(u, 0.0) + std::log1p(e));
  const double ds = u >= 0.0 ? 1.0 / (1.0 + e) : e / (1.0 + e), dds = ds * (1.0 - ds) / p.smoothing;
  t.value = 0.5 * p.stiffness * sp * sp;
  const double dV = p.stiffness * sp * ds;  // dV/dz
  t.normal = d / rho;
  t.gradient = -dV * t.normal;              // dz/dd = -n
  if (!derivatives) return t;
  t.along = p.stiffness * (ds * ds + sp * dds);
  t.across = -dV / rho;
  t.hessian = t.across * Eigen::Matrix3d::Identity() + (t.along - t.across) * t.normal * t.normal.transpose();
  return t;
}

std::vector<SelfCollisionSphere> self_collision_spheres(const RobotModel& model) {
  std::vector<SelfCollisionSphere> out;
  for (int k = 0; k < model.num_links(); ++k) {
    for (const Geometry& g : model.links[static_cast<size_t>(k)].collision) {
      switch (g.kind) {
        case Geometry::Kind::Sphere:
          if (g.size.x() > 0.0) out.push_back({k, g.t, g.size.x()});
          break;
        case Geometry::Kind::Box:
          add_box(out, k, g, Eigen::Vector3d::Zero(), 0.5 * g.size);
          break;
        case Geometry::Kind::Cylinder:
          add_cylinder(out, k, g);
          break;
        case Geometry::Kind::Mesh:
          if (g.bounds_valid) {
            const Eigen::Vector3d lo = g.bounds_min.cwiseProduct(g.scale), hi = g.bounds_max.cwiseProduct(g.scale);
            add_box(out, k, g, 0.5 * (lo + hi), 0.5 * (hi - lo).cwiseAbs());
          }
          break;
      }
    }
  }
  return out;
}

std::vector<std::pair<int, int>> self_collision_pairs(const RobotModel& model,
                                                      const std::vector<SelfCollisionSphere>& spheres,
                                                      const std::vector<std::pair<int, int>>& excluded) {
  const int K = model.num_links();
  std::vector<char> has(static_cast<size_t>(K), 0);
  for (const SelfCollisionSphere& s : spheres) has[static_cast<size_t>(s.link)] = 1;
  // The nearest proper ancestor carrying spheres (-1: none).
  std::vector<int> up(static_cast<size_t>(K), -1);
  for (int k = 0; k < K; ++k) {
    int a = model.links[static_cast<size_t>(k)].parent;
    while (a >= 0 && !has[static_cast<size_t>(a)]) a = model.links[static_cast<size_t>(a)].parent;
    up[static_cast<size_t>(k)] = a;
  }
  const auto skip = [&](int a, int b) {
    if (a == b || up[static_cast<size_t>(a)] == b || up[static_cast<size_t>(b)] == a) return true;
    return std::any_of(excluded.begin(), excluded.end(), [&](const std::pair<int, int>& e) {
      return (e.first == a && e.second == b) || (e.first == b && e.second == a);
    });
  };
  std::vector<std::pair<int, int>> out;
  const int S = static_cast<int>(spheres.size());
  for (int i = 0; i < S; ++i)
    for (int j = i + 1; j < S; ++j)
      if (!skip(spheres[static_cast<size_t>(i)].link, spheres[static_cast<size_t>(j)].link)) out.emplace_back(i, j);
  return out;
}

}  // namespace trajopt
