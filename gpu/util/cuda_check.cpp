// The cuBLAS half of cuda_check.hpp: names a failing cuBLAS status (kept here so the header needs no cuBLAS headers).
#include "gpu/util/cuda_check.hpp"

#include <cublas_v2.h>

namespace trajopt::gpu::detail {

static_assert(CUBLAS_STATUS_SUCCESS == 0, "TRAJOPT_CUBLAS_CHECK compares the status with 0");

void throw_cublas_error(int status, const char* call, const char* file, int line) {
  const auto s = static_cast<cublasStatus_t>(status);
  throw std::runtime_error(std::string(call) + " failed at " + file + ":" + std::to_string(line) + ": " +
                           cublasGetStatusName(s) + " (" + cublasGetStatusString(s) + ")");
}

}  // namespace trajopt::gpu::detail
