// The batched triangular-solve kernel (gpu/linalg/batched_lu_solve.hpp) against Eigen's triangular solves on
// the same factors: random unit-lower L and upper U packed as getrf packs them, with and without LAPACK-style
// pivots, block sizes around the kernel's 32-row panels and its 256 threads, several columns and a leading
// dimension larger than the block. Skips without a GPU (the argument checks run everywhere).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/LU>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "batched_solve_buffers.hpp"
#include "gpu/device_info.hpp"
#include "gpu/linalg/batched_lu_solve.hpp"
#include "gpu/util/device_buffer.hpp"
#include "skip_without_gpu.hpp"

namespace trajopt {
namespace {

using Eigen::MatrixXd;
using gpu::DeviceBuffer;

struct Factors {
  MatrixXd packed;        // L below the diagonal (unit diagonal implied), U on and above it
  std::vector<int> piv;   // 1-based: row k was swapped with row piv[k] - 1 (k <= piv[k] - 1)
};

// Well-conditioned factors (random triangular ones are exponentially ill-conditioned): off-diagonal entries
// at most 0.5 / n in magnitude, U's diagonal 1 .. 2 with both signs, so both are diagonally dominant.
Factors random_factors(int n, bool pivoted, std::mt19937& gen) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Factors f;
  f.packed.resize(n, n);
  for (int c = 0; c < n; ++c) {
    for (int r = 0; r < n; ++r) {
      if (r > c) f.packed(r, c) = 0.5 * u(gen) / n;
      else if (r < c) f.packed(r, c) = 0.5 * u(gen) / n;
      else f.packed(r, c) = (1.0 + 0.5 * (u(gen) + 1.0)) * (u(gen) < 0 ? -1.0 : 1.0);
    }
  }
  f.piv.resize(n);
  for (int k = 0; k < n; ++k) f.piv[k] = pivoted ? k + 1 + static_cast<int>(gen() % static_cast<unsigned>(n - k)) : k + 1;
  return f;
}

// U^{-1} L^{-1} P b on the host.
MatrixXd reference(const Factors& f, MatrixXd b) {
  for (int k = 0; k < static_cast<int>(f.piv.size()); ++k) b.row(k).swap(b.row(f.piv[k] - 1));
  f.packed.triangularView<Eigen::UnitLower>().solveInPlace(b);
  f.packed.triangularView<Eigen::Upper>().solveInPlace(b);
  return b;
}

void expect_matches_eigen(int n, int m, int extra_ld, int batch, bool pivoted, unsigned seed) {
  SCOPED_TRACE("n = " + std::to_string(n) + ", m = " + std::to_string(m) + ", ldb = n + " +
               std::to_string(extra_ld) + ", batch " + std::to_string(batch) + (pivoted ? ", pivoted" : ""));
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int ldb = n + extra_ld;
  std::vector<Factors> factors;
  std::vector<MatrixXd> rhs;
  std::vector<double> packed, b;
  std::vector<int> pivots;
  for (int j = 0; j < batch; ++j) {
    factors.push_back(random_factors(n, pivoted, gen));
    packed.insert(packed.end(), factors.back().packed.data(), factors.back().packed.data() + n * n);
    pivots.insert(pivots.end(), factors.back().piv.begin(), factors.back().piv.end());
    MatrixXd bj = MatrixXd::NullaryExpr(ldb, m, [&] { return u(gen); });
    rhs.push_back(bj);
    b.insert(b.end(), bj.data(), bj.data() + bj.size());
  }
  testing::BatchedSolveBuffers d(packed, b, n, m, ldb, batch);
  DeviceBuffer<int> d_piv;
  d_piv.upload(pivots.data(), pivots.size());
  gpu::batched_lu_solve(d.factor_ptrs.data(), pivoted ? d_piv.data() : nullptr, d.rhs_ptrs.data(), n, m, ldb, batch,
                        nullptr);
  const std::vector<double> x = d.solutions();
  for (int j = 0; j < batch; ++j) {
    const Eigen::Map<const MatrixXd> xj(x.data() + static_cast<std::size_t>(j) * ldb * m, ldb, m);
    const MatrixXd want = reference(factors[j], rhs[j].topRows(n));
    EXPECT_LT((xj.topRows(n) - want).norm(), 1e-12 * (1.0 + want.norm())) << "block " << j;
    EXPECT_EQ(xj.bottomRows(extra_ld), rhs[j].bottomRows(extra_ld)) << "rows past n must stay untouched, block " << j;
  }
}

TEST(BatchedLuSolve, MatchesEigenAcrossPanelAndThreadBoundaries) {
  SKIP_WITHOUT_GPU();
  unsigned seed = 1;
  for (const int n : {1, 2, 31, 32, 33, 96, 188, 255, 256, 257, 600}) {
    for (const bool pivoted : {false, true}) expect_matches_eigen(n, 1, 0, 5, pivoted, seed++);
  }
}

TEST(BatchedLuSolve, SeveralColumnsAndALargerLeadingDimension) {
  SKIP_WITHOUT_GPU();
  expect_matches_eigen(188, gpu::kLuSolveMaxColumns, 0, 3, false, 11);
  expect_matches_eigen(70, 3, 17, 4, true, 12);
  expect_matches_eigen(40, 2, 5, 1, false, 13);
}

TEST(BatchedLuSolve, RejectsShapesItDoesNotTake) {
  // Checked before any launch: runs without a GPU.
  EXPECT_THROW(gpu::batched_lu_solve(nullptr, nullptr, nullptr, 0, 1, 1, 1, nullptr), std::invalid_argument);
  EXPECT_THROW(gpu::batched_lu_solve(nullptr, nullptr, nullptr, gpu::kLuSolveMaxBlock + 1, 1, gpu::kLuSolveMaxBlock + 1,
                                     1, nullptr),
               std::invalid_argument);
  EXPECT_THROW(gpu::batched_lu_solve(nullptr, nullptr, nullptr, 8, gpu::kLuSolveMaxColumns + 1, 8, 1, nullptr),
               std::invalid_argument);
  EXPECT_THROW(gpu::batched_lu_solve(nullptr, nullptr, nullptr, 8, 1, 7, 1, nullptr), std::invalid_argument);
  EXPECT_NO_THROW(gpu::batched_lu_solve(nullptr, nullptr, nullptr, 8, 0, 8, 1, nullptr));  // nothing to solve
}

}  // namespace
}  // namespace trajopt
