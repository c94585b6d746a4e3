#pragma once
// A motion into numbered PNG frames (frame_00000.png, ...) at a chosen frame rate, rendered in
// parallel: each worker thread has its own OSMesa context and takes the next frame number
// from a shared counter, so frames finish in any order but are named by their index.
#include <string>
#include <vector>

#include "io/render/camera.hpp"
#include "io/render/frame_renderer.hpp"
#include "io/render/render_input.hpp"
#include "io/render/render_options.hpp"
#include "io/render/scene_assets.hpp"

namespace trajopt::render {

struct RenderStats {
  int frames = 0;
  int threads = 0;
  double seconds = 0.0;       // wall time, set-up included
  std::string out_dir;
};

// The CPU side of a render: the shared assets, the camera track and each frame's state.
class VideoPlan {
 public:
  VideoPlan(const RenderInput& input, const RenderOptions& options);
  [[nodiscard]] const SceneAssets& assets() const { return assets_; }
  [[nodiscard]] const std::vector<double>& times() const { return times_; }
  [[nodiscard]] const CameraTrack& camera() const { return camera_; }
  // What the frame at time t [s] shows: link poses, camera, overlay geometry.
  [[nodiscard]] FrameState state(double t) const;
  // The frame as an image: rendered by `renderer`, caption drawn when asked.
  Image image(FrameRenderer& renderer, double t) const;

 private:
  const RenderInput& input_;
  RenderOptions options_;
  MeshCache cache_;
  SceneAssets assets_;
  CameraTrack camera_;
  std::vector<double> times_;
};

// Renders every frame of `input` into options.out_dir (created when missing). Frame files
// already there with higher numbers than this render makes are removed, so that a shorter
// render into the same folder leaves no stale tail for ffmpeg to pick up.
RenderStats render_video_frames(const RenderInput& input, const RenderOptions& options);

// The file name of frame k: frame_%05d.png.
std::string frame_file_name(int k);

}  // namespace trajopt::render
