#include "gpu/optim/device_evaluation.hpp"

#include <cuda_runtime.h>

#include <cub/block/block_reduce.cuh>
#include <memory>
#include <stdexcept>
#include <vector>

#include "gpu/model/device_model.hpp"
#include "gpu/optim/device_spline.hpp"
#include "gpu/optim/device_term_table.hpp"
#include "gpu/util/cuda_check.hpp"
#include "gpu/util/device_buffer.hpp"

namespace trajopt::gpu {

namespace {

constexpr int kSummaryThreads = 256;

// Galerkin constraints C_j = sum_{i >= 2} S_ij FD_i[root rows]: one thread per entry (a, j),
// summing over the frames lo[j] <= i < hi[j] whose spline row touches j, in increasing i and
// without fma, as the CPU accumulates.
__global__ void galerkin_kernel(const double* __restrict__ FD, const int* __restrict__ first,
                                const double* __restrict__ w, const int* __restrict__ lo, const int* __restrict__ hi,
                                int n, int nc, int Z, double* __restrict__ Cg) {
  const int e = blockIdx.x * blockDim.x + threadIdx.x;
  if (e >= nc * Z) return;
  const int j = e / nc, a = e % nc;  // Galerkin: nc = the root rows
  double acc = 0.0;
  for (int i = lo[j]; i < hi[j]; ++i)
    acc = __dadd_rn(acc, __dmul_rn(w[4 * i + (j - first[i])], FD[static_cast<size_t>(i) * n + a]));
  Cg[e] = acc;
}

// Per-frame constraints (constraint_layout.hpp): Cg[owner(i)][slot(i) nr + a] = FD_i[a], one
// thread per (frame i >= 2, root row a); empty slots stay 0 (Cg is cleared first).
__global__ void per_frame_kernel(const double* __restrict__ FD, const int* __restrict__ owner,
                                 const int* __restrict__ slot, int n, int nr, int nc, int F, double* __restrict__ Cg) {
  const int e = blockIdx.x * blockDim.x + threadIdx.x;
  if (e >= nr * (F - 2)) return;
  const int i = 2 + e / nr, a = e % nr;
  Cg[static_cast<size_t>(owner[i]) * nc + static_cast<size_t>(slot[i]) * nr + a] = FD[static_cast<size_t>(i) * n + a];
}

struct MaxOp {
  __device__ double operator()(double x, double y) const { return fmax(x, y); }
};

// Thread block t < T: term t's sum over the frames into out[3 + t]; thread block T: the norms of Cg into
// out[1] and out[2]. f is the host's sum of the terms, in term order (as this kernel summed them
// when it was one block: 15 us a launch for the humanoid at 1000 frames, three an iteration, H100).
__global__ void __launch_bounds__(kSummaryThreads) summary_kernel(const double* __restrict__ tv, int F, int T,
                                                                 const double* __restrict__ Cg, int ncg,
                                                                 double* __restrict__ out) {
  using Reduce = cub::BlockReduce<double, kSummaryThreads>;
  __shared__ typename Reduce::TempStorage tmp;
  const int t = static_cast<int>(blockIdx.x);
  if (t < T) {
    double acc = 0.0;
    for (int i = threadIdx.x; i < F; i += kSummaryThreads) acc += tv[static_cast<size_t>(i) * T + t];
    const double sum = Reduce(tmp).Sum(acc);
    if (threadIdx.x == 0) out[3 + t] = sum;
    return;
  }
  double mx = 0.0, l1 = 0.0;
  for (int e = threadIdx.x; e < ncg; e += kSummaryThreads) {
    const double x = fabs(Cg[e]);
    mx = fmax(mx, x);
    l1 += x;
  }
  const double c_inf = Reduce(tmp).Reduce(mx, MaxOp{});
  __syncthreads();  // tmp is reused
  const double c_l1 = Reduce(tmp).Sum(l1);
  if (threadIdx.x == 0) {
    out[1] = c_inf;
    out[2] = c_l1;
  }
}

}  // namespace

struct DeviceEvaluation::Impl {
  int n = 0, F = 0, Z = 0, nc = 0, m = 0, T = 0, nr = 0;
  bool per_frame = false;
  DeviceSpline spline;
  TermTable table;
  DeviceBuffer<DeviceTerm> terms;
  DeviceBuffer<int> row_term, tasks, aux_i, coord_link, parent, galerkin_lo, galerkin_hi, owner, slot;
  DeviceBuffer<double> aux_d, mass, first_moment;
  DeviceBuffer<double> X, r, Jr, tv, Cg, scalars;
  // contact_slip (table.needs_model): the dynamics model on the device, its view in device memory
  // (FrameData::model), and the problem's contact parameters (their smoothing, read per evaluate).
  std::unique_ptr<DeviceModel> model;
  DeviceBuffer<DeviceModelView> model_view;
  const ContactParams* contact = nullptr;
  double* host_scalars = nullptr;  // pinned, 3 + T
  DeviceBuffer<double> offset;  // m x F residual offset (multipliers), when shifted
  bool shifted = false;
  bool have_X = false;
  double f = 0.0, c_inf = 0.0, c_l1 = 0.0;
  std::vector<double> term_values;

  explicit Impl(const TrajectoryProblem& p) : spline(p.spline), table(build_term_table(p)) {
    n = p.n();
    F = p.num_frames();
    Z = p.num_control_points();
    nc = p.nc();
    nr = p.wrench_rows();
    per_frame = p.layout.form == ConstraintForm::PerFrame;
    m = table.m;
    T = static_cast<int>(table.terms.size());
    const auto upload = [](auto& buf, const auto& v) {
      buf.resize(std::max<size_t>(v.size(), 1));  // a valid pointer even when empty
      buf.upload(v.data(), v.size());
    };
    upload(terms, table.terms);
    upload(row_term, table.row_term);
    upload(tasks, table.tasks);
    upload(aux_i, table.aux_i);
    upload(aux_d, table.aux_d);
    upload(coord_link, table.coord_link);
    upload(parent, table.parent);
    upload(mass, table.mass);
    upload(first_moment, table.first_moment);
    if (table.needs_model) {
      model = std::make_unique<DeviceModel>(p.dynamics);
      model_view.upload(&model->view(), 1);
      contact = &p.dynamics.contact;
    }
    if (per_frame && nc > 0) {
      upload(owner, p.layout.owner);
      upload(slot, p.layout.slot);
    }
    // Frames whose spline row touches control point j: first(i) <= j <= first(i) + 3, i >= 2
    // (first is non-decreasing in i, so they are consecutive).
    std::vector<int> lo(static_cast<size_t>(Z), F), hi(static_cast<size_t>(Z), F);
    for (int j = 0; j < Z; ++j) {
      int a = F, b = F;
      for (int i = 2; i < F; ++i) {
        const int q = j - p.spline.first(i);
        if (q >= 0 && q < 4) {
          if (a == F) a = i;
          b = i + 1;
        }
      }
      lo[static_cast<size_t>(j)] = a;
      hi[static_cast<size_t>(j)] = a == F ? F : b;
    }
    if (p.residual_offset.size() > 0) {
      if (p.residual_offset.rows() != m || p.residual_offset.cols() != F)
        throw std::invalid_argument("device evaluation: the residual offset is not m x F");
      const auto cells = static_cast<size_t>(p.residual_offset.size());
      offset.resize(cells);
      offset.upload(p.residual_offset.data(), cells);
      shifted = true;
    }
    upload(galerkin_lo, lo);
    upload(galerkin_hi, hi);
    X.resize(static_cast<size_t>(n) * F);
    r.resize(std::max<size_t>(static_cast<size_t>(m) * F, 1));
    Jr.resize(std::max<size_t>(static_cast<size_t>(F) * m * 3 * n, 1));
    tv.resize(std::max<size_t>(static_cast<size_t>(F) * T, 1));
    Cg.resize(std::max<size_t>(static_cast<size_t>(nc) * Z, 1));
    scalars.resize(3 + static_cast<size_t>(T));
    TRAJOPT_CUDA_CHECK(cudaMallocHost(&host_scalars, (3 + static_cast<size_t>(T)) * sizeof(double)));
    term_values.assign(static_cast<size_t>(T), 0.0);
  }
  ~Impl() {
    if (host_scalars) cudaFreeHost(host_scalars);  // errors ignored: destructors must not throw
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  void evaluate(const DeviceKinematicsView& kin, const DeviceDynamicsView& dyn, bool derivatives, cudaStream_t s) {
    if (!have_X) throw std::logic_error("DeviceEvaluation::evaluate: call spline(C) first");
    FrameKernelArgs a;
    FrameData& c = a.frame;
    c.n = n;
    c.K = table.K;
    c.nr = table.nr;
    c.dt = table.dt;
    c.X = X.data();
    c.R = kin.R;
    c.t = kin.t;
    c.a = kin.a;
    c.v = kin.v;
    c.FD = dyn.FD;
    c.D = dyn.D;
    c.coord_link = coord_link.data();
    c.parent = parent.data();
    c.mass = mass.data();
    c.first_moment = first_moment.data();
    c.aux_i = aux_i.data();
    c.aux_d = aux_d.data();
    if (model) {
      c.model = model_view.data();
      c.contact_smoothing = contact->smoothing;
      c.contact_stiffness = contact->stiffness;
    }
    a.terms = terms.data();
    a.num_terms = T;
    a.row_term = row_term.data();
    a.tasks = tasks.data();
    a.num_tasks = static_cast<int>(table.tasks.size() / 2);
    a.m = m;
    a.scratch = table.scratch;
    a.frames = F;
    a.r = r.data();
    a.Jr = Jr.data();
    a.term_values = tv.data();
    a.offset = shifted ? offset.data() : nullptr;
    a.derivatives = derivatives;
    launch_frame_residuals(a, s);
    if (nc > 0 && per_frame) {
      const int threads = 128, total = nr * (F - 2);
      Cg.set_zero(s);
      per_frame_kernel<<<(total + threads - 1) / threads, threads, 0, s>>>(dyn.FD, owner.data(), slot.data(), n, nr,
                                                                           nc, F, Cg.data());
      TRAJOPT_CUDA_CHECK_LAUNCH();
    } else if (nc > 0) {
      const int threads = 128, total = nc * Z;
      galerkin_kernel<<<(total + threads - 1) / threads, threads, 0, s>>>(dyn.FD, spline.first(), spline.weights(),
                                                                          galerkin_lo.data(), galerkin_hi.data(), n, nr,
                                                                          Z, Cg.data());
      TRAJOPT_CUDA_CHECK_LAUNCH();
    }
    summary_kernel<<<T + 1, kSummaryThreads, 0, s>>>(tv.data(), F, T, Cg.data(), nc * Z, scalars.data());
    TRAJOPT_CUDA_CHECK_LAUNCH();
    TRAJOPT_CUDA_CHECK(cudaMemcpyAsync(host_scalars, scalars.data(), (3 + static_cast<size_t>(T)) * sizeof(double),
                                       cudaMemcpyDeviceToHost, s));
    TRAJOPT_CUDA_CHECK(cudaStreamSynchronize(s));
    f = 0.0;
    for (int t = 0; t < T; ++t) f += host_scalars[3 + t];
    c_inf = host_scalars[1];
    c_l1 = host_scalars[2];
    for (int t = 0; t < T; ++t) term_values[static_cast<size_t>(t)] = host_scalars[3 + t];
  }
};

DeviceEvaluation::DeviceEvaluation(const TrajectoryProblem& p) : impl_(std::make_unique<Impl>(p)) {}
DeviceEvaluation::~DeviceEvaluation() = default;
DeviceEvaluation::DeviceEvaluation(DeviceEvaluation&&) noexcept = default;
DeviceEvaluation& DeviceEvaluation::operator=(DeviceEvaluation&&) noexcept = default;

const double* DeviceEvaluation::spline(const double* C, void* stream) {
  impl_->spline.evaluate(C, impl_->X.data(), impl_->n, stream);
  impl_->have_X = true;
  return impl_->X.data();
}

void DeviceEvaluation::evaluate(const DeviceKinematicsView& kin, const DeviceDynamicsView& dyn, bool derivatives,
                                void* stream) {
  impl_->evaluate(kin, dyn, derivatives, static_cast<cudaStream_t>(stream));
}

double DeviceEvaluation::f() const { return impl_->f; }
double DeviceEvaluation::c_inf() const { return impl_->c_inf; }
double DeviceEvaluation::c_l1() const { return impl_->c_l1; }
const std::vector<double>& DeviceEvaluation::term_values() const { return impl_->term_values; }
const double* DeviceEvaluation::X() const { return impl_->X.data(); }
const double* DeviceEvaluation::r() const { return impl_->r.data(); }
const double* DeviceEvaluation::Jr() const { return impl_->Jr.data(); }
const double* DeviceEvaluation::Cg() const { return impl_->Cg.data(); }
int DeviceEvaluation::m() const { return impl_->m; }

}  // namespace trajopt::gpu
