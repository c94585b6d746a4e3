#pragma once
// Device copies of a batch of n x n factors and of their n x m right-hand sides (leading dimension ldb),
// with the arrays of per-block pointers the batched solve kernels take: shared by the solve kernels' tests.
#include <cstddef>
#include <vector>

#include "gpu/util/device_buffer.hpp"

namespace trajopt::testing {

struct BatchedSolveBuffers {
  gpu::DeviceBuffer<double> factors, rhs;
  gpu::DeviceBuffer<const double*> factor_ptrs;
  gpu::DeviceBuffer<double*> rhs_ptrs;

  // packed: the batch's factors one after another (n^2 each); b: its right-hand sides (ldb m each).
  BatchedSolveBuffers(const std::vector<double>& packed, const std::vector<double>& b, int n, int m, int ldb,
                      int batch) {
    factors.upload(packed.data(), packed.size());
    rhs.upload(b.data(), b.size());
    std::vector<const double*> fptr;
    std::vector<double*> bptr;
    for (int j = 0; j < batch; ++j) {
      fptr.push_back(factors.data() + static_cast<std::size_t>(j) * n * n);
      bptr.push_back(rhs.data() + static_cast<std::size_t>(j) * ldb * m);
    }
    factor_ptrs.upload(fptr.data(), fptr.size());
    rhs_ptrs.upload(bptr.data(), bptr.size());
  }

  [[nodiscard]] std::vector<double> solutions() const {
    std::vector<double> x(rhs.size());
    rhs.download(x.data(), x.size());
    return x;
  }
};

}  // namespace trajopt::testing
