#pragma once
// Forward simulation with the optimizer's own discrete dynamics (method.md section 2): given
// x_{i-1} and x_{i-2}, solve
//     FD_i(x_i; x_{i-1}, x_{i-2}) = [0 ; u_i]
// for x_i by Newton's method on the exact Jacobian D_{i,0} (core/dynamics/dynamics_residual.hpp),
// globalized by a backtracking (Armijo) line search on |residual|^2, with Levenberg-Marquardt
// steps where the Jacobian is so ill-conditioned that no fraction of the Newton step helps; a
// frame where that stalls (implicit friction can leave a local minimum of |residual|^2 that is no
// solution) is retried from x_{i-1}, then by continuation on the contact and friction smoothing
// and on the friction coefficient,
// always ending on the task's own residual, and only then reported as an error. The residual is
// the very one the optimizer constrains, so a simulated motion is dynamically consistent by
// construction and re-simulating it with its own torques reproduces it.
//
// Properties of the scheme worth knowing when reading results: the forces (gravity, contact,
// joint-limit penalty, PD hold) are evaluated at x_i, i.e. implicitly, so the integrator is
// first-order and slightly dissipative (energy decays at O(dt)); linear momentum is conserved
// exactly in free flight, angular momentum to O(dt). The root rotation vector is continued
// from frame to frame, not re-centred: a root that turns by nearly 2 pi about one axis (where the
// left Jacobian is singular) would stop the Newton solve.
//
// Reads: DynamicsModel (robot, contacts, terrain, dt), start frames, a torque source.
// Writes: a Trajectory (core/trajectory/trajectory.hpp) and Newton statistics. No I/O.
#include <Eigen/Core>
#include <Eigen/LU>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/dynamics/dynamics_model.hpp"
#include "core/dynamics/dynamics_residual.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "core/trajectory/trajectory.hpp"

namespace trajopt {

// Joint torques per frame and per actuated joint, by name. Row i is u_i, the torque acting
// over frame i (t = i dt), the same indexing as Trajectory::U's columns; rows 0 and 1 are not
// used (the start frames are given). Frames beyond the last row hold the last row; joints not
// named get zero torque.
struct TorqueTable {
  std::vector<std::string> joints;  // actuated coordinate names, one per column
  Eigen::MatrixXd tau;              // frames x joints [N m] (revolute) or [N] (prismatic)
};

enum class TorqueMode {
  Zero,    // passive: u = 0
  PdHold,  // u = Kp (q_ref - q_i) - Kd (q_i - q_{i-1}) / dt, evaluated implicitly at x_i
  Table,   // u_i from a TorqueTable
  // u_i from a TorqueTable plus PD feedback towards a reference motion x_ref,i (its joints):
  // u = tau_i + Kp (q_ref,i - q_i) - Kd ((q_i - q_{i-1}) - (q_ref,i - q_ref,i-1)) / dt, at x_i.
  // A replay that corrects its drift: how much feedback it needs says how far the feed-forward
  // alone is from reproducing the reference (an open-loop replay of a legged motion diverges:
  // docs/results.md). Frames beyond the reference hold its last frame at rest.
  Tracking,
};

// Per actuated joint gains in coordinate order (n_u entries each).
struct PdGains {
  Eigen::VectorXd kp;  // [N m/rad] (or N/m for prismatic joints)
  Eigen::VectorXd kd;  // [N m s/rad] (or N s/m)
};

// Default PD gains scale with the robot's total mass m [kg], the same for every joint:
// kp = 10 m [N m/rad], kd = 0.5 m [N m s/rad] (a damping time kd/kp = 0.05 s). For the 13.7 kg
// quadruped that is kp = 137, kd = 6.8, stiff enough to hold its standing height within about
// 1 cm under its own weight and damped enough to settle after a drop; the 1.85 kg spider gets
// kp = 18.5 for a static holding torque of 0.63 N m.
inline constexpr double kDefaultKpPerKg = 10.0;  // [N m/(rad kg)]
inline constexpr double kDefaultKdPerKg = 0.5;   // [N m s/(rad kg)]
PdGains default_pd_gains(const RobotModel& model);

struct TorqueSource {
  TorqueMode mode = TorqueMode::Zero;
  Eigen::VectorXd x_ref;  // PdHold: a full configuration (n); its joint entries are held
  PdGains gains;          // PdHold, Tracking: empty vectors = default_pd_gains
  TorqueTable table;      // Table, Tracking: the feed-forward
  Eigen::MatrixXd X_track;  // Tracking: the reference motion, n x F (F >= 2)

  static TorqueSource zero() { return {}; }
  static TorqueSource pd_hold(const Eigen::VectorXd& x_ref, PdGains gains = {});
  static TorqueSource from_table(TorqueTable table);
  static TorqueSource tracking(TorqueTable table, Eigen::MatrixXd X_track, PdGains gains = {});
};

struct SimulatorOptions {
  // Newton stops when |FD_i - [0; u_i]| < tolerance * weight_scale, weight_scale = m |g| [N]
  // (m times standard gravity when gravity is zero, so free flight has a scale too).
  double tolerance = 1e-9;
  int max_iterations = 50;  // Newton iterations per frame before the step is declared failed
  int max_backtracks = 40;  // step halvings per iteration in the line search
  int threads = 0;          // for the final make_trajectory (0 = all cores); stepping is serial
};

struct SimulationStats {
  int frames = 0;                 // frames solved (all but the two start frames)
  long total_iterations = 0;      // Newton iterations over all frames
  int max_iterations = 0;         // most Newton iterations of one frame
  long backtracks = 0;            // line-search halvings over all frames
  double max_residual = 0.0;      // largest final |residual| / weight_scale of any frame [-]
  double weight_scale = 0.0;      // [N]
  double wall_time = 0.0;         // [s], stepping and make_trajectory
  std::vector<int> iterations;    // per frame (0 for the start frames)
  std::vector<double> residual;   // per frame: final |residual| / weight_scale (0 for the start frames)
  std::vector<int> rescued;       // frames whose first Newton solve failed and a fallback succeeded
};

// A step that did not converge: names the frame and its time.
class SimulationError : public std::runtime_error {
 public:
  SimulationError(int frame, double time, const std::string& message);
  [[nodiscard]] int frame() const { return frame_; }
  [[nodiscard]] double time() const { return time_; }

 private:
  int frame_;
  double time_;
};

struct Simulation {
  Trajectory trajectory;
  SimulationStats stats;
};

// Steps the discrete dynamics one frame at a time, reusing its buffers (a 3-frame window of
// configurations, kinematics and dynamics). Not thread-safe; one per thread.
class Simulator {
 public:
  // The model must outlive the simulator. Throws std::invalid_argument for a torque source
  // that does not fit the model (wrong sizes, a table column that is not an actuated joint).
  Simulator(const DynamicsModel& model, TorqueSource torques, SimulatorOptions options = {});

  // Frames 0..num_frames-1 starting from x_0 and x_1; x_1 - x_0 = dt v is the start velocity
  // (x_1 = x_0: at rest). Throws SimulationError when a step fails to converge.
  Simulation run(const Eigen::VectorXd& x0, const Eigen::VectorXd& x1, int num_frames);

  // One step: x_i (returned) from x_{i-1}, x_{i-2}; i selects the torque row and names errors.
  // Returns the number of Newton iterations through `iterations` when given.
  Eigen::VectorXd step(int i, const Eigen::VectorXd& x_prev, const Eigen::VectorXd& x_prev2, int* iterations = nullptr);

  [[nodiscard]] double weight_scale() const { return weight_scale_; }
  [[nodiscard]] const PdGains& gains() const { return gains_; }
  // The torque table's torques at frame i (Table and Tracking; zero otherwise), per actuated
  // coordinate: the feed-forward u_i the simulator applies before any feedback.
  [[nodiscard]] Eigen::VectorXd feed_forward(int i) const;

 private:
  struct StepInfo {
    int iterations = 0;
    int backtracks = 0;
    double residual = 0.0;  // relative
    int rescue = 0;         // 0 first try; 1 restart from x_{i-1}; 2, 3 continuation on eps, on mu
  };
  StepInfo solve_current(int i);                   // window columns 0, 1 loaded; solves column 2
  bool newton(int i, StepInfo& info, std::string& why);  // from the current column 2
  double residual_at(int i, bool derivatives);     // kinematics + dynamics of column 2: |r|
  void fill_feed_forward(int i, Eigen::Ref<Eigen::VectorXd> u) const;  // feed_forward without allocating
  // Adds the PD feedback towards joint references (q_ref,i and q_ref,i-1, full configurations)
  // to u_, evaluated at column 2, and its derivative to du_.
  void add_pd_feedback(const Eigen::Ref<const Eigen::VectorXd>& ref, const Eigen::Ref<const Eigen::VectorXd>& ref_prev);
  void load_window_column(int c, const Eigen::VectorXd& x);
  void shift_window();

  const DynamicsModel& model_;
  const DynamicsModel* active_;                 // model_, or homotopy_ during a continuation
  std::unique_ptr<DynamicsModel> homotopy_;     // model_ with softened contact, made on first need
  TorqueSource torques_;
  SimulatorOptions options_;
  PdGains gains_;
  std::vector<int> table_coord_;  // coordinate of each table column
  double weight_scale_ = 1.0;
  int n_ = 0, nr_ = 0, K_ = 0;
  Eigen::MatrixXd X_;             // n x 3 window: x_{i-2}, x_{i-1}, x_i
  KinematicsBatch kin_;
  DynamicsBatch dyn_;
  Eigen::VectorXd r_, dx_, x_base_, check_, u_, du_;
  Eigen::MatrixXd J_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
};

// Convenience: construct a Simulator and run it. From rest when x1 is omitted (x_1 = x_0).
Simulation simulate(const DynamicsModel& model, const Eigen::VectorXd& x0, const Eigen::VectorXd& x1, int num_frames,
                    const TorqueSource& torques, const SimulatorOptions& options = {});
Simulation simulate(const DynamicsModel& model, const Eigen::VectorXd& x0, int num_frames, const TorqueSource& torques,
                    const SimulatorOptions& options = {});

}  // namespace trajopt
