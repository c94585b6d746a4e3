#pragma once
// What CUDA devices this process can use; the CLI's --device auto asks this before choosing.
#include <cstddef>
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

// Free and total memory of a device [bytes]; false when it cannot be queried. Never throws.
bool device_memory(int index, std::size_t* free_bytes, std::size_t* total_bytes);

// The compute capabilities this build carries code for: a device below the lowest is unsupported.
int minimum_compute_capability();  // major * 10 + minor

}  // namespace trajopt::gpu
