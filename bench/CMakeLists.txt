# Standalone benchmark programs (not tests: they time, they never pass or fail). Built with the CUDA backend.
if(NOT TRAJOPT_HAVE_CUDA)
  return()
endif()
add_executable(gpu_bcr_bench gpu_bcr_bench.cu cpu_reference.cpp)
target_link_libraries(gpu_bcr_bench PRIVATE trajopt_gpu trajopt_core CUDA::cublas trajopt_warnings)
target_compile_options(gpu_bcr_bench PRIVATE
  $<$<COMPILE_LANGUAGE:CUDA>:$<$<BOOL:${TRAJOPT_WERROR}>:-Werror=all-warnings>>)

# The card's FP64 rate and memory bandwidth, for the floors in docs/performance.md.
add_executable(gpu_roofline gpu_roofline.cu)
target_include_directories(gpu_roofline PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(gpu_roofline PRIVATE trajopt_gpu CUDA::cublas CUDA::cudart trajopt_warnings)
target_compile_options(gpu_roofline PRIVATE
  $<$<COMPILE_LANGUAGE:CUDA>:$<$<BOOL:${TRAJOPT_WERROR}>:-Werror=all-warnings>>)
