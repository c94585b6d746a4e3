#pragma once
// The environment as triangles: the same height field z(x, y) the dynamics use
// (core/dynamics/terrain.hpp: plane and tilt, stairs, boxes, height maps), sampled on a grid
// whose lines are dense where the field bends (step edges, box edges, bumps: spacing chosen so
// that flat triangles stay within half a millimetre of it) and sparse where it is flat, over the
// region of the motion and its features, then growing coarser outwards to the horizon, so the
// ground looks unbounded while the triangle count stays small (llvmpipe pays per triangle).
// Normals are the height field's own (from its gradient), colours tell raised features from the
// plain ground.
#include <Eigen/Core>

#include "core/dynamics/terrain.hpp"
#include "io/render/triangle_mesh.hpp"

namespace trajopt::render {

struct TerrainMeshOptions {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(-1.0), hi = Eigen::Vector2d::Constant(1.0);  // detailed region [m]
  double far = 40.0;             // how far beyond the detailed region the ground extends [m]
  double tolerance = 5e-4;       // largest height error of the triangles in the detailed region [m]
  int max_samples = 800;         // per axis inside the detailed region, at most
};

// Grows the detailed region [lo, hi] (xy) to take in the features of the terrain (stairs to
// their top step, boxes, height maps), as far as they lie within `reach` of it.
void include_features(const Terrain& terrain, double reach, Eigen::Vector2d& lo, Eigen::Vector2d& hi);

// Empty when the terrain is disabled (free flight: nothing to stand on, nothing drawn).
TriangleMesh terrain_mesh(const Terrain& terrain, const TerrainMeshOptions& options);

// The ground's colour and that of raised features (stairs, boxes, bumps), linear RGB.
inline Eigen::Vector4f ground_color() { return {0.64f, 0.64f, 0.62f, 1.0f}; }
inline Eigen::Vector4f feature_color() { return {0.62f, 0.52f, 0.42f, 1.0f}; }

}  // namespace trajopt::render
