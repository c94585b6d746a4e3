// The device's y = K x (gpu/optim/device_sbt_product.hpp) against the dense product of the same
// SBT matrix on the CPU, for block sizes below, at and across the kernel's 32-row tiles, one to
// many blocks. Skips without a GPU (except the argument checks, which touch no device).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <stdexcept>
#include <string>

#include "core/linalg/sbt_matrix.hpp"
#include "gpu/optim/device_sbt_product.hpp"
#include "gpu/util/device_buffer.hpp"
#include "sbt_test_matrices.hpp"
#include "skip_without_gpu.hpp"

namespace trajopt {
namespace {

TEST(DeviceSbtProduct, RejectsNegativeSizesAndIgnoresEmptyOnes) {
  EXPECT_THROW(gpu::sbt_multiply(nullptr, -1, 3, nullptr, nullptr), std::invalid_argument);
  EXPECT_THROW(gpu::sbt_multiply(nullptr, 3, -1, nullptr, nullptr), std::invalid_argument);
  EXPECT_NO_THROW(gpu::sbt_multiply(nullptr, 0, 3, nullptr, nullptr));  // nothing to do: no launch
  EXPECT_NO_THROW(gpu::sbt_multiply(nullptr, 3, 0, nullptr, nullptr));
}

TEST(DeviceSbtProduct, MatchesTheDenseProduct) {
  SKIP_WITHOUT_GPU();
  testing::SbtRng rng(23);
  struct Size {
    Eigen::Index D, B;
  };
  for (const Size s : {Size{1, 1}, Size{1, 5}, Size{2, 3}, Size{7, 31}, Size{7, 32}, Size{5, 33}, Size{13, 64},
                       Size{4, 188}, Size{3, 200}, Size{40, 12}}) {
    SCOPED_TRACE("D = " + std::to_string(s.D) + ", B = " + std::to_string(s.B));
    SbtMatrix K(s.D, s.B);
    for (Eigen::Index d = 0; d < s.D; ++d) K.diag(d) = rng.matrix(s.B, s.B);  // not symmetric: A_d as stored
    for (Eigen::Index d = 0; d + 1 < s.D; ++d) K.lower(d) = rng.matrix(s.B, s.B);
    const Eigen::VectorXd x = rng.matrix(K.size(), 1);
    const Eigen::VectorXd expected = K.to_dense() * x;
    gpu::DeviceBuffer<double> dK, dx, dy;
    dK.upload(K.data(), K.data_size());
    dx.upload(x.data(), static_cast<std::size_t>(x.size()));
    dy.resize(static_cast<std::size_t>(x.size()));
    gpu::sbt_multiply(dK.data(), s.D, s.B, dx.data(), dy.data());
    Eigen::VectorXd y(x.size());
    dy.download(y.data(), static_cast<std::size_t>(y.size()));
    EXPECT_LT((y - expected).norm(), 1e-13 * (1.0 + expected.norm()));
  }
}

}  // namespace
}  // namespace trajopt
