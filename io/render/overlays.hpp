#pragma once
// The overlay geometry of one frame, in world coordinates: contact force arrows, the centre of
// mass path, footprints. Rebuilt every frame (it changes with time); the caption text is drawn
// on the finished image instead (io/render/bitmap_font.hpp).
#include "core/dynamics/terrain.hpp"
#include "io/render/motion.hpp"
#include "io/render/render_options.hpp"
#include "io/render/triangle_mesh.hpp"

namespace trajopt::render {

struct OverlayMeshes {
  TriangleMesh solid;   // arrows, path, COM marker: drawn like the robot
  TriangleMesh decals;  // footprints: flat on the terrain, drawn with a depth offset
};

// Scales: an arrow for a force equal to the robot's weight is `robot_size` long; contacts are
// counted as touching (footprints) when their force exceeds 2 % of the weight.
OverlayMeshes build_overlays(const Motion& motion, const MotionFrame& now, const Terrain& terrain,
                             const Overlays& which, double robot_size);

// The caption of the frame at time t: "<name>  t = 1.23 s".
std::string caption(const Motion& motion, double t);

}  // namespace trajopt::render
