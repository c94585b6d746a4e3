// The blocked unpivoted LU kernel (gpu/linalg/batched_lu_nopivot.hpp) against an unpivoted LU on the host
// (Doolittle, written here), on diagonally dominant matrices (no pivoting needed), sizes around its 32-column
// panels, its 64 x 8 update tiles and its limit; and the factors solve A x = b with the solve kernel
// (gpu/linalg/batched_lu_solve.hpp) as Eigen's LU does. Skips without a GPU (the argument checks run everywhere).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/LU>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "gpu/device_info.hpp"
#include "gpu/linalg/batched_lu_nopivot.hpp"
#include "gpu/linalg/batched_lu_solve.hpp"
#include "gpu/util/device_buffer.hpp"
#include "skip_without_gpu.hpp"

namespace trajopt {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using gpu::DeviceBuffer;

// Row-diagonally dominant, nonsymmetric, both signs on the diagonal.
MatrixXd dominant(int n, std::mt19937& gen) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MatrixXd A = MatrixXd::NullaryExpr(n, n, [&] { return u(gen); });
  for (int i = 0; i < n; ++i) A(i, i) = (A.row(i).cwiseAbs().sum() + 1.0) * (i % 3 == 1 ? -1.0 : 1.0);
  return A;
}

// L \ U in place (L unit lower), no pivoting: the reference the kernel must reproduce.
MatrixXd doolittle(MatrixXd A) {
  const int n = static_cast<int>(A.rows());
  for (int k = 0; k < n; ++k) {
    for (int i = k + 1; i < n; ++i) A(i, k) /= A(k, k);
    A.bottomRightCorner(n - k - 1, n - k - 1).noalias() -= A.col(k).tail(n - k - 1) * A.row(k).tail(n - k - 1);
  }
  return A;
}

struct DeviceBatch {
  DeviceBuffer<double> data;
  DeviceBuffer<double*> ptrs;
};

DeviceBatch upload(const std::vector<MatrixXd>& ms) {
  DeviceBatch d;
  std::vector<double> flat;
  for (const MatrixXd& m : ms) flat.insert(flat.end(), m.data(), m.data() + m.size());
  d.data.upload(flat.data(), flat.size());
  std::vector<double*> ptrs;
  std::size_t off = 0;
  for (const MatrixXd& m : ms) {
    ptrs.push_back(d.data.data() + off);
    off += static_cast<std::size_t>(m.size());
  }
  d.ptrs.upload(ptrs.data(), ptrs.size());
  return d;
}

std::vector<MatrixXd> download(const DeviceBatch& d, const std::vector<MatrixXd>& shapes) {
  std::vector<double> flat(d.data.size());
  d.data.download(flat.data(), flat.size());
  std::vector<MatrixXd> out;
  std::size_t off = 0;
  for (const MatrixXd& s : shapes) {
    out.push_back(Eigen::Map<const MatrixXd>(flat.data() + off, s.rows(), s.cols()));
    off += static_cast<std::size_t>(s.size());
  }
  return out;
}

TEST(BatchedLuNoPivot, MatchesTheHostFactorsAcrossPanelsTilesAndTheLimit) {
  SKIP_WITHOUT_GPU();
  std::mt19937 gen(5);
  for (const int n : {1, 2, 31, 32, 33, 63, 64, 65, 96, 97, 120, 188, 200, 255, 300, gpu::kLuNoPivotMaxBlock}) {
    SCOPED_TRACE("n = " + std::to_string(n));
    std::vector<MatrixXd> A;
    for (int j = 0; j < 3; ++j) A.push_back(dominant(n, gen));
    DeviceBatch d = upload(A);
    gpu::batched_lu_nopivot(d.ptrs.data(), n, static_cast<int>(A.size()), nullptr);
    const std::vector<MatrixXd> got = download(d, A);
    for (std::size_t j = 0; j < A.size(); ++j) {
      const MatrixXd want = doolittle(A[j]);
      EXPECT_LT((got[j] - want).norm(), 1e-12 * want.norm()) << "block " << j;
    }
  }
}

TEST(BatchedLuNoPivot, ItsFactorsSolveLikeEigen) {
  SKIP_WITHOUT_GPU();
  std::mt19937 gen(6);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = 188;
  std::vector<MatrixXd> A, b;
  for (int j = 0; j < 4; ++j) {
    A.push_back(dominant(n, gen));
    b.push_back(MatrixXd::NullaryExpr(n, 2, [&] { return u(gen); }));
  }
  DeviceBatch dA = upload(A), db = upload(b);
  gpu::batched_lu_nopivot(dA.ptrs.data(), n, 4, nullptr);
  gpu::batched_lu_solve(dA.ptrs.data(), nullptr, db.ptrs.data(), n, 2, n, 4, nullptr);
  const std::vector<MatrixXd> x = download(db, b);
  for (int j = 0; j < 4; ++j) {
    const MatrixXd want = A[j].partialPivLu().solve(b[j]);
    EXPECT_LT((x[j] - want).norm(), 1e-12 * want.norm()) << "block " << j;
    EXPECT_LT((A[j] * x[j] - b[j]).norm(), 1e-13 * (A[j].norm() * x[j].norm())) << "block " << j;
  }
}

TEST(BatchedLuNoPivot, RejectsSizesItDoesNotTake) {
  // Checked before any launch: runs without a GPU.
  EXPECT_THROW(gpu::batched_lu_nopivot(nullptr, 0, 1, nullptr), std::invalid_argument);
  EXPECT_THROW(gpu::batched_lu_nopivot(nullptr, gpu::kLuNoPivotMaxBlock + 1, 1, nullptr), std::invalid_argument);
  EXPECT_THROW(gpu::batched_lu_nopivot(nullptr, 8, -1, nullptr), std::invalid_argument);
  EXPECT_NO_THROW(gpu::batched_lu_nopivot(nullptr, 8, 0, nullptr));  // nothing to factorize
}

}  // namespace
}  // namespace trajopt
