#include "bench/cpu_reference.hpp"

#include <algorithm>
#include <chrono>

#include "core/linalg/block_cyclic_reduction.hpp"
#include "core/linalg/sbt_matrix.hpp"

namespace trajopt::bench {

double cpu_bcr_factorize_ms(const double* A, long D, long B) {
  SbtMatrix M(D, B);
  std::copy(A, A + M.data_size(), M.data());
  BlockCyclicReduction bcr;
  bcr.factorize(M);  // warm-up: allocations
  const auto t0 = std::chrono::steady_clock::now();
  bcr.factorize(M);
  const auto t1 = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::milli>(t1 - t0).count();
}

}  // namespace trajopt::bench
