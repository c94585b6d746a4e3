#pragma once
// The one place that turns a device choice into a SolverBackend: the CPU backend, or the CUDA
// backend when this build has it, a supported device is present, the task fits in its memory
// and the CUDA backend can be set up on it. `auto` falls back to the CPU and says why in
// the log; `cuda` asked for explicitly fails with InputError (exit code 2) instead.
#include <memory>
#include <string>

#include "core/optim/solver_backend.hpp"
#include "core/optim/trajectory_problem.hpp"
#include "core/task/task.hpp"

namespace trajopt::app {

struct BackendChoice {
  std::unique_ptr<SolverBackend> backend;
  Device device = Device::Cpu;   // the one chosen
  std::string device_name;       // "cpu" or the GPU's name
};

// True when this build has the CUDA backend and a device is present (for batch defaults).
bool gpu_available();

// label names the task in messages ("spider_walk").
BackendChoice make_backend(Device requested, const TrajectoryProblem& problem, const std::string& label);

}  // namespace trajopt::app
