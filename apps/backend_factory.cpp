#include "apps/backend_factory.hpp"

#include <spdlog/spdlog.h>

#include <stdexcept>

#include "core/optim/cpu_backend.hpp"
#include "io/input_error.hpp"
#ifdef TRAJOPT_HAVE_CUDA
#include "gpu/device_info.hpp"
#include "gpu/optim/cuda_backend.hpp"
#endif

namespace trajopt::app {

namespace {

BackendChoice cpu(const TrajectoryProblem& problem) {
  return {std::make_unique<CpuBackend>(problem), Device::Cpu, "cpu"};
}

#ifdef TRAJOPT_HAVE_CUDA
// The CUDA backend on device 0 (CUDA_VISIBLE_DEVICES selects the card), or why not.
std::unique_ptr<SolverBackend> try_cuda(const TrajectoryProblem& problem, std::string& why, std::string& name) {
  const auto devices = gpu::list_devices(&why);
  if (devices.empty()) return nullptr;
  const gpu::DeviceInfo& d = devices.front();
  name = d.name;
  if (d.major * 10 + d.minor < gpu::minimum_compute_capability()) {
    why = fmt::format("{} has compute capability {}.{}; this build needs {}.{} or later", d.name, d.major, d.minor,
                      gpu::minimum_compute_capability() / 10, gpu::minimum_compute_capability() % 10);
    return nullptr;
  }
  std::size_t free_b = 0, total_b = 0;
  const std::size_t need = gpu::estimated_device_bytes(problem);
  if (gpu::device_memory(d.index, &free_b, &total_b) && need > free_b) {
    why = fmt::format("the task needs about {:.2f} GiB of device memory and {} has {:.2f} GiB free", need / 1073741824.0, d.name,
                      free_b / 1073741824.0);
    return nullptr;
  }
  try {
    return std::make_unique<gpu::CudaBackend>(problem, d.index);
  } catch (const std::invalid_argument& e) {
    why = e.what();
  } catch (const std::runtime_error& e) {
    why = std::string("CUDA error while setting up: ") + e.what();
  }
  return nullptr;
}
#endif

}  // namespace

bool gpu_available() {
#ifdef TRAJOPT_HAVE_CUDA
  return !gpu::list_devices().empty();
#else
  return false;
#endif
}

BackendChoice make_backend(Device requested, const TrajectoryProblem& problem, const std::string& label) {
  if (requested == Device::Cpu) return cpu(problem);
  std::string why, name;
#ifdef TRAJOPT_HAVE_CUDA
  if (auto b = try_cuda(problem, why, name)) {
    if (requested == Device::Auto) spdlog::info("{}: device auto: using the GPU ({})", label, name);
    return {std::move(b), Device::Cuda, name};
  }
#else
  why = "this build has no CUDA backend (nvcc was not found at configure time)";
#endif
  if (requested == Device::Cuda) throw InputError("--device", "", "cuda was asked for, but " + why);
  spdlog::info("{}: device auto: using the CPU ({})", label, why);
  return cpu(problem);
}

}  // namespace trajopt::app
