// Device block cyclic reduction against the CPU BlockCyclicReduction: same solutions to 1e-9, residuals below
// 1e-10, the same singular block reported. Skips without a GPU (except the argument checks, which touch no device).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/linalg/block_cyclic_reduction.hpp"
#include "core/linalg/sbt_matrix.hpp"
#include "gpu/device_info.hpp"
#include "gpu/linalg/device_bcr.hpp"
#include "gpu/util/device_buffer.hpp"
#include "sbt_test_matrices.hpp"
#include "skip_without_gpu.hpp"

namespace trajopt {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using gpu::BcrLu;
using gpu::BcrSolve;
using gpu::DeviceBcr;

// The factorizations of the diagonal blocks (ours, gpu/linalg/batched_lu.hpp, and cuBLAS's) and the four ways
// a solve applies them (explicit inverses, cuBLAS's getrs or trsm on the LU factors, our kernel on them, our
// kernel once with the kept coupling products for the rest).
struct BcrConfig {
  BcrLu lu;
  BcrSolve solve;
  const char* name;
  gpu::BcrWide wide = gpu::BcrWide::Auto;  // where the factorization's many-column solves use our kernel
};
constexpr BcrConfig kConfigs[] = {{BcrLu::Cublas, BcrSolve::Inverse, "cuBLAS LU, inverse solves"},
                                  {BcrLu::Own, BcrSolve::Inverse, "own LU, inverse solves"},
                                  {BcrLu::Cublas, BcrSolve::Lu, "cuBLAS LU, getrs solves"},
                                  // Unpivoted LUs: every system here is diagonally dominant or quasi-definite.
                                  {BcrLu::CublasNoPivot, BcrSolve::Lu, "cuBLAS LU without pivoting, triangular solves"},
                                  // Our batched triangular-solve kernel, on unpivoted and on pivoted factors.
                                  {BcrLu::CublasNoPivot, BcrSolve::LuKernel, "cuBLAS LU without pivoting, our solve kernel"},
                                  {BcrLu::Cublas, BcrSolve::LuKernel, "cuBLAS LU, our solve kernel"},
                                  // Our blocked LU without pivoting, with either solve.
                                  {BcrLu::OwnNoPivot, BcrSolve::LuKernel, "own blocked LU without pivoting, our solve kernel"},
                                  {BcrLu::OwnNoPivot, BcrSolve::Lu, "own blocked LU without pivoting, triangular solves"},
                                  // The factorization's many-column solves by our kernel on every level, on none.
                                  {BcrLu::OwnNoPivot, BcrSolve::LuKernel, "own LU, our kernels on every level",
                                   gpu::BcrWide::Always},
                                  {BcrLu::OwnNoPivot, BcrSolve::LuKernel, "own LU, cuBLAS's trsm on every level",
                                   gpu::BcrWide::Never},
                                  // The solves with the kept coupling products, on unpivoted factors (the
                                  // default: kDefaultBcrLu, kDefaultBcrSolve) and on pivoted ones.
                                  {BcrLu::OwnNoPivot, BcrSolve::Couplings, "own blocked LU without pivoting, couplings"},
                                  {BcrLu::Cublas, BcrSolve::Couplings, "cuBLAS LU, couplings"}};
void configure(DeviceBcr& bcr, const BcrConfig& c) {
  bcr.set_lu(c.lu);
  bcr.set_solve(c.solve);
  bcr.set_wide(c.wide);
}
using gpu::DeviceBuffer;
using testing::SbtRng;

DeviceBuffer<double> upload(const SbtMatrix& A) {
  DeviceBuffer<double> d;
  d.upload(A.data(), A.data_size());
  return d;
}

// Factorizes A on the device, solves A x = b there and returns x.
MatrixXd device_solve(DeviceBcr& bcr, const SbtMatrix& A, const MatrixXd& b) {
  DeviceBuffer<double> dA = upload(A);
  bcr.factorize(dA.data(), A.num_blocks(), A.block_size());
  DeviceBuffer<double> db;
  db.upload(b.data(), static_cast<std::size_t>(b.size()));
  bcr.solve_in_place(db.data(), b.cols());
  MatrixXd x(b.rows(), b.cols());
  db.download(x.data(), static_cast<std::size_t>(x.size()));
  return x;
}

double rel_residual(const SbtMatrix& A, const MatrixXd& x, const MatrixXd& b) {
  return (A.multiply(x) - b).norm() / b.norm();
}

// The device and CPU solutions of A x = b for m = 1 and m = 3 right-hand sides (one factorization each side).
void expect_matches_cpu(const SbtMatrix& A, SbtRng& rng, const BcrConfig& config) {
  SCOPED_TRACE(config.name);
  BlockCyclicReduction cpu;
  cpu.factorize(A);
  DeviceBcr dev;
  configure(dev, config);
  DeviceBuffer<double> dA = upload(A);
  dev.factorize(dA.data(), A.num_blocks(), A.block_size());
  EXPECT_EQ(dev.num_levels(), cpu.num_levels());
  for (const Index m : {Index{1}, Index{3}}) {
    SCOPED_TRACE("m = " + std::to_string(m));
    const MatrixXd b = rng.matrix(A.size(), m);
    const MatrixXd x_cpu = cpu.solve(b);
    DeviceBuffer<double> db;
    db.upload(b.data(), static_cast<std::size_t>(b.size()));
    dev.solve_in_place(db.data(), m);
    MatrixXd x(b.rows(), m);
    db.download(x.data(), static_cast<std::size_t>(x.size()));
    ASSERT_TRUE(x.allFinite());
    EXPECT_LT((x - x_cpu).norm() / x_cpu.norm(), 1e-9);
    EXPECT_LT(rel_residual(A, x, b), 1e-10);
  }
}

// ---------------------------------------------------------------------------------------------------------------
// Argument checks (no device needed: they fail before the first CUDA call).

TEST(DeviceBcr, RejectsBadSizesAndSolveBeforeFactorize) {
  DeviceBcr bcr;
  const double* fake = reinterpret_cast<const double*>(std::uintptr_t{0x1000});  // never dereferenced
  EXPECT_THROW(bcr.factorize(fake, 0, 3), std::invalid_argument);
  EXPECT_THROW(bcr.factorize(fake, 3, 0), std::invalid_argument);
  EXPECT_THROW(bcr.factorize(fake, -1, 3), std::invalid_argument);
  EXPECT_THROW(bcr.factorize(nullptr, 3, 3), std::invalid_argument);
  EXPECT_THROW(bcr.factorize(fake, 1L << 20, 1L << 12), std::invalid_argument);  // D B beyond cuBLAS's int
  EXPECT_FALSE(bcr.factorized());
  double dummy = 0.0;
  EXPECT_THROW(bcr.solve_in_place(&dummy, 1), std::logic_error);
  EXPECT_EQ(bcr.device_bytes(), std::size_t{0});
}

// ---------------------------------------------------------------------------------------------------------------
// Agreement with the CPU, over block sizes (parameter) and block counts.

class DeviceBcrSizes : public ::testing::TestWithParam<Index> {};

TEST_P(DeviceBcrSizes, MatchesCpuOnSpdIndefiniteAndKkt) {
  SKIP_WITHOUT_GPU();
  const Index B = GetParam();
  SbtRng rng(1000 + static_cast<std::uint64_t>(B));
  for (const Index D : {1, 2, 3, 5, 16, 63, 64, 300}) {
    const std::string shape = "D = " + std::to_string(D) + ", B = " + std::to_string(B);
    {
      SCOPED_TRACE(shape + ", SPD");
      const SbtMatrix A = testing::random_dominant_sbt(D, B, true, rng);
      for (const BcrConfig& c : kConfigs) expect_matches_cpu(A, rng, c);
    }
    {
      SCOPED_TRACE(shape + ", indefinite");
      const SbtMatrix A = testing::random_dominant_sbt(D, B, false, rng);
      for (const BcrConfig& c : kConfigs) expect_matches_cpu(A, rng, c);
    }
    // The quasi-definite KKT family needs both parts; the largest case is covered by the two above.
    if (B >= 2 && !(B >= 200 && D >= 300)) {
      SCOPED_TRACE(shape + ", KKT");
      const Index na = std::max<Index>(1, B / 3);
      const SbtMatrix A = testing::random_kkt_sbt(D, B - na, na, 1e-4, rng);
      for (const BcrConfig& c : kConfigs) expect_matches_cpu(A, rng, c);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(BlockSizes, DeviceBcrSizes, ::testing::Values(1, 2, 7, 48, 96, 200),
                         [](const ::testing::TestParamInfo<Index>& p) { return "B" + std::to_string(p.param); });

// ---------------------------------------------------------------------------------------------------------------
// Workspace reuse, the copy of A, streams.

TEST(DeviceBcr, ReusesWorkspaceAndRefactorizesNewValuesAndShapes) {
  SKIP_WITHOUT_GPU();
  SbtRng rng(7);
  DeviceBcr bcr;
  const SbtMatrix A1 = testing::random_kkt_sbt(37, 5, 2, 1e-4, rng);
  const SbtMatrix A2 = testing::random_kkt_sbt(37, 5, 2, 1e-4, rng);
  const MatrixXd b = rng.matrix(A1.size(), 2);
  EXPECT_LT(rel_residual(A1, device_solve(bcr, A1, b), b), 1e-10);
  const std::size_t bytes = bcr.device_bytes();
  EXPECT_GT(bytes, std::size_t{0});
  EXPECT_LT(rel_residual(A2, device_solve(bcr, A2, b), b), 1e-10);  // same shape: new values
  EXPECT_EQ(bcr.device_bytes(), bytes);                               // ... in the same storage
  const SbtMatrix A3 = testing::random_dominant_sbt(12, 9, false, rng);  // new shape
  const MatrixXd b3 = rng.matrix(A3.size(), 1);
  EXPECT_LT(rel_residual(A3, device_solve(bcr, A3, b3), b3), 1e-10);
  EXPECT_EQ(bcr.num_blocks(), 12);
  EXPECT_EQ(bcr.block_size(), 9);
}

// One object switched between the solve modes (each switch reshapes its workspace at the next factorize) and
// with the phase profile on: the phases are filled only while asked for.
TEST(DeviceBcr, SwitchesSolveModesAndProfilesOnRequest) {
  SKIP_WITHOUT_GPU();
  SbtRng rng(17);
  const SbtMatrix A = testing::random_kkt_sbt(29, 12, 4, 1e-4, rng);
  const MatrixXd b = rng.matrix(A.size(), 2);
  DeviceBcr bcr;
  EXPECT_EQ(bcr.solve_mode(), gpu::kDefaultBcrSolve);
  bcr.set_solve(BcrSolve::Lu);
  const MatrixXd x_lu = device_solve(bcr, A, b);
  EXPECT_EQ(bcr.profile().lu_ms, 0.0);  // profiling off
  const std::size_t bytes_lu = bcr.device_bytes();
  bcr.set_solve(BcrSolve::Inverse);
  EXPECT_FALSE(bcr.factorized());  // the next solve needs a factorize in the new mode
  bcr.set_profiling(true);
  const MatrixXd x_inv = device_solve(bcr, A, b);
  EXPECT_GT(bcr.device_bytes(), bytes_lu);  // the inverses and the wider W
  const gpu::BcrProfile p = bcr.profile();
  EXPECT_GT(p.lu_ms, 0.0);
  EXPECT_GT(p.getrs_ms, 0.0);
  EXPECT_GT(p.schur_ms, 0.0);
  EXPECT_GE(p.other_ms, 0.0);
  EXPECT_LT(rel_residual(A, x_inv, b), 1e-10);
  EXPECT_LT(rel_residual(A, x_lu, b), 1e-10);
  EXPECT_LT((x_inv - x_lu).norm() / x_lu.norm(), 1e-9);
  bcr.set_solve(BcrSolve::Lu);  // back, in the storage already held
  EXPECT_LT(rel_residual(A, device_solve(bcr, A, b), b), 1e-10);
  DeviceBcr kept;  // a new object: buffers keep their capacity across mode switches
  kept.set_solve(BcrSolve::Couplings);
  const MatrixXd x_couplings = device_solve(kept, A, b);
  EXPECT_GT(kept.device_bytes(), bytes_lu);  // every level's W kept, not one level's
  EXPECT_LT(rel_residual(A, x_couplings, b), 1e-10);
  EXPECT_LT((x_couplings - x_lu).norm() / x_lu.norm(), 1e-9);
}

// The LUs without pivoting (cuBLAS's, BcrLu::CublasNoPivot, and our blocked one, BcrLu::OwnNoPivot) on the systems
// where no pivoting is stable: diagonally dominant ones, definite and indefinite, with every solve mode.
TEST(DeviceBcr, UnpivotedLuSolvesDiagonallyDominantSystems) {
  SKIP_WITHOUT_GPU();
  SbtRng rng(19);
  for (const bool spd : {true, false}) {
    const SbtMatrix A = testing::random_dominant_sbt(33, 10, spd, rng);
    for (const BcrSolve solve : {BcrSolve::Inverse, BcrSolve::Lu, BcrSolve::LuKernel, BcrSolve::Couplings}) {
      SCOPED_TRACE(std::string(spd ? "SPD" : "indefinite") +
                   (solve == BcrSolve::Inverse ? ", inverse"
                    : solve == BcrSolve::Lu    ? ", getrs"
                    : solve == BcrSolve::LuKernel ? ", kernel"
                                                  : ", couplings"));
      expect_matches_cpu(A, rng, BcrConfig{BcrLu::CublasNoPivot, solve, "cuBLAS LU without pivoting"});
      expect_matches_cpu(A, rng, BcrConfig{BcrLu::OwnNoPivot, solve, "own blocked LU without pivoting"});
    }
  }
}

TEST(DeviceBcr, KeepsItsOwnCopyOfTheMatrix) {
  SKIP_WITHOUT_GPU();
  SbtRng rng(8);
  const SbtMatrix A = testing::random_dominant_sbt(21, 6, false, rng);
  DeviceBuffer<double> dA = upload(A);
  DeviceBcr bcr;
  bcr.factorize(dA.data(), A.num_blocks(), A.block_size());
  const std::vector<double> garbage(A.data_size(), std::numeric_limits<double>::quiet_NaN());
  dA.upload(garbage.data(), garbage.size());  // the caller's buffer changes after factorize
  const MatrixXd b = rng.matrix(A.size(), 1);
  DeviceBuffer<double> db;
  db.upload(b.data(), static_cast<std::size_t>(b.size()));
  bcr.solve_in_place(db.data(), 1);
  MatrixXd x(b.rows(), 1);
  db.download(x.data(), static_cast<std::size_t>(x.size()));
  EXPECT_LT(rel_residual(A, x, b), 1e-10);
}

TEST(DeviceBcr, RunsOnAUserStream) {
  SKIP_WITHOUT_GPU();
  SbtRng rng(9);
  const SbtMatrix A = testing::random_kkt_sbt(45, 8, 4, 1e-4, rng);
  const MatrixXd b = rng.matrix(A.size(), 2);
  cudaStream_t stream = nullptr;
  ASSERT_EQ(cudaStreamCreateWithFlags(&stream, cudaStreamNonBlocking), cudaSuccess);
  DeviceBuffer<double> dA, db;
  dA.upload_async(A.data(), A.data_size(), stream);
  db.upload_async(b.data(), static_cast<std::size_t>(b.size()), stream);
  DeviceBcr bcr;
  bcr.factorize(dA.data(), A.num_blocks(), A.block_size(), stream);
  bcr.solve_in_place(db.data(), 2, stream);
  MatrixXd x(b.rows(), 2);
  db.download_async(x.data(), static_cast<std::size_t>(x.size()), stream);
  ASSERT_EQ(cudaStreamSynchronize(stream), cudaSuccess);
  EXPECT_LT(rel_residual(A, x, b), 1e-10);
  cudaStreamDestroy(stream);
}

// Solve graphs (DeviceBcr::set_graphs): on a user stream the first solve of a shape is captured and later ones
// replay it. Replays must give the bits of direct launches, see new factors of the same shape (the graph holds
// pointers, not values), and be retired by a new shape or m, in every configuration.
TEST(DeviceBcr, GraphReplaysGiveTheBitsOfDirectSolves) {
  SKIP_WITHOUT_GPU();
  SbtRng rng(23);
  cudaStream_t stream = nullptr;
  ASSERT_EQ(cudaStreamCreateWithFlags(&stream, cudaStreamNonBlocking), cudaSuccess);
  const auto solve = [&](DeviceBcr& bcr, const SbtMatrix& A, const MatrixXd& b) {
    DeviceBuffer<double> dA, db;
    dA.upload(A.data(), A.data_size());
    db.upload(b.data(), static_cast<std::size_t>(b.size()));
    bcr.factorize(dA.data(), A.num_blocks(), A.block_size(), stream);
    bcr.solve_in_place(db.data(), b.cols(), stream);
    MatrixXd x(b.rows(), b.cols());
    db.download_async(x.data(), static_cast<std::size_t>(x.size()), stream);
    EXPECT_EQ(cudaStreamSynchronize(stream), cudaSuccess);
    return x;
  };
  for (const BcrConfig& c : kConfigs) {
    SCOPED_TRACE(c.name);
    DeviceBcr graphed, direct;
    configure(graphed, c);
    configure(direct, c);
    graphed.set_graphs(true);
    direct.set_graphs(false);
    EXPECT_TRUE(graphed.graphs());
    const SbtMatrix A1 = testing::random_kkt_sbt(37, 9, 3, 1e-4, rng), A2 = testing::random_kkt_sbt(37, 9, 3, 1e-4, rng);
    const SbtMatrix A3 = testing::random_kkt_sbt(20, 9, 3, 1e-4, rng);
    const MatrixXd b1 = rng.matrix(A1.size(), 1), b3 = rng.matrix(A3.size(), 1), b2 = rng.matrix(A1.size(), 2);
    for (const auto& [A, b] : {std::pair{&A1, &b1}, {&A1, &b1}, {&A2, &b1}, {&A3, &b3}, {&A1, &b2}, {&A1, &b1}}) {
      const MatrixXd xg = solve(graphed, *A, *b), xd = solve(direct, *A, *b);
      EXPECT_EQ(xg, xd);
      EXPECT_LT(rel_residual(*A, xg, *b), 1e-10);
    }
    EXPECT_TRUE(graphed.graphs()) << "capture failed: " << graphed.graph_failure();
  }
  cudaStreamDestroy(stream);
}

// ---------------------------------------------------------------------------------------------------------------
// Singular blocks: the level and block of the first bad pivot, as the CPU reports them.

struct Failure {
  int level = -1;
  Index block = -1;
  Index input_block = -1;
  double rcond = 1.0;
};

Failure device_failure(DeviceBcr& bcr, const SbtMatrix& A) {
  DeviceBuffer<double> dA = upload(A);
  try {
    bcr.factorize(dA.data(), A.num_blocks(), A.block_size());
  } catch (const SingularBlockError& e) {
    return {e.level(), e.block(), e.input_block(), e.rcond()};
  }
  ADD_FAILURE() << "DeviceBcr::factorize did not report a singular block";
  return {};
}

Failure cpu_failure(const SbtMatrix& A) {
  BlockCyclicReduction cpu;
  try {
    cpu.factorize(A);
  } catch (const SingularBlockError& e) {
    return {e.level(), e.block(), e.input_block(), e.rcond()};
  }
  ADD_FAILURE() << "BlockCyclicReduction::factorize did not report a singular block";
  return {};
}

// Zeroes row and column 0 of a block, then puts v at (0, 0): exact zeros survive every product, so the
// reduced blocks keep the same 1 + (B-1) structure and their (0, 0) entries are computed exactly.
void split_first_index(SbtMatrix::BlockMap a, double v) {
  a.row(0).setZero();
  a.col(0).setZero();
  a(0, 0) = v;
}

TEST(DeviceBcr, ReportsASingularInputBlockLikeTheCpu) {
  SKIP_WITHOUT_GPU();
  SbtRng rng(11);
  SbtMatrix A = testing::random_dominant_sbt(5, 7, false, rng);
  split_first_index(A.diag(3), 0.0);  // column 0 of A_3 is zero: an exact zero pivot at level 0
  const Failure cpu = cpu_failure(A);
  for (const BcrConfig& c : kConfigs) {
    SCOPED_TRACE(c.name);
    DeviceBcr bcr;
    configure(bcr, c);
    const Failure dev = device_failure(bcr, A);
    EXPECT_EQ(dev.level, 0);
    EXPECT_EQ(dev.block, 3);
    EXPECT_EQ(dev.level, cpu.level);
    EXPECT_EQ(dev.block, cpu.block);
    EXPECT_EQ(dev.input_block, cpu.input_block);
    EXPECT_EQ(dev.rcond, 0.0);
    EXPECT_FALSE(bcr.factorized());
    double* no_rhs = nullptr;
    EXPECT_THROW(bcr.solve_in_place(no_rhs, 1), std::logic_error);

    // The same object factorizes a good matrix afterwards.
    const SbtMatrix good = testing::random_dominant_sbt(5, 7, false, rng);
    const MatrixXd b = rng.matrix(good.size(), 1);
    EXPECT_LT(rel_residual(good, device_solve(bcr, good, b), b), 1e-10);
  }
}

TEST(DeviceBcr, ReportsASingularSchurComplementLikeTheCpu) {
  SKIP_WITHOUT_GPU();
  SbtRng rng(12);
  // D = 4: level 1 holds blocks e = 0, 2 and eliminates its block 1 (input block 2):
  //   A'_1 = A_2 - L_1 A_1^{-1} L_1^T - L_2^T A_3^{-1} L_2, whose (0, 0) entry is 2 - 1 - 1 = 0 exactly.
  SbtMatrix A = testing::random_dominant_sbt(4, 7, true, rng);
  split_first_index(A.diag(1), 1.0);
  split_first_index(A.diag(2), 2.0);
  split_first_index(A.diag(3), 1.0);
  split_first_index(A.lower(1), 1.0);
  split_first_index(A.lower(2), 1.0);
  const Failure cpu = cpu_failure(A);
  for (const BcrConfig& c : kConfigs) {
    SCOPED_TRACE(c.name);
    DeviceBcr bcr;
    configure(bcr, c);
    const Failure dev = device_failure(bcr, A);
    EXPECT_EQ(dev.level, 1);
    EXPECT_EQ(dev.block, 1);
    EXPECT_EQ(dev.input_block, 2);
    EXPECT_EQ(dev.level, cpu.level);
    EXPECT_EQ(dev.block, cpu.block);
    EXPECT_EQ(dev.input_block, cpu.input_block);
  }
}

TEST(DeviceBcr, ReportsNonFiniteAndSingleBlockFailures) {
  SKIP_WITHOUT_GPU();
  SbtRng rng(13);
  for (const BcrConfig& c : kConfigs) {
    SCOPED_TRACE(c.name);
    DeviceBcr bcr;
    configure(bcr, c);
    SbtMatrix A = testing::random_dominant_sbt(6, 5, false, rng);
    A.diag(1)(2, 2) = std::numeric_limits<double>::quiet_NaN();
    const Failure nan = device_failure(bcr, A);
    EXPECT_EQ(nan.level, 0);
    EXPECT_EQ(nan.block, 1);
    EXPECT_TRUE(std::isnan(nan.rcond));

    SbtMatrix one(1, 4);
    one.setZero();  // D = 1: the last level's only block
    const Failure single = device_failure(bcr, one);
    EXPECT_EQ(single.level, 0);
    EXPECT_EQ(single.block, 0);
    EXPECT_EQ(single.level, cpu_failure(one).level);
  }
}

}  // namespace
}  // namespace trajopt
