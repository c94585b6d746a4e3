#include "apps/device_choice.hpp"

#include <spdlog/spdlog.h>

#include "io/input_error.hpp"
#ifdef TRAJOPT_HAVE_CUDA
#include "gpu/device_info.hpp"
#endif

namespace trajopt::app {

Device parse_device(const std::string& name) {
  if (name == "cpu") return Device::Cpu;
  if (name == "cuda") return Device::Cuda;
  if (name == "auto") return Device::Auto;
  throw InputError("--device", "", "unknown device '" + name + "' (cpu, cuda or auto)");
}

Device resolve_device(Device requested) {
  if (requested == Device::Cpu) return Device::Cpu;
  std::string why;
#ifdef TRAJOPT_HAVE_CUDA
  const auto devices = gpu::list_devices(&why);
  if (!devices.empty()) {
    // The device is there, but the CUDA solver backend is not part of this version yet.
    why = "found " + devices[0].name + ", but this version has no CUDA solver backend yet";
  }
#else
  why = "this build has no CUDA backend (nvcc was not found at configure time)";
#endif
  if (requested == Device::Cuda) throw InputError("--device", "", "cuda was asked for: " + why);
  spdlog::info("device auto: using the CPU ({})", why);
  return Device::Cpu;
}

}  // namespace trajopt::app
