// The device query: on a machine without a GPU it must report none, with a reason, and not throw.
#include <gtest/gtest.h>

#include "gpu/device_info.hpp"

namespace trajopt {
namespace {

TEST(GpuDeviceInfo, ListsDevicesOrSaysWhyNone) {
  std::string why;
  const auto devices = gpu::list_devices(&why);
  if (devices.empty()) {
    EXPECT_FALSE(why.empty());
    GTEST_SKIP() << "no CUDA device: " << why;
  }
  for (const auto& d : devices) {
    EXPECT_FALSE(d.name.empty());
    EXPECT_GT(d.memory_gib, 0.5);
    EXPECT_GE(d.major, 5);
  }
}

}  // namespace
}  // namespace trajopt
