#pragma once
// SKIP_WITHOUT_GPU(): skips the calling test, naming why, where no CUDA device is usable (gpu::list_devices). The GPU
// tests build wherever nvcc is found (CI has no GPU) and run on the GPU machine.
#include <gtest/gtest.h>

#include <string>

#include "gpu/device_info.hpp"

#define SKIP_WITHOUT_GPU()                                                                                  \
  do {                                                                                                      \
    std::string why_no_gpu_;                                                                                \
    if (::trajopt::gpu::list_devices(&why_no_gpu_).empty()) GTEST_SKIP() << "no CUDA device: " << why_no_gpu_; \
  } while (0)
