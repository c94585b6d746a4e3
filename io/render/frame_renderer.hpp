#pragma once
// Draws frames of a scene with OpenGL in its own OSMesa context: one FrameRenderer per render
// thread (GL contexts are not shared), each holding its copy of the scene's GPU buffers.
// Passes per frame: the sun's shadow map (robot and overlays), then into a multisampled
// framebuffer the sky, the terrain with its grid, footprints, the robot and the overlays;
// resolved into the context's buffer and read back as an Image.
#include <memory>
#include <vector>

#include "io/render/camera.hpp"
#include "io/render/image.hpp"
#include "io/render/overlays.hpp"
#include "io/render/scene_assets.hpp"

namespace trajopt::render {

struct FrameState {
  double time = 0.0;                       // [s]
  std::vector<Eigen::Matrix4f> links;      // world transform of each link
  CameraPose camera;
  Eigen::Vector3d focus = Eigen::Vector3d::Zero();  // centre of the shadow-casting region [m]
  OverlayMeshes overlays;
};

class FrameRenderer {
 public:
  // Creates the context and uploads `assets` (which must outlive the renderer).
  FrameRenderer(const SceneAssets& assets, int width, int height, int msaa);
  ~FrameRenderer();
  FrameRenderer(const FrameRenderer&) = delete;
  FrameRenderer& operator=(const FrameRenderer&) = delete;

  Image render(const FrameState& state);

 private:
  struct Gl;
  const SceneAssets& assets_;
  int width_, height_;
  std::unique_ptr<Gl> gl_;
};

// The direction towards the sun (unit, world frame).
Eigen::Vector3d sun_direction();

}  // namespace trajopt::render
