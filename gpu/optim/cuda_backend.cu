// The CUDA backend (cuda_backend.hpp): the device stages chained on one stream per backend.
//
// Reads: the TrajectoryProblem (uploaded once by the stages' constructors). Holds on the device:
// C, dC, the trial C, every stage's outputs, a pristine copy of the KKT right-hand side (the BCR
// solves in place and a re-damped system is solved again). Writes to the host: the scalars of
// PointValues and StepInfo, and C on iterate().
#include "gpu/optim/cuda_backend.hpp"

#include <cublas_v2.h>
#include <cuda_runtime.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/linalg/block_cyclic_reduction.hpp"
#include "gpu/dynamics/device_dynamics.hpp"
#include "gpu/linalg/device_bcr.hpp"
#include "gpu/optim/device_evaluation.hpp"
#include "gpu/optim/device_kkt.hpp"
#include "gpu/optim/device_sbt_product.hpp"
#include "gpu/util/cuda_check.hpp"
#include "gpu/util/device_buffer.hpp"

namespace trajopt::gpu {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// out = C + alpha dC, elementwise over n Z entries (out may be C).
__global__ void axpy_kernel(const double* C, const double* __restrict__ dC, double alpha, double* out,
                            long size) {
  for (long k = blockIdx.x * static_cast<long>(blockDim.x) + threadIdx.x; k < size; k += static_cast<long>(gridDim.x) * blockDim.x)
    out[k] = C[k] + alpha * dC[k];
}

void axpy(const double* C, const double* dC, double alpha, double* out, long size, cudaStream_t stream) {
  if (size == 0) return;
  const int threads = 256;
  const int blocks = static_cast<int>(std::min<long>((size + threads - 1) / threads, 4096));
  axpy_kernel<<<blocks, threads, 0, stream>>>(C, dC, alpha, out, size);
  TRAJOPT_CUDA_CHECK_LAUNCH();
}

// out = b - y.
__global__ void difference_kernel(const double* __restrict__ b, const double* __restrict__ y, double* __restrict__ out, long size) {
  for (long k = blockIdx.x * static_cast<long>(blockDim.x) + threadIdx.x; k < size; k += static_cast<long>(gridDim.x) * blockDim.x)
    out[k] = b[k] - y[k];
}

// A measurement knob for A/B runs of the same binary, not a task setting: the environment variable
// `name` names one of `choices`; unset or empty gives `fallback`; anything else is an error that
// lists the choices.
template <class E>
E choice_from_environment(const char* name, E fallback, std::initializer_list<std::pair<const char*, E>> choices) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return fallback;
  const std::string s(v);
  std::string names;
  for (const auto& [key, value] : choices) {
    if (s == key) return value;
    names += (names.empty() ? "" : ", ") + std::string(key);
  }
  throw std::invalid_argument(std::string(name) + " must be one of " + names + ", got '" + s + "'");
}

// TRAJOPT_GPU_BCR_SOLVE=lu|kernel|inverse|couplings: how the device BCR applies its factors; TRAJOPT_GPU_BCR_LU=
// cublas|own|nopivot|own-nopivot: which LU it uses (gpu/linalg/device_bcr.hpp: the defaults and why);
// TRAJOPT_GPU_BCR_GRAPH=on|off: whether its solves replay CUDA graphs; TRAJOPT_GPU_BCR_WIDE=auto|always|never:
// where its factorization's many-column solves use our kernel. For A/B measurements of one binary,
// not task settings.
BcrSolve bcr_solve_from_environment() {
  return choice_from_environment("TRAJOPT_GPU_BCR_SOLVE", kDefaultBcrSolve,
                                 {{"lu", BcrSolve::Lu}, {"kernel", BcrSolve::LuKernel}, {"inverse", BcrSolve::Inverse},
                                  {"couplings", BcrSolve::Couplings}});
}
BcrLu bcr_lu_from_environment() {
  return choice_from_environment("TRAJOPT_GPU_BCR_LU", kDefaultBcrLu,
                                 {{"cublas", BcrLu::Cublas}, {"own", BcrLu::Own}, {"nopivot", BcrLu::CublasNoPivot},
                                  {"own-nopivot", BcrLu::OwnNoPivot}});
}

void difference(const double* b, const double* y, double* out, long size, cudaStream_t stream) {
  if (size == 0) return;
  const int threads = 256;
  const int blocks = static_cast<int>(std::min<long>((size + threads - 1) / threads, 4096));
  difference_kernel<<<blocks, threads, 0, stream>>>(b, y, out, size);
  TRAJOPT_CUDA_CHECK_LAUNCH();
}

}  // namespace

std::size_t estimated_device_bytes(const TrajectoryProblem& p) {
  const std::size_t n = static_cast<std::size_t>(p.n()), F = static_cast<std::size_t>(p.num_frames());
  const std::size_t m = static_cast<std::size_t>(p.residual_rows()), K = static_cast<std::size_t>(p.dynamics.robot->num_links());
  const std::size_t B = static_cast<std::size_t>(p.kkt_block()), D = static_cast<std::size_t>(p.kkt_blocks());
  const std::size_t per_frame = 3 * n * n                 // D_{i,s}
                                + 3 * n * m + m            // Jr, r
                                + (5 * n + 1) * (5 * n + 1) + m * (5 * n + 1)  // the assembly's Gram matrices
                                + 12 * K + 6 * n + n;      // kinematics, X
  const std::size_t kkt = (2 * D) * B * B;
  // Self-collision's per-frame cross maps Psi (36 doubles per link pair).
  const std::size_t self = p.dynamics.self_collision.enabled ? F * p.dynamics.self_link_pairs.size() * 36 : 0;
  // K, the BCR's copy and its reduced levels (a geometric series: about one more copy), the
  // factors and products of one level, and every level's coupling products (BcrSolve::Couplings:
  // about D of B x 2B, one more K).
  return 8 * (F * per_frame + 5 * kkt + self);
}

struct CudaBackend::Impl {
  int n, Z, nc;
  long size;  // n Z
  cudaStream_t stream = nullptr;
  DeviceDynamics dyn;
  DeviceEvaluation eval;
  DeviceKkt kkt;
  DeviceBcr bcr;
  DeviceBuffer<double> C, Ctrial, rhs0;
  DeviceBuffer<double> rhs_corrected, corrected, dC_corrected;  // correct_step's system and step
  const double* step = nullptr;  // the step trial and accept take: kkt.dC() or dC_corrected
  DeviceBuffer<double> product, residual, correction, candidate;  // iterative refinement
  RefinementSettings refinement;
  cublasHandle_t blas = nullptr;
  double assembled_gamma = -1.0;  // the damping and regularization K holds (-1: K is to assemble)
  double assembled_delta = -1.0;
  BackendTimings timings;
  std::vector<double> term_values;
  std::vector<std::string> term_names;
  std::size_t estimated_bytes = 0;
  int dyn_frames = 0;
  cudaEvent_t ev[3]{};

  Impl(const TrajectoryProblem& p) : n(p.n()), Z(p.num_control_points()), nc(p.nc()), size(static_cast<long>(p.n()) * p.num_control_points()),
                                     dyn(p.dynamics), eval(p), kkt(p), estimated_bytes(estimated_device_bytes(p)),
                                     dyn_frames(p.num_frames()) {
    for (const auto& t : p.terms) term_names.push_back(t->name());
    TRAJOPT_CUDA_CHECK(cudaStreamCreateWithFlags(&stream, cudaStreamNonBlocking));
    TRAJOPT_CUBLAS_CHECK(cublasCreate(&blas));
    TRAJOPT_CUBLAS_CHECK(cublasSetStream(blas, stream));
    for (auto& e : ev) TRAJOPT_CUDA_CHECK(cudaEventCreate(&e));
    bcr.set_solve(bcr_solve_from_environment());
    bcr.set_lu(bcr_lu_from_environment());
    bcr.set_graphs(choice_from_environment("TRAJOPT_GPU_BCR_GRAPH", kDefaultBcrGraphs, {{"on", true}, {"off", false}}));
    bcr.set_wide(choice_from_environment("TRAJOPT_GPU_BCR_WIDE", BcrWide::Auto,
                                         {{"auto", BcrWide::Auto}, {"always", BcrWide::Always}, {"never", BcrWide::Never}}));
    C.resize(static_cast<std::size_t>(size));
    Ctrial.resize(static_cast<std::size_t>(size));
    step = kkt.dC();
  }
  ~Impl() {
    for (auto& e : ev) cudaEventDestroy(e);
    if (blas) cublasDestroy(blas);
    if (stream) cudaStreamDestroy(stream);
  }

  PointValues run_evaluation(const double* Cdev, bool derivatives) {
    const double* X = eval.spline(Cdev, stream);
    dyn.evaluate(X, dyn_frames, derivatives, stream);
    eval.evaluate(DeviceKinematicsView{dyn.R(), dyn.t(), dyn.a(), dyn.v()},
                  DeviceDynamicsView{dyn.FD(), dyn.D(), dyn.force(), dyn.penetration(), dyn.position()}, derivatives, stream);
    PointValues v{eval.f(), eval.c_inf(), eval.c_l1(), true};
    v.finite = std::isfinite(v.f) && std::isfinite(v.c_l1);
    return v;
  }

  // max_i |x_i| (cuBLAS's index of the first largest, then that one value): waits for the stream.
  double max_abs(const double* x, long size) {
    if (size == 0) return 0.0;
    int index = 0;
    TRAJOPT_CUBLAS_CHECK(cublasIdamax(blas, static_cast<int>(size), x, 1, &index));
    double out = 0.0;
    TRAJOPT_CUDA_CHECK(cudaMemcpyAsync(&out, x + (index - 1), sizeof(double), cudaMemcpyDeviceToHost, stream));
    TRAJOPT_CUDA_CHECK(cudaStreamSynchronize(stream));
    return std::abs(out);
  }
  double norm(const double* x, long size) {
    double out = 0.0;
    TRAJOPT_CUBLAS_CHECK(cublasDnrm2(blas, static_cast<int>(size), x, 1, &out));  // waits for the stream
    return out;
  }

  // residual = b - K x; returns |residual| / |b|.
  double relative_residual(const double* x, const double* b, double* res, double rhs_norm) {
    const long N = static_cast<long>(rhs0.size());
    sbt_multiply(kkt.K(), kkt.blocks(), kkt.block_size(), x, product.data(), stream);
    difference(b, product.data(), res, N, stream);
    return norm(res, N) / rhs_norm;
  }

  // x, BCR's solution of K x = b, refined as the CPU's solve_refined does
  // (core/linalg/iterative_refinement.cpp: up to refinement.max_steps steps while the relative
  // residual exceeds refinement.tolerance and keeps falling): BCR's fixed block order loses
  // digits on quasi-definite systems. Returns the refinement steps taken (BCR solves after the first);
  // the relative residual it ended with goes into timings.worst_kkt_residual.
  int refine(double* x, const double* b) {
    const long N = static_cast<long>(rhs0.size());
    product.resize(static_cast<std::size_t>(N));
    residual.resize(static_cast<std::size_t>(N));
    correction.resize(static_cast<std::size_t>(N));
    candidate.resize(static_cast<std::size_t>(N));
    const double bn = std::max(norm(b, N), 1e-300);
    double res = relative_residual(x, b, residual.data(), bn);
    int steps = 0;
    while (steps < refinement.max_steps && res > refinement.tolerance) {
      ++steps;
      TRAJOPT_CUDA_CHECK(cudaMemcpyAsync(correction.data(), residual.data(), static_cast<std::size_t>(N) * sizeof(double),
                                         cudaMemcpyDeviceToDevice, stream));
      bcr.solve_in_place(correction.data(), 1, stream);
      axpy(x, correction.data(), 1.0, candidate.data(), N, stream);
      const double res_new = relative_residual(candidate.data(), b, correction.data(), bn);
      if (!(res_new < res)) break;  // no more progress (or not finite)
      TRAJOPT_CUDA_CHECK(cudaMemcpyAsync(x, candidate.data(), static_cast<std::size_t>(N) * sizeof(double),
                                         cudaMemcpyDeviceToDevice, stream));
      std::swap(residual, correction);
      res = res_new;
    }
    timings.worst_kkt_residual = std::max(timings.worst_kkt_residual, res);
    return steps;
  }
};

CudaBackend::CudaBackend(const TrajectoryProblem& problem, int device) {
  TRAJOPT_CUDA_CHECK(cudaSetDevice(device));
  impl_ = std::make_unique<Impl>(problem);
  set_iterate(problem.C0);
}

CudaBackend::~CudaBackend() = default;

void CudaBackend::set_iterate(const Eigen::MatrixXd& C) {
  if (C.rows() != impl_->n || C.cols() != impl_->Z) throw std::invalid_argument("CudaBackend::set_iterate: wrong shape");
  impl_->C.upload(C.data(), static_cast<std::size_t>(impl_->size));
}

Eigen::MatrixXd CudaBackend::iterate() const {
  Eigen::MatrixXd C(impl_->n, impl_->Z);
  TRAJOPT_CUDA_CHECK(cudaStreamSynchronize(impl_->stream));
  impl_->C.download(C.data(), static_cast<std::size_t>(impl_->size));
  return C;
}

PointValues CudaBackend::evaluate() {
  const auto t0 = Clock::now();
  const PointValues v = impl_->run_evaluation(impl_->C.data(), true);
  impl_->term_values = impl_->eval.term_values();
  impl_->assembled_gamma = -1.0;
  impl_->timings.evaluate += since(t0);
  return v;
}

StepInfo CudaBackend::compute_step(double gamma, double delta) {
  Impl& d = *impl_;
  StepInfo info;
  const auto t0 = Clock::now();
  TRAJOPT_CUDA_CHECK(cudaEventRecord(d.ev[0], d.stream));
  if (d.assembled_gamma < 0.0) {
    d.kkt.assemble(d.eval.r(), d.eval.Jr(), d.eval.m(), d.dyn.D(), d.eval.Cg(), gamma, delta, d.stream);
    d.rhs0.resize(static_cast<std::size_t>(d.kkt.blocks() * d.kkt.block_size()));
    TRAJOPT_CUDA_CHECK(cudaMemcpyAsync(d.rhs0.data(), d.kkt.rhs(), d.rhs0.size() * sizeof(double), cudaMemcpyDeviceToDevice, d.stream));
  } else {
    d.kkt.redamp(d.assembled_gamma, gamma, d.stream);
    if (delta != d.assembled_delta) d.kkt.reregularize(delta, d.stream);
    TRAJOPT_CUDA_CHECK(cudaMemcpyAsync(d.kkt.rhs(), d.rhs0.data(), d.rhs0.size() * sizeof(double), cudaMemcpyDeviceToDevice, d.stream));
  }
  d.assembled_gamma = gamma;
  d.assembled_delta = delta;
  TRAJOPT_CUDA_CHECK(cudaEventRecord(d.ev[1], d.stream));
  try {
    TRAJOPT_CUDA_CHECK(cudaEventSynchronize(d.ev[1]));  // so that the factorization's time is its own
    const auto tf = Clock::now();
    d.bcr.factorize(d.kkt.K(), d.kkt.blocks(), d.kkt.block_size(), d.stream);  // synchronizes: the pivot check
    d.timings.factorize += since(tf);
    d.bcr.solve_in_place(d.kkt.rhs(), 1, d.stream);
    d.timings.bcr_solves += 1 + d.refine(d.kkt.rhs(), d.rhs0.data());
    ++d.timings.kkt_solves;
  } catch (const SingularBlockError& ex) {
    info.failure = ex.what();
  }
  TRAJOPT_CUDA_CHECK(cudaEventRecord(d.ev[2], d.stream));
  if (info.failure.empty()) d.kkt.finish_step(gamma, d.stream);  // waits for the stream
  TRAJOPT_CUDA_CHECK(cudaEventSynchronize(d.ev[2]));
  float assemble_ms = 0.0f;
  TRAJOPT_CUDA_CHECK(cudaEventElapsedTime(&assemble_ms, d.ev[0], d.ev[1]));
  const double total = since(t0);
  d.timings.assemble += 1e-3 * assemble_ms;
  d.timings.solve += std::max(0.0, total - 1e-3 * assemble_ms);
  if (!info.failure.empty()) return info;
  if (!d.kkt.solution_finite()) {
    info.failure = "the KKT solution is not finite";
    return info;
  }
  info.ok = true;
  d.step = d.kkt.dC();
  info.grad_dot_step = d.kkt.grad_dot_step();
  info.step_inf = d.kkt.step_inf();
  info.lambda_inf = d.kkt.lambda_inf();
  info.lambda_l1 = d.kkt.lambda_l1();
  info.stationarity = d.kkt.stationarity();
  info.model_decrease = d.kkt.model_decrease();
  return info;
}

PointValues CudaBackend::trial(double alpha) {
  Impl& d = *impl_;
  const auto t0 = Clock::now();
  axpy(d.C.data(), d.step, alpha, d.Ctrial.data(), d.size, d.stream);
  const PointValues v = d.run_evaluation(d.Ctrial.data(), false);
  d.timings.line_search += since(t0);
  return v;
}

void CudaBackend::accept(double alpha) {
  Impl& d = *impl_;
  axpy(d.C.data(), d.step, alpha, d.C.data(), d.size, d.stream);
}

std::optional<double> CudaBackend::correct_step() {
  Impl& d = *impl_;
  if (d.nc == 0) return std::nullopt;
  const auto t0 = Clock::now();
  const auto N = d.rhs0.size();
  d.rhs_corrected.resize(N);
  d.corrected.resize(N);
  d.dC_corrected.resize(static_cast<std::size_t>(d.size));
  // The constraints at the last trial are the evaluation's Cg (trial(1), as the interface asks).
  d.kkt.correction_rhs(d.rhs0.data(), d.eval.Cg(), d.rhs_corrected.data(), d.stream);
  TRAJOPT_CUDA_CHECK(cudaMemcpyAsync(d.corrected.data(), d.rhs_corrected.data(), N * sizeof(double), cudaMemcpyDeviceToDevice, d.stream));
  d.bcr.solve_in_place(d.corrected.data(), 1, d.stream);
  d.timings.bcr_solves += 1 + d.refine(d.corrected.data(), d.rhs_corrected.data());
  const bool finite = std::isfinite(d.norm(d.corrected.data(), static_cast<long>(N)));
  d.timings.solve += since(t0);
  if (!finite) return std::nullopt;
  d.kkt.extract_step(d.corrected.data(), d.dC_corrected.data(), d.stream);
  d.step = d.dC_corrected.data();
  return d.max_abs(d.step, d.size);
}

void CudaBackend::restore_step() { impl_->step = impl_->kkt.dC(); }

std::vector<std::pair<std::string, double>> CudaBackend::term_values() const {
  // Names in the problem's term order; the device reports the values in that order.
  std::vector<std::pair<std::string, double>> out;
  for (size_t t = 0; t < impl_->term_names.size(); ++t)
    out.emplace_back(impl_->term_names[t], t < impl_->term_values.size() ? impl_->term_values[t] : 0.0);
  return out;
}

BackendTimings CudaBackend::timings() const { return impl_->timings; }

void CudaBackend::set_contact_params(const ContactParams& params) { impl_->dyn.set_contact_params(params); }
void CudaBackend::set_refinement(const RefinementSettings& settings) { impl_->refinement = settings; }

std::size_t CudaBackend::device_bytes() const { return impl_->estimated_bytes; }

}  // namespace trajopt::gpu
