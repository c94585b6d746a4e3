// `trajopt simulate TASK [--torques FILE.csv [--track] | --hold] [--start RESULT.json] [--one-step]
// [--duration S] [--out DIR] [--set k=v]...`: runs the task's robot forward through the discrete
// dynamics (core/sim/simulator.hpp) from its initial pose at rest (or a result's first two
// frames), with zero torques, a PD hold of the initial pose, a torque table, or a torque table
// with PD tracking of the --start result's motion, and writes trajectory.csv / result.json like
// `run` does. --one-step instead checks every frame of the --start result by
// one step from its own two previous frames (core/sim/one_step_check.hpp) and writes one_step.csv.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "apps/exit_codes.hpp"
#include "core/sim/one_step_check.hpp"
#include "core/sim/simulator.hpp"
#include "io/input_error.hpp"
#include "io/result_reader.hpp"
#include "io/result_writer.hpp"
#include "io/task_setup.hpp"

namespace trajopt::app {

namespace {

nlohmann::json vec(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

// How hard a tracking replay had to correct: the feedback torque (the simulated joint torque less
// the table's feed-forward) over frames 2.., and the root's distance from the reference.
struct TrackingSummary {
  double peak_feedback = 0.0;      // [N m or N]
  std::string peak_joint;
  double rms_ratio = 0.0;          // RMS feedback / RMS feed-forward [-]
  double max_root_distance = 0.0;  // [m], over the reference's frames
};

TrackingSummary summarize_tracking(const Trajectory& tr, const Simulator& sim, const Eigen::MatrixXd& X_track,
                                   const RobotModel& model) {
  TrackingSummary t;
  const int nr = model.num_root(), nu = model.num_actuated();
  double fb2 = 0.0, ff2 = 0.0;
  for (int i = 2; i < tr.num_frames(); ++i) {
    const Eigen::VectorXd u_ff = sim.feed_forward(i);
    for (int j = 0; j < nu; ++j) {
      const double ff = u_ff(j);
      const double fb = tr.U(j, i) - ff;
      fb2 += fb * fb;
      ff2 += ff * ff;
      if (std::abs(fb) > t.peak_feedback) {
        t.peak_feedback = std::abs(fb);
        t.peak_joint = model.coord_names[static_cast<size_t>(nr + j)];
      }
    }
    if (nr >= 3 && i < X_track.cols())
      t.max_root_distance = std::max(t.max_root_distance, (tr.X.col(i).head<3>() - X_track.col(i).head<3>()).norm());
  }
  t.rms_ratio = ff2 > 0.0 ? std::sqrt(fb2 / ff2) : 0.0;
  return t;
}

// A step that reproduces its frame to rounding lands within these of it; anything further found
// another solution of the step equations (or none).
constexpr double kSameRoot = 1e-6;  // [m] root distance, [rad] joint difference

int run_one_step(Simulator& simulator, const Eigen::MatrixXd& X, const RobotModel& model, double dt,
                 const std::string& out, const std::string& name) {
  const std::vector<OneStepError> errors = one_step_errors(simulator, X, model.num_root());
  std::string csv = "frame,time,root_distance,joint_error,joint,newton_iterations,solved\n";
  std::vector<std::string> departures;
  int failed = 0;
  for (const OneStepError& e : errors) {
    const std::string joint = e.joint >= 0 ? model.coord_names[static_cast<size_t>(e.joint)] : "";
    csv += fmt::format("{},{:.6f},{:.9g},{:.9g},{},{},{}\n", e.frame, e.frame * dt, e.root_distance, e.joint_error,
                       joint, e.iterations, e.solved ? 1 : 0);
    if (!e.solved) {
      ++failed;
      departures.push_back(fmt::format("{} (t = {:.2f} s): no solution found", e.frame, e.frame * dt));
    } else if (e.root_distance > kSameRoot || e.joint_error > kSameRoot) {
      departures.push_back(fmt::format("{} (t = {:.2f} s): root {:.2g} m, {} {:.2g}", e.frame, e.frame * dt,
                                       e.root_distance, joint, e.joint_error));
    }
  }
  std::filesystem::create_directories(out);
  write_file_atomically((std::filesystem::path(out) / "one_step.csv").string(), csv);
  spdlog::info("{}: one step from the result's own two previous frames reproduces {} of {} frames within {:g} m / "
               "{:g} rad; wrote {}/one_step.csv",
               name, errors.size() - departures.size(), errors.size(), kSameRoot, kSameRoot, out);
  const size_t shown = std::min<size_t>(departures.size(), 8);
  for (size_t k = 0; k < shown; ++k) spdlog::info("  lands elsewhere at frame {}", departures[k]);
  if (departures.size() > shown) spdlog::info("  ... and {} more frames", departures.size() - shown);
  if (failed > 0) spdlog::warn("{}: {} frames had no solution from the result's own history", name, failed);
  return exit_code::kSuccess;
}

}  // namespace

Runner add_simulate(CLI::App& app) {
  struct Options {
    std::string task, torques, start, out;
    bool hold = false, one_step = false, track = false;
    double duration = 0.0, kp = -1.0, kd = -1.0;
    std::vector<std::string> overrides, package_path;
  };
  auto opt = std::make_shared<Options>();
  app.add_option("task", opt->task, "Task file (.yaml)")->required();
  CLI::Option* torques = app.add_option(
      "--torques", opt->torques,
      "CSV of joint torques [N m]: columns named by joint (or tau_<joint>), optional time [s]; a trajopt "
      "trajectory.csv works as it is");
  CLI::Option* hold = app.add_flag("--hold", opt->hold, "Hold the initial pose with PD joint torques");
  torques->excludes(hold);
  app.add_option("--start", opt->start,
                 "Start from this result.json's first two frames (its start pose and velocity) instead of the "
                 "task's initial pose at rest: replaying a result's torques needs its own start")
      ->check(CLI::ExistingFile);
  app.add_flag("--track", opt->track,
               "With --torques and --start: add PD feedback (--kp, --kd) towards the --start result's joint motion, "
               "a replay that corrects its drift; logs how large the feedback gets against the feed-forward");
  app.add_flag("--one-step", opt->one_step,
               "Check the --start result frame by frame: one step from its own two previous frames with the "
               "--torques, compared with its next frame; writes one_step.csv instead of a trajectory");
  app.add_option("--kp", opt->kp,
                 "PD stiffness of --hold or --track [N m/rad] for every joint (default 10 x total mass)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--kd", opt->kd,
                 "PD damping of --hold or --track [N m s/rad] for every joint (default 0.5 x total mass)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--duration", opt->duration, "Simulated time [s] (default the task's horizon.duration)")
      ->check(CLI::PositiveNumber);
  app.add_option("--out", opt->out, "Output directory (overrides output.directory)");
  app.add_option("--set", opt->overrides, "Override a task key: key.path=value (repeatable)");
  app.add_option("--package-path", opt->package_path, "Folders holding ROS packages for package:// URIs");

  return [opt]() {
    const TaskSetup setup = load_task_setup(opt->task, opt->overrides, opt->package_path);
    const DynamicsModel dm = setup.dynamics_model();
    const RobotModel& model = setup.model;
    const double dt = dm.dt;
    const double duration = opt->duration > 0.0 ? opt->duration : setup.task.horizon.duration;
    const double steps = duration / dt;
    if (std::abs(steps - std::round(steps)) > 1e-6 * std::max(1.0, steps) || std::round(steps) < 2.0 ||
        steps > 1e6)
      throw InputError("--duration", "",
                       fmt::format("{} s must be a whole number, at least 2 and at most 1e6, of time steps dt = {} s",
                                   duration, dt));
    const int frames = static_cast<int>(std::llround(steps)) + 1;

    // The optimizer's first frames are not the task's pose at rest: continuation lifts the start to
    // contact equilibrium, and frame 1 already carries the spline's start acceleration.
    Eigen::VectorXd x0 = setup.x_initial, x1 = setup.x_initial;
    const std::string& start_file = opt->start;
    if (opt->one_step && (start_file.empty() || opt->torques.empty()))
      throw InputError("--one-step", "", "needs the result to check (--start RESULT.json) and its torques (--torques)");
    if (opt->track && (start_file.empty() || opt->torques.empty()))
      throw InputError("--track", "", "needs the result to track (--start RESULT.json) and its torques (--torques)");
    if (opt->track && opt->one_step) throw InputError("--track", "", "--track and --one-step exclude each other");
    ResultConfigurations ref;
    if (!start_file.empty()) {
      ref = read_result_configurations(start_file, model);
      if (ref.X.cols() < 2) throw InputError(start_file, "", "the result holds fewer than two frames to start from");
      if (std::abs(ref.dt - dt) > 1e-9 * dt)
        throw InputError(start_file, "dt",
                         fmt::format("the result has dt = {} s, the task {} s: its start velocity would be wrong", ref.dt,
                                     dt));
      x0 = ref.X.col(0);
      x1 = ref.X.col(1);
    }

    TorqueSource source;
    std::string mode = "zero";
    PdGains gains = default_pd_gains(model);
    if (opt->kp >= 0.0) gains.kp.setConstant(opt->kp);
    if (opt->kd >= 0.0) gains.kd.setConstant(opt->kd);
    if (opt->hold) {
      source = TorqueSource::pd_hold(setup.x_initial, gains);
      mode = "pd_hold";
    } else if (opt->track) {
      source = TorqueSource::tracking(read_torque_table(opt->torques, model, dt), ref.X, gains);
      mode = "tracking";
    } else if (!opt->torques.empty()) {
      source = TorqueSource::from_table(read_torque_table(opt->torques, model, dt));
      mode = "table";
    }
    if (!opt->hold && !opt->track && (opt->kp >= 0.0 || opt->kd >= 0.0))
      throw InputError("--kp/--kd", "", "the PD gains apply only with --hold or --track");

    SimulatorOptions so;
    so.threads = setup.task.solver.threads;
    Simulator simulator(dm, source, so);
    if (opt->one_step) {
      const std::string out = opt->out.empty() ? setup.task.output.directory : opt->out;
      return run_one_step(simulator, ref.X.leftCols(std::min<Eigen::Index>(frames, ref.X.cols())), model, dt, out,
                          setup.task.name);
    }
    Simulation sim;
    try {
      sim = simulator.run(x0, x1, frames);
    } catch (const SimulationError& e) {
      spdlog::error("{}: {}", opt->task, e.what());
      return exit_code::kInternalError;
    }
    const Trajectory& tr = sim.trajectory;
    const SimulationStats& st = sim.stats;

    nlohmann::json torques_info = {{"mode", mode}};
    if (mode == "pd_hold" || mode == "tracking") {
      torques_info["kp"] = vec(simulator.gains().kp);
      torques_info["kd"] = vec(simulator.gains().kd);
      torques_info["reference"] = mode == "pd_hold" ? "initial pose" : start_file;
    }
    std::string tracking_line;
    if (mode == "tracking") {
      const TrackingSummary t = summarize_tracking(tr, simulator, ref.X, model);
      torques_info["feedback"] = {{"peak", t.peak_feedback},
                                  {"peak_joint", t.peak_joint},
                                  {"rms_feedback_over_rms_feedforward", t.rms_ratio},
                                  {"max_root_distance", t.max_root_distance}};
      tracking_line = fmt::format("; tracking: root within {:.1f} mm of the reference, feedback peak {:.3g} ({}), "
                                  "RMS feedback / RMS feed-forward {:.3f}",
                                  1e3 * t.max_root_distance, t.peak_feedback, t.peak_joint, t.rms_ratio);
    }
    if (mode == "table" || mode == "tracking") {
      torques_info["file"] = opt->torques;
      torques_info["joints"] = source.table.joints;
      torques_info["rows"] = source.table.tau.rows();
    }
    const nlohmann::json info = {
        {"method", "simulate"},
        {"integrator", "implicit discrete dynamics FD_i(x_i; x_{i-1}, x_{i-2}) = [0; u_i] (method.md section 2), "
                       "Newton with backtracking line search"},
        {"duration", duration},
        {"dt", dt},
        {"frames", frames},
        {"torques", torques_info},
        {"start", start_file.empty() ? std::string("task initial pose at rest") : start_file},
        {"tolerance", so.tolerance},
        {"max_iterations", so.max_iterations},
        {"newton",
         {{"total_iterations", st.total_iterations},
          {"mean_iterations", st.frames ? static_cast<double>(st.total_iterations) / st.frames : 0.0},
          {"max_iterations", st.max_iterations},
          {"backtracks", st.backtracks},
          {"max_residual", st.max_residual},
          {"weight_scale", st.weight_scale},
          {"rescued_frames", st.rescued}}},
        {"history", {{"iterations", st.iterations}, {"residual", st.residual}}},
        {"wall_time", st.wall_time},
    };
    const std::string out = opt->out.empty() ? setup.task.output.directory : opt->out;
    write_result(out, setup, tr, info, setup.task.output.csv, setup.task.output.json);

    double max_pen = 0.0;
    for (double p : tr.penetration) max_pen = std::max(max_pen, p);
    const int last = tr.num_frames() - 1;
    const std::string height = model.base == BaseType::Floating
                                   ? fmt::format("final root height {:.4f} m", tr.X(2, last))
                                   : fmt::format("final COM height {:.4f} m", tr.com(2, last));
    if (!st.rescued.empty())
      spdlog::debug("{} frames needed a Newton fallback (restart, or continuation on the contact smoothing or the friction), the first {}",
                    st.rescued.size(), st.rescued.front());
    spdlog::info("{}: simulated {} frames ({} s, dt {} s, torques {}) in {:.3f} s ({} Newton iterations): max "
                 "penetration {:.2f} mm, {}{}; wrote {}",
                 setup.task.name, frames, duration, dt, mode, st.wall_time, st.total_iterations, 1e3 * max_pen, height,
                 tracking_line, out);
    return exit_code::kSuccess;
  };
}

}  // namespace trajopt::app
