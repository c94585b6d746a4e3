# trajopt_gpu: the CUDA backend, mirroring core's stages one to one. Built only when nvcc is found.
if(NOT TRAJOPT_HAVE_CUDA)
  return()
endif()
file(GLOB_RECURSE TRAJOPT_GPU_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cu ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(trajopt_gpu STATIC ${TRAJOPT_GPU_SOURCES})
target_include_directories(trajopt_gpu PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trajopt_gpu PUBLIC trajopt_core CUDA::cudart PRIVATE CUDA::cublas trajopt_warnings)
# The lowest architecture this build carries code for; device_choice refuses older cards.
set(_trajopt_min_arch 1000)
foreach(_arch IN LISTS CMAKE_CUDA_ARCHITECTURES)
  string(REGEX MATCH "^[0-9]+" _num "${_arch}")
  if(_num AND _num LESS _trajopt_min_arch)
    set(_trajopt_min_arch ${_num})
  endif()
endforeach()
target_compile_definitions(trajopt_gpu PUBLIC TRAJOPT_HAVE_CUDA=1 PRIVATE TRAJOPT_MIN_CUDA_ARCH=${_trajopt_min_arch})
set_target_properties(trajopt_gpu PROPERTIES CUDA_SEPARABLE_COMPILATION OFF POSITION_INDEPENDENT_CODE ON)
# Eigen headers draw nvcc warning 20012 (__host__ __device__ annotations); silence that one only.
target_compile_options(trajopt_gpu PRIVATE
  $<$<COMPILE_LANGUAGE:CUDA>:--diag-suppress=20012 -Xcudafe=--display_error_number --expt-relaxed-constexpr
  $<$<BOOL:${TRAJOPT_WERROR}>:-Werror=all-warnings>>)
