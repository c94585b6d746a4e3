#pragma once
// Block cyclic reduction (BCR) for symmetric block-tridiagonal systems SBT(B) (method.md
// section 6, supplement Figure 2), on the CPU with OpenMP.
//
// Level k holds an SBT(B) matrix M_k with D_k blocks (M_0 = the input). The odd blocks
// d = 1, 3, 5, ... are eliminated with dense block solves, all independent:
//   x_d = A_d^{-1} (r_d - L_{d-1} x_{d-1} - L_d^T x_{d+1})
// and the even blocks e = 0, 2, 4, ... form M_{k+1} with D_{k+1} = ceil(D_k / 2) blocks:
//   A'_e = A_e - L_{e-1} A_{e-1}^{-1} L_{e-1}^T - L_e^T A_{e+1}^{-1} L_e
//   L'_e = -L_{e+1} A_{e+1}^{-1} L_e                (couples e+2 to e)
//   r'_e = r_e - L_{e-1} A_{e-1}^{-1} r_{e-1} - L_e^T A_{e+1}^{-1} r_{e+1}
// (terms with an index outside 0..D_k-1 dropped), until one block remains; that block is solved
// and the odd unknowns are recovered level by level in reverse. Depth ceil(log2 D), work
// O(D B^3) to factorize, O(D B^2) per right-hand side to solve. Any D >= 1 works: an odd D_k
// simply keeps its last block (even index) for the next level.
//
// The KKT blocks are symmetric indefinite. Every block is factorized as P^T L D L^T P with
// symmetric (diagonal) pivoting (Eigen::LDLT), which keeps a quasi-definite block quasi-definite
// at every step. Until 2026-12-21 it was partial-pivoting LU (Eigen::PartialPivLU): row
// interchanges chosen by magnitude mix the -delta I rows (1e-9) into the H rows (up to 1e6), and
// on the humanoid's KKT systems the refined solves ended at a relative residual of 2.7e-5 at
// 1000 frames (8.3e-3 at 10000); with LDL^T they end at 1.2e-10, the accuracy of the GPU's
// unpivoted LU (docs/linear-algebra.md, "Pivoting"). Pivoting stays inside blocks: BCR fixes the
// block elimination order, so a nonsingular matrix can still meet a singular block or Schur
// complement (for example [1 1 0; 1 1 1; 0 1 c] with B = 1), and LDL^T also fails on blocks that
// need a 2 x 2 pivot (a zero diagonal, like [0 1; 1 0]); both are reported as
// SingularBlockError. Quasi-definite matrices ([H A^T; A -delta I] with H SPD, delta > 0, in any
// symmetric block order, like the interleaved KKT system) and SPD matrices never break down in
// exact arithmetic.
#include <Eigen/Core>
#include <Eigen/Cholesky>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/linalg/sbt_matrix.hpp"

namespace trajopt {

// A diagonal block to be factorized (an input block or a reduced one) was singular,
// ill-conditioned beyond BcrOptions::min_rcond, or not finite.
class SingularBlockError : public std::runtime_error {
 public:
  SingularBlockError(const std::string& message, int level, Eigen::Index block, Eigen::Index input_block,
                     double rcond)
      : std::runtime_error(message), level_(level), block_(block), input_block_(input_block), rcond_(rcond) {}
  // The reduction level (0 = the input matrix) and the block index within that level.
  [[nodiscard]] int level() const { return level_; }
  [[nodiscard]] Eigen::Index block() const { return block_; }
  // The input block the reduced block sits at: block << level.
  [[nodiscard]] Eigen::Index input_block() const { return input_block_; }
  [[nodiscard]] double rcond() const { return rcond_; }

 private:
  int level_;
  Eigen::Index block_;
  Eigen::Index input_block_;
  double rcond_;
};

struct BcrOptions {
  // Threads for the block loops of each level; 0 = the OpenMP default (omp_get_max_threads()).
  int threads = 0;
  // A block whose estimated reciprocal 1-norm condition number (LDLT::rcond) is below
  // this is reported singular. Exactly singular blocks come out near machine epsilon (~1e-16);
  // the KKT blocks' legitimate conditioning ~ |H| / delta stays well above 1e-14.
  double min_rcond = 1e-14;
  // factorize rejects input diagonal blocks with |A_d - A_d^T|_max > tol * max(1, |A_d|_max):
  // the reduction formulas assume symmetry. Negative disables the check.
  double symmetry_tol = 1e-10;
};

class BlockCyclicReduction {
 public:
  using Index = Eigen::Index;

  BlockCyclicReduction() = default;
  explicit BlockCyclicReduction(const BcrOptions& options) : options_(options) {}

  [[nodiscard]] const BcrOptions& options() const { return options_; }
  void set_options(const BcrOptions& options) { options_ = options; }
  void set_threads(int threads) { options_.threads = threads; }

  // Factorizes A (copied; A may change or die afterwards). Reuses all storage when D and B are
  // the same as last time. Throws std::invalid_argument for a non-finite or asymmetric input and
  // SingularBlockError for a singular block; the object is then not factorized.
  void factorize(const SbtMatrix& A);

  // x = A^{-1} b for one or several right-hand sides (b is n x m). solve_in_place overwrites b.
  // The level workspaces are kept and grown as needed (factorize sizes them for m = 1), so a
  // solve with one column allocates nothing at all; with m > 1 columns only Eigen's transient
  // packing buffers of its matrix kernels remain (heap for large B). Not safe to call
  // concurrently on one object.
  // solve returns the plain type of b: VectorXd for a vector, MatrixXd for a matrix.
  template <typename Derived>
  [[nodiscard]] typename Derived::PlainObject solve(const Eigen::MatrixBase<Derived>& b) {
    typename Derived::PlainObject x = b;
    solve_in_place(x);
    return x;
  }
  void solve_in_place(Eigen::Ref<Eigen::MatrixXd> b);

  [[nodiscard]] bool factorized() const { return factorized_; }
  [[nodiscard]] Index num_blocks() const { return num_blocks_; }
  [[nodiscard]] Index block_size() const { return block_size_; }
  [[nodiscard]] Index size() const { return num_blocks_ * block_size_; }
  // Reductions performed: ceil(log2 D) (0 for D <= 1).
  [[nodiscard]] Index num_levels() const { return levels_.empty() ? 0 : static_cast<Index>(levels_.size()) - 1; }
  // M_k, 0 <= k <= num_levels(): the input copy (k = 0) and the reduced systems.
  [[nodiscard]] const SbtMatrix& level_matrix(Index k) const;

 private:
  struct Level {
    SbtMatrix matrix;  // M_k
    // LDL^T of the blocks eliminated at this level: ldlt[j] for block 2j+1; on the last level
    // (one block) ldlt[0] for block 0.
    std::vector<Eigen::LDLT<Eigen::MatrixXd>> ldlt;
  };

  [[nodiscard]] int thread_count() const;
  void shape_levels(Index num_blocks, Index block_size);
  void check_block(int level, Index block, double rcond) const;  // throws SingularBlockError
  void reserve_rhs(Index cols);
  template <bool kVector>
  void sweep(Eigen::Ref<Eigen::MatrixXd> b);  // the forward and backward passes of solve

  BcrOptions options_;
  bool factorized_ = false;
  Index num_blocks_ = 0;
  Index block_size_ = 0;
  std::vector<Level> levels_;
  std::vector<Eigen::MatrixXd> scratch_;   // two B x B products per thread (factorize)
  std::vector<double> rcond_;              // rcond estimates of one level's eliminated blocks
  std::vector<Eigen::MatrixXd> rhs_;       // rhs_[k]: right-hand side of level k >= 1, D_k B x m
  Eigen::MatrixXd odd_;                    // per eliminated block A_d^{-1} r_d / back-substitution sums
  Index rhs_cols_ = 0;                     // m the workspaces are sized for
};

}  // namespace trajopt
