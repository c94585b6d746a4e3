// Compact block storage (SBT, BLT) and block cyclic reduction against dense Eigen references.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "core/linalg/blt_matrix.hpp"
#include "core/linalg/block_cyclic_reduction.hpp"
#include "core/linalg/sbt_matrix.hpp"

namespace trajopt {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : gen_(seed) {}
  double uniform() { return dist_(gen_); }  // in [-1, 1]
  MatrixXd matrix(Index rows, Index cols) {
    MatrixXd m(rows, cols);
    for (Index j = 0; j < cols; ++j) {
      for (Index i = 0; i < rows; ++i) m(i, j) = uniform();
    }
    return m;
  }
  MatrixXd symmetric(Index n) {
    const MatrixXd m = matrix(n, n);
    return 0.5 * (m + m.transpose());
  }

 private:
  std::mt19937_64 gen_;
  std::uniform_real_distribution<double> dist_{-1.0, 1.0};
};

// Strictly diagonally dominant with random diagonal signs: each row's off-diagonal entries sum
// to at most 3B - 1 in magnitude, the diagonal is at least 3B + 1. With all signs positive the
// matrix is SPD; with mixed signs it is indefinite, and dominance survives every Schur
// complement, so the reduction cannot break down either way.
SbtMatrix random_dominant(Index D, Index B, bool definite, Rng& rng) {
  SbtMatrix A(D, B);
  const auto dB = static_cast<double>(B);
  for (Index d = 0; d < D; ++d) {
    auto a = A.diag(d);
    a = rng.symmetric(B);
    for (Index i = 0; i < B; ++i) {
      const double sign = definite || rng.uniform() > 0.0 ? 1.0 : -1.0;
      a(i, i) = sign * (3.0 * dB + 1.0 + std::abs(rng.uniform()));
    }
    if (d + 1 < D) A.lower(d) = rng.matrix(B, B);
  }
  return A;
}

// The interleaved KKT matrix of method.md section 6: block d holds (dT_c block d, lambda
// block d), nh + na unknowns. H is SBT(nh) SPD, A couples constraint block d to variable blocks
// d-1, d, d+1, and -delta I closes the (2,2) part: symmetric quasi-definite, so indefinite but
// factorizable in any symmetric block order.
SbtMatrix random_kkt(Index D, Index nh, Index na, double delta, Rng& rng) {
  const Index B = nh + na;
  SbtMatrix K(D, B);
  K.setZero();
  const auto dnh = static_cast<double>(nh);
  for (Index d = 0; d < D; ++d) {
    auto k = K.diag(d);
    k.topLeftCorner(nh, nh) = rng.symmetric(nh);
    k.topLeftCorner(nh, nh).diagonal().array() += 3.0 * dnh + 1.0;
    const MatrixXd a_dd = rng.matrix(na, nh);
    k.bottomLeftCorner(na, nh) = a_dd;
    k.topRightCorner(nh, na) = a_dd.transpose();
    k.bottomRightCorner(na, na) = -delta * MatrixXd::Identity(na, na);
    if (d + 1 < D) {
      auto l = K.lower(d);                            // rows: block d+1, columns: block d
      l.topLeftCorner(nh, nh) = rng.matrix(nh, nh);   // H_{d+1,d}
      l.topRightCorner(nh, na) = rng.matrix(na, nh).transpose();  // A_{d,d+1}^T
      l.bottomLeftCorner(na, nh) = rng.matrix(na, nh);            // A_{d+1,d}
    }
  }
  return K;
}

double rel_residual(const SbtMatrix& A, const MatrixXd& x, const MatrixXd& b) {
  return (A.multiply(x) - b).norm() / b.norm();
}

BcrOptions with_threads(int threads) {
  BcrOptions o;
  o.threads = threads;
  return o;
}

// Solves with BCR and checks the residual; with `dense`, also against Eigen's PartialPivLU.
void check_solve(const SbtMatrix& A, Rng& rng, bool dense, double solution_tol) {
  BlockCyclicReduction bcr;
  bcr.factorize(A);
  EXPECT_EQ(bcr.num_levels(), static_cast<Index>(std::ceil(std::log2(static_cast<double>(A.num_blocks())))));
  const VectorXd b = rng.matrix(A.size(), 1);
  const VectorXd x = bcr.solve(b);
  EXPECT_LT(rel_residual(A, x, b), 1e-10);
  if (dense) {
    const MatrixXd K = A.to_dense();
    const VectorXd x_ref = K.partialPivLu().solve(b);
    EXPECT_LT((K * x - b).norm() / b.norm(), 1e-10);
    EXPECT_LT((x - x_ref).norm() / x_ref.norm(), solution_tol);
  }
}

struct Shape {
  Index D;
  Index B;
};

std::string label(Index D, Index B) { return "D = " + std::to_string(D) + ", B = " + std::to_string(B); }

// ---------------------------------------------------------------------------------------------
// SbtMatrix

TEST(SbtMatrix, LayoutIsOneBufferDiagonalsThenLowers) {
  SbtMatrix A(5, 3);
  EXPECT_EQ(A.size(), 15);
  EXPECT_EQ(A.data_size(), std::size_t{9 * 9});
  for (Index d = 0; d < 5; ++d) EXPECT_EQ(A.diag(d).data(), A.data() + d * 9);
  for (Index d = 0; d < 4; ++d) EXPECT_EQ(A.lower(d).data(), A.data() + (5 + d) * 9);
  A.setZero();
  A.lower(2)(1, 0) = 7.0;  // column-major: row 1, column 0 is element 1
  EXPECT_EQ(A.data()[(5 + 2) * 9 + 1], 7.0);
  const MatrixXd K = A.to_dense();
  EXPECT_EQ(K(3 * 3 + 1, 2 * 3 + 0), 7.0);  // block row 3, block column 2
  EXPECT_EQ(K(2 * 3 + 0, 3 * 3 + 1), 7.0);  // its mirror L_2^T

  const double* before = A.data();
  A.resize(5, 3);
  EXPECT_EQ(A.data(), before);  // same shape: no reallocation
  A.resize(1, 4);
  EXPECT_EQ(A.data_size(), std::size_t{16});
  A.resize(0, 4);
  EXPECT_EQ(A.data_size(), std::size_t{0});
  EXPECT_EQ(A.to_dense().size(), 0);
}

TEST(SbtMatrix, MultiplyMatchesDense) {
  Rng rng(1);
  for (const Shape s : {Shape{1, 1}, Shape{1, 4}, Shape{2, 3}, Shape{7, 5}, Shape{13, 1}, Shape{30, 8}}) {
    SCOPED_TRACE(label(s.D, s.B));
    SbtMatrix A = random_dominant(s.D, s.B, false, rng);
    const MatrixXd K = A.to_dense();
    EXPECT_TRUE(K.isApprox(K.transpose(), 0.0));
    EXPECT_TRUE(A.is_symmetric());
    const MatrixXd x = rng.matrix(A.size(), 3);
    EXPECT_LT((A.multiply(x) - K * x).norm(), 1e-13 * (K * x).norm());
    const VectorXd v = rng.matrix(A.size(), 1);
    VectorXd y(A.size());
    A.multiply(v, y);
    EXPECT_LT((y - K * v).norm(), 1e-13 * (K * v).norm());

    // multiply and to_dense use a diagonal block as stored, even when it breaks the invariant.
    A.diag(s.D - 1)(0, s.B - 1) += 1.0;
    if (s.B > 1) {
      EXPECT_FALSE(A.is_symmetric(1e-12));
    }
    const MatrixXd K2 = A.to_dense();
    EXPECT_LT((A.multiply(x) - K2 * x).norm(), 1e-13 * (K2 * x).norm());
  }
}

TEST(SbtMatrix, MultiplyRejectsWrongSizes) {
  const SbtMatrix A(3, 2);
  MatrixXd y(6, 1);
  EXPECT_THROW(A.multiply(MatrixXd::Zero(5, 1), y), std::invalid_argument);
  MatrixXd y2(6, 2);
  EXPECT_THROW(A.multiply(MatrixXd::Zero(6, 1), y2), std::invalid_argument);
  EXPECT_THROW(SbtMatrix(-1, 2), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// BltMatrix

TEST(BltMatrix, MultiplyAndTransposeMultiplyMatchDense) {
  Rng rng(2);
  struct BltShape {
    Index R, C, r, h, w;
  };
  for (const BltShape s : {BltShape{6, 6, 3, 4, 5}, BltShape{7, 5, 3, 2, 3}, BltShape{4, 6, 2, 3, 1},
                           BltShape{5, 5, 1, 2, 2}, BltShape{3, 3, 8, 2, 4}, BltShape{1, 1, 3, 1, 1}}) {
    SCOPED_TRACE("R = " + std::to_string(s.R) + ", C = " + std::to_string(s.C) + ", r = " + std::to_string(s.r));
    BltMatrix M(s.R, s.C, s.r, s.h, s.w);
    EXPECT_EQ(M.data_size(), static_cast<std::size_t>(s.R * s.r * s.h * s.w));
    // Fill every slot, padding included: padding must be ignored.
    for (std::size_t k = 0; k < M.data_size(); ++k) M.data()[k] = rng.uniform();
    const MatrixXd dense = M.to_dense();
    ASSERT_EQ(dense.rows(), s.R * s.h);
    ASSERT_EQ(dense.cols(), s.C * s.w);
    for (Index i = 0; i < s.R; ++i) {
      for (Index j = 0; j < s.C; ++j) {
        const bool inside = j <= i && j > i - s.r;
        EXPECT_EQ(M.has_block(i, j), inside);
        const auto blk = dense.block(i * s.h, j * s.w, s.h, s.w);
        if (inside) {
          EXPECT_TRUE(blk == M.block(i, j));
          // Slot k = j - (i - r + 1) of row i, per the documented layout.
          EXPECT_EQ(M.block(i, j).data(), M.data() + (i * s.r + j - (i - s.r + 1)) * s.h * s.w);
        } else {
          EXPECT_EQ(blk.cwiseAbs().maxCoeff(), 0.0);
        }
      }
    }
    const MatrixXd x = rng.matrix(M.cols(), 2);
    EXPECT_LT((M.multiply(x) - dense * x).norm(), 1e-13 * (1.0 + (dense * x).norm()));
    const MatrixXd y = rng.matrix(M.rows(), 2);
    EXPECT_LT((M.transpose_multiply(y) - dense.transpose() * y).norm(),
              1e-13 * (1.0 + (dense.transpose() * y).norm()));
    VectorXd xv(M.cols());
    M.transpose_multiply(VectorXd(y.col(0)), xv);
    EXPECT_LT((xv - dense.transpose() * y.col(0)).norm(), 1e-13 * (1.0 + xv.norm()));
  }
}

TEST(BltMatrix, ResizeZerosAndChecksShapes) {
  BltMatrix M(3, 3, 3, 2, 2);
  for (std::size_t k = 0; k < M.data_size(); ++k) M.data()[k] = 1.0;
  M.resize(3, 3, 3, 2, 2);
  EXPECT_EQ(M.to_dense().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_THROW(M.resize(3, 3, 0, 2, 2), std::invalid_argument);
  EXPECT_THROW((void)M.multiply(MatrixXd::Zero(5, 1)), std::invalid_argument);
  EXPECT_THROW((void)M.transpose_multiply(MatrixXd::Zero(5, 1)), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// BlockCyclicReduction: accuracy against dense LU

const std::vector<Shape>& dense_shapes() {
  // D not powers of two (and some that are), B from 1 to 200, D B up to 3000.
  static const std::vector<Shape> shapes{{1, 1},  {2, 1},  {3, 1},   {300, 1}, {5, 2},   {7, 3},
                                         {8, 4},  {13, 5}, {100, 7}, {300, 10}, {2, 13}, {3, 17},
                                         {7, 64}, {5, 100}, {1, 200}, {2, 200}, {3, 200}, {8, 150}};
  return shapes;
}

TEST(BlockCyclicReduction, DefiniteMatchesDenseLu) {
  Rng rng(3);
  for (const Shape s : dense_shapes()) {
    SCOPED_TRACE(label(s.D, s.B));
    check_solve(random_dominant(s.D, s.B, true, rng), rng, true, 1e-12);
  }
}

TEST(BlockCyclicReduction, IndefiniteDominantMatchesDenseLu) {
  Rng rng(4);
  for (const Shape s : dense_shapes()) {
    if (s.D * s.B > 1200) continue;  // the definite test already covers the biggest dense sizes
    SCOPED_TRACE(label(s.D, s.B));
    check_solve(random_dominant(s.D, s.B, false, rng), rng, true, 1e-12);
  }
}

TEST(BlockCyclicReduction, KktMatchesDenseLu) {
  Rng rng(5);
  struct KktShape {
    Index D, nh, na;
    double delta;
  };
  for (const KktShape s : {KktShape{1, 1, 1, 1e-3}, KktShape{2, 1, 1, 1e-3}, KktShape{3, 2, 1, 1e-6},
                           KktShape{5, 3, 2, 1e-3}, KktShape{7, 4, 2, 1e-8}, KktShape{8, 5, 3, 1e-3},
                           KktShape{13, 6, 2, 1e-6}, KktShape{100, 8, 4, 1e-6}, KktShape{300, 3, 1, 1e-3},
                           KktShape{40, 20, 10, 1e-8}, KktShape{3, 120, 80, 1e-6}}) {
    SCOPED_TRACE(label(s.D, s.nh + s.na) + ", delta = " + std::to_string(s.delta));
    const SbtMatrix K = random_kkt(s.D, s.nh, s.na, s.delta, rng);
    if (K.size() <= 400) {  // really indefinite: eigenvalues of both signs (checked where cheap)
      const VectorXd ev = Eigen::SelfAdjointEigenSolver<MatrixXd>(K.to_dense(), Eigen::EigenvaluesOnly).eigenvalues();
      EXPECT_LT(ev.minCoeff(), 0.0);
      EXPECT_GT(ev.maxCoeff(), 0.0);
    }
    check_solve(K, rng, true, 1e-9);
  }
}

TEST(BlockCyclicReduction, LargeSystemsResidualOnly) {
  Rng rng(6);
  check_solve(random_dominant(50, 200, true, rng), rng, false, 0.0);
  check_solve(random_kkt(50, 120, 80, 1e-6, rng), rng, false, 0.0);
  check_solve(random_dominant(300, 8, false, rng), rng, false, 0.0);
  check_solve(random_kkt(300, 5, 3, 1e-6, rng), rng, false, 0.0);
}

// The first reduced system is exactly the Schur complement of the odd blocks (method.md's
// one-level formulas), and it is again symmetric.
TEST(BlockCyclicReduction, ReducedSystemIsSchurComplementOfOddBlocks) {
  Rng rng(7);
  for (const Shape s : {Shape{2, 3}, Shape{7, 3}, Shape{8, 2}, Shape{11, 4}}) {
    SCOPED_TRACE(label(s.D, s.B));
    const SbtMatrix K = random_kkt(s.D, s.B - 1, 1, 1e-3, rng);
    BlockCyclicReduction bcr;
    bcr.factorize(K);
    const MatrixXd dense = K.to_dense();
    std::vector<Index> even;
    std::vector<Index> odd;
    for (Index i = 0; i < K.size(); ++i) ((i / s.B) % 2 == 0 ? even : odd).push_back(i);
    const MatrixXd kee = dense(even, even);
    const MatrixXd keo = dense(even, odd);
    const MatrixXd koo = dense(odd, odd);
    const MatrixXd schur = kee - keo * koo.partialPivLu().solve(keo.transpose());
    const SbtMatrix& reduced = bcr.level_matrix(1);
    EXPECT_EQ(reduced.num_blocks(), (s.D + 1) / 2);
    EXPECT_TRUE(reduced.is_symmetric());
    EXPECT_LT((reduced.to_dense() - schur).norm(), 1e-12 * schur.norm());
  }
}

// ---------------------------------------------------------------------------------------------
// BlockCyclicReduction: API behaviour

TEST(BlockCyclicReduction, MultipleRightHandSides) {
  Rng rng(8);
  const SbtMatrix K = random_kkt(21, 6, 3, 1e-4, rng);
  BlockCyclicReduction bcr;
  bcr.factorize(K);
  const MatrixXd dense = K.to_dense();
  const Eigen::PartialPivLU<MatrixXd> lu(dense);
  for (const Index m : {Index{3}, Index{1}, Index{5}, Index{2}}) {  // workspace grows, then is reused
    SCOPED_TRACE("m = " + std::to_string(m));
    const MatrixXd b = rng.matrix(K.size(), m);
    const MatrixXd x = bcr.solve(b);
    EXPECT_LT(rel_residual(K, x, b), 1e-10);
    EXPECT_LT((x - lu.solve(b)).norm(), 1e-9 * x.norm());
    for (Index c = 0; c < m; ++c) {
      const VectorXd xc = bcr.solve(VectorXd(b.col(c)));
      EXPECT_LT((xc - x.col(c)).norm(), 1e-13 * xc.norm());
    }
    MatrixXd inplace = b;
    bcr.solve_in_place(inplace);
    EXPECT_TRUE(inplace == x);
  }
  // A column block of a bigger matrix, solved in place through Ref.
  MatrixXd wide = rng.matrix(K.size(), 4);
  const MatrixXd expect = bcr.solve(MatrixXd(wide.middleCols(1, 2)));
  bcr.solve_in_place(wide.middleCols(1, 2));
  EXPECT_TRUE(wide.middleCols(1, 2) == expect);
}

TEST(BlockCyclicReduction, RefactorizeSameShape) {
  Rng rng(9);
  const SbtMatrix K1 = random_kkt(37, 5, 2, 1e-4, rng);
  const SbtMatrix K2 = random_kkt(37, 5, 2, 1e-4, rng);
  const VectorXd b = rng.matrix(K1.size(), 1);
  BlockCyclicReduction bcr;
  bcr.factorize(K1);
  const VectorXd x1 = bcr.solve(b);
  const double* storage = bcr.level_matrix(1).data();
  bcr.factorize(K2);
  EXPECT_EQ(bcr.level_matrix(1).data(), storage);  // same shape: storage reused
  const VectorXd x2 = bcr.solve(b);
  EXPECT_LT(rel_residual(K2, x2, b), 1e-10);
  EXPECT_GT((x2 - x1).norm(), 1e-3 * x1.norm());
  // The factorization is a copy: changing the input afterwards does not affect it.
  SbtMatrix K3 = K2;
  bcr.factorize(K3);
  K3.setZero();
  EXPECT_LT((bcr.solve(b) - x2).norm(), 1e-14 * x2.norm());
  // A different shape works too.
  const SbtMatrix K4 = random_dominant(6, 9, false, rng);
  bcr.factorize(K4);
  const VectorXd b4 = rng.matrix(K4.size(), 1);
  EXPECT_LT(rel_residual(K4, bcr.solve(b4), b4), 1e-10);
}

TEST(BlockCyclicReduction, ThreadCountsAgree) {
  Rng rng(10);
  for (const Shape s : {Shape{37, 40}, Shape{101, 6}, Shape{8, 100}}) {
    SCOPED_TRACE(label(s.D, s.B));
    const SbtMatrix K = random_kkt(s.D, s.B - s.B / 3, s.B / 3, 1e-5, rng);
    const MatrixXd b = rng.matrix(K.size(), 2);
    BlockCyclicReduction one(with_threads(1));
    BlockCyclicReduction two(with_threads(2));
    one.factorize(K);
    two.factorize(K);
    const MatrixXd x1 = one.solve(b);
    const MatrixXd x2 = two.solve(b);
    EXPECT_LE((x1 - x2).cwiseAbs().maxCoeff(), 1e-13 * x1.cwiseAbs().maxCoeff());
    EXPECT_LT(rel_residual(K, x2, b), 1e-10);
  }
}

TEST(BlockCyclicReduction, SingularInputBlockReportsLevelAndBlock) {
  Rng rng(11);
  SbtMatrix K = random_dominant(5, 3, true, rng);
  K.diag(3).setZero();
  BlockCyclicReduction bcr;
  try {
    bcr.factorize(K);
    FAIL() << "expected SingularBlockError";
  } catch (const SingularBlockError& e) {
    EXPECT_EQ(e.level(), 0);
    EXPECT_EQ(e.block(), 3);
    EXPECT_EQ(e.input_block(), 3);
    EXPECT_LT(e.rcond(), 1e-14);
    const std::string what = e.what();
    EXPECT_NE(what.find("block 3 of level 0"), std::string::npos) << what;
  }
  EXPECT_FALSE(bcr.factorized());
  EXPECT_THROW((void)bcr.solve(VectorXd::Ones(K.size())), std::logic_error);

  // One block, numerically singular (rank one).
  SbtMatrix one(1, 2);
  one.diag(0) << 1.0, 2.0, 2.0, 4.0;
  EXPECT_THROW(bcr.factorize(one), SingularBlockError);
  // Ill-conditioned beyond min_rcond, and not finite.
  one.diag(0) << 1.0, 0.0, 0.0, 1e-17;
  EXPECT_THROW(bcr.factorize(one), SingularBlockError);
  // Non-finite input is rejected up front; overflow inside the reduction is a singular block:
  // here A'_0 = 1 - 1e200 * 1e300 * 1e200 overflows to -inf at level 1.
  one.diag(0) << 1.0, 0.0, 0.0, std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(bcr.factorize(one), std::invalid_argument);
  SbtMatrix overflow(2, 1);
  overflow.diag(0)(0, 0) = 1.0;
  overflow.diag(1)(0, 0) = 1e-300;
  overflow.lower(0)(0, 0) = 1e200;
  try {
    bcr.factorize(overflow);
    FAIL() << "expected SingularBlockError";
  } catch (const SingularBlockError& e) {
    EXPECT_EQ(e.level(), 1);
    EXPECT_EQ(e.block(), 0);
  }
  // ... unless the threshold allows it.
  one.diag(0) << 1.0, 0.0, 0.0, 1e-17;
  BcrOptions loose;
  loose.min_rcond = 1e-20;
  BlockCyclicReduction tolerant(loose);
  EXPECT_NO_THROW(tolerant.factorize(one));
}

// [2 1 0; 1 1 1; 0 1 1] is nonsingular (det -1), but eliminating block 1 leaves the reduced
// block 1 - 1 * 1 * 1 = 0 at level 1: an indefinite breakdown of the fixed block order.
TEST(BlockCyclicReduction, SingularReducedBlockReportsLevel) {
  SbtMatrix K(3, 1);
  K.diag(0)(0, 0) = 2.0;
  K.diag(1)(0, 0) = 1.0;
  K.diag(2)(0, 0) = 1.0;
  K.lower(0)(0, 0) = 1.0;
  K.lower(1)(0, 0) = 1.0;
  EXPECT_NEAR(K.to_dense().determinant(), -1.0, 1e-14);
  BlockCyclicReduction bcr;
  try {
    bcr.factorize(K);
    FAIL() << "expected SingularBlockError";
  } catch (const SingularBlockError& e) {
    EXPECT_EQ(e.level(), 1);
    EXPECT_EQ(e.block(), 1);
    EXPECT_EQ(e.input_block(), 2);
    const std::string what = e.what();
    EXPECT_NE(what.find("block 1 of level 1"), std::string::npos) << what;
  }
}

TEST(BlockCyclicReduction, RejectsBadInput) {
  Rng rng(12);
  SbtMatrix K = random_dominant(4, 3, true, rng);
  K.diag(2)(0, 1) += 1e-3;  // breaks the symmetric invariant
  BlockCyclicReduction bcr;
  EXPECT_THROW(bcr.factorize(K), std::invalid_argument);
  K.diag(2)(1, 0) += 1e-3;
  bcr.factorize(K);
  EXPECT_THROW((void)bcr.solve(VectorXd::Ones(K.size() + 1)), std::invalid_argument);
  EXPECT_THROW(BlockCyclicReduction(with_threads(-1)).factorize(K), std::invalid_argument);
  // Empty systems are trivially solvable.
  bcr.factorize(SbtMatrix(0, 3));
  EXPECT_EQ(bcr.solve(VectorXd(0)).size(), 0);
}

}  // namespace
}  // namespace trajopt
