#pragma once
// Block lower-triangular matrix BLT(r) in compact storage (method.md section 6, supplement
// Figure 1(a,b)): R block rows of fixed height h and C block columns of fixed width w; block-row
// i holds at most r nonzero blocks, at block columns i-r+1 .. i (those inside 0..C-1). dJ/dT_x
// is BLT(3) with h = rows of one frame's residual and w = |x|.
//
// Layout: every block row keeps r slots, slot k holding the block at block column
// j = i - r + 1 + k (left to right, as in the dense matrix). Slots whose column falls outside
// 0..C-1 exist but are not part of the matrix: they are ignored by multiply and to_dense and are
// zeroed by resize/setZero. Each slot is an h x w column-major block, all in one buffer:
//   data()[((i * r + k) * h * w) + c * h + l] = (block at row i, slot k)_{l c}
// The uniform stride lets a GPU kernel address block (i, k) without an index table.
#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace trajopt {

class BltMatrix {
 public:
  using Index = Eigen::Index;
  using BlockMap = Eigen::Map<Eigen::MatrixXd>;
  using ConstBlockMap = Eigen::Map<const Eigen::MatrixXd>;

  BltMatrix() = default;
  BltMatrix(Index num_block_rows, Index num_block_cols, Index bandwidth, Index row_height, Index col_width) {
    resize(num_block_rows, num_block_cols, bandwidth, row_height, col_width);
  }

  // R block rows of height h, C block columns of width w, r >= 1 blocks a row. Zero-filled.
  void resize(Index num_block_rows, Index num_block_cols, Index bandwidth, Index row_height, Index col_width);
  void setZero();

  [[nodiscard]] Index num_block_rows() const { return num_block_rows_; }  // R
  [[nodiscard]] Index num_block_cols() const { return num_block_cols_; }  // C
  [[nodiscard]] Index bandwidth() const { return bandwidth_; }            // r
  [[nodiscard]] Index row_height() const { return row_height_; }          // h
  [[nodiscard]] Index col_width() const { return col_width_; }            // w
  [[nodiscard]] Index rows() const { return num_block_rows_ * row_height_; }
  [[nodiscard]] Index cols() const { return num_block_cols_ * col_width_; }

  // Block columns of the blocks of block-row i: first_col(i) .. last_col(i) (empty if first > last).
  [[nodiscard]] Index first_col(Index i) const;
  [[nodiscard]] Index last_col(Index i) const;
  [[nodiscard]] bool has_block(Index i, Index j) const { return j >= first_col(i) && j <= last_col(i); }

  // The block at block-row i, block-column j; requires has_block(i, j) (eigen_assert).
  [[nodiscard]] BlockMap block(Index i, Index j);
  [[nodiscard]] ConstBlockMap block(Index i, Index j) const;

  [[nodiscard]] double* data() { return data_.data(); }
  [[nodiscard]] const double* data() const { return data_.data(); }
  [[nodiscard]] std::size_t data_size() const { return data_.size(); }

  // y = M x (x: cols() x m, y: rows() x m) and x = M^T y; outputs must not alias inputs.
  void multiply(const Eigen::Ref<const Eigen::MatrixXd>& x, Eigen::Ref<Eigen::MatrixXd> y) const;
  void transpose_multiply(const Eigen::Ref<const Eigen::MatrixXd>& y, Eigen::Ref<Eigen::MatrixXd> x) const;
  [[nodiscard]] Eigen::MatrixXd multiply(const Eigen::Ref<const Eigen::MatrixXd>& x) const;
  [[nodiscard]] Eigen::MatrixXd transpose_multiply(const Eigen::Ref<const Eigen::MatrixXd>& y) const;

  [[nodiscard]] Eigen::MatrixXd to_dense() const;

 private:
  [[nodiscard]] std::size_t slot_offset(Index i, Index j) const;

  Index num_block_rows_ = 0;
  Index num_block_cols_ = 0;
  Index bandwidth_ = 1;
  Index row_height_ = 0;
  Index col_width_ = 0;
  std::vector<double> data_;
};

}  // namespace trajopt
