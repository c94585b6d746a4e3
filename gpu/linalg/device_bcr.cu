// Device block cyclic reduction: the level loop of core/linalg/block_cyclic_reduction.cpp with each level's
// independent block operations batched. Notation as there: level k holds M_k with D_k blocks; its odd blocks
// d = 2j + 1 are eliminated, its even blocks e = 2i form M_{k+1}.
//
// Factorize, per level (8 launches, 9 with explicit inverses; the small kernels of our own run one thread block
// per 32 x 32 tile or slice of a block, since a level has as few as one block):
//   prep      W_j = [L_{2j} | L_{2j+1}^T] (B x 2B; zero right half when L_{2j+1} does not exist),
//             A'_i = A_{2i} (copied into M_{k+1}); with BcrSolve::Inverse the [L | L^T] go to a source
//             buffer S_j instead and the level's inverse store gets I
//   getrf     LU of the odd diagonal blocks, in place in M_k (cuBLAS getrfBatched unpivoted or with partial
//             pivoting, our pivoted batched_lu or our blocked unpivoted batched_lu_nopivot: DeviceBcr::set_lu)
//   check     zero pivots / non-finite factors -> one status word (atomicMin: lowest level, then block)
//   getrs     W_j <- A_{2j+1}^{-1} W_j  =  [F_{2j} | G_{2j+2}],  F_e = A_{e+1}^{-1} L_e, G_e = A_{e-1}^{-1} L_{e-1}^T;
//             with BcrSolve::Inverse: X_j <- A_{2j+1}^{-1} I (B columns instead of 2B), then W_j = X_j S_j, one
//             strided-batched GEMM
//   gemm x 3  A'_i -= L_{2i-1} G_{2i},  A'_i -= L_{2i}^T F_{2i},  L'_i = -L_{2i+1} F_{2i}
//   symmetrize A'_i (rounding makes it slightly asymmetric; the CPU does the same)
// then the last level's single block is factorized. The status word is read once at the end.
//
// Solve (right-hand sides r_k of level k in our own buffers, leading dimension D_k B):
//   forward  y_j = A_{2j+1}^{-1} r_{2j+1};  r'_i = r_{2i} - L_{2i-1} y_{i-1} - L_{2i}^T y_i
//   last     x = A^{-1} r on the single block
//   backward x_{2i} = x'_i;  x_{2j+1} = A_{2j+1}^{-1} (r_{2j+1} - L_{2j} x'_j - L_{2j+1}^T x'_{j+1})
// where A^{-1} r is a strided-batched GEMM with the stored inverses (BcrSolve::Inverse), getrs on the
// LU factors (BcrSolve::Lu), or our batched triangular-solve kernel on them (BcrSolve::LuKernel).
// With BcrSolve::Couplings every level keeps its W_j = [F_{2j} | G_{2j+2}], and since the diagonal blocks
// are symmetric, L_{2i-1} A_{2i-1}^{-1} = G_{2i}^T and L_{2i}^T A_{2i+1}^{-1} = F_{2i}^T:
//   forward  r'_i = r_{2i} - G_{2i}^T r_{2i-1} - F_{2i}^T r_{2i+1}      (products only)
//   solves   y = A_{2j+1}^{-1} r_{2j+1} in place, for every level's odd blocks and the last block at once
//   backward x_{2i} = x'_i;  x_{2j+1} = y_j - F_{2j} x'_j - G_{2j+2} x'_{j+1}   (products only)
#include <cublas_v2.h>
#include <cuda_runtime.h>

#include <algorithm>
#include <climits>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "gpu/linalg/batched_lu.hpp"
#include "gpu/linalg/bcr_coupling_products.hpp"
#include "gpu/linalg/batched_lu_nopivot.hpp"
#include "gpu/linalg/batched_lu_solve.hpp"
#include "gpu/linalg/batched_lu_solve_wide.hpp"
#include "gpu/linalg/bcr_errors.hpp"
#include "gpu/linalg/device_bcr.hpp"
#include "gpu/util/cuda_check.hpp"
#include "gpu/util/device_buffer.hpp"

namespace trajopt::gpu {

namespace {

using u64 = unsigned long long;
constexpr u64 kNoFailure = ~0ull;
constexpr int kThreads = 256;
constexpr int kTile = 32;  // transpose tile (kTile x kTile doubles, with kTile x 8 threads)

// Status key: lowest level first, then lowest block; the last bit says "non-finite" (else: zero pivot).
__device__ __host__ inline u64 failure_key(int level, long block, bool non_finite) {
  return (static_cast<u64>(level) << 48) | (static_cast<u64>(block) << 1) | (non_finite ? 1ull : 0ull);
}

// Thread block (task, tile): one kTile x kTile tile of one task (blockIdx.y = tile row * tiles + tile column,
// `tiles` = ceil(B / kTile) a side; the blocks' tiles in parallel, not one block's tiles in turn). Tasks
// 0..n_odd-1 build W_j; tasks n_odd.. copy the even diagonal blocks into the next level. Blocks are B x B
// column-major; `dk` is D_k.
__global__ void prep_level_kernel(const double* __restrict__ Mk, double* __restrict__ Mn, double* __restrict__ W,
                                  double* __restrict__ I_out, int dk, int B, int n_odd, int tiles) {
  const std::size_t BB = static_cast<std::size_t>(B) * B;
  const int task = blockIdx.x;
  const int bi = (blockIdx.y / tiles) * kTile, bj = (blockIdx.y % tiles) * kTile;  // tile's first row, column
  // f(r, c, index of (r, c) in a B x B column-major block) for this thread's entries of the tile.
  const auto for_tile = [&](auto&& f) {
    for (int y = threadIdx.y; y < kTile; y += blockDim.y) {
      const int r = bi + threadIdx.x, c = bj + y;
      if (r < B && c < B) f(r, c, static_cast<std::size_t>(c) * B + r);
    }
  };
  if (task >= n_odd) {  // A'_i = A_{2i}
    const int i = task - n_odd;
    const double* src = Mk + static_cast<std::size_t>(2 * i) * BB;
    double* dst = Mn + static_cast<std::size_t>(i) * BB;
    for_tile([&](int, int, std::size_t t) { dst[t] = src[t]; });
    return;
  }
  const int j = task;
  const int d = 2 * j + 1;
  double* w = W + static_cast<std::size_t>(j) * 2 * BB;
  const double* lo = Mk + static_cast<std::size_t>(dk + d - 1) * BB;  // L_{d-1}
  for_tile([&](int, int, std::size_t t) { w[t] = lo[t]; });
  if (I_out != nullptr) {  // the identity, whose solution is A_d^{-1}
    double* wi = I_out + static_cast<std::size_t>(j) * BB;
    for_tile([&](int r, int c, std::size_t t) { wi[t] = r == c ? 1.0 : 0.0; });
  }
  double* wt = w + BB;
  if (d + 1 >= dk) {  // no block below: that half of the right-hand side is zero
    for_tile([&](int, int, std::size_t t) { wt[t] = 0.0; });
    return;
  }
  const double* up = Mk + static_cast<std::size_t>(dk + d) * BB;  // L_d, stored; we need L_d^T
  // wt(r, c) = up(c, r) on this tile of wt: read the mirrored tile of `up` along its columns (coalesced), write
  // it transposed.
  __shared__ double tile[kTile][kTile + 1];
  for (int y = threadIdx.y; y < kTile; y += blockDim.y) {
    const int src_row = bj + threadIdx.x, src_col = bi + y;
    if (src_row < B && src_col < B) tile[y][threadIdx.x] = up[static_cast<std::size_t>(src_col) * B + src_row];
  }
  __syncthreads();
  for (int y = threadIdx.y; y < kTile; y += blockDim.y) {
    const int dst_row = bi + threadIdx.x, dst_col = bj + y;
    if (dst_row < B && dst_col < B) wt[static_cast<std::size_t>(dst_col) * B + dst_row] = tile[threadIdx.x][y];
  }
}

// Thread block (factor, slice): flags an exactly zero U pivot or any non-finite factor entry in its slice of
// the factor (gridDim.y slices). Factor j of the batch is block first + stride * j of level `level`.
// 32-bit offsets (B^2 < 2^31: factorize checks B), kCheckUnroll loads a thread in flight: with 64-bit offsets
// and a 64-bit modulo an entry, one load at a time, a launch took 11 us whatever the batch (H100, 2026-12-22).
constexpr int kCheckUnroll = 8;
__global__ void check_factors_kernel(const double* const* __restrict__ factors, int B, int level, int first,
                                     int stride, u64* __restrict__ status) {
  const double* f = factors[blockIdx.x];
  const int BB = B * B;
  const int slice = (BB + static_cast<int>(gridDim.y) - 1) / static_cast<int>(gridDim.y);
  const int begin = static_cast<int>(blockIdx.y) * slice, end = min(BB, begin + slice);
  const int step = static_cast<int>(blockDim.x);
  int non_finite = 0;
  int zero_pivot = 0;
  for (int base = begin + static_cast<int>(threadIdx.x); base < end; base += step * kCheckUnroll) {
    double v[kCheckUnroll];
#pragma unroll
    for (int u = 0; u < kCheckUnroll; ++u) v[u] = base + u * step < end ? __ldg(f + base + u * step) : 0.0;
#pragma unroll
    for (int u = 0; u < kCheckUnroll; ++u) {
      const int t = base + u * step;
      if (t >= end) break;
      if (!isfinite(v[u])) non_finite = 1;
      if (t % (B + 1) == 0 && v[u] == 0.0) zero_pivot = 1;  // diagonal entries: t = c * B + c
    }
  }
  non_finite = __syncthreads_or(non_finite);
  zero_pivot = __syncthreads_or(zero_pivot);
  if (threadIdx.x == 0 && (non_finite || zero_pivot)) {
    const long block = first + static_cast<long>(stride) * blockIdx.x;
    atomicMin(status, failure_key(level, block, zero_pivot == 0));
  }
}

// a <- I (B x B), for the last level's inverse.
__global__ void identity_kernel(double* __restrict__ a, int B) {
  const std::size_t BB = static_cast<std::size_t>(B) * B;
  for (std::size_t t = blockIdx.x * static_cast<std::size_t>(blockDim.x) + threadIdx.x; t < BB;
       t += static_cast<std::size_t>(gridDim.x) * blockDim.x)
    a[t] = (t % (B + 1) == 0) ? 1.0 : 0.0;
}

// a <- (a + a^T) / 2 for each block of Mn. Thread block (block, pair): pair indexes the tile pairs (ti <= tj) of
// the `tiles` x `tiles` tiling; both tiles go through shared memory, so that every read and write is along
// columns (coalesced). A diagonal tile is its own mirror.
__global__ void symmetrize_kernel(double* __restrict__ Mn, int B, int tiles) {
  double* a = Mn + static_cast<std::size_t>(blockIdx.x) * B * B;
  int ti = 0, pair = blockIdx.y;  // pair -> (ti, tj), row ti holding tiles - ti pairs
  while (pair >= tiles - ti) {
    pair -= tiles - ti;
    ++ti;
  }
  const int tj = ti + pair;
  const int bi = ti * kTile, bj = tj * kTile;  // tile (bi, bj) above the diagonal, (bj, bi) its mirror
  __shared__ double upper[kTile][kTile + 1], lower[kTile][kTile + 1];
  for (int y = threadIdx.y; y < kTile; y += blockDim.y) {
    const int x = threadIdx.x;
    if (bi + x < B && bj + y < B) upper[y][x] = a[static_cast<std::size_t>(bj + y) * B + bi + x];  // a(bi+x, bj+y)
    if (bj + x < B && bi + y < B) lower[y][x] = a[static_cast<std::size_t>(bi + y) * B + bj + x];  // a(bj+x, bi+y)
  }
  __syncthreads();
  for (int y = threadIdx.y; y < kTile; y += blockDim.y) {
    const int x = threadIdx.x;
    // a(bi+x, bj+y) and its mirror a(bj+y, bi+x) = lower[x][y]
    if (bi + x < B && bj + y < B) a[static_cast<std::size_t>(bj + y) * B + bi + x] = 0.5 * (upper[y][x] + lower[x][y]);
    if (bj + x < B && bi + y < B) a[static_cast<std::size_t>(bi + y) * B + bj + x] = 0.5 * (lower[y][x] + upper[x][y]);
  }
}

// Forward split of a level's right-hand side r (ld ldr): y_j = r_{2j+1} (ld ldy), rn_i = r_{2i} (ld ldn).
__global__ void split_rhs_kernel(const double* __restrict__ r, double* __restrict__ y, double* __restrict__ rn,
                                 int B, int m, int n_odd, long ldr, long ldy, long ldn) {
  const int task = blockIdx.x;
  const bool odd = task < n_odd;
  const int idx = odd ? task : task - n_odd;
  const long src_row = static_cast<long>(odd ? 2 * idx + 1 : 2 * idx) * B;
  double* dst = odd ? y : rn;
  const long ldd = odd ? ldy : ldn;
  const long dst_row = static_cast<long>(idx) * B;
  const long total = static_cast<long>(B) * m;
  for (long t = threadIdx.x; t < total; t += blockDim.x) {
    const long c = t / B, row = t % B;
    dst[c * ldd + dst_row + row] = r[c * ldr + src_row + row];
  }
}

// Backward merge: x_{2i} = x'_i (r ld ldr, xn ld ldn) for the n_even even blocks (thread blocks 0 .. n_even-1),
// then x_{2j+1} = y_j (y ld ldy) for the odd blocks of the thread blocks after them (none with getrs, which
// solves the odd blocks in place).
__global__ void merge_kernel(double* __restrict__ r, const double* __restrict__ xn, const double* __restrict__ y,
                             int B, int m, int n_even, long ldr, long ldn, long ldy) {
  const bool even = static_cast<int>(blockIdx.x) < n_even;
  const long i = even ? blockIdx.x : blockIdx.x - n_even;
  const double* src = even ? xn + i * B : y + i * B;
  const long lds = even ? ldn : ldy;
  const long dst_row = (even ? 2 * i : 2 * i + 1) * B;
  const long total = static_cast<long>(B) * m;
  for (long t = threadIdx.x; t < total; t += blockDim.x) {
    const long c = t / B, row = t % B;
    r[c * ldr + dst_row + row] = src[c * lds + row];
  }
}

int to_int(std::size_t v, const char* what) {
  if (v > static_cast<std::size_t>(INT_MAX)) throw std::invalid_argument(std::string("DeviceBcr: ") + what + " too large");
  return static_cast<int>(v);
}

}  // namespace

struct DeviceBcr::Impl {
  cublasHandle_t handle = nullptr;
  bool factorized = false;
  BcrLu lu = kDefaultBcrLu;
  BcrSolve solve = kDefaultBcrSolve;
  BcrWide wide = BcrWide::Auto;
  long D = 0, B = 0;
  int shaped_layout = -1;           // layout() the workspace was shaped for

  // Shape (host): blocks per level, offsets into the device buffers.
  std::vector<long> dk;             // D_k
  std::vector<std::size_t> mat_off; // start of M_k in `mats` (doubles)
  std::vector<std::size_t> inv_off; // start of level k's inverses in `inv` (BcrSolve::Inverse)
  std::vector<std::size_t> piv_off; // start of level k's pivots in `piv`
  std::vector<std::size_t> fac_off; // start of level k's factor pointers in `ptrs`
  std::vector<std::size_t> inv_ptr_off;  // start of level k's inverse pointers in `ptrs` (BcrSolve::Inverse)
  std::vector<std::size_t> w_off;   // start of level k's W_j in `W` (0 for every level unless Couplings)
  std::vector<std::size_t> w_ptr_off;  // start of level k's W_j pointers in `ptrs`
  long n_odd0 = 0;                  // odd blocks of level 0 (the largest batch), at least 1

  DeviceBuffer<double> mats;        // M_0 .. M_last, each (2 D_k - 1) B^2; odd diagonal blocks hold their LU
  DeviceBuffer<double> inv;         // per level, the inverses of its factorized blocks (BcrSolve::Inverse)
  DeviceBuffer<double> W;           // B x 2B right-hand sides / solutions of the reduction: n_odd0 of them, reused
                                    // by every level, or with Couplings every level's n_odd, kept
  DeviceBuffer<double> S;           // n_odd0 x (B x 2B): [L | L^T] for the GEMM with the inverses (BcrSolve::Inverse)
  DeviceBuffer<int> piv;            // pivots of every factorized block
  DeviceBuffer<int> info;           // getrf's info array (unused: check_factors_kernel decides)
  DeviceBuffer<u64> status;         // failure_key of the first bad pivot, or kNoFailure
  DeviceBuffer<double*> ptrs;       // factor pointers per level, then W pointers per level, then inverse pointers
                                    // per level

  // Right-hand-side workspaces, sized for m_cap columns: r_k (D_k B x m, ld D_k B) and y (n_odd0 B x m).
  long m_cap = 0;
  std::vector<std::size_t> rhs_off;
  DeviceBuffer<double> rhs;
  DeviceBuffer<double> y;
  DeviceBuffer<double*> sptrs;      // y_j pointers, then per level the odd (or last: single) block pointers of r_k
  std::vector<std::size_t> rptr_off;

  // Solve graphs (set_graphs): the captured solve levels for graph_m columns on graph_stream, valid while
  // graph_generation == generation.
  bool graphs = kDefaultBcrGraphs;
  std::string graph_failure;        // why capture failed (graphs turned off), empty while it has not
  long generation = 0;
  cudaGraphExec_t graph = nullptr;
  int graph_m = 0;
  cudaStream_t graph_stream = nullptr;
  long graph_generation = -1;
  void drop_graph() {
    if (graph != nullptr) cudaGraphExecDestroy(graph);
    graph = nullptr;
  }
  void run_solve(int mi, cudaStream_t stream);
  void solve_levels(int mi, cudaStream_t stream);
  void solve_levels_with_couplings(int mi, cudaStream_t stream);

  // cuBLAS's workspace is ours, graphs or not: a captured cuBLAS call must not allocate (cuBLAS documentation,
  // "CUDA Graphs Support"), and cublasSetStream resets the handle to its default pool. Direct solves use the
  // same buffer so that cuBLAS picks the same kernels for both: with the default pool for direct solves and
  // ours for graphs, the inverse mode's products differed in the last bits (H100, 2026-12-22). The size is
  // the one cuBLAS recommends: 32 MiB from Hopper (compute capability 9) on, 4 MiB below.
  DeviceBuffer<unsigned char> cublas_workspace;
  void bind_stream(cudaStream_t stream) {
    TRAJOPT_CUBLAS_CHECK(cublasSetStream(handle, stream));
    if (cublas_workspace.size() == 0) {
      int device = 0, major = 0;
      TRAJOPT_CUDA_CHECK(cudaGetDevice(&device));
      TRAJOPT_CUDA_CHECK(cudaDeviceGetAttribute(&major, cudaDevAttrComputeCapabilityMajor, device));
      cublas_workspace.resize(std::size_t{major >= 9 ? 32u : 4u} << 20);
    }
    TRAJOPT_CUBLAS_CHECK(cublasSetWorkspace(handle, cublas_workspace.data(), cublas_workspace.size()));
  }

  // Profiling: events recorded after each phase of factorize; the phase of each interval.
  bool profiling = false;
  std::vector<cudaEvent_t> events;
  std::vector<int> event_phase;
  int n_marks = 0;
  BcrProfile last_profile;

  ~Impl() {
    drop_graph();
    for (cudaEvent_t e : events) cudaEventDestroy(e);
    if (handle) cublasDestroy(handle);
  }

  enum Phase { kLu, kGetrs, kSchur, kOther };
  // Records the end of a phase on `stream` (nothing unless profiling).
  void mark(int phase, cudaStream_t stream) {
    if (!profiling) return;
    if (n_marks == static_cast<int>(events.size())) {
      cudaEvent_t e{};
      TRAJOPT_CUDA_CHECK(cudaEventCreate(&e));
      events.push_back(e);
      event_phase.push_back(kOther);
    }
    event_phase[n_marks] = phase;
    TRAJOPT_CUDA_CHECK(cudaEventRecord(events[n_marks++], stream));
  }
  // After the stream is synchronized: sums the intervals into last_profile.
  void collect_profile() {
    if (!profiling) return;
    last_profile = BcrProfile{};
    for (int e = 1; e < n_marks; ++e) {
      float ms = 0.0f;
      TRAJOPT_CUDA_CHECK(cudaEventElapsedTime(&ms, events[e - 1], events[e]));
      double* slot[] = {&last_profile.lu_ms, &last_profile.getrs_ms, &last_profile.schur_ms, &last_profile.other_ms};
      *slot[event_phase[e]] += ms;
    }
  }

  [[nodiscard]] bool unpivoted() const { return lu == BcrLu::CublasNoPivot || lu == BcrLu::OwnNoPivot; }
  // Whether the few-column solves (and, unpivoted, the many-column ones where it wins) use our kernels.
  [[nodiscard]] bool kernel_solves() const { return solve == BcrSolve::LuKernel || solve == BcrSolve::Couplings; }
  // What the workspace's shape depends on besides (D, B): 0 plain, 1 inverses and S, 2 W kept per level.
  [[nodiscard]] int layout() const { return solve == BcrSolve::Inverse ? 1 : solve == BcrSolve::Couplings ? 2 : 0; }

  // LU of `batch` blocks of size Bi behind the device pointers `fac`, pivots into `piv` (unless unpivoted).
  void getrf(double* const* fac, int Bi, int* piv, int batch, cudaStream_t stream) {
    if (lu == BcrLu::Own) {
      batched_lu(fac, Bi, piv, batch, stream);
    } else if (lu == BcrLu::OwnNoPivot && Bi <= kLuNoPivotMaxBlock) {
      batched_lu_nopivot(fac, Bi, batch, stream);
    } else if (unpivoted()) {
      TRAJOPT_CUBLAS_CHECK(cublasDgetrfBatched(handle, Bi, fac, Bi, nullptr, info.data(), batch));
    } else {
      TRAJOPT_CUBLAS_CHECK(cublasDgetrfBatched(handle, Bi, fac, Bi, piv, info.data(), batch));
    }
  }

  // The solves' A^{-1} X: our kernel where the mode and the shape allow it (LuKernel, Couplings), else getrs.
  void solve_blocks(double* const* fac, const int* p, double* const* rhs, int Bi, int m, int ldb, int batch,
                    cudaStream_t stream) {
    if (kernel_solves() && m <= kLuSolveMaxColumns && Bi <= kLuSolveMaxBlock) {
      batched_lu_solve(fac, unpivoted() ? nullptr : p, rhs, Bi, m, ldb, batch, stream);
      return;
    }
    getrs(fac, p, rhs, Bi, m, ldb, batch);
  }

  // A^{-1} X for `batch` factorized blocks behind `fac` and right-hand sides behind `rhs` (m columns, ld ldb).
  void getrs(double* const* fac, const int* p, double* const* rhs, int Bi, int m, int ldb, int batch) {
    if (unpivoted() && kernel_solves() && Bi <= kLuSolveWideMaxBlock && wide_kernel_wins(batch, m)) {
      cudaStream_t stream = nullptr;
      TRAJOPT_CUBLAS_CHECK(cublasGetStream(handle, &stream));  // the caller's: bind_stream set it
      batched_lu_solve_wide(fac, rhs, Bi, m, ldb, batch, stream);
      return;
    }
    if (unpivoted()) {  // L U X = R: two triangular solves, no row interchanges
      const double one = 1.0;
      TRAJOPT_CUBLAS_CHECK(cublasDtrsmBatched(handle, CUBLAS_SIDE_LEFT, CUBLAS_FILL_MODE_LOWER, CUBLAS_OP_N,
                                              CUBLAS_DIAG_UNIT, Bi, m, &one, fac, Bi, rhs, ldb, batch));
      TRAJOPT_CUBLAS_CHECK(cublasDtrsmBatched(handle, CUBLAS_SIDE_LEFT, CUBLAS_FILL_MODE_UPPER, CUBLAS_OP_N,
                                              CUBLAS_DIAG_NON_UNIT, Bi, m, &one, fac, Bi, rhs, ldb, batch));
      return;
    }
    int host_info = 0;
    TRAJOPT_CUBLAS_CHECK(
        cublasDgetrsBatched(handle, CUBLAS_OP_N, Bi, m, fac, Bi, p, rhs, ldb, &host_info, batch));
    if (host_info != 0) throw std::runtime_error("DeviceBcr: cublasDgetrsBatched rejected argument " +
                                                 std::to_string(-host_info));
  }

  [[nodiscard]] int last() const { return static_cast<int>(dk.size()) - 1; }
  [[nodiscard]] long n_factors(int k) const { return k == last() ? 1 : dk[k] / 2; }
  [[nodiscard]] std::size_t bb() const { return static_cast<std::size_t>(B) * B; }
  [[nodiscard]] double* mat(int k) { return mats.data() + mat_off[k]; }
  [[nodiscard]] double* inverses(int k) { return inv.data() + inv_off[k]; }
  [[nodiscard]] double* w_level(int k) { return W.data() + w_off[k]; }
  [[nodiscard]] double* rhs_of(int k) { return rhs.data() + rhs_off[k]; }
  [[nodiscard]] long ld_rhs(int k) const { return dk[k] * B; }
  [[nodiscard]] long ld_y() const { return n_odd0 * B; }

  int sm_count = 0;  // of the device the handle was created on
  void ensure_handle() {
    if (handle) return;
    TRAJOPT_CUBLAS_CHECK(cublasCreate(&handle));
    int device = 0;
    TRAJOPT_CUDA_CHECK(cudaGetDevice(&device));
    TRAJOPT_CUDA_CHECK(cudaDeviceGetAttribute(&sm_count, cudaDevAttrMultiProcessorCount, device));
  }

  // Whether our many-column kernel or cuBLAS's batched trsm solves `batch` blocks for m columns:
  // ours while its thread blocks (one a block and 32 columns, one an SM at a time) fill the card
  // at most 16 times. Measured on an H100 (2026-12-22, docs/performance.md "fifth round"): once
  // its update lost its predicates (80 us a wave of thread blocks), ours on every level beat
  // cuBLAS on every size but the largest levels, where the two were even (1001 blocks of 188:
  // 7.40 against 7.40 ms over all levels) or cuBLAS ahead (1001 of 120: 2.97 against 2.72 ms with
  // ours only up to twice the card). Session 20's version (0.14 ms a wave) won only up to twice.
  [[nodiscard]] bool wide_kernel_wins(int batch, int m) const {
    if (wide != BcrWide::Auto) return wide == BcrWide::Always;
    return static_cast<long>(batch) * ((m + 31) / 32) <= 16L * sm_count;
  }

  // Allocates the levels for (D, B) and the solve mode; nothing when they are unchanged.
  void shape(long num_blocks, long block_size) {
    const bool inverse = solve == BcrSolve::Inverse;
    const bool keep_w = solve == BcrSolve::Couplings;
    if (num_blocks == D && block_size == B && layout() == shaped_layout && !dk.empty()) return;
    D = num_blocks;
    B = block_size;
    shaped_layout = layout();
    ++generation;
    dk.assign(1, D);
    while (dk.back() > 1) dk.push_back((dk.back() + 1) / 2);
    const int L = last();
    n_odd0 = std::max<long>(1, D / 2);
    mat_off.resize(dk.size());
    inv_off.resize(dk.size());
    inv_ptr_off.resize(dk.size());
    piv_off.resize(dk.size());
    fac_off.resize(dk.size());
    w_off.assign(dk.size(), 0);
    w_ptr_off.resize(dk.size());
    std::size_t m_total = 0, i_total = 0, p_total = 0, f_total = 0, w_total = 0, w_count = 0;
    for (int k = 0; k <= L; ++k) {
      mat_off[k] = m_total;
      inv_off[k] = i_total;
      piv_off[k] = p_total;
      fac_off[k] = f_total;
      m_total += static_cast<std::size_t>(2 * dk[k] - 1) * bb();
      if (inverse) i_total += static_cast<std::size_t>(n_factors(k)) * bb();
      p_total += static_cast<std::size_t>(n_factors(k) * B);
      f_total += static_cast<std::size_t>(n_factors(k));
    }
    for (int k = 0; k < L; ++k) {  // the last level has no W
      w_ptr_off[k] = f_total + w_count;
      w_count += static_cast<std::size_t>(dk[k] / 2);
      if (keep_w) {
        w_off[k] = w_total;
        w_total += static_cast<std::size_t>(dk[k] / 2) * 2 * bb();
      }
    }
    if (!keep_w) w_total = static_cast<std::size_t>(n_odd0) * 2 * bb();
    w_ptr_off[L] = f_total + w_count;
    for (int k = 0; k <= L; ++k) inv_ptr_off[k] = f_total + w_count + (inverse ? fac_off[k] : 0);
    mats.resize(m_total);
    inv.resize(i_total);
    W.resize(w_total);
    S.resize(inverse ? static_cast<std::size_t>(n_odd0) * 2 * bb() : 0);
    piv.resize(p_total);
    info.resize(static_cast<std::size_t>(n_odd0));
    status.resize(1);

    std::vector<double*> host(f_total + w_count + (inverse ? f_total : 0));
    for (int k = 0; k <= L; ++k) {
      for (long j = 0; j < n_factors(k); ++j) {
        const long block = k == L ? 0 : 2 * j + 1;
        host[fac_off[k] + j] = mat(k) + static_cast<std::size_t>(block) * bb();
        if (inverse) host[inv_ptr_off[k] + j] = inverses(k) + static_cast<std::size_t>(j) * bb();
      }
    }
    for (int k = 0; k < L; ++k)
      for (long j = 0; j < dk[k] / 2; ++j) host[w_ptr_off[k] + j] = w_level(k) + static_cast<std::size_t>(j) * 2 * bb();
    ptrs.upload(host.data(), host.size());
    m_cap = 0;  // right-hand-side workspaces follow the shape
  }

  // Sizes the right-hand-side workspaces for m columns (grows only).
  void reserve_rhs(long m) {
    if (m <= m_cap) return;
    ++generation;
    const int L = last();
    rhs_off.resize(dk.size());
    std::size_t total = 0;
    for (int k = 0; k <= L; ++k) {
      rhs_off[k] = total;
      total += static_cast<std::size_t>(dk[k] * B * m);
    }
    rhs.resize(total);
    y.resize(static_cast<std::size_t>(n_odd0 * B * m));
    std::vector<double*> host(static_cast<std::size_t>(n_odd0));
    for (long j = 0; j < n_odd0; ++j) host[j] = y.data() + j * B;
    rptr_off.resize(dk.size());
    for (int k = 0; k <= L; ++k) {
      rptr_off[k] = host.size();
      for (long j = 0; j < n_factors(k); ++j) {
        const long block = k == L ? 0 : 2 * j + 1;
        host.push_back(rhs_of(k) + block * B);
      }
    }
    sptrs.upload(host.data(), host.size());
    m_cap = m;
  }

  // dst (B x m, ld ldd) = A_inv (B x B) src (B x m, ld lds) for `batch` blocks with the given strides.
  void apply_inverses(const double* A_inv, const double* src, long lds, long long src_stride, double* dst, long ldd,
                      long long dst_stride, int m, int batch) {
    const double one = 1.0, zero = 0.0;
    const int Bi = static_cast<int>(B);
    TRAJOPT_CUBLAS_CHECK(cublasDgemmStridedBatched(handle, CUBLAS_OP_N, CUBLAS_OP_N, Bi, m, Bi, &one, A_inv, Bi,
                                                   static_cast<long long>(bb()), src, static_cast<int>(lds),
                                                   src_stride, &zero, dst, static_cast<int>(ldd), dst_stride,
                                                   batch));
  }
};

DeviceBcr::DeviceBcr() : impl_(std::make_unique<Impl>()) {}
DeviceBcr::~DeviceBcr() = default;
DeviceBcr::DeviceBcr(DeviceBcr&&) noexcept = default;
DeviceBcr& DeviceBcr::operator=(DeviceBcr&&) noexcept = default;

void DeviceBcr::set_lu(BcrLu lu) {
  if (!impl_) impl_ = std::make_unique<Impl>();
  impl_->lu = lu;
  ++impl_->generation;  // the solves' kernels depend on it (pivots or none)
}
BcrLu DeviceBcr::lu() const { return impl_ ? impl_->lu : kDefaultBcrLu; }

void DeviceBcr::set_solve(BcrSolve solve) {
  if (!impl_) impl_ = std::make_unique<Impl>();
  impl_->solve = solve;
  ++impl_->generation;
  impl_->factorized = false;  // the factors of the other mode lack (or ignore) the inverses
}
BcrSolve DeviceBcr::solve_mode() const { return impl_ ? impl_->solve : kDefaultBcrSolve; }

void DeviceBcr::set_profiling(bool on) {
  if (!impl_) impl_ = std::make_unique<Impl>();
  impl_->profiling = on;
}
BcrProfile DeviceBcr::profile() const { return impl_ ? impl_->last_profile : BcrProfile{}; }

void DeviceBcr::set_wide(BcrWide wide) {
  if (!impl_) impl_ = std::make_unique<Impl>();
  impl_->wide = wide;
}
BcrWide DeviceBcr::wide() const { return impl_ ? impl_->wide : BcrWide::Auto; }

void DeviceBcr::set_graphs(bool on) {
  if (!impl_) impl_ = std::make_unique<Impl>();
  impl_->graphs = on;
}
bool DeviceBcr::graphs() const { return impl_ ? impl_->graphs : kDefaultBcrGraphs; }
std::string DeviceBcr::graph_failure() const { return impl_ ? impl_->graph_failure : std::string(); }

bool DeviceBcr::factorized() const { return impl_ && impl_->factorized; }
long DeviceBcr::num_blocks() const { return impl_ ? impl_->D : 0; }
long DeviceBcr::block_size() const { return impl_ ? impl_->B : 0; }
int DeviceBcr::num_levels() const { return impl_ && !impl_->dk.empty() ? impl_->last() : 0; }

std::size_t DeviceBcr::device_bytes() const {
  if (!impl_) return 0;
  const Impl& s = *impl_;
  return s.mats.bytes() + s.inv.bytes() + s.W.bytes() + s.S.bytes() + s.piv.bytes() + s.info.bytes() + s.status.bytes() +
         s.ptrs.bytes() + s.rhs.bytes() + s.y.bytes() + s.sptrs.bytes() + s.cublas_workspace.bytes();
}

void DeviceBcr::factorize(const double* A, long D, long B, void* stream_ptr) {
  if (!impl_) impl_ = std::make_unique<Impl>();
  Impl& s = *impl_;
  s.factorized = false;
  if (D < 1 || B < 1) {
    throw std::invalid_argument("DeviceBcr::factorize: need D >= 1 blocks of size B >= 1, got D = " +
                                std::to_string(D) + ", B = " + std::to_string(B));
  }
  if (A == nullptr) throw std::invalid_argument("DeviceBcr::factorize: A is a null device pointer");
  // cuBLAS takes int sizes: the rows of a right-hand side (D B) are its leading dimension.
  to_int(static_cast<std::size_t>(D) * static_cast<std::size_t>(B), "D * B");
  to_int(static_cast<std::size_t>(B) * static_cast<std::size_t>(B), "B * B");  // and a block's entries (the check)
  const auto stream = static_cast<cudaStream_t>(stream_ptr);
  s.ensure_handle();
  s.bind_stream(stream);
  s.shape(D, B);

  const int Bi = static_cast<int>(B);
  const std::size_t BB = s.bb();
  const auto sBB = static_cast<long long>(BB);
  const long long sW = 2 * sBB;  // stride between the W_j
  const bool inverse = s.solve == BcrSolve::Inverse;
  const int L = s.last();
  const int tiles = (Bi + kTile - 1) / kTile;  // tiles a side of a block, for the tiled kernels
  // Slices a factor's check is split into: about 4096 entries each, so that few large blocks still fill the card.
  const int check_slices = static_cast<int>(std::min<std::size_t>(64, (BB + 4095) / 4096));
  s.n_marks = 0;
  s.mark(Impl::kOther, stream);
  TRAJOPT_CUDA_CHECK(cudaMemcpyAsync(s.mat(0), A, static_cast<std::size_t>(2 * D - 1) * BB * sizeof(double),
                                     cudaMemcpyDeviceToDevice, stream));
  TRAJOPT_CUDA_CHECK(cudaMemsetAsync(s.status.data(), 0xFF, sizeof(u64), stream));
  const double one = 1.0, minus_one = -1.0, zero = 0.0;

  for (int k = 0; k < L; ++k) {
    const int dk = static_cast<int>(s.dk[k]);
    const int dn = static_cast<int>(s.dk[k + 1]);
    const int n_odd = dk / 2;
    const int n_even = (dk + 1) / 2;
    const double* Mk = s.mat(k);
    double* Mn = s.mat(k + 1);
    double* const* fac = s.ptrs.data() + s.fac_off[k];
    int* piv = s.piv.data() + s.piv_off[k];
    double* Wk = s.w_level(k);
    double* const* W_ptrs = s.ptrs.data() + s.w_ptr_off[k];

    prep_level_kernel<<<dim3(n_odd + n_even, tiles * tiles), dim3(kTile, 8), 0, stream>>>(
        Mk, Mn, inverse ? s.S.data() : Wk, inverse ? s.inverses(k) : nullptr, dk, Bi, n_odd, tiles);
    TRAJOPT_CUDA_CHECK_LAUNCH();
    s.mark(Impl::kOther, stream);
    s.getrf(fac, Bi, piv, n_odd, stream);
    s.mark(Impl::kLu, stream);
    check_factors_kernel<<<dim3(n_odd, check_slices), kThreads, 0, stream>>>(fac, Bi, k, 1, 2, s.status.data());
    TRAJOPT_CUDA_CHECK_LAUNCH();
    s.mark(Impl::kOther, stream);
    if (inverse) {  // X_j = A_{2j+1}^{-1} (kept for the solves), then W_j = X_j S_j
      s.getrs(fac, piv, s.ptrs.data() + s.inv_ptr_off[k], Bi, Bi, Bi, n_odd);
      s.mark(Impl::kGetrs, stream);
      s.apply_inverses(s.inverses(k), s.S.data(), Bi, sW, Wk, Bi, sW, 2 * Bi, n_odd);
    } else {
      s.getrs(fac, piv, W_ptrs, Bi, 2 * Bi, Bi, n_odd);
    }
    s.mark(Impl::kGetrs, stream);
    const double* Wd = Wk;
    // A'_i -= L_{2i-1} G_{2i},  i = 1 .. n_even-1   (G_{2i} = second part of W_{i-1})
    if (n_even > 1) {
      TRAJOPT_CUBLAS_CHECK(cublasDgemmStridedBatched(
          s.handle, CUBLAS_OP_N, CUBLAS_OP_N, Bi, Bi, Bi, &minus_one, Mk + (dk + 1) * BB, Bi, 2 * sBB, Wd + BB, Bi,
          sW, &one, Mn + BB, Bi, sBB, n_even - 1));
    }
    // A'_i -= L_{2i}^T F_{2i},  i = 0 .. n_odd-1   (F_{2i} = first part of W_i)
    TRAJOPT_CUBLAS_CHECK(cublasDgemmStridedBatched(s.handle, CUBLAS_OP_T, CUBLAS_OP_N, Bi, Bi, Bi, &minus_one,
                                                   Mk + dk * BB, Bi, 2 * sBB, Wd, Bi, sW, &one, Mn, Bi, sBB,
                                                   n_odd));
    // L'_i = -L_{2i+1} F_{2i},  i = 0 .. D_{k+1}-2
    if (dn > 1) {
      TRAJOPT_CUBLAS_CHECK(cublasDgemmStridedBatched(
          s.handle, CUBLAS_OP_N, CUBLAS_OP_N, Bi, Bi, Bi, &minus_one, Mk + (dk + 1) * BB, Bi, 2 * sBB, Wd, Bi,
          sW, &zero, Mn + dn * BB, Bi, sBB, dn - 1));
    }
    s.mark(Impl::kSchur, stream);
    symmetrize_kernel<<<dim3(n_even, tiles * (tiles + 1) / 2), dim3(kTile, 8), 0, stream>>>(Mn, Bi, tiles);
    TRAJOPT_CUDA_CHECK_LAUNCH();
    s.mark(Impl::kOther, stream);
  }
  // The single block of the last level (and its inverse).
  double* const* fac_last = s.ptrs.data() + s.fac_off[L];
  s.getrf(fac_last, Bi, s.piv.data() + s.piv_off[L], 1, stream);
  s.mark(Impl::kLu, stream);
  check_factors_kernel<<<dim3(1, check_slices), kThreads, 0, stream>>>(fac_last, Bi, L, 0, 1, s.status.data());
  TRAJOPT_CUDA_CHECK_LAUNCH();
  if (inverse) {
    const int grid = static_cast<int>(std::min<std::size_t>((BB + kThreads - 1) / kThreads, 1024));
    identity_kernel<<<grid, kThreads, 0, stream>>>(s.inverses(L), Bi);
    TRAJOPT_CUDA_CHECK_LAUNCH();
    s.mark(Impl::kOther, stream);
    s.getrs(fac_last, s.piv.data() + s.piv_off[L], s.ptrs.data() + s.inv_ptr_off[L], Bi, Bi, Bi, 1);
    s.mark(Impl::kGetrs, stream);
  }
  s.mark(Impl::kOther, stream);

  u64 status = 0;
  TRAJOPT_CUDA_CHECK(cudaMemcpyAsync(&status, s.status.data(), sizeof(u64), cudaMemcpyDeviceToHost, stream));
  TRAJOPT_CUDA_CHECK(cudaStreamSynchronize(stream));
  s.collect_profile();
  if (status != kNoFailure) {
    const int level = static_cast<int>(status >> 48);
    const long block = static_cast<long>((status >> 1) & ((1ull << 47) - 1));
    detail::throw_singular_block(level, block, B, (status & 1ull) != 0);
  }
  s.factorized = true;
}

void DeviceBcr::solve_in_place(double* b, long m, void* stream_ptr) {
  if (!factorized()) throw std::logic_error("DeviceBcr::solve_in_place: factorize first");
  if (m < 0) throw std::invalid_argument("DeviceBcr::solve_in_place: m must be >= 0, got " + std::to_string(m));
  if (m == 0) return;
  if (b == nullptr) throw std::invalid_argument("DeviceBcr::solve_in_place: b is a null device pointer");
  Impl& s = *impl_;
  to_int(static_cast<std::size_t>(m), "m");
  const auto stream = static_cast<cudaStream_t>(stream_ptr);
  s.bind_stream(stream);
  s.reserve_rhs(m);

  const std::size_t n = static_cast<std::size_t>(s.D * s.B);
  // Our own copy of b: every pointer array then stays fixed between calls (ld D B either way), which is also what
  // lets one captured graph serve every solve of a shape.
  TRAJOPT_CUDA_CHECK(cudaMemcpyAsync(s.rhs_of(0), b, n * m * sizeof(double), cudaMemcpyDeviceToDevice, stream));
  s.run_solve(static_cast<int>(m), stream);
  TRAJOPT_CUDA_CHECK(cudaMemcpyAsync(b, s.rhs_of(0), n * m * sizeof(double), cudaMemcpyDeviceToDevice, stream));
}

// The solve's levels on our right-hand-side buffers: launched directly, or captured once into a CUDA graph and
// replayed (graphs on, a stream of our own: the legacy default stream cannot be captured). The graph holds the
// pointers of this shape and m; shape changes and mode changes bump `generation`, which retires it.
void DeviceBcr::Impl::run_solve(int mi, cudaStream_t stream) {
  if (!graphs || stream == nullptr) {
    solve_levels(mi, stream);
    return;
  }
  if (graph == nullptr || graph_m != mi || graph_stream != stream || graph_generation != generation) {
    drop_graph();
    TRAJOPT_CUDA_CHECK(cudaStreamBeginCapture(stream, cudaStreamCaptureModeThreadLocal));
    cudaGraph_t captured = nullptr;
    bool recorded = true;
    try {
      solve_levels(mi, stream);
    } catch (const std::exception&) {
      recorded = false;  // a call capture does not allow (nothing ran): solve directly from now on
    }
    const cudaError_t ended = cudaStreamEndCapture(stream, &captured);  // the stream is usable again either way
    cudaError_t instantiated = cudaErrorUnknown;
    if (recorded && ended == cudaSuccess && captured != nullptr) instantiated = cudaGraphInstantiate(&graph, captured, 0);
    if (captured != nullptr) cudaGraphDestroy(captured);
    if (instantiated != cudaSuccess) {
      graph = nullptr;
      graphs = false;
      graph_failure = cudaGetErrorString(recorded && ended == cudaSuccess ? instantiated : ended);
      (void)cudaGetLastError();  // the capture's error is not the solve's
      solve_levels(mi, stream);
      return;
    }
    graph_m = mi;
    graph_stream = stream;
    graph_generation = generation;
  }
  TRAJOPT_CUDA_CHECK(cudaGraphLaunch(graph, stream));
}

void DeviceBcr::Impl::solve_levels(int mi, cudaStream_t stream) {
  if (solve == BcrSolve::Couplings) {
    solve_levels_with_couplings(mi, stream);
    return;
  }
  Impl& s = *this;
  const int Bi = static_cast<int>(s.B);
  const std::size_t BB = s.bb();
  const auto sBB = static_cast<long long>(BB);
  const auto sB = static_cast<long long>(s.B);
  const int L = s.last();
  const bool inverse = s.solve == BcrSolve::Inverse;
  const double one = 1.0, minus_one = -1.0;
  const int ldy = static_cast<int>(s.ld_y());
  double* y = s.y.data();
  double* const* y_ptrs = s.sptrs.data();

  for (int k = 0; k < L; ++k) {
    const int dk = static_cast<int>(s.dk[k]);
    const int n_odd = dk / 2, n_even = (dk + 1) / 2;
    const double* Mk = s.mat(k);
    double* r = s.rhs_of(k);
    double* rn = s.rhs_of(k + 1);
    const int ldr = static_cast<int>(s.ld_rhs(k)), ldn = static_cast<int>(s.ld_rhs(k + 1));
    if (inverse) {  // rn_i = r_{2i};  y_j = A_{2j+1}^{-1} r_{2j+1}
      split_rhs_kernel<<<n_even, kThreads, 0, stream>>>(r, y, rn, Bi, mi, 0, ldr, ldy, ldn);
      TRAJOPT_CUDA_CHECK_LAUNCH();
      s.apply_inverses(s.inverses(k), r + s.B, ldr, 2 * sB, y, ldy, sB, mi, n_odd);
    } else {
      split_rhs_kernel<<<n_odd + n_even, kThreads, 0, stream>>>(r, y, rn, Bi, mi, n_odd, ldr, ldy, ldn);
      TRAJOPT_CUDA_CHECK_LAUNCH();
      s.solve_blocks(s.ptrs.data() + s.fac_off[k], s.piv.data() + s.piv_off[k], y_ptrs, Bi, mi, ldy, n_odd, stream);
    }
    // r'_i -= L_{2i-1} y_{i-1},  i = 1 .. n_even-1
    if (n_even > 1) {
      TRAJOPT_CUBLAS_CHECK(cublasDgemmStridedBatched(s.handle, CUBLAS_OP_N, CUBLAS_OP_N, Bi, mi, Bi, &minus_one,
                                                     Mk + (dk + 1) * BB, Bi, 2 * sBB, y, ldy, sB, &one, rn + s.B,
                                                     ldn, sB, n_even - 1));
    }
    // r'_i -= L_{2i}^T y_i,  i = 0 .. n_odd-1
    TRAJOPT_CUBLAS_CHECK(cublasDgemmStridedBatched(s.handle, CUBLAS_OP_T, CUBLAS_OP_N, Bi, mi, Bi, &minus_one,
                                                   Mk + dk * BB, Bi, 2 * sBB, y, ldy, sB, &one, rn, ldn, sB, n_odd));
  }
  if (inverse) {  // x = A^{-1} r on the single block: into y, then back (ld B there)
    s.apply_inverses(s.inverses(L), s.rhs_of(L), Bi, sBB, y, ldy, sB, mi, 1);
    TRAJOPT_CUDA_CHECK(cudaMemcpy2DAsync(s.rhs_of(L), s.B * sizeof(double), y, ldy * sizeof(double),
                                         s.B * sizeof(double), static_cast<std::size_t>(mi),
                                         cudaMemcpyDeviceToDevice, stream));
  } else {
    s.solve_blocks(s.ptrs.data() + s.fac_off[L], s.piv.data() + s.piv_off[L], s.sptrs.data() + s.rptr_off[L], Bi, mi,
                   Bi, 1, stream);
  }
  for (int k = L; k-- > 0;) {
    const int dk = static_cast<int>(s.dk[k]);
    const int n_odd = dk / 2, n_even = (dk + 1) / 2;
    const double* Mk = s.mat(k);
    double* r = s.rhs_of(k);
    const double* xn = s.rhs_of(k + 1);
    const int ldr = static_cast<int>(s.ld_rhs(k)), ldn = static_cast<int>(s.ld_rhs(k + 1));
    // r_{2j+1} -= L_{2j} x'_j,  j = 0 .. n_odd-1
    TRAJOPT_CUBLAS_CHECK(cublasDgemmStridedBatched(s.handle, CUBLAS_OP_N, CUBLAS_OP_N, Bi, mi, Bi, &minus_one,
                                                   Mk + dk * BB, Bi, 2 * sBB, xn, ldn, sB, &one, r + s.B, ldr,
                                                   2 * sB, n_odd));
    // r_{2j+1} -= L_{2j+1}^T x'_{j+1},  j = 0 .. n_even-2
    if (n_even > 1) {
      TRAJOPT_CUBLAS_CHECK(cublasDgemmStridedBatched(s.handle, CUBLAS_OP_T, CUBLAS_OP_N, Bi, mi, Bi, &minus_one,
                                                     Mk + (dk + 1) * BB, Bi, 2 * sBB, xn + s.B, ldn, sB, &one,
                                                     r + s.B, ldr, 2 * sB, n_even - 1));
    }
    if (inverse) {
      s.apply_inverses(s.inverses(k), r + s.B, ldr, 2 * sB, y, ldy, sB, mi, n_odd);
    } else {
      s.solve_blocks(s.ptrs.data() + s.fac_off[k], s.piv.data() + s.piv_off[k], s.sptrs.data() + s.rptr_off[k], Bi,
                     mi, ldr, n_odd, stream);
    }
    merge_kernel<<<n_even + (inverse ? n_odd : 0), kThreads, 0, stream>>>(r, xn, y, Bi, mi, n_even, ldr, ldn, ldy);
    TRAJOPT_CUDA_CHECK_LAUNCH();
  }
}

// BcrSolve::Couplings (the file's head: the formulas). One launch a level forward and one backward
// (gpu/linalg/bcr_coupling_products.hpp), plus the triangular solves: one launch for every level when m = 1 (the
// kernel's column stride is then unused, so the levels' different leading dimensions do not matter), one a level
// otherwise. The forward pass only reads the odd blocks of r_k, so their solves may wait for its end and
// overwrite them in place.
void DeviceBcr::Impl::solve_levels_with_couplings(int mi, cudaStream_t stream) {
  Impl& s = *this;
  const int Bi = static_cast<int>(s.B);
  const int L = s.last();
  for (int k = 0; k < L; ++k) {
    bcr_reduce_rhs(s.w_level(k), s.rhs_of(k), s.rhs_of(k + 1), Bi, mi, static_cast<int>(s.dk[k]), s.ld_rhs(k),
                   s.ld_rhs(k + 1), stream);
  }
  // y = A_{2j+1}^{-1} r_{2j+1} on every level's odd blocks, x = A^{-1} r on the last level's block: the factor,
  // pivot and right-hand-side pointer arrays hold the levels one after the other.
  if (mi == 1) {
    const int all = static_cast<int>(s.fac_off[L] + 1);
    s.solve_blocks(s.ptrs.data() + s.fac_off[0], s.piv.data(), s.sptrs.data() + s.rptr_off[0], Bi, 1, Bi, all, stream);
  } else {
    for (int k = 0; k <= L; ++k) {
      s.solve_blocks(s.ptrs.data() + s.fac_off[k], s.piv.data() + s.piv_off[k], s.sptrs.data() + s.rptr_off[k], Bi,
                     mi, static_cast<int>(s.ld_rhs(k)), static_cast<int>(s.n_factors(k)), stream);
    }
  }
  for (int k = L; k-- > 0;) {
    bcr_back_substitute(s.w_level(k), s.rhs_of(k), s.rhs_of(k + 1), Bi, mi, static_cast<int>(s.dk[k]), s.ld_rhs(k),
                        s.ld_rhs(k + 1), stream);
  }
}

}  // namespace trajopt::gpu
