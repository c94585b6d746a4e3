#include "gpu/optim/device_kkt.hpp"

#include <cublas_v2.h>
#include <cuda_runtime.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/optim/trajectory_problem.hpp"
#include "gpu/optim/device_sbt_product.hpp"
#include "gpu/util/cuda_check.hpp"
#include "gpu/util/device_buffer.hpp"

namespace trajopt::gpu {

namespace {

constexpr int kSlots = 5;                // control points touching frame i's residual: first(i-2) .. first(i)+3
constexpr double kDampingFloor = 1e-8;   // assemble_kkt's Marquardt scaling floor
constexpr int kThreads = 256;
constexpr int kSummaries = 7;            // b^T dc, |dc|_inf, |lambda|_inf, stationarity, dc^T H dc, finite, |lambda|_1

// The problem's shape and spline as the kernels read them (device pointers).
struct Shape {
  int n, nc, b, B, D, Z, F, m;
  int nr;             // root rows per frame; nc = nr x slots
  bool per_frame;     // constraint_layout.hpp: per-frame rows (else Galerkin)
  const int* first;   // F: the first control point of spline row i
  const double* w;    // 4 F: its weights
  const int* base;    // F: control point of frame i's slot 0, first(i-2) (i >= 2)
  const int* lo;      // 4 D: first frame whose residual touches control point j (lo > hi: none)
  const int* hi;      // 4 D: last such frame
  const int* pinned;  // 4 D: fixed boundary point or padding
  const int* own_first;  // Z (per frame form): the first frame control point j owns (its slot 0)
  const int* owned;      // Z (per frame form): how many frames j owns
};

// S_ij: the weight of control point j in frame i (0 outside its 4-point support).
__device__ double basis(const Shape& s, int i, int j) {
  const int q = j - s.first[i];
  return (q >= 0 && q < 4) ? s.w[4 * i + q] : 0.0;
}

// Products and sums below are rounded one by one (no FMA contraction), as the CPU computes them.
__device__ double mul_add(double acc, double w, double x) { return __dadd_rn(acc, __dmul_rn(w, x)); }

// P_i = [J-hat_{i,base} .. J-hat_{i,base+4}, r_i] (m x (5n+1)) for frame i = 2 + blockIdx.x, with
// J-hat_{i,j} = sum_s S_{i-s,j} J_{i,s} summed in s order as projected_jacobian does.
__global__ void pack_kernel(Shape s, const double* __restrict__ r, const double* __restrict__ Jr, double* __restrict__ P) {
  const int i = 2 + static_cast<int>(blockIdx.x);
  const int L = kSlots * s.n;
  const size_t total = static_cast<size_t>(s.m) * (L + 1);
  const double* J = Jr + static_cast<size_t>(i) * s.m * 3 * s.n;
  double* Pi = P + static_cast<size_t>(blockIdx.x) * total;
  for (size_t e = threadIdx.x; e < total; e += blockDim.x) {
    const int col = static_cast<int>(e / s.m), row = static_cast<int>(e % s.m);
    double v = 0.0;
    if (col == L) {
      v = r[static_cast<size_t>(i) * s.m + row];
    } else {
      const int j = s.base[i] + col / s.n, c = col % s.n;
      for (int t = 0; t < 3; ++t) {
        const double wt = basis(s, i - t, j);
        if (wt != 0.0) v = mul_add(v, wt, J[static_cast<size_t>(t * s.n + c) * s.m + row]);
      }
    }
    Pi[e] = v;
  }
}

// H_jk[a, c] = sum over the frames touching both (ascending) of (J-hat_{i,j}^T J-hat_{i,k})[a, c],
// read from the frames' Gram matrices G_i = P_i[:, :5n]^T P_i (5n x (5n+1)).
__device__ double h_entry(const Shape& s, const double* G, int j, int k, int a, int c) {
  const int L = kSlots * s.n;
  const int lo = max(s.lo[j], s.lo[k]), hi = min(s.hi[j], s.hi[k]);
  double sum = 0.0;
  for (int i = lo; i <= hi; ++i) {
    const double* Gi = G + static_cast<size_t>(i - 2) * L * (L + 1);
    sum += Gi[static_cast<size_t>((k - s.base[i]) * s.n + c) * L + (j - s.base[i]) * s.n + a];
  }
  return sum;
}

// b_j[a] = sum over the frames touching j (ascending) of (J-hat_{i,j}^T r_i)[a]: G_i's last column.
__device__ double g_entry(const Shape& s, const double* G, int j, int a) {
  const int L = kSlots * s.n;
  double sum = 0.0;
  for (int i = s.lo[j]; i <= s.hi[j]; ++i)
    sum += G[static_cast<size_t>(i - 2) * L * (L + 1) + static_cast<size_t>(L) * L + (j - s.base[i]) * s.n + a];
  return sum;
}

// A_jk[a, c]: row lambda_j, column dc_k, in the order of assemble_kkt's constraint_block and
// projected_constraint. Per frame: (sum_s S_{i-s,k} D_{i,s})[a mod nr, c] for the frame i in j's
// slot a / nr (0 for an empty slot); Galerkin: sum_{i >= 2} S_ij (sum_s S_{i-s,k} D_{i,s})[a, c].
__device__ double a_entry(const Shape& s, const double* Dyn, int j, int k, int a, int c) {
  const size_t nn = static_cast<size_t>(s.n) * s.n;
  if (s.per_frame) {
    const int q = a / s.nr, row = a % s.nr;
    if (q >= s.owned[j]) return 0.0;
    const int i = s.own_first[j] + q;
    double aj = 0.0;
    for (int t = 0; t < 3; ++t) {
      const double wt = basis(s, i - t, k);
      if (wt != 0.0) aj = mul_add(aj, wt, Dyn[(static_cast<size_t>(i) * 3 + t) * nn + static_cast<size_t>(c) * s.n + row]);
    }
    return aj;
  }
  double acc = 0.0;
  for (int i = max(2, s.lo[j]); i <= s.hi[j]; ++i) {
    const double w = basis(s, i, j);
    if (w == 0.0) continue;
    double aj = 0.0;
    for (int t = 0; t < 3; ++t) {
      const double wt = basis(s, i - t, k);
      if (wt != 0.0) aj = mul_add(aj, wt, Dyn[(static_cast<size_t>(i) * 3 + t) * nn + static_cast<size_t>(c) * s.n + a]);
    }
    acc = mul_add(acc, w, aj);
  }
  return acc;
}

// Entry (p a, q c) of a diagonal block: p, q control points of the block, a, c in [0, b) (< n: dc,
// else lambda). Writes the damping of (p, a) when it is that point's diagonal entry.
__device__ double diag_entry(const Shape& s, const double* G, const double* Dyn, double gamma, double delta, int p,
                             int q, int a, int c, double* damping) {
  const int n = s.n;
  const bool row_dc = a < n, col_dc = c < n;
  if ((row_dc && s.pinned[p]) || (col_dc && s.pinned[q])) {  // dc_p = 0: identity row and column
    if (row_dc && col_dc && p == q && a == c) {
      if (p < s.Z) damping[static_cast<size_t>(p) * n + a] = 0.0;
      return 1.0;
    }
    return 0.0;
  }
  if (row_dc && col_dc) {
    if (p == q && a == c) {
      const double h = h_entry(s, G, p, p, a, a);
      const double d = h < kDampingFloor ? kDampingFloor : h;  // std::max(h, floor), NaN kept
      damping[static_cast<size_t>(p) * n + a] = d;
      return __dadd_rn(h, __dmul_rn(gamma, d));
    }
    if (p > q) return h_entry(s, G, p, q, a, c);
    if (p < q) return h_entry(s, G, q, p, c, a);
    return h_entry(s, G, p, p, max(a, c), min(a, c));  // one value for both triangles: exactly symmetric
  }
  if (p >= s.Z || q >= s.Z) return (!row_dc && !col_dc && p == q && a == c) ? -1.0 : 0.0;  // padding
  if (!row_dc && col_dc) return a_entry(s, Dyn, p, q, a - n, c);
  if (row_dc && !col_dc) return a_entry(s, Dyn, q, p, c - n, a);
  if (p != q || a != c) return 0.0;
  // An empty per-frame slot pins its multiplier to 0.
  return s.per_frame && (a - n) / s.nr >= s.owned[p] ? -1.0 : -delta;
}

// Entry (p a, q c) of the sub-diagonal block below: p in block Jb, q in block Jb - 1.
__device__ double lower_entry(const Shape& s, const double* G, const double* Dyn, int p, int q, int a, int c) {
  const int n = s.n;
  const bool row_dc = a < n, col_dc = c < n;
  if ((row_dc && s.pinned[p]) || (col_dc && s.pinned[q])) return 0.0;
  if (p - q > 4 || p >= s.Z) return 0.0;  // assemble_kkt couples points at most 4 apart
  if (row_dc && col_dc) return h_entry(s, G, p, q, a, c);
  if (!row_dc && col_dc) return a_entry(s, Dyn, p, q, a - n, c);
  if (row_dc && !col_dc) return a_entry(s, Dyn, q, p, c - n, a);
  return 0.0;
}

// Block row Jb = blockIdx.x: its diagonal block, the sub-diagonal block to its left and its part
// of rhs and the gradient. Grid rows blockIdx.y share the block's entries.
__global__ void assemble_kernel(Shape s, const double* __restrict__ G, const double* __restrict__ Dyn,
                                const double* __restrict__ Cg, double gamma, double delta, double* __restrict__ K,
                                double* __restrict__ rhs, double* __restrict__ gradient, double* __restrict__ damping) {
  const int Jb = static_cast<int>(blockIdx.x);
  const int B = s.B, b = s.b, n = s.n;
  const size_t BB = static_cast<size_t>(B) * B;
  const size_t entries = Jb > 0 ? 2 * BB : BB;
  const size_t stride = static_cast<size_t>(gridDim.y) * blockDim.x;
  for (size_t e = static_cast<size_t>(blockIdx.y) * blockDim.x + threadIdx.x; e < entries; e += stride) {
    const bool lower = e >= BB;
    const size_t f = lower ? e - BB : e;
    const int R = static_cast<int>(f % B), C = static_cast<int>(f / B);
    const int p = 4 * Jb + R / b, a = R % b;
    const int q = 4 * (lower ? Jb - 1 : Jb) + C / b, c = C % b;
    if (lower)
      K[static_cast<size_t>(s.D + Jb - 1) * BB + f] = lower_entry(s, G, Dyn, p, q, a, c);
    else
      K[static_cast<size_t>(Jb) * BB + f] = diag_entry(s, G, Dyn, gamma, delta, p, q, a, c, damping);
  }
  if (blockIdx.y != 0) return;
  for (int R = threadIdx.x; R < B; R += blockDim.x) {
    const int p = 4 * Jb + R / b, a = R % b;
    double v = 0.0;
    if (p < s.Z && a < n) {
      const double g = g_entry(s, G, p, a);
      gradient[static_cast<size_t>(p) * n + a] = g;
      if (!s.pinned[p]) v = -g;
    } else if (p < s.Z) {
      v = -Cg[static_cast<size_t>(p) * s.nc + (a - n)];
    }
    rhs[static_cast<size_t>(Jb) * B + R] = v;
  }
}

// K += dg D on the free control points' diagonal entries, as redamp_kkt.
__global__ void redamp_kernel(Shape s, double dg, const double* __restrict__ damping, double* __restrict__ K) {
  const int idx = static_cast<int>(blockIdx.x * blockDim.x + threadIdx.x);
  if (idx >= s.n * s.Z) return;
  const int j = idx / s.n, a = idx % s.n;
  if (s.pinned[j]) return;
  const int R = (j % 4) * s.b + a;
  double& k = K[static_cast<size_t>(j / 4) * s.B * s.B + static_cast<size_t>(R) * s.B + R];
  k = __dadd_rn(k, __dmul_rn(dg, damping[idx]));
}

// K's diagonal entry of multiplier row r of control point j = -delta where a constraint fills it,
// as reregularize_kkt (empty per-frame slots and padding keep their -1).
__global__ void reregularize_kernel(Shape s, double delta, double* __restrict__ K) {
  const int idx = static_cast<int>(blockIdx.x * blockDim.x + threadIdx.x);
  if (idx >= s.nc * s.Z) return;
  const int j = idx / s.nc, r = idx % s.nc;
  if (s.per_frame && r / s.nr >= s.owned[j]) return;
  const int R = (j % 4) * s.b + s.n + r;
  K[static_cast<size_t>(j / 4) * s.B * s.B + static_cast<size_t>(R) * s.B + R] = -delta;
}

// sol (interleaved [dc_j; lambda_j], padding last) -> dC (n x Z), lambda (nc x Z) and x = [dc; 0].
__global__ void split_kernel(Shape s, const double* __restrict__ sol, double* __restrict__ dC,
                             double* __restrict__ lambda, double* __restrict__ x) {
  const int idx = static_cast<int>(blockIdx.x * blockDim.x + threadIdx.x);
  if (idx >= s.D * s.B) return;
  const int j = idx / s.b, a = idx % s.b;
  const double v = sol[idx];
  double xv = 0.0;
  if (j < s.Z) {
    if (a < s.n) {
      dC[static_cast<size_t>(j) * s.n + a] = v;
      xv = v;
    } else {
      lambda[static_cast<size_t>(j) * s.nc + (a - s.n)] = v;
    }
  }
  x[idx] = xv;
}

// out = rhs0 with constraint row r of control point j set to Kx - Cg_trial (correction_rhs).
__global__ void correction_rhs_kernel(Shape s, const double* __restrict__ rhs0, const double* __restrict__ Kx,
                                      const double* __restrict__ Cg, double* __restrict__ out) {
  const int idx = static_cast<int>(blockIdx.x * blockDim.x + threadIdx.x);
  if (idx >= s.D * s.B) return;
  const int j = idx / s.b, a = idx % s.b;
  out[idx] = (j < s.Z && a >= s.n) ? Kx[idx] - Cg[static_cast<size_t>(j) * s.nc + (a - s.n)] : rhs0[idx];
}

// dC (n x Z) from an interleaved solution.
__global__ void extract_kernel(Shape s, const double* __restrict__ sol, double* __restrict__ dC) {
  const int idx = static_cast<int>(blockIdx.x * blockDim.x + threadIdx.x);
  if (idx >= s.n * s.Z) return;
  const int j = idx / s.n, a = idx % s.n;
  dC[idx] = sol[static_cast<size_t>(j) * s.b + a];
}

// One block: b^T dc, |dc|_inf, |lambda|_inf, |K x|_inf and dc^T (K x - gamma D dc) over the free
// points, whether the whole solution is finite, and |lambda|_1 (compute_step's formulas). Each thread
// sums its entries t, t + kThreads, ... in that order and the tree below combines the threads, so the
// bits do not depend on the loads: those are issued kSummaryUnroll entries at a time. One load after
// another (until 2026-12-22), the kernel took 116 us an iteration for the humanoid at 1000 frames
// (60 000 entries; Nsight Compute, H100). More thread blocks would be faster still but would change
// the order of the sums, and with it the rounding of every step after it.
constexpr int kSummaryUnroll = 8;

__global__ void __launch_bounds__(kThreads) summary_kernel(Shape s, double gamma, const double* __restrict__ sol,
                                                           const double* __restrict__ dC,
                                                           const double* __restrict__ lambda,
                                                           const double* __restrict__ gradient,
                                                           const double* __restrict__ damping,
                                                           const double* __restrict__ Kx, double* __restrict__ out) {
  __shared__ double sh[kSummaries][kThreads];
  double gdot = 0.0, sinf = 0.0, linf = 0.0, stat = 0.0, quad = 0.0, finite = 1.0, l1 = 0.0;
  constexpr int kU = kSummaryUnroll;
  const int t = threadIdx.x;
  const int nZ = s.n * s.Z, ncZ = s.nc * s.Z, DB = s.D * s.B;
  for (int base = t; base < nZ; base += kThreads * kU) {
    double v[kU], g[kU], kd[kU], dm[kU];
    bool free_point[kU];
#pragma unroll
    for (int u = 0; u < kU; ++u) {
      const int idx = base + u * kThreads;
      const bool in = idx < nZ;
      const int j = in ? idx / s.n : 0, a = in ? idx % s.n : 0;
      v[u] = in ? dC[idx] : 0.0;
      g[u] = in ? gradient[idx] : 0.0;
      free_point[u] = in && !s.pinned[j];
      kd[u] = free_point[u] ? Kx[static_cast<size_t>(j) * s.b + a] : 0.0;
      dm[u] = free_point[u] ? damping[idx] : 0.0;
    }
#pragma unroll
    for (int u = 0; u < kU; ++u) {
      if (base + u * kThreads >= nZ) break;
      gdot += g[u] * v[u];
      sinf = fmax(sinf, fabs(v[u]));
      if (free_point[u]) {
        stat = fmax(stat, fabs(kd[u]));
        quad += v[u] * (kd[u] - gamma * (dm[u] * v[u]));
      }
    }
  }
  for (int base = t; base < ncZ; base += kThreads * kU) {
    double l[kU];
#pragma unroll
    for (int u = 0; u < kU; ++u) l[u] = base + u * kThreads < ncZ ? lambda[base + u * kThreads] : 0.0;
#pragma unroll
    for (int u = 0; u < kU; ++u) {
      if (base + u * kThreads >= ncZ) break;
      linf = fmax(linf, fabs(l[u]));
      l1 += fabs(l[u]);
    }
  }
  for (int base = t; base < DB; base += kThreads * kU) {
    double x[kU];
#pragma unroll
    for (int u = 0; u < kU; ++u) x[u] = base + u * kThreads < DB ? sol[base + u * kThreads] : 0.0;
#pragma unroll
    for (int u = 0; u < kU; ++u)
      if (!isfinite(x[u])) finite = 0.0;
  }
  sh[0][t] = gdot;
  sh[1][t] = sinf;
  sh[2][t] = linf;
  sh[3][t] = stat;
  sh[4][t] = quad;
  sh[5][t] = finite;
  sh[6][t] = l1;
  __syncthreads();
  for (int h = kThreads / 2; h > 0; h /= 2) {
    if (t < h) {
      sh[0][t] += sh[0][t + h];
      sh[1][t] = fmax(sh[1][t], sh[1][t + h]);
      sh[2][t] = fmax(sh[2][t], sh[2][t + h]);
      sh[3][t] = fmax(sh[3][t], sh[3][t + h]);
      sh[4][t] += sh[4][t + h];
      sh[5][t] = fmin(sh[5][t], sh[5][t + h]);
      sh[6][t] += sh[6][t + h];
    }
    __syncthreads();
  }
  if (t < kSummaries) out[t] = sh[t][0];
}

unsigned blocks_for(long count) { return static_cast<unsigned>((count + kThreads - 1) / kThreads); }

}  // namespace

struct DeviceKkt::Impl {
  int n = 0, nc = 0, b = 0, B = 0, D = 0, Z = 0, F = 0, m = -1, nr = 0;
  bool per_frame = false;
  DeviceBuffer<int> first, base, lo, hi, pinned, own_first, owned;
  DeviceBuffer<double> w;
  DeviceBuffer<double> P, G;                       // per frame [J-hat, r] and its Gram matrix
  DeviceBuffer<double> K, rhs, gradient, damping;  // the system
  DeviceBuffer<double> dC, lambda, x, Kx, summary; // the step
  double* host_summary = nullptr;                  // pinned, kSummaries doubles
  double results[kSummaries] = {0, 0, 0, 0, 0, 0, 0};
  cublasHandle_t blas = nullptr;

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl() {
    if (blas) cublasDestroy(blas);
    if (host_summary) cudaFreeHost(host_summary);
  }

  [[nodiscard]] Shape shape() const {
    return Shape{n,           nc,       b,         B,         D,         Z,           F,
                 m,           nr,       per_frame, first.data(), w.data(), base.data(), lo.data(),
                 hi.data(),   pinned.data(), own_first.data(), owned.data()};
  }

  // Per-frame buffers for m residual rows.
  void size_frames(int rows) {
    if (rows == m) return;
    m = rows;
    const auto L = static_cast<size_t>(kSlots) * n;
    const auto frames = static_cast<size_t>(F - 2);
    P.resize(frames * static_cast<size_t>(m) * (L + 1));
    G.resize(frames * L * (L + 1));
  }
};

DeviceKkt::DeviceKkt(const TrajectoryProblem& p) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.n = p.n();
  s.nc = p.nc();
  s.nr = p.wrench_rows();
  s.per_frame = p.layout.form == ConstraintForm::PerFrame && s.nc > 0;
  s.b = p.point_block();
  s.B = p.kkt_block();
  s.D = p.kkt_blocks();
  s.Z = p.num_control_points();
  s.F = p.num_frames();
  if (s.F < 3 || s.Z < 1 || s.n < 1)
    throw std::invalid_argument("DeviceKkt: need at least 3 frames, 1 control point and 1 coordinate (F = " +
                                std::to_string(s.F) + ", Z = " + std::to_string(s.Z) + ", n = " + std::to_string(s.n) + ")");
  if (p.fixed.size() != static_cast<size_t>(s.Z))
    throw std::invalid_argument("DeviceKkt: " + std::to_string(p.fixed.size()) + " fixed flags for " +
                                std::to_string(s.Z) + " control points");
  const CubicBSpline& sp = p.spline;
  const int points = 4 * s.D;
  std::vector<int> first(static_cast<size_t>(s.F)), base(static_cast<size_t>(s.F), 0);
  std::vector<double> w(4 * static_cast<size_t>(s.F));
  for (int i = 0; i < s.F; ++i) {
    first[static_cast<size_t>(i)] = sp.first(i);
    for (int q = 0; q < 4; ++q) w[4 * static_cast<size_t>(i) + static_cast<size_t>(q)] = sp.weights(i)[static_cast<size_t>(q)];
    if (i >= 2) base[static_cast<size_t>(i)] = sp.first(i - 2);
  }
  // Frame support per control point, as assemble_kkt's frame_support; padding points have none.
  std::vector<int> lo(static_cast<size_t>(points), s.F), hi(static_cast<size_t>(points), -1), pinned(static_cast<size_t>(points), 1);
  for (int i = 2; i < s.F; ++i) {
    if (sp.first(i) + 3 - sp.first(i - 2) >= kSlots)
      throw std::invalid_argument("DeviceKkt: frame " + std::to_string(i) + " touches more than 5 control points");
    for (int j = sp.first(i - 2); j <= sp.first(i) + 3; ++j) {
      lo[static_cast<size_t>(j)] = std::min(lo[static_cast<size_t>(j)], i);
      hi[static_cast<size_t>(j)] = std::max(hi[static_cast<size_t>(j)], i);
    }
  }
  for (int j = 0; j < s.Z; ++j) pinned[static_cast<size_t>(j)] = p.fixed[static_cast<size_t>(j)] ? 1 : 0;
  s.first.upload(first.data(), first.size());
  s.w.upload(w.data(), w.size());
  s.base.upload(base.data(), base.size());
  s.lo.upload(lo.data(), lo.size());
  s.hi.upload(hi.data(), hi.size());
  s.pinned.upload(pinned.data(), pinned.size());
  // The frames each control point owns (constraint_layout.hpp); a valid pointer when unused.
  const std::vector<int> none(1, 0);
  const std::vector<int>& own_first = s.per_frame ? p.layout.first_owned : none;
  const std::vector<int>& owned = s.per_frame ? p.layout.owned : none;
  s.own_first.upload(own_first.data(), own_first.size());
  s.owned.upload(owned.data(), owned.size());

  const auto system = static_cast<size_t>(s.D) * static_cast<size_t>(s.B);
  s.K.resize((2 * static_cast<size_t>(s.D) - 1) * static_cast<size_t>(s.B) * static_cast<size_t>(s.B));
  s.rhs.resize(system);
  s.x.resize(system);
  s.Kx.resize(system);
  s.gradient.resize(static_cast<size_t>(s.n) * s.Z);
  s.damping.resize(static_cast<size_t>(s.n) * s.Z);
  s.dC.resize(static_cast<size_t>(s.n) * s.Z);
  s.lambda.resize(static_cast<size_t>(s.nc) * s.Z);
  s.summary.resize(kSummaries);
  TRAJOPT_CUDA_CHECK(cudaMallocHost(reinterpret_cast<void**>(&s.host_summary), kSummaries * sizeof(double)));
  TRAJOPT_CUBLAS_CHECK(cublasCreate(&s.blas));
  s.size_frames(p.residual_rows());
}

DeviceKkt::~DeviceKkt() = default;
DeviceKkt::DeviceKkt(DeviceKkt&&) noexcept = default;
DeviceKkt& DeviceKkt::operator=(DeviceKkt&&) noexcept = default;

void DeviceKkt::assemble(const double* r, const double* Jr, int m, const double* D, const double* Cg, double gamma,
                         double delta, void* stream) {
  Impl& s = *impl_;
  if (m < 0) throw std::invalid_argument("DeviceKkt::assemble: negative residual rows m = " + std::to_string(m));
  if (m > 0 && (!r || !Jr)) throw std::invalid_argument("DeviceKkt::assemble: r and Jr are null with m > 0");
  if (s.nc > 0 && (!D || !Cg)) throw std::invalid_argument("DeviceKkt::assemble: D and Cg are null with constraints");
  const auto st = static_cast<cudaStream_t>(stream);
  s.size_frames(m);
  const int L = kSlots * s.n, frames = s.F - 2;
  if (m > 0) {
    pack_kernel<<<static_cast<unsigned>(frames), kThreads, 0, st>>>(s.shape(), r, Jr, s.P.data());
    TRAJOPT_CUDA_CHECK_LAUNCH();
    // G_i = P_i[:, :5n]^T P_i for every frame i >= 2 at once.
    const double one = 1.0, zero = 0.0;
    const long long strideP = static_cast<long long>(m) * (L + 1), strideG = static_cast<long long>(L) * (L + 1);
    TRAJOPT_CUBLAS_CHECK(cublasSetStream(s.blas, st));
    TRAJOPT_CUBLAS_CHECK(cublasDgemmStridedBatched(s.blas, CUBLAS_OP_T, CUBLAS_OP_N, L, L + 1, m, &one, s.P.data(), m,
                                                   strideP, s.P.data(), m, strideP, &zero, s.G.data(), L, strideG,
                                                   frames));
  } else {
    s.G.set_zero(st);
  }
  const size_t BB = static_cast<size_t>(s.B) * s.B;
  const auto rows = static_cast<unsigned>(std::max<size_t>(1, (2 * BB + 4 * kThreads - 1) / (4 * kThreads)));
  assemble_kernel<<<dim3(static_cast<unsigned>(s.D), rows), kThreads, 0, st>>>(
      s.shape(), s.G.data(), D, Cg, gamma, delta, s.K.data(), s.rhs.data(), s.gradient.data(), s.damping.data());
  TRAJOPT_CUDA_CHECK_LAUNCH();
}

void DeviceKkt::redamp(double gamma_old, double gamma_new, void* stream) {
  Impl& s = *impl_;
  redamp_kernel<<<blocks_for(static_cast<long>(s.n) * s.Z), kThreads, 0, static_cast<cudaStream_t>(stream)>>>(
      s.shape(), gamma_new - gamma_old, s.damping.data(), s.K.data());
  TRAJOPT_CUDA_CHECK_LAUNCH();
}

void DeviceKkt::reregularize(double delta, void* stream) {
  Impl& s = *impl_;
  if (s.nc == 0) return;
  reregularize_kernel<<<blocks_for(static_cast<long>(s.nc) * s.Z), kThreads, 0, static_cast<cudaStream_t>(stream)>>>(
      s.shape(), delta, s.K.data());
  TRAJOPT_CUDA_CHECK_LAUNCH();
}

void DeviceKkt::finish_step(double gamma, void* stream) {
  Impl& s = *impl_;
  const auto st = static_cast<cudaStream_t>(stream);
  split_kernel<<<blocks_for(static_cast<long>(s.D) * s.B), kThreads, 0, st>>>(s.shape(), s.rhs.data(), s.dC.data(),
                                                                             s.lambda.data(), s.x.data());
  TRAJOPT_CUDA_CHECK_LAUNCH();
  // (H + gamma D) dc on the control-point rows: K times [dc; 0].
  sbt_multiply(s.K.data(), s.D, s.B, s.x.data(), s.Kx.data(), stream);
  summary_kernel<<<1, kThreads, 0, st>>>(s.shape(), gamma, s.rhs.data(), s.dC.data(), s.lambda.data(),
                                         s.gradient.data(), s.damping.data(), s.Kx.data(), s.summary.data());
  TRAJOPT_CUDA_CHECK_LAUNCH();
  s.summary.download_async(s.host_summary, kSummaries, st);
  TRAJOPT_CUDA_CHECK(cudaStreamSynchronize(st));
  std::copy(s.host_summary, s.host_summary + kSummaries, s.results);
}

void DeviceKkt::correction_rhs(const double* rhs0, const double* Cg_trial, double* out, void* stream) const {
  const Impl& s = *impl_;
  if (s.nc == 0) throw std::logic_error("DeviceKkt::correction_rhs: no constraints to correct");
  correction_rhs_kernel<<<blocks_for(static_cast<long>(s.D) * s.B), kThreads, 0, static_cast<cudaStream_t>(stream)>>>(
      s.shape(), rhs0, s.Kx.data(), Cg_trial, out);
  TRAJOPT_CUDA_CHECK_LAUNCH();
}

void DeviceKkt::extract_step(const double* sol, double* dC, void* stream) const {
  const Impl& s = *impl_;
  extract_kernel<<<blocks_for(static_cast<long>(s.n) * s.Z), kThreads, 0, static_cast<cudaStream_t>(stream)>>>(
      s.shape(), sol, dC);
  TRAJOPT_CUDA_CHECK_LAUNCH();
}

double* DeviceKkt::K() { return impl_->K.data(); }
double* DeviceKkt::rhs() { return impl_->rhs.data(); }
const double* DeviceKkt::K() const { return impl_->K.data(); }
const double* DeviceKkt::rhs() const { return impl_->rhs.data(); }
long DeviceKkt::blocks() const { return impl_->D; }
long DeviceKkt::block_size() const { return impl_->B; }
const double* DeviceKkt::gradient() const { return impl_->gradient.data(); }
const double* DeviceKkt::damping() const { return impl_->damping.data(); }
const double* DeviceKkt::dC() const { return impl_->dC.data(); }
const double* DeviceKkt::lambda() const { return impl_->nc > 0 ? impl_->lambda.data() : nullptr; }
bool DeviceKkt::solution_finite() const { return impl_->results[5] != 0.0; }
double DeviceKkt::grad_dot_step() const { return impl_->results[0]; }
double DeviceKkt::step_inf() const { return impl_->results[1]; }
double DeviceKkt::lambda_inf() const { return impl_->results[2]; }
double DeviceKkt::lambda_l1() const { return impl_->results[6]; }
double DeviceKkt::stationarity() const { return impl_->results[3]; }
double DeviceKkt::model_decrease() const { return -impl_->results[0] - 0.5 * impl_->results[4]; }

}  // namespace trajopt::gpu
