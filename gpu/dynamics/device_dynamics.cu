// DeviceDynamics (device_dynamics.hpp): owns the device model and the output buffers, and runs
// launch_forward_kinematics then launch_dynamics on the caller's stream.
//
// Reads: DynamicsModel (once), X. Writes: its buffers R, t, a, v, FD, D, force, penetration, position.
#include <stdexcept>

#include "gpu/dynamics/device_dynamics.hpp"
#include "gpu/dynamics/dynamics_residual.cuh"
#include "gpu/kinematics/forward_kinematics.cuh"
#include "gpu/model/device_model.hpp"
#include "gpu/util/device_buffer.hpp"

namespace trajopt::gpu {

namespace {

const DynamicsModel& check_supported(const DynamicsModel& model) {
  if (!model.robot) throw std::invalid_argument("DeviceDynamics: DynamicsModel::robot is null");
  return model;
}

}  // namespace

struct DeviceDynamics::Impl {
  DeviceModel model;
  int frames = 0;
  DeviceBuffer<double> R, t, a, v, FD, D, force, penetration, position;
  DeviceBuffer<double> psi;  // self-collision cross maps, scratch [f][e][36]

  explicit Impl(const DynamicsModel& m) : model(check_supported(m)) { prepare_dynamics_kernel(model.view()); }

  void resize(int F, bool derivatives) {
    const DeviceModelView& m = model.view();
    const auto Fs = static_cast<size_t>(F), K = static_cast<size_t>(m.K), n = static_cast<size_t>(m.n),
               C = static_cast<size_t>(m.C);
    R.resize(Fs * K * 9);
    t.resize(Fs * K * 3);
    a.resize(Fs * n * 3);
    v.resize(Fs * n * 3);
    FD.resize(Fs * n);
    if (derivatives) D.resize(Fs * 3 * n * n);
    if (derivatives && m.self_enabled) psi.resize(Fs * static_cast<size_t>(m.num_link_pairs) * 36);
    force.resize(Fs * C * 3);
    penetration.resize(Fs * C);
    position.resize(Fs * C * 3);
    frames = F;
  }
};

DeviceDynamics::DeviceDynamics(const DynamicsModel& model) : impl_(std::make_unique<Impl>(model)) {}
DeviceDynamics::~DeviceDynamics() = default;
DeviceDynamics::DeviceDynamics(DeviceDynamics&&) noexcept = default;
DeviceDynamics& DeviceDynamics::operator=(DeviceDynamics&&) noexcept = default;

void DeviceDynamics::set_contact_params(const ContactParams& p) { impl_->model.set_contact_params(p); }

void DeviceDynamics::evaluate(const double* X, int frames, bool derivatives, void* stream) {
  if (frames < 0) throw std::invalid_argument("DeviceDynamics::evaluate: negative frame count");
  Impl& s = *impl_;
  s.resize(frames, derivatives);
  if (frames == 0) return;
  const auto st = static_cast<cudaStream_t>(stream);
  const DeviceModelView& m = s.model.view();
  launch_forward_kinematics(m, X, frames, s.R.data(), s.t.data(), s.a.data(), s.v.data(), st);
  launch_dynamics(m, X, frames, s.R.data(), s.t.data(), s.a.data(), s.v.data(), derivatives, s.FD.data(),
                  derivatives ? s.D.data() : nullptr, s.force.data(), s.penetration.data(), s.position.data(),
                  s.psi.data(), st);
}

const double* DeviceDynamics::R() const { return impl_->R.data(); }
const double* DeviceDynamics::t() const { return impl_->t.data(); }
const double* DeviceDynamics::a() const { return impl_->a.data(); }
const double* DeviceDynamics::v() const { return impl_->v.data(); }
const double* DeviceDynamics::FD() const { return impl_->FD.data(); }
const double* DeviceDynamics::D() const { return impl_->D.data(); }
const double* DeviceDynamics::force() const { return impl_->force.data(); }
const double* DeviceDynamics::penetration() const { return impl_->penetration.data(); }
const double* DeviceDynamics::position() const { return impl_->position.data(); }
int DeviceDynamics::n() const { return impl_->model.view().n; }
int DeviceDynamics::links() const { return impl_->model.view().K; }
int DeviceDynamics::contacts() const { return impl_->model.view().C; }
int DeviceDynamics::frames() const { return impl_->frames; }

}  // namespace trajopt::gpu
