#pragma once
// The environment as one smooth height field z(x, y) (method.md section 3): a ground plane with
// an optional tilt, plus smoothed stairs, smoothed boxes and a bicubic height map, added
// together. The signed distance is phi(P) = (P_z - z) / |g|, g = (-z_x, -z_y, 1), with unit
// normal n = g / |g|: exact for a plane, a first-order distance elsewhere (exact on treads and
// box tops; on risers it under-estimates the horizontal clearance by the local slope).
// Height fields cannot overhang; that is the price of derivatives that stay closed-form.
//
// Reads: TerrainSpec built once per task. Writes nothing; pure functions of a point.
#include <Eigen/Core>
#include <vector>

namespace trajopt {

struct TerrainStairs {
  Eigen::Vector2d start, dir;   // first riser at start, ascending along the unit dir
  double height, depth, smoothing;
  int steps;
};
struct TerrainBox {
  Eigen::Vector2d center;       // (x, y)
  double cos_yaw, sin_yaw;
  Eigen::Vector2d half;         // half extents in its own axes
  double top;                   // height of its top above the ground plane there
  double smoothing;
};
struct TerrainHeightMap {
  Eigen::Vector2d origin;       // world (x, y) of sample (0, 0)
  double cell = 0.05;
  int nx = 0, ny = 0;           // samples along x and y
  std::vector<double> z;        // row-major, z[iy * nx + ix], [m]
};

struct Terrain {
  bool enabled = true;          // false: no environment at all (free flight)
  double ground_height = 0.0;
  Eigen::Vector2d slope = Eigen::Vector2d::Zero();  // dz/dx, dz/dy of the plane
  std::vector<TerrainStairs> stairs;
  std::vector<TerrainBox> boxes;
  std::vector<TerrainHeightMap> height_maps;
};

struct HeightSample {
  double z = 0.0;
  Eigen::Vector2d grad = Eigen::Vector2d::Zero();    // (z_x, z_y)
  Eigen::Matrix2d hess = Eigen::Matrix2d::Zero();    // second derivatives
};

struct DistanceSample {
  double phi = 0.0;                                  // signed distance [m]
  Eigen::Vector3d dphi = Eigen::Vector3d::Zero();    // d phi / d P
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();      // unit normal
  Eigen::Matrix3d dn = Eigen::Matrix3d::Zero();      // d n / d P
};

HeightSample terrain_height(const Terrain& terrain, const Eigen::Vector2d& xy);
DistanceSample terrain_distance(const Terrain& terrain, const Eigen::Vector3d& P);

}  // namespace trajopt
