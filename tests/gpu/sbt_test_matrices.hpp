#pragma once
// Random SBT systems for the GPU linear-algebra tests (the same families as tests/linalg/test_bcr.cpp, whose
// generators live in that .cpp): diagonally dominant SPD or indefinite, and the interleaved quasi-definite KKT
// matrix of method.md section 6.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <random>

#include "core/linalg/sbt_matrix.hpp"

namespace trajopt::testing {

class SbtRng {
 public:
  explicit SbtRng(std::uint64_t seed) : gen_(seed) {}
  double uniform() { return dist_(gen_); }  // in [-1, 1]
  Eigen::MatrixXd matrix(Eigen::Index rows, Eigen::Index cols) {
    Eigen::MatrixXd m(rows, cols);
    for (Eigen::Index j = 0; j < cols; ++j)
      for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = uniform();
    return m;
  }
  Eigen::MatrixXd symmetric(Eigen::Index n) {
    const Eigen::MatrixXd m = matrix(n, n);
    return 0.5 * (m + m.transpose());
  }

 private:
  std::mt19937_64 gen_;
  std::uniform_real_distribution<double> dist_{-1.0, 1.0};
};

// Strictly diagonally dominant (|diagonal| >= 3B + 1 > the row's off-diagonal sum) with random diagonal signs
// unless `definite`: SPD when definite, indefinite otherwise; dominance survives every Schur complement, so
// block cyclic reduction cannot break down either way.
inline SbtMatrix random_dominant_sbt(Eigen::Index D, Eigen::Index B, bool definite, SbtRng& rng) {
  SbtMatrix A(D, B);
  const auto dB = static_cast<double>(B);
  for (Eigen::Index d = 0; d < D; ++d) {
    auto a = A.diag(d);
    a = rng.symmetric(B);
    for (Eigen::Index i = 0; i < B; ++i) {
      const double sign = definite || rng.uniform() > 0.0 ? 1.0 : -1.0;
      a(i, i) = sign * (3.0 * dB + 1.0 + std::abs(rng.uniform()));
    }
    if (d + 1 < D) A.lower(d) = rng.matrix(B, B);
  }
  return A;
}

// Interleaved KKT matrix: block d holds nh step unknowns and na multipliers; H SPD (dominant), constraint
// Jacobian blocks random, -delta I on the multipliers: symmetric quasi-definite (indefinite, never breaks down).
inline SbtMatrix random_kkt_sbt(Eigen::Index D, Eigen::Index nh, Eigen::Index na, double delta, SbtRng& rng) {
  const Eigen::Index B = nh + na;
  SbtMatrix K(D, B);
  K.setZero();
  const auto dnh = static_cast<double>(nh);
  for (Eigen::Index d = 0; d < D; ++d) {
    auto k = K.diag(d);
    k.topLeftCorner(nh, nh) = rng.symmetric(nh);
    k.topLeftCorner(nh, nh).diagonal().array() += 3.0 * dnh + 1.0;
    const Eigen::MatrixXd a_dd = rng.matrix(na, nh);
    k.bottomLeftCorner(na, nh) = a_dd;
    k.topRightCorner(nh, na) = a_dd.transpose();
    k.bottomRightCorner(na, na) = -delta * Eigen::MatrixXd::Identity(na, na);
    if (d + 1 < D) {
      auto l = K.lower(d);
      l.topLeftCorner(nh, nh) = rng.matrix(nh, nh);
      l.topRightCorner(nh, na) = rng.matrix(na, nh).transpose();
      l.bottomLeftCorner(na, nh) = rng.matrix(na, nh);
    }
  }
  return K;
}

}  // namespace trajopt::testing
