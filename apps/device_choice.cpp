#include "apps/device_choice.hpp"

#include "io/input_error.hpp"

namespace trajopt::app {

Device parse_device(const std::string& name) {
  if (name == "cpu") return Device::Cpu;
  if (name == "cuda") return Device::Cuda;
  if (name == "auto") return Device::Auto;
  throw InputError("--device", "", "unknown device '" + name + "' (cpu, cuda or auto)");
}

}  // namespace trajopt::app
