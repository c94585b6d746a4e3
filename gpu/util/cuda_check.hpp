#pragma once
// Error checks for CUDA runtime and cuBLAS calls: a failing call throws std::runtime_error naming the call,
// file:line and the library's error string. Plain C++ (no CUDA syntax), so host-only translation units may use it;
// cuBLAS's headers stay out of it (the cuBLAS status is passed as an int to cuda_check.cpp, which names it).
#include <cuda_runtime_api.h>

#include <stdexcept>
#include <string>

namespace trajopt::gpu::detail {

[[noreturn]] inline void throw_cuda_error(cudaError_t err, const char* call, const char* file, int line) {
  throw std::runtime_error(std::string(call) + " failed at " + file + ":" + std::to_string(line) + ": " +
                           cudaGetErrorName(err) + " (" + cudaGetErrorString(err) + ")");
}

// status: a cublasStatus_t value. Defined in cuda_check.cpp (part of trajopt_gpu).
[[noreturn]] void throw_cublas_error(int status, const char* call, const char* file, int line);

}  // namespace trajopt::gpu::detail

// Evaluates `call` once; throws if it did not return cudaSuccess.
#define TRAJOPT_CUDA_CHECK(call)                                                    \
  do {                                                                              \
    const cudaError_t trajopt_cuda_err_ = (call);                                   \
    if (trajopt_cuda_err_ != cudaSuccess)                                           \
      ::trajopt::gpu::detail::throw_cuda_error(trajopt_cuda_err_, #call, __FILE__, __LINE__); \
  } while (0)

// Evaluates `call` (a cuBLAS call) once; throws if it did not return CUBLAS_STATUS_SUCCESS (= 0).
#define TRAJOPT_CUBLAS_CHECK(call)                                                  \
  do {                                                                              \
    const int trajopt_cublas_status_ = static_cast<int>(call);                      \
    if (trajopt_cublas_status_ != 0)                                                \
      ::trajopt::gpu::detail::throw_cublas_error(trajopt_cublas_status_, #call, __FILE__, __LINE__); \
  } while (0)

// Checks the launch of the kernel just issued (launch configuration errors; asynchronous faults surface later).
#define TRAJOPT_CUDA_CHECK_LAUNCH() TRAJOPT_CUDA_CHECK(cudaGetLastError())
