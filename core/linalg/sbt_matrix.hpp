#pragma once
// Symmetric block-tridiagonal matrix SBT(B) in compact storage (method.md section 6, supplement
// Figure 1(d)): D diagonal blocks A_0..A_{D-1} and D-1 sub-diagonal blocks L_0..L_{D-2}, each
// B x B. L_d is the block at block-row d+1, block-column d; the block above the diagonal at
// block-row d, block-column d+1 is L_d^T and is not stored.
//
// Layout (one contiguous buffer, so a GPU backend copies it as one transfer):
//   data()[d * B*B + j * B + i]        = (A_d)_{ij}   d = 0..D-1   (column-major blocks)
//   data()[(D + d) * B*B + j * B + i]  = (L_d)_{ij}   d = 0..D-2
// i.e. all diagonal blocks first, then all sub-diagonal blocks.
//
// Symmetric invariant: the matrix represented is [A_d on the diagonal, L_d below, L_d^T above]
// and it is symmetric when every A_d is symmetric. Storage cannot enforce that; callers must
// keep A_d symmetric (BlockCyclicReduction relies on it: its reduced systems are SBT only then).
// is_symmetric() checks it. multiply() and to_dense() use A_d exactly as stored.
#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace trajopt {

class SbtMatrix {
 public:
  using Index = Eigen::Index;
  using BlockMap = Eigen::Map<Eigen::MatrixXd>;
  using ConstBlockMap = Eigen::Map<const Eigen::MatrixXd>;

  SbtMatrix() = default;
  SbtMatrix(Index num_blocks, Index block_size) { resize(num_blocks, block_size); }

  // Sets D >= 0 diagonal blocks of size B >= 0. Keeps the buffer (values unspecified) when the
  // total size is unchanged, so refilling a matrix of the same shape does not reallocate.
  void resize(Index num_blocks, Index block_size);
  void setZero();

  [[nodiscard]] Index num_blocks() const { return num_blocks_; }  // D
  [[nodiscard]] Index block_size() const { return block_size_; }  // B
  [[nodiscard]] Index size() const { return num_blocks_ * block_size_; }  // n = D B (rows = cols)

  // A_d, 0 <= d < D, and L_d, 0 <= d < D-1 (bounds checked with eigen_assert).
  [[nodiscard]] BlockMap diag(Index d);
  [[nodiscard]] ConstBlockMap diag(Index d) const;
  [[nodiscard]] BlockMap lower(Index d);
  [[nodiscard]] ConstBlockMap lower(Index d) const;

  // The whole compact buffer, (2D - 1) B^2 doubles (0 when D = 0).
  [[nodiscard]] double* data() { return data_.data(); }
  [[nodiscard]] const double* data() const { return data_.data(); }
  [[nodiscard]] std::size_t data_size() const { return data_.size(); }

  // y = A x for one or several columns (x and y are n x m and must not alias).
  void multiply(const Eigen::Ref<const Eigen::MatrixXd>& x, Eigen::Ref<Eigen::MatrixXd> y) const;
  [[nodiscard]] Eigen::MatrixXd multiply(const Eigen::Ref<const Eigen::MatrixXd>& x) const;

  // The n x n dense matrix (for tests and small problems).
  [[nodiscard]] Eigen::MatrixXd to_dense() const;

  // True when every A_d satisfies |A_d - A_d^T|_max <= tol * max(1, |A_d|_max).
  [[nodiscard]] bool is_symmetric(double tol = 0.0) const;

 private:
  [[nodiscard]] std::size_t block_offset(Index k) const;  // start of the k-th stored block

  Index num_blocks_ = 0;
  Index block_size_ = 0;
  std::vector<double> data_;
};

}  // namespace trajopt
