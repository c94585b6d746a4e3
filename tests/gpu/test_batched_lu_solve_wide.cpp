// The many-column triangular-solve kernel (gpu/linalg/batched_lu_solve_wide.hpp) against Eigen's
// triangular solves on the same unpivoted factors: block sizes around its 32-row panels and its
// limit, column counts around its 32-column tiles (DeviceBcr's 2B and B among them), a leading
// dimension larger than the block. Skips without a GPU (the argument checks run everywhere).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "batched_solve_buffers.hpp"
#include "gpu/linalg/batched_lu_solve_wide.hpp"
#include "skip_without_gpu.hpp"

namespace trajopt {
namespace {

using Eigen::MatrixXd;

// L below the diagonal (unit diagonal implied), U on and above it: off-diagonal entries at most
// 0.5 / n in magnitude, U's diagonal 1 .. 2 with both signs, so that both are well conditioned.
MatrixXd random_factors(int n, std::mt19937& gen) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MatrixXd f(n, n);
  for (int c = 0; c < n; ++c) {
    for (int r = 0; r < n; ++r) {
      f(r, c) = r == c ? (1.0 + 0.5 * (u(gen) + 1.0)) * (u(gen) < 0 ? -1.0 : 1.0) : 0.5 * u(gen) / n;
    }
  }
  return f;
}

void expect_matches_eigen(int n, int m, int extra_ld, int batch, unsigned seed) {
  SCOPED_TRACE("n = " + std::to_string(n) + ", m = " + std::to_string(m) + ", ldb = n + " + std::to_string(extra_ld) +
               ", batch " + std::to_string(batch));
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int ldb = n + extra_ld;
  std::vector<MatrixXd> factors, rhs;
  std::vector<double> packed, b;
  for (int j = 0; j < batch; ++j) {
    factors.push_back(random_factors(n, gen));
    packed.insert(packed.end(), factors.back().data(), factors.back().data() + n * n);
    rhs.push_back(MatrixXd::NullaryExpr(ldb, m, [&] { return u(gen); }));
    b.insert(b.end(), rhs.back().data(), rhs.back().data() + rhs.back().size());
  }
  testing::BatchedSolveBuffers d(packed, b, n, m, ldb, batch);
  gpu::batched_lu_solve_wide(d.factor_ptrs.data(), d.rhs_ptrs.data(), n, m, ldb, batch, nullptr);
  const std::vector<double> x = d.solutions();
  for (int j = 0; j < batch; ++j) {
    const Eigen::Map<const MatrixXd> xj(x.data() + static_cast<std::size_t>(j) * ldb * m, ldb, m);
    MatrixXd want = rhs[j].topRows(n);
    factors[j].triangularView<Eigen::UnitLower>().solveInPlace(want);
    factors[j].triangularView<Eigen::Upper>().solveInPlace(want);
    EXPECT_LT((xj.topRows(n) - want).norm(), 1e-12 * (1.0 + want.norm())) << "block " << j;
    EXPECT_EQ(xj.bottomRows(extra_ld), rhs[j].bottomRows(extra_ld)) << "rows past n must stay untouched, block " << j;
  }
}

TEST(BatchedLuSolveWide, MatchesEigenAcrossPanelsTilesAndTheLimit) {
  SKIP_WITHOUT_GPU();
  unsigned seed = 1;
  for (const int n : {1, 2, 31, 32, 33, 96, 120, 188, 255, 300, gpu::kLuSolveWideMaxBlock}) {
    for (const int m : {1, 31, 32, 33, 2 * n}) expect_matches_eigen(n, m, 0, 3, seed++);
  }
}

TEST(BatchedLuSolveWide, ALargerLeadingDimensionAndOneBlock) {
  SKIP_WITHOUT_GPU();
  expect_matches_eigen(188, 376, 7, 1, 101);
  expect_matches_eigen(70, 45, 33, 4, 102);
}

TEST(BatchedLuSolveWide, RejectsShapesItDoesNotTake) {
  // Checked before any launch: runs without a GPU.
  EXPECT_THROW(gpu::batched_lu_solve_wide(nullptr, nullptr, 0, 1, 1, 1, nullptr), std::invalid_argument);
  EXPECT_THROW(gpu::batched_lu_solve_wide(nullptr, nullptr, gpu::kLuSolveWideMaxBlock + 1, 1,
                                          gpu::kLuSolveWideMaxBlock + 1, 1, nullptr),
               std::invalid_argument);
  EXPECT_THROW(gpu::batched_lu_solve_wide(nullptr, nullptr, 8, -1, 8, 1, nullptr), std::invalid_argument);
  EXPECT_THROW(gpu::batched_lu_solve_wide(nullptr, nullptr, 8, 1, 7, 1, nullptr), std::invalid_argument);
  EXPECT_NO_THROW(gpu::batched_lu_solve_wide(nullptr, nullptr, 8, 0, 8, 1, nullptr));  // nothing to solve
}

}  // namespace
}  // namespace trajopt
