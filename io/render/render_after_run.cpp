#include "io/render/render_after_run.hpp"

#include <filesystem>

#include "io/render/render_input.hpp"
#include "io/render/video_renderer.hpp"

namespace trajopt::render {

void render_after_run(const TaskSetup& setup, const Trajectory& trajectory, const std::string& out_dir) {
  const RenderSpec& spec = setup.task.output.render;
  if (!spec.enabled) return;
  const RenderInput input = render_input_from_trajectory(setup, trajectory);
  RenderOptions options = options_from_spec(spec, (std::filesystem::path(out_dir) / "frames").string());
  options.threads = setup.task.solver.threads;
  render_video_frames(input, options);
}

}  // namespace trajopt::render
