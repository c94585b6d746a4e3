#pragma once
// The one call `trajopt run` makes after writing its outputs: when the task's output.render is
// enabled, the motion's frames are rendered into <output directory>/frames.
#include <string>

#include "core/trajectory/trajectory.hpp"
#include "io/task_setup.hpp"

namespace trajopt::render {

// Does nothing when setup.task.output.render.enabled is false.
void render_after_run(const TaskSetup& setup, const Trajectory& trajectory, const std::string& out_dir);

}  // namespace trajopt::render
