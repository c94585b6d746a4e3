#pragma once
// Which backend a run uses: `cpu`, `cuda` or `auto` (the GPU when this build has the CUDA
// backend and a device is present). Throws InputError (exit code 2) for `cuda` when it cannot be
// honoured; `auto` falls back to the CPU and says why.
#include <string>

#include "core/task/task.hpp"

namespace trajopt::app {

Device parse_device(const std::string& name);
Device resolve_device(Device requested);

}  // namespace trajopt::app
