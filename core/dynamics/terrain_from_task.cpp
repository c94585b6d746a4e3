#include "core/dynamics/terrain_from_task.hpp"

#include <cmath>

namespace trajopt {

Terrain terrain_from_task(const EnvironmentSpec& env, const std::vector<TerrainHeightMap>& height_maps) {
  Terrain t;
  t.enabled = env.ground || !env.stairs.empty() || !env.boxes.empty() || env.height_map.has_value();
  // Without the ground plane the features still stand on z = ground_height (there is nothing
  // below them): a height field has no holes.
  t.ground_height = env.ground_height;
  const double slope = std::tan(env.ground_tilt);
  t.slope = slope * Eigen::Vector2d(std::cos(env.ground_tilt_heading), std::sin(env.ground_tilt_heading));
  for (const StairsSpec& s : env.stairs)
    t.stairs.push_back({s.start, Eigen::Vector2d(std::cos(s.heading), std::sin(s.heading)), s.step_height,
                        s.step_depth, s.smoothing, s.num_steps});
  for (const BoxSpec& b : env.boxes) {
    TerrainBox tb;
    tb.center = b.center.head<2>();
    tb.cos_yaw = std::cos(b.yaw);
    tb.sin_yaw = std::sin(b.yaw);
    tb.half = 0.5 * b.size.head<2>();
    tb.top = b.center.z() + 0.5 * b.size.z() - env.ground_height;
    tb.smoothing = 0.01;
    t.boxes.push_back(tb);
  }
  t.height_maps = height_maps;
  return t;
}

}  // namespace trajopt
