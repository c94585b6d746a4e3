// `trajopt run TASK... [--device] [--out DIR] [--set ...]`: optimizes the motion of each task on
// the chosen backend and writes trajectory.csv and result.json. Ctrl-C stops cleanly and writes
// the best iterate; a run that does not converge writes its best iterate and exits with 3.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "apps/device_choice.hpp"
#include "apps/exit_codes.hpp"
#include "apps/problem_summary.hpp"
#include "core/optim/continuation.hpp"
#include "core/optim/cpu_backend.hpp"
#include "core/optim/problem_builder.hpp"
#include "core/optim/sqp_solver.hpp"
#include "core/trajectory/trajectory.hpp"
#include "io/input_error.hpp"
#include "io/render/render_after_run.hpp"
#include "io/result_reader.hpp"
#include "io/result_writer.hpp"
#include "io/task_setup.hpp"

namespace trajopt::app {

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_sigint(int) { g_stop.store(true); }

nlohmann::json history_json(const SqpResult& r) {
  nlohmann::json h = nlohmann::json::array();
  for (const IterationRecord& it : r.history)
    h.push_back({{"iteration", it.iteration}, {"objective", 2.0 * it.f}, {"constraint_inf", it.c_inf},
                 {"merit", it.merit}, {"step_inf", it.step_inf}, {"alpha", it.alpha}, {"damping", it.damping},
                 {"stationarity", it.stationarity}, {"ratio", it.ratio}, {"seconds", it.seconds}});
  return h;
}

int run_one(const std::string& path, const std::vector<std::string>& overrides, const std::vector<std::string>& package_path,
            const std::string& device_opt, const std::string& out_opt) {
  TaskSetup setup = load_task_setup(path, overrides, package_path);
  std::cout << problem_summary(setup) << "\n";
  const Device device = resolve_device(device_opt.empty() ? setup.task.solver.device : parse_device(device_opt));
  (void)device;  // only the CPU backend exists in this build path (see resolve_device)

  ProblemInputs in;
  in.task = &setup.task;
  in.dynamics = setup.dynamics_model();
  in.x_initial = setup.x_initial;
  in.x_final = setup.x_final;
  if (!setup.task.solver.warm_start.empty())
    in.warm_start_frames = read_result_configurations(setup.task.solver.warm_start, setup.model).X;
  TrajectoryProblem problem = build_problem(in);
  CpuBackend backend(problem);

  SqpOptions so;
  so.max_iterations = setup.task.solver.max_iterations;
  so.tol_constraint = setup.task.solver.tol_constraint;
  so.tol_stationarity = setup.task.solver.tol_stationarity;
  so.tol_relative_decrease = setup.task.solver.tol_relative_decrease;
  so.initial_damping = setup.task.solver.initial_damping;
  so.body_weight = problem.body_weight();

  const bool tty = isatty(STDERR_FILENO) != 0 && spdlog::get_level() <= spdlog::level::info;
  SqpCallbacks cb;
  cb.stop = &g_stop;
  cb.on_iteration = [&](const IterationRecord& it) {
    if (tty) std::cerr << "\r\033[K";
    spdlog::info("iter {:4d}  objective {:.6e}  |C| {:.3e} ({:.2e} mg)  step {:.2e}  alpha {:.3f}  damping {:.1e}  ratio {:+.2f}  {:.2f} s",
                 it.iteration, 2.0 * it.f, it.c_inf, it.c_inf / so.body_weight, it.step_inf, it.alpha, it.damping,
                 it.ratio, it.seconds);
    if (tty) {
      const int width = 30, done = width * it.iteration / std::max(1, so.max_iterations);
      std::cerr << "[" << std::string(static_cast<size_t>(done), '#') << std::string(static_cast<size_t>(width - done), ' ')
                << "] " << it.iteration << "/" << so.max_iterations << std::flush;
    }
  };
  g_stop.store(false);
  auto previous = std::signal(SIGINT, on_sigint);
  spdlog::info("solving '{}' on the {} backend ({} threads)", setup.task.name, backend.name(),
               setup.task.solver.threads > 0 ? std::to_string(setup.task.solver.threads) : std::string("all"));
  ContinuationOptions co;
  co.stages = setup.task.solver.continuation_stages;
  co.factor = setup.task.solver.continuation_factor;
  const ContinuationResult cr = solve_with_continuation(problem, backend, so, co, cb, [&](int s, const ContactParams& cp) {
    spdlog::info("stage {}/{}: contact smoothing {:.2g} m, friction smoothing {:.2g} m/s", s + 1, co.stages, cp.smoothing,
                 cp.friction_smoothing);
  });
  SqpResult res = cr.final;
  res.iterations = cr.total_iterations;
  res.seconds = cr.seconds;
  res.history.clear();  // the whole convergence history, stage after stage
  for (const SqpResult& st : cr.stages) res.history.insert(res.history.end(), st.history.begin(), st.history.end());
  std::signal(SIGINT, previous);
  if (tty) std::cerr << "\r\033[K";

  const Trajectory traj = make_trajectory(problem.dynamics, problem.spline.evaluate(backend.iterate()), problem.threads);
  const BackendTimings tm = backend.timings();
  nlohmann::json info{{"backend", backend.name()},
                      {"status", to_string(res.status)},
                      {"message", res.message},
                      {"iterations", res.iterations},
                      {"objective", 2.0 * res.f},
                      {"constraint_inf", res.c_inf},
                      {"constraint_inf_relative", res.c_inf / so.body_weight},
                      {"seconds", res.seconds},
                      {"timings", {{"evaluate", tm.evaluate}, {"assemble", tm.assemble}, {"solve", tm.solve}, {"line_search", tm.line_search}}},
                      {"control_points", problem.num_control_points()},
                      {"history", history_json(res)}};
  for (const auto& [name, value] : backend.term_values()) info["terms"][name] = 2.0 * value;
  const std::string dir = out_opt.empty() ? setup.task.output.directory : out_opt;
  write_result(dir, setup, traj, info, setup.task.output.csv, setup.task.output.json);
  render::render_after_run(setup, traj, dir);  // when output.render.enabled: frames into <dir>/frames
  const double dx = traj.X.rows() >= 3 && setup.model.num_root() ? traj.X(0, traj.num_frames() - 1) - traj.X(0, 0) : 0.0;
  spdlog::info("{}: {} after {} iterations in {:.1f} s: {}; objective {:.4e}, |C| {:.2e} of the body weight, root moved {:.3f} m; wrote {}",
               setup.task.name, to_string(res.status), res.iterations, res.seconds, res.message, 2.0 * res.f,
               res.c_inf / so.body_weight, dx, dir);
  switch (res.status) {
    case SqpStatus::Converged: return exit_code::kSuccess;
    case SqpStatus::Interrupted: return exit_code::kInterrupted;
    default: return exit_code::kNotConverged;
  }
}

}  // namespace

Runner add_run(CLI::App& app) {
  struct Options {
    std::vector<std::string> tasks;
    std::vector<std::string> overrides, package_path;
    std::string device, out;
  };
  auto opt = std::make_shared<Options>();
  app.add_option("tasks", opt->tasks, "Task files (.yaml) or folders of them")->required();
  app.add_option("--set", opt->overrides, "Override a task key: key.path=value (repeatable)");
  app.add_option("--package-path", opt->package_path, "Folders holding ROS packages for package:// URIs");
  app.add_option("--device", opt->device, "cpu, cuda or auto (default: the task's solver.device)")
      ->check(CLI::IsMember({"cpu", "cuda", "auto"}));
  app.add_option("--out", opt->out, "Output directory (overrides output.directory; one task only)");
  return [opt]() {
    std::vector<std::string> files;
    for (const std::string& t : opt->tasks) {
      if (std::filesystem::is_directory(t)) {
        std::vector<std::string> in_dir;
        for (const auto& e : std::filesystem::directory_iterator(t))
          if (e.path().extension() == ".yaml" || e.path().extension() == ".yml") in_dir.push_back(e.path().string());
        std::sort(in_dir.begin(), in_dir.end());
        files.insert(files.end(), in_dir.begin(), in_dir.end());
      } else {
        files.push_back(t);
      }
    }
    if (!opt->out.empty() && files.size() > 1)
      throw InputError("--out", "", "--out names one directory; with several tasks use each task's output.directory");
    int worst = exit_code::kSuccess;
    for (const std::string& f : files) {
      const int rc = run_one(f, opt->overrides, opt->package_path, opt->device, opt->out);
      if (rc == exit_code::kInterrupted) return rc;
      worst = std::max(worst, rc);
    }
    return worst;
  };
}

}  // namespace trajopt::app
