# GPU tests: built whenever the CUDA backend is; each skips cleanly where no GPU is present.
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
if(srcs)
  add_executable(gpu_tests ${srcs})
  target_link_libraries(gpu_tests PRIVATE trajopt_test_support trajopt_gpu)
  gtest_discover_tests(gpu_tests DISCOVERY_TIMEOUT 120 PROPERTIES LABELS gpu)
endif()
