#include "core/linalg/sbt_matrix.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace trajopt {

void SbtMatrix::resize(Index num_blocks, Index block_size) {
  if (num_blocks < 0 || block_size < 0) {
    throw std::invalid_argument("SbtMatrix::resize: negative size (D = " + std::to_string(num_blocks) +
                                ", B = " + std::to_string(block_size) + ")");
  }
  num_blocks_ = num_blocks;
  block_size_ = block_size;
  const Index stored = num_blocks == 0 ? 0 : 2 * num_blocks - 1;
  data_.resize(static_cast<std::size_t>(stored * block_size * block_size));
}

void SbtMatrix::setZero() { std::fill(data_.begin(), data_.end(), 0.0); }

std::size_t SbtMatrix::block_offset(Index k) const {
  return static_cast<std::size_t>(k * block_size_ * block_size_);
}

SbtMatrix::BlockMap SbtMatrix::diag(Index d) {
  eigen_assert(d >= 0 && d < num_blocks_);
  return {data_.data() + block_offset(d), block_size_, block_size_};
}

SbtMatrix::ConstBlockMap SbtMatrix::diag(Index d) const {
  eigen_assert(d >= 0 && d < num_blocks_);
  return {data_.data() + block_offset(d), block_size_, block_size_};
}

SbtMatrix::BlockMap SbtMatrix::lower(Index d) {
  eigen_assert(d >= 0 && d + 1 < num_blocks_);
  return {data_.data() + block_offset(num_blocks_ + d), block_size_, block_size_};
}

SbtMatrix::ConstBlockMap SbtMatrix::lower(Index d) const {
  eigen_assert(d >= 0 && d + 1 < num_blocks_);
  return {data_.data() + block_offset(num_blocks_ + d), block_size_, block_size_};
}

void SbtMatrix::multiply(const Eigen::Ref<const Eigen::MatrixXd>& x, Eigen::Ref<Eigen::MatrixXd> y) const {
  const Index n = size();
  if (x.rows() != n || y.rows() != n || y.cols() != x.cols()) {
    throw std::invalid_argument("SbtMatrix::multiply: x is " + std::to_string(x.rows()) + " x " +
                                std::to_string(x.cols()) + ", y is " + std::to_string(y.rows()) + " x " +
                                std::to_string(y.cols()) + ", matrix is " + std::to_string(n) + " x " +
                                std::to_string(n));
  }
  const Index B = block_size_;
  for (Index d = 0; d < num_blocks_; ++d) {
    auto yd = y.middleRows(d * B, B);
    yd.noalias() = diag(d) * x.middleRows(d * B, B);
    if (d > 0) yd.noalias() += lower(d - 1) * x.middleRows((d - 1) * B, B);
    if (d + 1 < num_blocks_) yd.noalias() += lower(d).transpose() * x.middleRows((d + 1) * B, B);
  }
}

Eigen::MatrixXd SbtMatrix::multiply(const Eigen::Ref<const Eigen::MatrixXd>& x) const {
  Eigen::MatrixXd y(size(), x.cols());
  multiply(x, y);
  return y;
}

Eigen::MatrixXd SbtMatrix::to_dense() const {
  const Index B = block_size_;
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(size(), size());
  for (Index d = 0; d < num_blocks_; ++d) {
    dense.block(d * B, d * B, B, B) = diag(d);
    if (d + 1 < num_blocks_) {
      dense.block((d + 1) * B, d * B, B, B) = lower(d);
      dense.block(d * B, (d + 1) * B, B, B) = lower(d).transpose();
    }
  }
  return dense;
}

bool SbtMatrix::is_symmetric(double tol) const {
  if (block_size_ == 0) return true;
  for (Index d = 0; d < num_blocks_; ++d) {
    const auto a = diag(d);
    const double scale = std::max(1.0, a.cwiseAbs().maxCoeff());
    // Written as !(<=) so that a NaN entry counts as asymmetric.
    if (!((a - a.transpose()).cwiseAbs().maxCoeff() <= tol * scale)) return false;
  }
  return true;
}

}  // namespace trajopt
