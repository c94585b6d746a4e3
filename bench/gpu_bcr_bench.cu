// gpu_bcr_bench: times DeviceBcr::factorize and solve_in_place (one right-hand side) on random quasi-definite
// KKT-shaped SBT systems, with cudaEvents after a warm-up, and prints the factorization's FLOP count and rate.
// Not a test: nothing here passes or fails (the residual is printed as a sanity check).
//
//   gpu_bcr_bench [--reps N] [--cpu] [--breakdown] [--lu own|cublas|nopivot|own-nopivot] [--solve inverse|lu|kernel|couplings] [--wide auto|always|never] [--profile] [D:B ...]
//     --reps N      timed repetitions per size (default 5; the mean is printed)
//     --cpu         also time the CPU BlockCyclicReduction (all OpenMP threads) on the same matrix
//     --breakdown   also time the top level's cuBLAS batched primitives alone (getrf, getrs with 2B columns,
//                   one strided-batched gemm), to show where a level's time goes
//     --lu          which LU factors the blocks: own, cublas, nopivot (cuBLAS without pivoting) or own-nopivot
//                   (our blocked one without pivoting); default: the library's
//     --solve       how the factors are applied: explicit inverses, getrs, our batched
//                   triangular-solve kernel, or that kernel once a solve with the kept coupling
//                   products for the rest (couplings); default: the library's
//     --wide        where the factorization's many-column solves use our kernel (DeviceBcr::set_wide;
//                   default auto)
//     --profile     also print the factorization's GPU time by phase (LU, getrs, Schur GEMMs, the rest),
//                   from cudaEvents between its launches, of the last timed repetition
//     D:B           sizes (default 101:96 251:96 64:188 251:188 1001:188 2501:188)
//
// FLOP count of the factorization (useful work; the zero right half of the last odd block's getrs, the
// symmetrization and the explicit inverses of BcrSolve::Inverse, which the solves then save, are not counted). Level k has D_k blocks, n_o = floor(D_k/2) odd, n_e = ceil(D_k/2) even:
//   LU with partial pivoting of each odd block:     2/3 B^3 - 1/2 B^2 - 1/6 B       (LAPACK's getrf count)
//   getrs of each odd block on [L_{d-1} | L_d^T]:   (2 B^2 - B) per column, 2B columns (B for the last odd
//                                                   block when D_k is even)
//   gemm, 2 B^3 each:  A'_i -= L G (n_e - 1), A'_i -= L^T F (n_o), L'_i = -L F (D_{k+1} - 1)
// plus the last level's LU. Per level that is about D_k (1/2 (2/3 + 4) + 3) B^3 = 16/3 D_k B^3, and
// sum_k D_k ~ 2 D, so about 32/3 D B^3 in all.
#include <cuda_runtime.h>
#include <cublas_v2.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "bench/cpu_reference.hpp"
#include "gpu/linalg/device_bcr.hpp"
#include "gpu/util/cuda_check.hpp"
#include "gpu/util/device_buffer.hpp"

namespace {

using trajopt::gpu::DeviceBcr;
using trajopt::gpu::DeviceBuffer;

struct Size {
  long D, B;
};

// splitmix64: fast and good enough for test matrices of a few hundred million entries.
struct Rng {
  std::uint64_t s;
  double uniform() {  // in [-1, 1)
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * (2.0 / 9007199254740992.0) - 1.0;
  }
};

// Interleaved KKT blocks: nh = 3B/4 step unknowns (H dominant SPD), na = B/4 multipliers (-delta I),
// random constraint couplings: symmetric quasi-definite, like the solver's systems.
std::vector<double> random_kkt(long D, long B, Rng& rng) {
  const long na = std::max(1L, B / 4), nh = B - na;
  const std::size_t BB = static_cast<std::size_t>(B) * B;
  std::vector<double> A(static_cast<std::size_t>(2 * D - 1) * BB, 0.0);
  for (long d = 0; d < D; ++d) {
    double* a = A.data() + d * BB;
    for (long j = 0; j < B; ++j) {
      for (long i = j; i < B; ++i) {
        double v = 0.0;
        if (i < nh) v = rng.uniform() + (i == j ? 3.0 * nh + 1.0 : 0.0);  // H block (j <= i < nh)
        else if (j < nh) v = rng.uniform();                                  // constraint Jacobian
        else if (i == j) v = -1e-4;                                          // -delta I
        a[j * B + i] = v;
        a[i * B + j] = v;
      }
    }
  }
  for (long d = 0; d + 1 < D; ++d) {
    double* l = A.data() + (D + d) * BB;
    for (long j = 0; j < B; ++j)
      for (long i = 0; i < B; ++i) l[j * B + i] = (i >= nh && j >= nh) ? 0.0 : rng.uniform();
  }
  return A;
}

// y = A x for the SBT compact layout (host, for the residual check).
std::vector<double> sbt_multiply(const std::vector<double>& A, long D, long B, const std::vector<double>& x) {
  const std::size_t BB = static_cast<std::size_t>(B) * B;
  std::vector<double> y(static_cast<std::size_t>(D * B), 0.0);
  for (long d = 0; d < D; ++d) {
    const double* a = A.data() + d * BB;
    for (long j = 0; j < B; ++j)
      for (long i = 0; i < B; ++i) y[d * B + i] += a[j * B + i] * x[d * B + j];
    if (d + 1 < D) {
      const double* l = A.data() + (D + d) * BB;  // block (d+1, d); its transpose sits at (d, d+1)
      for (long j = 0; j < B; ++j) {
        for (long i = 0; i < B; ++i) {
          y[(d + 1) * B + i] += l[j * B + i] * x[d * B + j];
          y[d * B + j] += l[j * B + i] * x[(d + 1) * B + i];
        }
      }
    }
  }
  return y;
}

double factorize_flops(long D, long B) {
  const double b = static_cast<double>(B);
  const double lu = 2.0 / 3.0 * b * b * b - 0.5 * b * b - b / 6.0;
  const double solve_col = 2.0 * b * b - b;
  const double gemm = 2.0 * b * b * b;
  double total = 0.0;
  long dk = D;
  while (dk > 1) {
    const long n_odd = dk / 2, n_even = (dk + 1) / 2, dn = n_even;
    const long cols = 2 * B * n_odd - (dk % 2 == 0 ? B : 0);
    total += static_cast<double>(n_odd) * lu + static_cast<double>(cols) * solve_col +
             static_cast<double>((n_even - 1) + n_odd + (dn - 1)) * gemm;
    dk = dn;
  }
  return total + lu;
}

struct Timer {
  cudaEvent_t start{}, stop{};
  Timer() {
    TRAJOPT_CUDA_CHECK(cudaEventCreate(&start));
    TRAJOPT_CUDA_CHECK(cudaEventCreate(&stop));
  }
  ~Timer() {
    cudaEventDestroy(start);
    cudaEventDestroy(stop);
  }
  void begin() { TRAJOPT_CUDA_CHECK(cudaEventRecord(start)); }
  double end_ms() {
    TRAJOPT_CUDA_CHECK(cudaEventRecord(stop));
    TRAJOPT_CUDA_CHECK(cudaEventSynchronize(stop));
    float ms = 0.0f;
    TRAJOPT_CUDA_CHECK(cudaEventElapsedTime(&ms, start, stop));
    return static_cast<double>(ms);
  }
};

// The top level's batched cuBLAS primitives alone, batch D/2, on copies of the diagonal and lower blocks.
void breakdown(const DeviceBuffer<double>& dA, long D, long B, int reps) {
  const int n = static_cast<int>(B), batch = static_cast<int>(std::max(1L, D / 2));
  const std::size_t BB = static_cast<std::size_t>(B) * B;
  cublasHandle_t h = nullptr;
  TRAJOPT_CUBLAS_CHECK(cublasCreate(&h));
  DeviceBuffer<double> M(batch * BB), M0(batch * BB), R(batch * 2 * BB), C(batch * BB);
  TRAJOPT_CUDA_CHECK(cudaMemcpy(M0.data(), dA.data(), batch * BB * sizeof(double), cudaMemcpyDeviceToDevice));
  TRAJOPT_CUDA_CHECK(cudaMemcpy(R.data(), dA.data() + D * BB, std::min<std::size_t>(batch * 2, D - 1) * BB *
                                sizeof(double), cudaMemcpyDeviceToDevice));
  std::vector<double*> hm(batch), hr(batch);
  for (int j = 0; j < batch; ++j) {
    hm[j] = M.data() + j * BB;
    hr[j] = R.data() + j * 2 * BB;
  }
  DeviceBuffer<double*> pm, pr;
  pm.upload(hm.data(), hm.size());
  pr.upload(hr.data(), hr.size());
  DeviceBuffer<int> piv(static_cast<std::size_t>(batch) * B), info(batch);
  Timer t;
  double getrf = 0.0, getrs = 0.0, gemm = 0.0;
  for (int r = 0; r <= reps; ++r) {  // r = 0 is the warm-up
    TRAJOPT_CUDA_CHECK(cudaMemcpy(M.data(), M0.data(), batch * BB * sizeof(double), cudaMemcpyDeviceToDevice));
    t.begin();
    TRAJOPT_CUBLAS_CHECK(cublasDgetrfBatched(h, n, pm.data(), n, piv.data(), info.data(), batch));
    const double a = t.end_ms();
    int hinfo = 0;
    t.begin();
    TRAJOPT_CUBLAS_CHECK(cublasDgetrsBatched(h, CUBLAS_OP_N, n, 2 * n, pm.data(), n, piv.data(), pr.data(), n,
                                             &hinfo, batch));
    const double b = t.end_ms();
    const double one = 1.0, minus_one = -1.0;
    t.begin();
    TRAJOPT_CUBLAS_CHECK(cublasDgemmStridedBatched(h, CUBLAS_OP_N, CUBLAS_OP_N, n, n, n, &minus_one, M.data(), n,
                                                   static_cast<long long>(BB), R.data(), n,
                                                   static_cast<long long>(2 * BB), &one, C.data(), n,
                                                   static_cast<long long>(BB), batch));
    const double c = t.end_ms();
    if (r > 0) {
      getrf += a / reps;
      getrs += b / reps;
      gemm += c / reps;
    }
  }
  const double bd = static_cast<double>(B), nb = static_cast<double>(batch);
  const double f_lu = nb * (2.0 / 3.0 * bd * bd * bd), f_rs = nb * 2.0 * bd * (2.0 * bd * bd), f_mm = nb * 2.0 * bd * bd * bd;
  std::printf("    top level, batch %d: getrf %.3f ms (%.0f GFLOP/s), getrs(2B cols) %.3f ms (%.0f GFLOP/s), "
              "gemm %.3f ms (%.0f GFLOP/s)\n",
              batch, getrf, f_lu / getrf * 1e-6, getrs, f_rs / getrs * 1e-6, gemm, f_mm / gemm * 1e-6);
  cublasDestroy(h);
}

// *out = the value named `v` among `names`; false (with a message naming the flag and its choices) if none is.
template <class E>
bool parse_choice(const char* flag, const std::string& v, std::initializer_list<std::pair<const char*, E>> names,
                  E* out) {
  std::string list;
  for (const auto& [name, value] : names) {
    if (v == name) {
      *out = value;
      return true;
    }
    list += (list.empty() ? "" : ", ") + std::string(name);
  }
  std::fprintf(stderr, "gpu_bcr_bench: %s takes one of %s, got '%s'\n", flag, list.c_str(), v.c_str());
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  using trajopt::gpu::BcrLu;
  using trajopt::gpu::BcrSolve;
  using trajopt::gpu::BcrWide;
  int reps = 5;
  bool cpu = false, split = false;
  trajopt::gpu::BcrLu lu = trajopt::gpu::kDefaultBcrLu;
  trajopt::gpu::BcrSolve solve_mode = trajopt::gpu::kDefaultBcrSolve;
  bool profile = false;
  trajopt::gpu::BcrWide wide = trajopt::gpu::BcrWide::Auto;
  std::vector<Size> sizes;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--reps" && a + 1 < argc) {
      reps = std::max(1, std::atoi(argv[++a]));
    } else if (arg == "--cpu") {
      cpu = true;
    } else if (arg == "--lu" && a + 1 < argc) {
      if (!parse_choice("--lu", argv[++a],
                        {{"own", BcrLu::Own}, {"cublas", BcrLu::Cublas}, {"nopivot", BcrLu::CublasNoPivot},
                         {"own-nopivot", BcrLu::OwnNoPivot}},
                        &lu))
        return 2;
    } else if (arg == "--solve" && a + 1 < argc) {
      if (!parse_choice("--solve", argv[++a],
                        {{"inverse", BcrSolve::Inverse}, {"lu", BcrSolve::Lu}, {"kernel", BcrSolve::LuKernel},
                         {"couplings", BcrSolve::Couplings}},
                        &solve_mode))
        return 2;
    } else if (arg == "--wide" && a + 1 < argc) {
      if (!parse_choice("--wide", argv[++a],
                        {{"auto", BcrWide::Auto}, {"always", BcrWide::Always}, {"never", BcrWide::Never}}, &wide))
        return 2;
    } else if (arg == "--profile") {
      profile = true;
    } else if (arg == "--breakdown") {
      split = true;
    } else if (arg.find(':') != std::string::npos) {
      sizes.push_back({std::atol(arg.c_str()), std::atol(arg.c_str() + arg.find(':') + 1)});
    } else {
      std::fprintf(stderr, "gpu_bcr_bench: unknown argument '%s' (usage: [--reps N] [--cpu] [--breakdown] [--lu own|cublas|nopivot|own-nopivot] [--solve inverse|lu|kernel|couplings] [--wide auto|always|never] [--profile] [D:B ...])\n",
                   arg.c_str());
      return 2;
    }
  }
  if (sizes.empty()) sizes = {{101, 96}, {251, 96}, {64, 188}, {251, 188}, {1001, 188}, {2501, 188}};

  try {
    cudaDeviceProp prop{};
    TRAJOPT_CUDA_CHECK(cudaGetDeviceProperties(&prop, 0));
    std::printf("device: %s, %d SMs; %d timed repetitions after one warm-up; 1 right-hand side; %s LU; %s solves\n",
                prop.name, prop.multiProcessorCount, reps, lu == trajopt::gpu::BcrLu::Own ? "own" : lu == trajopt::gpu::BcrLu::Cublas ? "cuBLAS" : lu == trajopt::gpu::BcrLu::OwnNoPivot ? "own blocked unpivoted" : "cuBLAS unpivoted",
                solve_mode == trajopt::gpu::BcrSolve::Inverse    ? "inverse"
                : solve_mode == trajopt::gpu::BcrSolve::LuKernel ? "own kernel"
                : solve_mode == trajopt::gpu::BcrSolve::Couplings ? "coupling-product"
                                                                 : "getrs");
    std::printf("%6s %5s %7s %12s %11s %9s %10s %10s %11s %9s\n", "D", "B", "levels", "factor GFLOP",
                "factor ms", "GFLOP/s", "solve ms", "resid", "device MiB", cpu ? "cpu ms" : "");
    Rng rng{42};
    for (const Size& s : sizes) {
      const std::vector<double> A = random_kkt(s.D, s.B, rng);
      std::vector<double> b(static_cast<std::size_t>(s.D * s.B));
      for (double& v : b) v = rng.uniform();
      DeviceBuffer<double> dA, db;
      dA.upload(A.data(), A.size());
      db.resize(b.size());
      DeviceBcr bcr;
      bcr.set_lu(lu);
      bcr.set_solve(solve_mode);
      bcr.set_wide(wide);
      bcr.set_profiling(profile);
      Timer t;
      double f_ms = 0.0, s_ms = 0.0;
      for (int r = 0; r <= reps; ++r) {  // r = 0: warm-up (allocations, cuBLAS's first calls)
        t.begin();
        bcr.factorize(dA.data(), s.D, s.B);
        const double fm = t.end_ms();
        db.upload(b.data(), b.size());
        t.begin();
        bcr.solve_in_place(db.data(), 1);
        const double sm = t.end_ms();
        if (r > 0) {
          f_ms += fm / reps;
          s_ms += sm / reps;
        }
      }
      std::vector<double> x(b.size());
      db.download(x.data(), x.size());
      const std::vector<double> Ax = sbt_multiply(A, s.D, s.B, x);
      double rn = 0.0, bn = 0.0;
      for (std::size_t i = 0; i < b.size(); ++i) {
        rn += (Ax[i] - b[i]) * (Ax[i] - b[i]);
        bn += b[i] * b[i];
      }
      const double flops = factorize_flops(s.D, s.B);
      std::string cpu_col;
      if (cpu) cpu_col = std::to_string(trajopt::bench::cpu_bcr_factorize_ms(A.data(), s.D, s.B));
      std::printf("%6ld %5ld %7d %12.2f %11.3f %9.0f %10.3f %10.1e %11.1f %9s\n", s.D, s.B, bcr.num_levels(),
                  flops * 1e-9, f_ms, flops / f_ms * 1e-6, s_ms, std::sqrt(rn / bn),
                  static_cast<double>(bcr.device_bytes()) / (1024.0 * 1024.0), cpu_col.c_str());
      if (profile) {
        const trajopt::gpu::BcrProfile p = bcr.profile();
        std::printf("    factorize by phase: LU %.3f ms, getrs %.3f ms, Schur GEMMs %.3f ms, rest %.3f ms\n", p.lu_ms,
                    p.getrs_ms, p.schur_ms, p.other_ms);
      }
      if (split) breakdown(dA, s.D, s.B, reps);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gpu_bcr_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
