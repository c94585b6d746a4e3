#pragma once
// Block cyclic reduction on the device (method.md section 6, supplement Figure 2): the CUDA port of
// core/linalg/block_cyclic_reduction.hpp, same reduction formulas, same SBT compact layout
// (core/linalg/sbt_matrix.hpp). The blocks' factorizations differ (the CPU's LDL^T with symmetric pivoting, the
// device's LU, unpivoted by default: see BcrLu), so on well-conditioned systems the two agree to rounding and
// on the KKT systems to about their condition number times the rounding.
// Every level's independent block operations run as a few batched launches (cuBLAS getrf/getrs batched,
// strided-batched gemm, small kernels of our own); nothing synchronizes with the host except the one
// singular-pivot check at the end of factorize.
// Plain C++ header (pimpl), so the apps compiled by g++ may include it.
#include <cstddef>
#include <memory>
#include <string>

namespace trajopt::gpu {

// Which LU factors the diagonal blocks: our batched kernel (gpu/linalg/batched_lu.hpp) or
// cuBLAS's getrfBatched, both with partial pivoting and the same factor format; or cuBLAS's
// getrfBatched without pivoting (its pivot array null; the factors are then applied by two
// triangular solves). The blocks of a quasi-definite KKT system (H + gamma D over -delta I) are
// all factorizable without pivoting, and measured on the humanoid's KKT systems the unpivoted
// factors are the more accurate ones: row interchanges mix the -delta I rows into the H rows.
// OwnNoPivot: our blocked LU without pivoting (gpu/linalg/batched_lu_nopivot.hpp; cuBLAS's unpivoted
// getrf for blocks above kLuNoPivotMaxBlock), the same factors as CublasNoPivot up to rounding.
// An exactly zero pivot (a system that is not quasi-definite) is reported as a singular block.
enum class BcrLu { Own, Cublas, CublasNoPivot, OwnNoPivot };

// How the factorized blocks are applied. Inverse: factorize forms each factorized block's explicit
// inverse (getrs on I, B columns) and multiplies the off-diagonal blocks by it (one strided-batched
// GEMM) instead of running getrs on them (2B columns), and every solve level is strided-batched
// GEMMs only; Lu: getrs on the LU factors throughout, as the CPU BCR does (two batched getrs a solve
// level, latency-bound); LuKernel: as Lu, but the solves' few-column right-hand sides (at most
// kLuSolveMaxColumns, gpu/linalg/batched_lu_solve.hpp) go through our batched triangular-solve kernel,
// one launch a level instead of cuBLAS's general trsm or getrs; with unpivoted factors, on the
// levels with few blocks, the factorization's 2B-column solves go through our many-column kernel
// (gpu/linalg/batched_lu_solve_wide.hpp) instead of cuBLAS's batched trsm, which wins on the levels
// with many. Couplings: factorizes as LuKernel, but keeps every level's W_j = A_{2j+1}^{-1} [L_{2j} |
// L_{2j+1}^T] (the factorization computes them for the Schur update anyway; B x 2B a factorized block
// more of device memory), so that a solve's reductions and back-substitutions are products with them
// and the only triangular solves left, A_{2j+1}^{-1} r_{2j+1} of every level, are independent of each
// other: one launch for all levels (one a level for m > 1) instead of two launches a level, each
// waiting on the one before. The solutions agree to rounding; the solver refines either.
enum class BcrSolve { Inverse, Lu, LuKernel, Couplings };
// Where BcrSolve::LuKernel or Couplings with unpivoted factors puts the factorization's 2B-column solves: our
// many-column kernel on the levels whose thread blocks fill the card at most 16 times (twice until
// session 21 made the kernel 2.3x faster), cuBLAS's
// batched trsm on the others (Auto, the default), ours on every level (Always) or on none (Never,
// as before 2026-12-22's session 20). Always and Never are for measurements.
enum class BcrWide { Auto, Always, Never };
// What a new DeviceBcr (and so the CUDA backend) uses (docs/performance.md, "Device BCR modes
// measured"): our unpivoted blocked LU, its solves with the kept coupling products. On an H100
// (2026-12-22) our LU with our triangular-solve kernel took the humanoid's iteration at 1000
// frames from 24.9 ms (cuBLAS's unpivoted LU and getrs, the default since 2026-12-21, when that
// had replaced the pivoted LU's 51.6 ms) to 13.2 ms, its KKT solves' relative residual the same
// (1.1e-10), and after session 20's kernel work to 9.25 ms; Couplings (session 21) then took it
// to 7.2 ms (a BCR solve of 126 blocks of 188: 0.70 -> 0.22 ms), the residual 1.6e-10 (session
// 21's other kernel work: 6.4 ms). Not Inverse: fast, but its solves end at a residual of 5e4 there
// (the explicit inverses of ill-conditioned blocks), which refinement cannot repair.
inline constexpr BcrLu kDefaultBcrLu = BcrLu::OwnNoPivot;
inline constexpr BcrSolve kDefaultBcrSolve = BcrSolve::Couplings;
// Solve graphs (set_graphs) for a new DeviceBcr: off. On the same H100 they save 2% once the solve
// is one kernel a level (13.06 against 13.23 to 13.35 ms an iteration); the backend's tests ran
// with them on once (the same results), not as the default.
inline constexpr bool kDefaultBcrGraphs = false;

// GPU time of factorize's phases, summed over the levels of the last factorize (cudaEvents between
// the launches; only with set_profiling(true), which costs an event record a phase).
struct BcrProfile {
  double lu_ms = 0.0;      // getrf of the odd blocks (and the last level's block)
  double getrs_ms = 0.0;   // A_d^{-1} [L | L^T]: getrs, or with Inverse the getrs on I and the GEMM
  double schur_ms = 0.0;   // the three Schur-update GEMMs
  double other_ms = 0.0;   // prep, factor checks, symmetrization, inverse copies, the input copy
};

class DeviceBcr {
 public:
  DeviceBcr();  // touches no device: the cuBLAS handle and workspaces come with the first factorize
  ~DeviceBcr();
  DeviceBcr(DeviceBcr&&) noexcept;
  DeviceBcr& operator=(DeviceBcr&&) noexcept;
  DeviceBcr(const DeviceBcr&) = delete;
  DeviceBcr& operator=(const DeviceBcr&) = delete;

  // A: device pointer to an SBT compact buffer of D >= 1 diagonal blocks of size B >= 1 ((2D - 1) B^2 doubles,
  // diagonal blocks first, then sub-diagonal blocks, each column-major). A is copied: it may change afterwards.
  // The diagonal blocks must be symmetric (not checked: the CPU BlockCyclicReduction checks it).
  // Throws trajopt::SingularBlockError (with the level and block) when a block to be factorized has an exactly
  // zero pivot or non-finite entries (the CPU's test with min_rcond = 0), std::invalid_argument for bad sizes.
  // Reuses every workspace when D and B are unchanged. stream: a cudaStream_t (nullptr = the default stream);
  // factorize returns after synchronizing it (one 8-byte copy of the pivot check).
  void factorize(const double* A, long D, long B, void* stream = nullptr);

  // b: device pointer, D*B x m column-major (leading dimension D*B); overwritten with A^{-1} b. Asynchronous on
  // `stream`. Throws std::logic_error before a successful factorize, std::invalid_argument for m < 0 or null b.
  void solve_in_place(double* b, long m = 1, void* stream = nullptr);

  // Take effect at the next factorize.
  void set_lu(BcrLu lu);
  [[nodiscard]] BcrLu lu() const;
  void set_solve(BcrSolve solve);
  [[nodiscard]] BcrSolve solve_mode() const;
  // Where the many-column solves use our kernel (BcrWide; default Auto): from the next factorize or solve on.
  void set_wide(BcrWide wide);
  [[nodiscard]] BcrWide wide() const;
  // Solves on a stream of the caller's (not the legacy default stream) capture their level loop into a CUDA graph
  // at the first solve of a shape and m and replay it afterwards: one launch instead of eight a level (default:
  // kDefaultBcrGraphs); off runs the same launches directly (the results are the same bits). Where capture
  // fails, graphs turn off (graphs() false) and graph_failure() says why; that solve and later ones run directly.
  void set_graphs(bool on);
  [[nodiscard]] bool graphs() const;
  [[nodiscard]] std::string graph_failure() const;
  void set_profiling(bool on);
  [[nodiscard]] BcrProfile profile() const;  // of the last factorize with profiling on

  [[nodiscard]] bool factorized() const;
  [[nodiscard]] long num_blocks() const;  // D of the last factorize
  [[nodiscard]] long block_size() const;  // B
  [[nodiscard]] int num_levels() const;   // reductions, ceil(log2 D)
  [[nodiscard]] std::size_t device_bytes() const;  // device workspace held (levels, pivots, right-hand sides)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace trajopt::gpu
