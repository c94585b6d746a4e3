#pragma once
// The Gauss-Newton KKT system of core/optim/kkt_assembly.hpp on the device, plus the scalar
// summaries of a solved step that CpuBackend::compute_step reports (core/optim/cpu_backend.cpp):
//   assemble     K = [H + gamma D, A^T; A, -delta I] (interleaved, SBT(4 b) compact), rhs = -[b; C],
//                b = S^T J^T r, D = max(diag H, 1e-8), boundary and padding points pinned;
//   redamp       K += (gamma_new - gamma_old) D on the free control points' diagonal;
//   reregularize -delta on the filled multiplier rows' diagonal (as reregularize_kkt);
//   finish_step  after the BCR solved rhs in place: dC (n x Z), lambda (nc x Z), b^T dc, |dc|_inf,
//                |lambda|_inf, |(H + gamma D) dc|_inf and -(b^T dc + 1/2 dc^T H dc).
// Layouts are the CPU's (gpu_contract): r m x F, Jr per frame m x 3n, D_{i,s} n x n, Cg nc x Z, all
// column-major double device arrays. H is built as the CPU builds it, from the projected
// Jacobians J-hat_{i,j} = sum_s S_{i-s,j} J_{i,s} (never from J^T J, whose 1/dt^2 parts cancel
// when projected): per frame the m x (5n+1) matrix [J-hat of its <= 5 control points, r_i] and its
// Gram matrix by one batched GEMM, then each KKT entry sums its frames.
//
// Plain C++ header (CUDA hidden behind the pimpl). Not copyable; movable. All work is queued on
// `stream` (a cudaStream_t; nullptr = the default stream); only finish_step waits for it, to read
// back its six scalars.
#include <memory>

namespace trajopt {
struct TrajectoryProblem;
}

namespace trajopt::gpu {

class DeviceKkt {
 public:
  // Uploads the spline, the pinned points and the problem's sizes once; allocates all buffers
  // for m = p.residual_rows() residual rows (assemble reallocates only when m differs).
  explicit DeviceKkt(const TrajectoryProblem& p);
  ~DeviceKkt();
  DeviceKkt(DeviceKkt&&) noexcept;
  DeviceKkt& operator=(DeviceKkt&&) noexcept;
  DeviceKkt(const DeviceKkt&) = delete;
  DeviceKkt& operator=(const DeviceKkt&) = delete;

  // Device inputs: r (m x F), Jr (F blocks of m x 3n), D (F x 3 blocks of n x n; only the top nc
  // rows are read), Cg (nc x Z; may be null when nc = 0). gamma scales the damping D, delta
  // regularizes the multipliers. Frames 0 and 1 of r, Jr and D are not read.
  void assemble(const double* r, const double* Jr, int m, const double* D, const double* Cg, double gamma,
                double delta, void* stream = nullptr);
  // Re-damps the assembled K in place (K must still hold the assembled matrix).
  void redamp(double gamma_old, double gamma_new, void* stream = nullptr);
  // Sets the multiplier regularization of the assembled K in place to delta.
  void reregularize(double delta, void* stream = nullptr);

  // The system for the BCR: K in SbtMatrix compact storage (blocks() diagonal blocks of
  // block_size() squared, then the sub-diagonal ones) and rhs (blocks() * block_size()).
  double* K();
  double* rhs();
  [[nodiscard]] const double* K() const;
  [[nodiscard]] const double* rhs() const;
  [[nodiscard]] long blocks() const;
  [[nodiscard]] long block_size() const;
  // b = S^T J^T r and the damping D, n x Z flattened (control point major), as KktSystem's.
  [[nodiscard]] const double* gradient() const;
  [[nodiscard]] const double* damping() const;

  // After the BCR overwrote rhs() with the solution (K unchanged): splits it into dC and lambda
  // and computes the step's summaries with the damping gamma K was last damped with. Waits for
  // the stream.
  void finish_step(double gamma, void* stream = nullptr);
  // The second-order correction's right-hand side (SolverBackend::correct_step), after
  // finish_step: out = rhs0 (the assembled right-hand side, kept by the caller since the BCR
  // overwrote rhs()) with its constraint rows set to A dc - Cg_trial, A dc read from K [dc; 0].
  void correction_rhs(const double* rhs0, const double* Cg_trial, double* out, void* stream = nullptr) const;
  // The control-point part of an interleaved KKT solution, n x Z (as finish_step's dC).
  void extract_step(const double* sol, double* dC, void* stream = nullptr) const;
  [[nodiscard]] const double* dC() const;       // n x Z, device
  [[nodiscard]] const double* lambda() const;   // nc x Z, device (null when nc = 0)
  [[nodiscard]] bool solution_finite() const;   // every entry of the solution is finite
  [[nodiscard]] double grad_dot_step() const;   // b^T dc
  [[nodiscard]] double step_inf() const;        // |dc|_inf
  [[nodiscard]] double lambda_inf() const;      // |lambda|_inf (0 when nc = 0)
  [[nodiscard]] double lambda_l1() const;       // |lambda|_1 (0 when nc = 0)
  [[nodiscard]] double stationarity() const;    // |(H + gamma D) dc|_inf over the free control points
  [[nodiscard]] double model_decrease() const;  // -(b^T dc + 1/2 dc^T H dc)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace trajopt::gpu
