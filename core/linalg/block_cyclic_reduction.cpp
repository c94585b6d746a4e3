#include "core/linalg/block_cyclic_reduction.hpp"

#include <omp.h>

#include <algorithm>
#include <limits>
#include <sstream>

namespace trajopt {

namespace {

using Index = Eigen::Index;
using StridedMap = Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>>;

// The first rows x cols of a workspace that may have been sized for more columns.
StridedMap view(Eigen::MatrixXd& m, Index rows, Index cols) {
  return {m.data(), rows, cols, Eigen::OuterStride<>(m.rows())};
}

// The reduced diagonal blocks are symmetric in exact arithmetic; rounding makes
// L A^{-1} L^T slightly asymmetric. Restoring symmetry keeps M_{k+1} a true SBT matrix.
void symmetrize(SbtMatrix::BlockMap a) {
  for (Index j = 0; j < a.cols(); ++j) {
    for (Index i = j + 1; i < a.rows(); ++i) {
      const double v = 0.5 * (a(i, j) + a(j, i));
      a(i, j) = v;
      a(j, i) = v;
    }
  }
}

// rcond of a factorized block, NaN for non-finite factors and 0 for an exact zero pivot:
// Eigen's estimate returns 1 for any 1 x 1 block (NaN included) and is unreliable on inf.
double block_rcond(const Eigen::LDLT<Eigen::MatrixXd>& f) {
  if (!f.matrixLDLT().allFinite()) return std::numeric_limits<double>::quiet_NaN();
  if (f.vectorD().cwiseAbs().minCoeff() == 0.0) return 0.0;
  return f.rcond();
}

// Runs f(i, thread) for the independent blocks i = 0..n-1 of one level on up to max_threads
// threads. Small loops get smaller teams (a fork/join costs about as much as 1e4-1e5 flops);
// the result never depends on the team size, since each block is computed the same way by
// whichever thread takes it. Each thread sets its own nested thread count to 1 (a per-task
// OpenMP setting that ends with the region), so Eigen's products do not start threads of their
// own under ours: `threads` is the whole thread budget, and threads = 1 really is serial.
template <typename F>
void for_blocks(int max_threads, Index n, double flops_per_block, const F& f) {
  constexpr double kMinFlopsPerThread = 5e4;
  const auto by_work = static_cast<Index>(static_cast<double>(n) * flops_per_block / kMinFlopsPerThread);
  const int team = static_cast<int>(std::clamp<Index>(std::min(n, by_work), 1, max_threads));
#pragma omp parallel num_threads(team)
  {
    omp_set_num_threads(1);
#pragma omp for schedule(static)
    for (Index i = 0; i < n; ++i) f(i, omp_get_thread_num());
  }
}

}  // namespace

int BlockCyclicReduction::thread_count() const {
  if (options_.threads < 0) {
    throw std::invalid_argument("BlockCyclicReduction: threads must be >= 0 (0 = OpenMP default), got " +
                                std::to_string(options_.threads));
  }
  return options_.threads > 0 ? options_.threads : std::max(1, omp_get_max_threads());
}

void BlockCyclicReduction::shape_levels(Index num_blocks, Index block_size) {
  const bool same = num_blocks == num_blocks_ && block_size == block_size_ && !levels_.empty();
  num_blocks_ = num_blocks;
  block_size_ = block_size;
  if (same) return;
  std::vector<Index> sizes{num_blocks};
  while (sizes.back() > 1) sizes.push_back((sizes.back() + 1) / 2);
  levels_.resize(sizes.size());
  rhs_.resize(sizes.size());
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    const Index dk = sizes[k];
    levels_[k].matrix.resize(dk, block_size);
    levels_[k].ldlt.resize(static_cast<std::size_t>(dk == 1 ? 1 : dk / 2));
  }
  rhs_cols_ = 0;
  reserve_rhs(1);
}

void BlockCyclicReduction::reserve_rhs(Index cols) {
  if (cols <= rhs_cols_) return;
  const Index B = block_size_;
  for (std::size_t k = 1; k < levels_.size(); ++k) rhs_[k].resize(levels_[k].matrix.num_blocks() * B, cols);
  // One block minimum: the last level uses it to solve its single block out of place.
  odd_.resize(std::max<Index>(1, num_blocks_ / 2) * B, cols);
  rhs_cols_ = cols;
}

void BlockCyclicReduction::check_block(int level, Index block, double rc) const {
  // !(>=) so that a NaN estimate (non-finite entries) is caught too.
  if (rc >= options_.min_rcond) return;
  std::ostringstream msg;
  msg << "BlockCyclicReduction::factorize: diagonal block " << block << " of level " << level << " (input block "
      << (block << level) << ", B = " << block_size_ << ") is singular, ill-conditioned or not finite: "
      << "estimated rcond " << rc << " < min_rcond " << options_.min_rcond;
  if (level > 0) {
    msg << ". It is a Schur complement formed by the reduction: an indefinite matrix can be nonsingular and"
           " still break down in this fixed block order";
  }
  throw SingularBlockError(msg.str(), level, block, block << level, rc);
}

void BlockCyclicReduction::factorize(const SbtMatrix& A) {
  factorized_ = false;
  const Index D = A.num_blocks();
  const Index B = A.block_size();
  if (!Eigen::Map<const Eigen::VectorXd>(A.data(), static_cast<Index>(A.data_size())).allFinite()) {
    throw std::invalid_argument("BlockCyclicReduction::factorize: the matrix has non-finite entries");
  }
  if (options_.symmetry_tol >= 0.0 && !A.is_symmetric(options_.symmetry_tol)) {
    throw std::invalid_argument("BlockCyclicReduction::factorize: a diagonal block is not symmetric (tolerance " +
                                std::to_string(options_.symmetry_tol) + "); BCR needs the SBT invariant");
  }
  shape_levels(D, B);
  if (D == 0 || B == 0) {
    factorized_ = true;
    return;
  }
  const int nt = thread_count();
  scratch_.resize(static_cast<std::size_t>(2 * nt));
  for (auto& s : scratch_) s.resize(B, B);
  rcond_.resize(static_cast<std::size_t>(D / 2));
  levels_[0].matrix = A;

  const auto dB = static_cast<double>(B);
  const double block_flops = dB * dB * dB;
  const int last = static_cast<int>(levels_.size()) - 1;
  for (int k = 0; k < last; ++k) {
    const SbtMatrix& M = levels_[static_cast<std::size_t>(k)].matrix;
    SbtMatrix& Mn = levels_[static_cast<std::size_t>(k) + 1].matrix;
    auto& ldlt = levels_[static_cast<std::size_t>(k)].ldlt;
    const Index dk = M.num_blocks();
    const Index n_odd = dk / 2;
    const Index n_even = (dk + 1) / 2;

    // Odd blocks: independent LDL^T factorizations.
    for_blocks(nt, n_odd, block_flops, [&](Index j, int) {
      const auto js = static_cast<std::size_t>(j);
      ldlt[js].compute(M.diag(2 * j + 1));
      rcond_[js] = block_rcond(ldlt[js]);
    });
    // Checked outside the parallel region: an exception must not cross it.
    for (Index j = 0; j < n_odd; ++j) check_block(k, 2 * j + 1, rcond_[static_cast<std::size_t>(j)]);

    // Even blocks: the reduced system M_{k+1}, one block row per even e = 2i.
    for_blocks(nt, n_even, 10.0 * block_flops, [&](Index i, int thread) {
      const Index e = 2 * i;
      const auto t = static_cast<std::size_t>(thread);
      Eigen::MatrixXd& G = scratch_[2 * t];      // A_{e-1}^{-1} L_{e-1}^T
      Eigen::MatrixXd& F = scratch_[2 * t + 1];  // A_{e+1}^{-1} L_e
      auto a = Mn.diag(i);
      a = M.diag(e);
      if (e > 0) {
        G = ldlt[static_cast<std::size_t>(i - 1)].solve(M.lower(e - 1).transpose());
        a.noalias() -= M.lower(e - 1) * G;
      }
      if (e + 1 < dk) {
        F = ldlt[static_cast<std::size_t>(i)].solve(M.lower(e));
        a.noalias() -= M.lower(e).transpose() * F;
        if (e + 2 < dk) Mn.lower(i).noalias() = -M.lower(e + 1) * F;
      }
      symmetrize(a);
    });
  }
  auto& final_ldlt = levels_.back().ldlt.front();
  double final_rcond = 0.0;
  for_blocks(1, 1, 0.0, [&](Index, int) {  // inside a region only to keep Eigen serial
    final_ldlt.compute(levels_.back().matrix.diag(0));
    final_rcond = block_rcond(final_ldlt);
  });
  check_block(last, 0, final_rcond);
  factorized_ = true;
}

void BlockCyclicReduction::solve_in_place(Eigen::Ref<Eigen::MatrixXd> b) {
  if (!factorized_) throw std::logic_error("BlockCyclicReduction::solve: factorize first");
  if (b.rows() != size()) {
    throw std::invalid_argument("BlockCyclicReduction::solve: right-hand side has " + std::to_string(b.rows()) +
                                " rows, the matrix " + std::to_string(size()));
  }
  if (size() == 0 || b.cols() == 0) return;
  reserve_rhs(b.cols());
  // One column takes Eigen's vector kernels, which need no packing buffers (the matrix kernels
  // allocate them on the heap for large B): a single-RHS solve then allocates nothing.
  if (b.cols() == 1) {
    sweep<true>(b);
  } else {
    sweep<false>(b);
  }
}

namespace {

// Rows start..start+len-1 of a right-hand-side view, as a vector segment when kVector.
template <bool kVector>
auto rows_of(StridedMap& m, Index start, Index len) {
  if constexpr (kVector) {
    return m.col(0).segment(start, len);
  } else {
    return m.middleRows(start, len);
  }
}

}  // namespace

template <bool kVector>
void BlockCyclicReduction::sweep(Eigen::Ref<Eigen::MatrixXd> b) {
  const Index m = b.cols();
  const int nt = thread_count();
  const Index B = block_size_;
  const auto rhs = [&](std::size_t k) {
    return k == 0 ? StridedMap(b.data(), size(), m, Eigen::OuterStride<>(b.outerStride()))
                  : view(rhs_[k], levels_[k].matrix.num_blocks() * B, m);
  };
  StridedMap y = view(odd_, odd_.rows(), m);
  const auto blk = [B](StridedMap& v, Index d) { return rows_of<kVector>(v, d * B, B); };
  const std::size_t last = levels_.size() - 1;
  const auto dB = static_cast<double>(B);
  const double block_flops = 2.0 * dB * dB * static_cast<double>(m);

  // Forward: y_d = A_d^{-1} r_d for the odd d, then r' for the even blocks.
  for (std::size_t k = 0; k < last; ++k) {
    const SbtMatrix& M = levels_[k].matrix;
    const auto& ldlt = levels_[k].ldlt;
    const Index dk = M.num_blocks();
    StridedMap r = rhs(k);
    StridedMap rn = rhs(k + 1);
    for_blocks(nt, dk / 2, block_flops, [&](Index j, int) {
      blk(y, j) = ldlt[static_cast<std::size_t>(j)].solve(blk(r, 2 * j + 1));
    });
    for_blocks(nt, (dk + 1) / 2, 2.0 * block_flops, [&](Index i, int) {
      const Index e = 2 * i;
      auto out = blk(rn, i);
      out = blk(r, e);
      if (e > 0) out.noalias() -= M.lower(e - 1) * blk(y, i - 1);
      if (e + 1 < dk) out.noalias() -= M.lower(e).transpose() * blk(y, i);
    });
  }

  for_blocks(1, 1, 0.0, [&](Index, int) {
    StridedMap r = rhs(last);
    auto tmp = blk(y, 0);
    tmp = blk(r, 0);
    blk(r, 0) = levels_[last].ldlt.front().solve(tmp);
  });

  // Backward: even unknowns come from the level above, odd ones from the elimination formula.
  for (std::size_t k = last; k-- > 0;) {
    const SbtMatrix& M = levels_[k].matrix;
    const auto& ldlt = levels_[k].ldlt;
    const Index dk = M.num_blocks();
    StridedMap r = rhs(k);
    StridedMap rn = rhs(k + 1);
    for_blocks(nt, dk, 1.5 * block_flops, [&](Index d, int) {
      if (d % 2 == 0) {
        blk(r, d) = blk(rn, d / 2);
        return;
      }
      const Index j = d / 2;
      auto s = blk(y, j);
      s = blk(r, d);
      s.noalias() -= M.lower(d - 1) * blk(rn, j);
      if (d + 1 < dk) s.noalias() -= M.lower(d).transpose() * blk(rn, j + 1);
      blk(r, d) = ldlt[static_cast<std::size_t>(j)].solve(s);
    });
  }
}

const SbtMatrix& BlockCyclicReduction::level_matrix(Index k) const {
  if (k < 0 || k >= static_cast<Index>(levels_.size())) {
    throw std::out_of_range("BlockCyclicReduction::level_matrix: level " + std::to_string(k) + " of " +
                            std::to_string(levels_.size()));
  }
  return levels_[static_cast<std::size_t>(k)].matrix;
}

}  // namespace trajopt
