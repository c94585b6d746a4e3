#pragma once
// What a render is asked for: where the frames go, how many per second, their size, the camera
// and the overlays. The command line (`trajopt render`) and a task's output.render both end up
// here.
#include <string>

#include "core/task/task.hpp"
#include "io/render/camera.hpp"

namespace trajopt::render {

struct Overlays {
  bool forces = false;      // contact force arrows, length proportional to the force
  bool com_path = false;    // the centre of mass's path (travelled part highlighted) and the COM
  bool footprints = false;  // where the contact spheres have touched the ground so far
  bool time = true;         // the frame's time (and the task's name) in the top-left corner
};

// A comma-separated list of forces, com, footprints, time; or all, or none. Throws
// std::invalid_argument naming the bad entry.
Overlays parse_overlays(const std::string& list);
std::string to_string(const Overlays& overlays);

struct RenderOptions {
  std::string out_dir;              // frames go here as frame_00000.png, frame_00001.png, ...
  double fps = 30.0;                // video frames per second (the trajectory is resampled)
  int width = 1280, height = 720;   // [pixels]
  CameraMode camera = CameraMode::Follow;
  Overlays overlays;
  int threads = 0;                  // parallel frame renderers; 0 = one per core
  int msaa = 4;                     // samples per pixel for anti-aliasing (1 = off)
  bool fast_png = true;             // faster, larger PNGs
};

// "1280x720" -> width, height (each 16 .. 8192). Throws std::invalid_argument.
void parse_size(const std::string& text, int& width, int& height);

// The options a task's output.render asks for, frames into `out_dir`.
RenderOptions options_from_spec(const RenderSpec& spec, const std::string& out_dir);

}  // namespace trajopt::render
