#include "core/sim/simulator.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace trajopt {

namespace {

constexpr double kStandardGravity = 9.80665;  // [m/s^2], the scale when gravity is off
constexpr double kArmijo = 1e-4;              // sufficient decrease of |r|^2 per unit step

std::string describe(int frame, double time, const std::string& message) {
  std::ostringstream os;
  os << "simulation step at frame " << frame << " (t = " << time << " s): " << message;
  return os.str();
}

}  // namespace

SimulationError::SimulationError(int frame, double time, const std::string& message)
    : std::runtime_error(describe(frame, time, message)), frame_(frame), time_(time) {}

PdGains default_pd_gains(const RobotModel& model) {
  const double m = model.total_mass();
  PdGains g;
  g.kp = Eigen::VectorXd::Constant(model.num_actuated(), kDefaultKpPerKg * m);
  g.kd = Eigen::VectorXd::Constant(model.num_actuated(), kDefaultKdPerKg * m);
  return g;
}

TorqueSource TorqueSource::pd_hold(const Eigen::VectorXd& x_ref, PdGains gains) {
  TorqueSource s;
  s.mode = TorqueMode::PdHold;
  s.x_ref = x_ref;
  s.gains = std::move(gains);
  return s;
}

TorqueSource TorqueSource::from_table(TorqueTable table) {
  TorqueSource s;
  s.mode = TorqueMode::Table;
  s.table = std::move(table);
  return s;
}

TorqueSource TorqueSource::tracking(TorqueTable table, Eigen::MatrixXd X_track, PdGains gains) {
  TorqueSource s;
  s.mode = TorqueMode::Tracking;
  s.table = std::move(table);
  s.X_track = std::move(X_track);
  s.gains = std::move(gains);
  return s;
}

Simulator::Simulator(const DynamicsModel& model, TorqueSource torques, SimulatorOptions options)
    : model_(model), active_(&model_), torques_(std::move(torques)), options_(options) {
  if (model_.robot == nullptr) throw std::invalid_argument("simulator: the dynamics model has no robot");
  const RobotModel& robot = *model_.robot;
  n_ = robot.num_coords();
  nr_ = robot.num_root();
  K_ = robot.num_links();
  const int nu = n_ - nr_;
  if (model_.ancestor.size() != static_cast<size_t>(K_) * static_cast<size_t>(K_))
    throw std::invalid_argument("simulator: the dynamics model is not finalized (call DynamicsModel::finalize)");
  if (!(model_.dt > 0.0)) throw std::invalid_argument("simulator: dt must be > 0");

  const bool pd = torques_.mode == TorqueMode::PdHold || torques_.mode == TorqueMode::Tracking;
  if (torques_.mode == TorqueMode::PdHold && torques_.x_ref.size() != n_)
    throw std::invalid_argument("simulator: PD hold reference has " + std::to_string(torques_.x_ref.size()) +
                                " entries, the robot " + std::to_string(n_) + " coordinates");
  if (torques_.mode == TorqueMode::Tracking && (torques_.X_track.rows() != n_ || torques_.X_track.cols() < 2))
    throw std::invalid_argument("simulator: the tracked motion must have " + std::to_string(n_) +
                                " rows and at least 2 frames, got " + std::to_string(torques_.X_track.rows()) + " x " +
                                std::to_string(torques_.X_track.cols()));
  if (pd) {
    const PdGains def = default_pd_gains(robot);
    gains_.kp = torques_.gains.kp.size() ? torques_.gains.kp : def.kp;
    gains_.kd = torques_.gains.kd.size() ? torques_.gains.kd : def.kd;
    if (gains_.kp.size() != nu || gains_.kd.size() != nu)
      throw std::invalid_argument("simulator: PD gains need one entry per actuated joint (" + std::to_string(nu) + ")");
  }
  if (torques_.mode == TorqueMode::Table || torques_.mode == TorqueMode::Tracking) {
    const TorqueTable& t = torques_.table;
    if (t.tau.cols() != static_cast<Eigen::Index>(t.joints.size()))
      throw std::invalid_argument("simulator: torque table has " + std::to_string(t.joints.size()) + " names for " +
                                  std::to_string(t.tau.cols()) + " columns");
    std::vector<char> seen(static_cast<size_t>(n_), 0);
    for (const std::string& name : t.joints) {
      const int c = robot.find_coord(name);
      if (c < nr_) throw std::invalid_argument("simulator: torque table column '" + name + "' is not an actuated joint");
      if (seen[static_cast<size_t>(c)]) throw std::invalid_argument("simulator: torque table names '" + name + "' twice");
      seen[static_cast<size_t>(c)] = 1;
      table_coord_.push_back(c);
    }
  }

  const double g = robot.gravity.norm();
  weight_scale_ = robot.total_mass() * (g > 0.0 ? g : kStandardGravity);
  if (!(weight_scale_ > 0.0)) weight_scale_ = kStandardGravity;  // a massless model still needs a scale

  X_.setZero(n_, 3);
  kin_.resize(3, K_, n_);
  dyn_.resize(3, n_, static_cast<int>(model_.contacts.size()), true);
  r_.setZero(n_);
  dx_.setZero(n_);
  x_base_.setZero(n_);
  check_.setZero(n_);
  lu_ = Eigen::PartialPivLU<Eigen::MatrixXd>(n_);
  u_.setZero(nu);
  du_.setZero(nu);
  J_.setZero(n_, n_);
}

void Simulator::load_window_column(int c, const Eigen::VectorXd& x) {
  X_.col(c) = x;
  const auto kc = static_cast<size_t>(c) * static_cast<size_t>(K_);
  const auto nc = static_cast<size_t>(c) * static_cast<size_t>(n_);
  forward_kinematics_frame(*model_.robot, X_.col(c), &kin_.R[kc], &kin_.t[kc], &kin_.a[nc], &kin_.v[nc]);
}

void Simulator::shift_window() {
  X_.col(0) = X_.col(1);
  X_.col(1) = X_.col(2);
  const auto K = static_cast<std::ptrdiff_t>(K_), n = static_cast<std::ptrdiff_t>(n_);
  std::copy(kin_.R.begin() + K, kin_.R.end(), kin_.R.begin());
  std::copy(kin_.t.begin() + K, kin_.t.end(), kin_.t.begin());
  std::copy(kin_.a.begin() + n, kin_.a.end(), kin_.a.begin());
  std::copy(kin_.v.begin() + n, kin_.v.end(), kin_.v.begin());
}

void Simulator::fill_feed_forward(int i, Eigen::Ref<Eigen::VectorXd> u) const {
  u.setZero();
  const Eigen::MatrixXd& tau = torques_.table.tau;
  if ((torques_.mode != TorqueMode::Table && torques_.mode != TorqueMode::Tracking) || tau.rows() == 0) return;
  const Eigen::Index row = std::min<Eigen::Index>(i, tau.rows() - 1);
  for (size_t c = 0; c < table_coord_.size(); ++c) u(table_coord_[c] - nr_) = tau(row, static_cast<Eigen::Index>(c));
}

Eigen::VectorXd Simulator::feed_forward(int i) const {
  Eigen::VectorXd u(n_ - nr_);
  fill_feed_forward(i, u);
  return u;
}

void Simulator::add_pd_feedback(const Eigen::Ref<const Eigen::VectorXd>& ref, const Eigen::Ref<const Eigen::VectorXd>& ref_prev) {
  const double dt = model_.dt;
  for (int j = 0; j < n_ - nr_; ++j) {
    const double q = X_(nr_ + j, 2), qp = X_(nr_ + j, 1);
    const double qr = ref(nr_ + j), qrp = ref_prev(nr_ + j);
    u_(j) += gains_.kp(j) * (qr - q) - gains_.kd(j) * ((q - qp) - (qr - qrp)) / dt;
    du_(j) = -(gains_.kp(j) + gains_.kd(j) / dt);
  }
}

double Simulator::residual_at(int i, bool derivatives) {
  const auto k2 = 2 * static_cast<size_t>(K_), n2 = 2 * static_cast<size_t>(n_);
  forward_kinematics_frame(*model_.robot, X_.col(2), &kin_.R[k2], &kin_.t[k2], &kin_.a[n2], &kin_.v[n2]);
  dynamics_frame(*active_, X_, kin_, 2, dyn_, derivatives);

  // Torques u_i and their (diagonal) derivative du/dq_i.
  u_.setZero();
  du_.setZero();
  switch (torques_.mode) {
    case TorqueMode::Zero:
      break;
    case TorqueMode::PdHold:  // tracking a motion at rest at the reference pose
      add_pd_feedback(torques_.x_ref, torques_.x_ref);
      break;
    case TorqueMode::Table:
      fill_feed_forward(i, u_);
      break;
    case TorqueMode::Tracking: {
      fill_feed_forward(i, u_);
      const Eigen::MatrixXd& R = torques_.X_track;
      const Eigen::Index last = R.cols() - 1;  // at rest at its last frame beyond it
      add_pd_feedback(R.col(std::min<Eigen::Index>(i, last)), R.col(std::min<Eigen::Index>(i - 1, last)));
      break;
    }
  }

  r_ = dyn_.FD.col(2);
  r_.tail(n_ - nr_) -= u_;
  if (derivatives) {
    J_ = dyn_.jac(2, 0);
    J_.diagonal().tail(n_ - nr_) -= du_;
  }
  return r_.norm();
}

bool Simulator::newton(int i, StepInfo& info, std::string& why) {
  const double tol = options_.tolerance * weight_scale_;
  double rn = residual_at(i, true);
  if (!std::isfinite(rn)) {
    why = "the residual is not finite at the initial guess";
    return false;
  }
  int iterations = 0;
  while (rn >= tol) {
    if (iterations >= options_.max_iterations) {
      std::ostringstream os;
      os << "Newton did not converge in " << options_.max_iterations << " iterations: |residual| = " << rn
         << " N (tolerance " << tol << " N = " << options_.tolerance << " x weight " << weight_scale_ << " N)";
      why = os.str();
      return false;
    }
    ++iterations;
    ++info.iterations;
    lu_.compute(J_);
    dx_.noalias() = lu_.solve(-r_);
    // Partial pivoting does not detect a (near-)singular Jacobian: check the solve, fall back.
    check_ = r_;
    check_.noalias() += J_ * dx_;
    if (!dx_.allFinite() || check_.norm() > 1e-6 * (rn + J_.norm() * dx_.norm()))
      dx_ = J_.colPivHouseholderQr().solve(-r_);
    if (!dx_.allFinite()) {
      why = "the Newton step is not finite (singular Jacobian)";
      return false;
    }
    x_base_ = X_.col(2);
    const double f0 = rn * rn;
    double alpha = 1.0;
    bool accepted = false;
    for (int b = 0; b <= options_.max_backtracks; ++b) {
      X_.col(2) = x_base_ + alpha * dx_;
      const double rt = residual_at(i, false);
      if (std::isfinite(rt) && rt * rt <= (1.0 - 2.0 * kArmijo * alpha) * f0) {
        rn = rt;
        accepted = true;
        break;
      }
      alpha *= 0.5;
      ++info.backtracks;
    }
    if (!accepted) {
      // A nearly singular J (measured on the spider's replay: condition 4e11, from a light
      // swinging leg and the stiff implicit friction coupling) makes the Newton step huge along
      // the near-null direction, where no fraction of it decreases |r|^2 within the halvings.
      // Levenberg-Marquardt steps (J^T J + lambda I) dx = -J^T r are descent directions of
      // bounded length: grow lambda until one decreases |r|^2 sufficiently.
      const Eigen::MatrixXd JtJ = J_.transpose() * J_;
      const Eigen::VectorXd g = J_.transpose() * r_;
      const double scale = JtJ.diagonal().maxCoeff();
      for (double lambda = 1e-12 * scale; lambda <= 1e4 * scale && !accepted; lambda *= 10.0) {
        Eigen::MatrixXd A = JtJ;
        A.diagonal().array() += lambda;
        dx_ = A.ldlt().solve(-g);
        X_.col(2) = x_base_ + dx_;
        const double rt = residual_at(i, false);
        if (std::isfinite(rt) && rt * rt <= f0 + 2.0 * kArmijo * g.dot(dx_)) {
          rn = rt;
          accepted = true;
        }
        ++info.backtracks;
      }
    }
    if (!accepted) {
      // Neither the Newton step nor a damped one decreases |r|^2: a local minimum of |r|^2
      // that is not a solution (J^T r = 0 with r != 0).
      X_.col(2) = x_base_;
      std::ostringstream os;
      os << "the line search found no decrease of |residual| = " << rn << " N along the Newton step (after "
         << options_.max_backtracks << " halvings): a local minimum of |residual| that is not a solution";
      why = os.str();
      return false;
    }
    if (rn >= tol) rn = residual_at(i, true);  // derivatives for the next iteration
  }
  info.residual = rn / weight_scale_;
  return true;
}

Simulator::StepInfo Simulator::solve_current(int i) {
  const double time = i * model_.dt;
  StepInfo info;
  std::string why;
  // 1. Constant-velocity extrapolation: exact for free flight without gravity, O(dt^2) off otherwise.
  X_.col(2) = 2.0 * X_.col(1) - X_.col(0);
  if (newton(i, info, why)) return info;
  const std::string first = why;

  // 2. The previous frame (zero velocity) as the start: a different basin.
  info.rescue = 1;
  X_.col(2) = X_.col(1);
  if (newton(i, info, why)) return info;

  // 3. Continuation on the contact smoothing: the step with eps and the friction smoothing eta
  // multiplied by 4^s, s = S..1, each stage started from the last, then the task's own model (as
  // the optimizer's continuation scales both). A large eps makes the normal force smooth over a
  // longer distance and a large eta the friction over a wider speed range, where Newton
  // converges from further away; the final stage solves the true residual, so the frame is as
  // consistent as any other.
  info.rescue = 2;
  if (!homotopy_) homotopy_ = std::make_unique<DynamicsModel>(model_);
  for (int stages : {2, 4}) {
    X_.col(2) = 2.0 * X_.col(1) - X_.col(0);
    bool ok = true;
    for (int s = stages; s >= 1 && ok; --s) {
      const double f = std::pow(4.0, s);
      homotopy_->contact = model_.contact;
      homotopy_->contact.smoothing *= f;
      homotopy_->contact.friction_smoothing *= f;
      active_ = homotopy_.get();
      ok = newton(i, info, why);
    }
    active_ = &model_;
    if (ok && newton(i, info, why)) return info;
  }
  // 4. Continuation on the friction coefficient, 0 to mu: without friction (and without normal
  // damping) the step is a stationary point of a smooth incremental potential, the problem
  // Newton solves best; the non-symmetric friction coupling is then switched on gradually.
  info.rescue = 3;
  for (int stages : {4, 16}) {
    X_.col(2) = 2.0 * X_.col(1) - X_.col(0);
    bool ok = true;
    for (int s = 0; s < stages && ok; ++s) {
      homotopy_->contact = model_.contact;
      homotopy_->contact.friction *= static_cast<double>(s) / stages;
      active_ = homotopy_.get();
      ok = newton(i, info, why);
    }
    active_ = &model_;
    if (ok && newton(i, info, why)) return info;
  }
  throw SimulationError(i, time,
                        first + "; restarting from the previous frame and continuation on the contact smoothing and on "
                                "the friction did not help either (last: " + why + "); a smaller horizon.dt usually helps");
}

Eigen::VectorXd Simulator::step(int i, const Eigen::VectorXd& x_prev, const Eigen::VectorXd& x_prev2, int* iterations) {
  if (x_prev.size() != n_ || x_prev2.size() != n_) throw std::invalid_argument("simulator: configuration size mismatch");
  load_window_column(0, x_prev2);
  load_window_column(1, x_prev);
  const StepInfo info = solve_current(i);
  if (iterations) *iterations = info.iterations;
  return X_.col(2);
}

Simulation Simulator::run(const Eigen::VectorXd& x0, const Eigen::VectorXd& x1, int num_frames) {
  const auto start = std::chrono::steady_clock::now();
  if (x0.size() != n_ || x1.size() != n_) throw std::invalid_argument("simulator: start configuration size mismatch");
  if (num_frames < 2) throw std::invalid_argument("simulator: at least 2 frames are needed");
  Simulation sim;
  SimulationStats& st = sim.stats;
  st.weight_scale = weight_scale_;
  st.iterations.assign(static_cast<size_t>(num_frames), 0);
  st.residual.assign(static_cast<size_t>(num_frames), 0.0);
  Eigen::MatrixXd X(n_, num_frames);
  X.col(0) = x0;
  X.col(1) = x1;
  load_window_column(0, x0);
  load_window_column(1, x1);
  for (int i = 2; i < num_frames; ++i) {
    const StepInfo info = solve_current(i);
    X.col(i) = X_.col(2);
    st.iterations[static_cast<size_t>(i)] = info.iterations;
    st.residual[static_cast<size_t>(i)] = info.residual;
    st.total_iterations += info.iterations;
    st.max_iterations = std::max(st.max_iterations, info.iterations);
    st.backtracks += info.backtracks;
    st.max_residual = std::max(st.max_residual, info.residual);
    if (info.rescue) st.rescued.push_back(i);
    ++st.frames;
    shift_window();
  }
  sim.trajectory = make_trajectory(model_, X, options_.threads);
  st.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return sim;
}

Simulation simulate(const DynamicsModel& model, const Eigen::VectorXd& x0, const Eigen::VectorXd& x1, int num_frames,
                    const TorqueSource& torques, const SimulatorOptions& options) {
  Simulator sim(model, torques, options);
  return sim.run(x0, x1, num_frames);
}

Simulation simulate(const DynamicsModel& model, const Eigen::VectorXd& x0, int num_frames, const TorqueSource& torques,
                    const SimulatorOptions& options) {
  return simulate(model, x0, x0, num_frames, torques, options);
}

}  // namespace trajopt
