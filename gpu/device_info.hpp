#pragma once
// What CUDA devices this process can use; the CLI's --device auto asks this before choosing.
#include <string>
#include <vector>

namespace trajopt::gpu {

struct DeviceInfo {
  int index = 0;
  std::string name;
  int major = 0, minor = 0;      // compute capability
  double memory_gib = 0.0;       // total device memory
  int multiprocessors = 0;
};

// Devices usable by this build (empty when there is no driver or no device). Never throws.
std::vector<DeviceInfo> list_devices(std::string* why_none = nullptr);

}  // namespace trajopt::gpu
