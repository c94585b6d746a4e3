#include "core/linalg/blt_matrix.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace trajopt {

void BltMatrix::resize(Index num_block_rows, Index num_block_cols, Index bandwidth, Index row_height,
                       Index col_width) {
  if (num_block_rows < 0 || num_block_cols < 0 || bandwidth < 1 || row_height < 0 || col_width < 0) {
    throw std::invalid_argument("BltMatrix::resize: invalid shape (R = " + std::to_string(num_block_rows) +
                                ", C = " + std::to_string(num_block_cols) + ", r = " + std::to_string(bandwidth) +
                                ", h = " + std::to_string(row_height) + ", w = " + std::to_string(col_width) + ")");
  }
  num_block_rows_ = num_block_rows;
  num_block_cols_ = num_block_cols;
  bandwidth_ = bandwidth;
  row_height_ = row_height;
  col_width_ = col_width;
  // assign, not resize: the padding slots must read as zero whatever the buffer held before.
  data_.assign(static_cast<std::size_t>(num_block_rows * bandwidth * row_height * col_width), 0.0);
}

void BltMatrix::setZero() { std::fill(data_.begin(), data_.end(), 0.0); }

BltMatrix::Index BltMatrix::first_col(Index i) const { return std::max<Index>(0, i - bandwidth_ + 1); }

BltMatrix::Index BltMatrix::last_col(Index i) const { return std::min<Index>(i, num_block_cols_ - 1); }

std::size_t BltMatrix::slot_offset(Index i, Index j) const {
  const Index k = j - (i - bandwidth_ + 1);
  return static_cast<std::size_t>((i * bandwidth_ + k) * row_height_ * col_width_);
}

BltMatrix::BlockMap BltMatrix::block(Index i, Index j) {
  eigen_assert(i >= 0 && i < num_block_rows_ && has_block(i, j));
  return {data_.data() + slot_offset(i, j), row_height_, col_width_};
}

BltMatrix::ConstBlockMap BltMatrix::block(Index i, Index j) const {
  eigen_assert(i >= 0 && i < num_block_rows_ && has_block(i, j));
  return {data_.data() + slot_offset(i, j), row_height_, col_width_};
}

namespace {

void check_shapes(const char* what, Eigen::Index in_rows, Eigen::Index in_cols, Eigen::Index out_rows,
                  Eigen::Index out_cols, Eigen::Index want_in, Eigen::Index want_out) {
  if (in_rows != want_in || out_rows != want_out || in_cols != out_cols) {
    throw std::invalid_argument(std::string("BltMatrix::") + what + ": input is " + std::to_string(in_rows) +
                                " x " + std::to_string(in_cols) + ", output is " + std::to_string(out_rows) +
                                " x " + std::to_string(out_cols) + ", expected " + std::to_string(want_in) +
                                " rows in and " + std::to_string(want_out) + " rows out");
  }
}

}  // namespace

void BltMatrix::multiply(const Eigen::Ref<const Eigen::MatrixXd>& x, Eigen::Ref<Eigen::MatrixXd> y) const {
  check_shapes("multiply", x.rows(), x.cols(), y.rows(), y.cols(), cols(), rows());
  const Index h = row_height_;
  const Index w = col_width_;
  for (Index i = 0; i < num_block_rows_; ++i) {
    auto yi = y.middleRows(i * h, h);
    yi.setZero();
    for (Index j = first_col(i); j <= last_col(i); ++j) yi.noalias() += block(i, j) * x.middleRows(j * w, w);
  }
}

void BltMatrix::transpose_multiply(const Eigen::Ref<const Eigen::MatrixXd>& y, Eigen::Ref<Eigen::MatrixXd> x) const {
  check_shapes("transpose_multiply", y.rows(), y.cols(), x.rows(), x.cols(), rows(), cols());
  const Index h = row_height_;
  const Index w = col_width_;
  x.setZero();
  for (Index i = 0; i < num_block_rows_; ++i) {
    for (Index j = first_col(i); j <= last_col(i); ++j) {
      x.middleRows(j * w, w).noalias() += block(i, j).transpose() * y.middleRows(i * h, h);
    }
  }
}

Eigen::MatrixXd BltMatrix::multiply(const Eigen::Ref<const Eigen::MatrixXd>& x) const {
  Eigen::MatrixXd y(rows(), x.cols());
  multiply(x, y);
  return y;
}

Eigen::MatrixXd BltMatrix::transpose_multiply(const Eigen::Ref<const Eigen::MatrixXd>& y) const {
  Eigen::MatrixXd x(cols(), y.cols());
  transpose_multiply(y, x);
  return x;
}

Eigen::MatrixXd BltMatrix::to_dense() const {
  const Index h = row_height_;
  const Index w = col_width_;
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(rows(), cols());
  for (Index i = 0; i < num_block_rows_; ++i) {
    for (Index j = first_col(i); j <= last_col(i); ++j) dense.block(i * h, j * w, h, w) = block(i, j);
  }
  return dense;
}

}  // namespace trajopt
