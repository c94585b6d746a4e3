# trajopt: GPU contact-aware trajectory optimization for legged robots and characters.
cmake_minimum_required(VERSION 3.22)
project(trajopt VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TRAJOPT_WERROR "Treat compiler warnings as errors (the CI build sets this)" OFF)
option(TRAJOPT_BUILD_TESTS "Build the GoogleTest suites" ON)
option(TRAJOPT_ENABLE_CUDA "Build the CUDA backend in gpu/ when nvcc is found" ON)

# Warnings for every target of ours, through one interface library.
add_library(trajopt_warnings INTERFACE)
target_compile_options(trajopt_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
  -Wcast-align -Woverloaded-virtual -Wdouble-promotion -Wformat=2>
  $<$<AND:$<COMPILE_LANGUAGE:CXX>,$<BOOL:${TRAJOPT_WERROR}>>:-Werror>)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(urdfdom REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(assimp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(PNG REQUIRED)

# CUDA backend: built whenever nvcc is found, otherwise the build is CPU-only and says so.
set(TRAJOPT_HAVE_CUDA OFF)
if(TRAJOPT_ENABLE_CUDA)
  include(CheckLanguage)
  check_language(CUDA)
  if(CMAKE_CUDA_COMPILER)
    if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
      # sm_80 (A100), sm_90 (H100/H200) as real code, plus PTX of 90 for newer cards.
      set(CMAKE_CUDA_ARCHITECTURES 80-real 90-real 90-virtual)
    endif()
    enable_language(CUDA)
    find_package(CUDAToolkit REQUIRED)
    # CMake 3.25 predates nvcc's C++20 dialect; teach it the flag so CUDA_STANDARD 20 works.
    if(NOT CMAKE_CUDA20_STANDARD_COMPILE_OPTION AND CMAKE_CUDA_COMPILER_VERSION VERSION_GREATER_EQUAL 12.0)
      set(CMAKE_CUDA20_STANDARD_COMPILE_OPTION "-std=c++20")
      set(CMAKE_CUDA20_EXTENSION_COMPILE_OPTION "-std=c++20")
      list(APPEND CMAKE_CUDA_COMPILE_FEATURES cuda_std_20)
    endif()
    set(CMAKE_CUDA_STANDARD 20)
    set(CMAKE_CUDA_STANDARD_REQUIRED ON)
    set(TRAJOPT_HAVE_CUDA ON)
    message(STATUS "trajopt: CUDA backend ON (nvcc ${CMAKE_CUDA_COMPILER_VERSION}, architectures ${CMAKE_CUDA_ARCHITECTURES})")
  else()
    message(STATUS "trajopt: nvcc not found: building CPU-only (no CUDA backend)")
  endif()
else()
  message(STATUS "trajopt: CUDA backend disabled by TRAJOPT_ENABLE_CUDA=OFF: building CPU-only")
endif()

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(gpu)
add_subdirectory(bench)
add_subdirectory(apps)

if(TRAJOPT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
