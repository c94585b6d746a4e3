#include <cuda_runtime.h>

#include "gpu/device_info.hpp"

#include <string>

namespace trajopt::gpu {

std::vector<DeviceInfo> list_devices(std::string* why_none) {
  std::vector<DeviceInfo> out;
  int count = 0;
  const cudaError_t err = cudaGetDeviceCount(&count);
  if (err != cudaSuccess) {
    if (why_none) {
      // The runtime's wording ("CUDA driver version is insufficient for CUDA runtime version") is
      // what it says when there is no driver at all, too: say that first.
      const char* what = err == cudaErrorInsufficientDriver ? "no NVIDIA driver, or one too old for this build's CUDA runtime"
                         : err == cudaErrorNoDevice         ? "no CUDA device"
                                                            : "CUDA is not usable";
      *why_none = std::string(what) + " (" + cudaGetErrorString(err) + ")";
    }
    cudaGetLastError();  // clear the sticky error so later calls start clean
    return out;
  }
  for (int d = 0; d < count; ++d) {
    cudaDeviceProp p{};
    if (cudaGetDeviceProperties(&p, d) != cudaSuccess) continue;
    DeviceInfo info;
    info.index = d;
    info.name = p.name;
    info.major = p.major;
    info.minor = p.minor;
    info.memory_gib = static_cast<double>(p.totalGlobalMem) / (1024.0 * 1024.0 * 1024.0);
    info.multiprocessors = p.multiProcessorCount;
    out.push_back(info);
  }
  if (out.empty() && why_none) *why_none = "no CUDA device found";
  return out;
}

bool device_memory(int index, std::size_t* free_bytes, std::size_t* total_bytes) {
  int previous = 0;
  if (cudaGetDevice(&previous) != cudaSuccess || cudaSetDevice(index) != cudaSuccess) {
    cudaGetLastError();
    return false;
  }
  std::size_t f = 0, t = 0;
  const bool ok = cudaMemGetInfo(&f, &t) == cudaSuccess;
  if (!ok) cudaGetLastError();
  cudaSetDevice(previous);
  if (free_bytes) *free_bytes = f;
  if (total_bytes) *total_bytes = t;
  return ok;
}

int minimum_compute_capability() {
  // CMAKE_CUDA_ARCHITECTURES starts at 80 (A100); the PTX of the highest runs on later cards.
  return TRAJOPT_MIN_CUDA_ARCH;
}

}  // namespace trajopt::gpu
