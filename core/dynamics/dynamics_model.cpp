#include "core/dynamics/dynamics_model.hpp"

#include <algorithm>

namespace trajopt {

void DynamicsModel::finalize() {
  const int K = robot->num_links();
  ancestor.assign(static_cast<size_t>(K) * static_cast<size_t>(K), 0);
  for (int a = 0; a < K; ++a)
    for (int b = 0; b < K; ++b)
      ancestor[static_cast<size_t>(a) * static_cast<size_t>(K) + static_cast<size_t>(b)] =
          robot->is_ancestor_or_self(a, b) ? 1 : 0;

  // Self-collision: pairs ordered by (link a < link b), then grouped with per-link bounds.
  const auto link_of = [&](int s) { return self_spheres[static_cast<size_t>(s)].link; };
  for (auto& [p, q] : self_pairs)
    if (link_of(p) > link_of(q)) std::swap(p, q);
  std::erase_if(self_pairs, [&](const std::pair<int, int>& pq) { return link_of(pq.first) == link_of(pq.second); });
  std::sort(self_pairs.begin(), self_pairs.end(), [&](const std::pair<int, int>& x, const std::pair<int, int>& y) {
    const std::pair<int, int> lx(link_of(x.first), link_of(x.second)), ly(link_of(y.first), link_of(y.second));
    return lx != ly ? lx < ly : x < y;
  });
  std::vector<Eigen::Vector3d> lo(static_cast<size_t>(K), Eigen::Vector3d::Constant(1e300)), hi(static_cast<size_t>(K), Eigen::Vector3d::Constant(-1e300));
  for (const SelfCollisionSphere& s : self_spheres) {
    lo[static_cast<size_t>(s.link)] = lo[static_cast<size_t>(s.link)].cwiseMin(s.p);
    hi[static_cast<size_t>(s.link)] = hi[static_cast<size_t>(s.link)].cwiseMax(s.p);
  }
  self_bound_center.assign(static_cast<size_t>(K), Eigen::Vector3d::Zero());
  self_bound_radius.assign(static_cast<size_t>(K), 0.0);
  for (const SelfCollisionSphere& s : self_spheres) {
    const auto k = static_cast<size_t>(s.link);
    self_bound_center[k] = 0.5 * (lo[k] + hi[k]);
  }
  for (const SelfCollisionSphere& s : self_spheres) {
    const auto k = static_cast<size_t>(s.link);
    self_bound_radius[k] = std::max(self_bound_radius[k], (s.p - self_bound_center[k]).norm() + s.r);
  }
  self_link_pairs.clear();
  for (int e = 0; e < static_cast<int>(self_pairs.size()); ++e) {
    const auto& [p, q] = self_pairs[static_cast<size_t>(e)];
    const int a = link_of(p), b = link_of(q);
    if (self_link_pairs.empty() || self_link_pairs.back().a != a || self_link_pairs.back().b != b) {
      SelfCollisionLinkPair lp;
      lp.a = a;
      lp.b = b;
      lp.begin = e;
      self_link_pairs.push_back(lp);
    }
    self_link_pairs.back().end = e + 1;
  }
}

}  // namespace trajopt
