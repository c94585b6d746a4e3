// `trajopt run TASK... [--device] [--jobs N] [--out DIR] [--set ...]`: optimizes the motion of
// each task on the chosen backend and writes trajectory.csv and result.json. Several tasks (or a
// folder of them) form a batch solved in one process, --jobs at a time: on the GPU each task has
// its own backend and stream, so they share the device concurrently; on the CPU the cores are
// split between them. Ctrl-C stops every task cleanly and writes its best iterate; a run that
// does not converge writes its best iterate and exits with 3 (a batch exits with its worst code).
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <limits>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "apps/backend_factory.hpp"
#include "apps/commands.hpp"
#include "apps/device_choice.hpp"
#include "apps/exit_codes.hpp"
#include "apps/problem_summary.hpp"
#include "core/optim/multiplier_update.hpp"
#include "core/optim/solve_sequence.hpp"
#include "core/optim/weight_schedule.hpp"
#include "core/trajectory/trajectory.hpp"
#include "io/input_error.hpp"
#include "io/render/render_after_run.hpp"
#include "io/report_writer.hpp"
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
                 {"stationarity", it.stationarity}, {"ratio", it.ratio}, {"seconds", it.seconds},
                 {"corrected", it.corrected},
                 {"merit_decrease", {{"objective", {it.objective_actual, it.objective_model}},
                                     {"constraints", {it.constraints_actual, it.constraints_model}}}}});
  return h;
}

struct RunContext {
  std::vector<std::string> overrides, package_path;
  std::string device, out;
  bool batch = false;          // several tasks: log lines name their task, no progress bar
  int threads_per_task = 0;    // 0 = the task's own setting
  int seed = -1;               // --seed: perturb the initial guess with this seed (-1: the task's own)
};

// --seed's noise on the initial control points when the task names none (an explicit value, 0
// included, is kept: a seed with initial_noise 0 reproduces the unperturbed start): 1 cm on the root
// position, 0.01 rad (0.57 degrees) on its rotation and every joint. Enough to break a
// symmetric start and to tell a robust solve from a lucky one, small against a stride.
constexpr double kSeedNoise = 0.01;

std::mutex g_print;

// How the log and result.json name objective k: its type, or where the task has two objectives of
// that type, "type[k]" (k its index in the task's objectives, as `--set objectives.k=...` counts).
std::string objective_key(const Task& task, int k) {
  const std::string& type = task.objectives[static_cast<size_t>(k)].type;
  const auto same = std::count_if(task.objectives.begin(), task.objectives.end(),
                                  [&](const ObjectiveSpec& o) { return o.type == type; });
  return same > 1 ? fmt::format("{}[{}]", type, k) : type;
}

int run_one(const std::string& path, const RunContext& rc) {
  TaskSetup setup = load_task_setup(path, rc.overrides, rc.package_path);
  if (rc.threads_per_task > 0 && setup.task.solver.threads == 0) setup.task.solver.threads = rc.threads_per_task;
  if (rc.seed >= 0) {
    setup.task.solver.seed = rc.seed;
    if (!setup.task.solver.initial_noise_given) setup.task.solver.initial_noise = kSeedNoise;
  }
  {
    const std::lock_guard<std::mutex> lock(g_print);
    std::cout << problem_summary(setup) << "\n";
  }
  const Device requested = rc.device.empty() ? setup.task.solver.device : parse_device(rc.device);
  const std::string prefix = rc.batch ? setup.task.name + ": " : std::string();

  ProblemInputs in = setup.problem_inputs();
  if (!setup.task.solver.warm_start.empty())
    in.warm_start_frames = read_result_configurations(setup.task.solver.warm_start, setup.model).X;
  // Every solve's backend on the device the first one settled on (auto may fall back to the CPU).
  Device device = requested;
  std::string device_name, backend_name;
  const BackendFactory factory = [&](const TrajectoryProblem& p) {
    BackendChoice c = make_backend(device, p, setup.task.name);
    device = c.device;
    device_name = c.device_name;
    backend_name = c.backend->name();
    return std::move(c.backend);
  };

  SqpOptions so;
  so.max_iterations = setup.task.solver.max_iterations;
  so.tol_constraint = setup.task.solver.tol_constraint;
  so.tol_stationarity = setup.task.solver.tol_stationarity;
  so.tol_relative_decrease = setup.task.solver.tol_relative_decrease;
  so.initial_damping = setup.task.solver.initial_damping;
  so.second_order_correction = setup.task.solver.second_order_correction;
  const double body_weight = trajopt::body_weight(setup.model);

  const bool tty = !rc.batch && isatty(STDERR_FILENO) != 0 && spdlog::get_level() <= spdlog::level::info;
  SqpCallbacks cb;
  cb.stop = &g_stop;
  cb.on_iteration = [&](const IterationRecord& it) {
    if (tty) std::cerr << "\r\033[K";
    spdlog::info("{}iter {:4d}  objective {:.6e}  |C| {:.3e} ({:.2e} mg)  step {:.2e}  alpha {:.3f}{}  damping {:.1e}  ratio {:+.2f}  {:.2f} s",
                 prefix, it.iteration, 2.0 * it.f, it.c_inf, it.c_inf / body_weight, it.step_inf, it.alpha,
                 it.corrected ? " (corrected)" : "", it.damping, it.ratio, it.seconds);
    spdlog::debug("{}          merit decrease, actual / model: objective {:.4e} / {:.4e}, constraints {:.4e} / {:.4e}", prefix,
                  it.objective_actual, it.objective_model, it.constraints_actual, it.constraints_model);
    if (tty) {
      const int width = 30, done = width * it.iteration / std::max(1, so.max_iterations);
      std::cerr << "[" << std::string(static_cast<size_t>(done), '#') << std::string(static_cast<size_t>(width - done), ' ')
                << "] " << it.iteration << "/" << so.max_iterations << std::flush;
    }
  };
  cb.on_start = [&](const PointValues& v) {
    spdlog::info("{}start     objective {:.6e}  |C| {:.3e} ({:.2e} mg)", prefix, 2.0 * v.f, v.c_inf, v.c_inf / body_weight);
  };
  SolveSequenceEvents ev;
  ev.on_solve_start = [&](const SolveSummary& s, int solves, int weight_solves) {
    if (s.index == 0)
      spdlog::info("solving '{}' on the {} backend ({})", setup.task.name, backend_name,
                   device == Device::Cuda ? device_name
                   : setup.task.solver.threads > 0 ? std::to_string(setup.task.solver.threads) + " threads"
                                                   : std::string("all threads"));
    if (solves == 1) return;
    std::string weights;
    for (const ObjectiveValue& w : s.weights)
      weights += fmt::format("{}{} {:.3g}{}", weights.empty() ? "" : ", ", objective_key(setup.task, w.objective), w.value,
                             setup.task.objectives[static_cast<size_t>(w.objective)].augmented ? " (augmented)" : "");
    if (!s.round)
      spdlog::info("{}weight schedule, solve {}/{}: {}", prefix, s.index + 1, solves, weights);
    else
      spdlog::info("{}multiplier round {}/{}, solve {}/{}{}: {}", prefix, s.index + 1 - weight_solves, solves - weight_solves,
                   s.index + 1, solves,
                   s.restarted_from < 0 ? std::string()
                   : s.at_kept_weights
                       ? fmt::format(" (from solve {} at its weights, with its own multiplier update: the last round changed nothing)", s.restarted_from + 1)
                       : fmt::format(" (from solve {}, whose limits are met best)", s.restarted_from + 1),
                   weights);
  };
  ev.on_stage = [&](int s, int stages, const ContactParams& cp) {
    spdlog::info("{}stage {}/{}: contact smoothing {:.2g} m, friction smoothing {:.2g} m/s", prefix, s + 1, stages,
                 cp.smoothing, cp.friction_smoothing);
  };
  ev.on_solve_end = [&](const SolveSummary& s) {
    spdlog::debug("{}solve {} ended after {} iterations: {}", prefix, s.index + 1, s.iterations, s.message);
    if (s.excess.empty()) return;
    if (s.start_kept)
      spdlog::warn("{}solve {} changed nothing: {}", prefix, s.index + 1, s.message);
    std::string worst;
    for (const ObjectiveValue& e : s.excess)
      worst += fmt::format("{}{} {:.3g}", worst.empty() ? "" : ", ", objective_key(setup.task, e.objective), e.value);
    spdlog::info("{}worst excess after solve {}: {}", prefix, s.index + 1, worst);
  };
  ev.on_settled = [&] { spdlog::info("{}every augmented excess below {:g}: no more rounds", prefix, kExcessTolerance); };
  ev.on_rounds_stalled = [&] { spdlog::info("{}two rounds in a row changed nothing: no more rounds", prefix); };
  ev.on_keep_earlier = [&](int kept, int last) {
    spdlog::info("{}keeping solve {} of {}: its limits are met best (multiplier rounds)", prefix, kept + 1, last + 1);
  };
  ContinuationOptions co;
  co.stages = setup.task.solver.continuation_stages;
  co.factor = setup.task.solver.continuation_factor;
  const SolveSequenceResult seq = solve_sequence(setup.task, std::move(in), factory, so, co, cb, ev);
  if (tty) std::cerr << "\r\033[K";
  const SqpResult& res = seq.result;
  const BackendTimings& tm = seq.timings;
  const TrajectoryProblem& problem = *seq.problem;
  const Trajectory traj = make_trajectory(problem.dynamics, seq.X, problem.threads);
  nlohmann::json stages_json = nlohmann::json::array();
  for (const SolveSummary& s : seq.solves) {
    nlohmann::json weights = nlohmann::json::object();
    for (const ObjectiveValue& w : s.weights) weights[objective_key(setup.task, w.objective)] = w.value;
    stages_json.push_back({{"solve", s.index + 1}, {"weights", weights}, {"multipliers", s.multipliers},
                           {"status", to_string(s.status)}, {"iterations", s.iterations}, {"objective", s.objective}});
    for (const ObjectiveValue& e : s.excess) stages_json.back()["excess"][objective_key(setup.task, e.objective)] = e.value;
    if (s.restarted_from >= 0) stages_json.back()["restarted_from"] = s.restarted_from + 1;
    if (s.at_kept_weights) stages_json.back()["at_kept_weights"] = true;
  }
  nlohmann::json info{{"backend", seq.backend->name()},
                      {"device", device_name},
                      {"status", to_string(res.status)},
                      {"message", res.message},
                      {"iterations", res.iterations},
                      {"objective", 2.0 * res.f},
                      {"constraint_inf", res.c_inf},
                      {"constraint_inf_relative", res.c_inf / body_weight},
                      {"seconds", res.seconds},
                      {"timings", {{"evaluate", tm.evaluate}, {"assemble", tm.assemble}, {"solve", tm.solve}, {"factorize", tm.factorize},
                                   {"line_search", tm.line_search}, {"kkt_solves", tm.kkt_solves}, {"bcr_solves", tm.bcr_solves},
                                   {"worst_kkt_residual", tm.worst_kkt_residual}}},
                      {"control_points", problem.num_control_points()},
                      {"seed", setup.task.solver.seed},
                      {"initial_noise", setup.task.solver.initial_noise},
                      {"history", history_json(res)}};
  if (weight_stages(setup.task) + augmented_rounds(setup.task) > 1) info["weight_schedule"] = stages_json;
  if (augmented_rounds(setup.task) > 0) info["kept_solve"] = seq.kept_solve + 1;
  for (const auto& [name, value] : seq.terms) info["terms"][name] = 2.0 * value;
  info["validity"] = validity_report_json(setup, traj);  // docs/report.md
  const std::string dir = rc.out.empty() ? setup.task.output.directory : rc.out;
  write_result(dir, setup, traj, info, setup.task.output.csv, setup.task.output.json);
  render::render_after_run(setup, traj, dir);  // when output.render.enabled: frames into <dir>/frames
  const double dx = traj.X.rows() >= 3 && setup.model.num_root() ? traj.X(0, traj.num_frames() - 1) - traj.X(0, 0) : 0.0;
  spdlog::info("{}: {} after {} iterations in {:.1f} s: {}; objective {:.4e}, |C| {:.2e} of the body weight, root moved {:.3f} m; wrote {}",
               setup.task.name, to_string(res.status), res.iterations, res.seconds, res.message, 2.0 * res.f,
               res.c_inf / body_weight, dx, dir);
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
    int jobs = 0;
    int seed = -1;
  };
  auto opt = std::make_shared<Options>();
  app.add_option("tasks", opt->tasks, "Task files (.yaml) or folders of them")->required();
  app.add_option("--set", opt->overrides, "Override a task key: key.path=value (repeatable)");
  app.add_option("--package-path", opt->package_path, "Folders holding ROS packages for package:// URIs");
  app.add_option("--device", opt->device, "cpu, cuda or auto (default: the task's solver.device)")
      ->check(CLI::IsMember({"cpu", "cuda", "auto"}));
  app.add_option("--out", opt->out, "Output directory (overrides output.directory; one task only)");
  app.add_option("--jobs", opt->jobs,
                 "Tasks solved at once in a batch (default: 1 on the CPU, up to 16 sharing the GPU)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--seed", opt->seed,
                 "Perturb the initial guess: solver.seed = SEED, and solver.initial_noise = 0.01 where neither the "
                 "task nor a --set names it (robustness runs)")
      ->check(CLI::NonNegativeNumber);
  return [opt]() {
    std::vector<std::string> files;
    for (const std::string& t : opt->tasks) {
      if (std::filesystem::is_directory(t)) {
        std::vector<std::string> in_dir;
        for (const auto& e : std::filesystem::directory_iterator(t))
          if (e.path().extension() == ".yaml" || e.path().extension() == ".yml") in_dir.push_back(e.path().string());
        std::sort(in_dir.begin(), in_dir.end());
        if (in_dir.empty()) throw InputError(t, "", "the folder holds no task files (.yaml)");
        files.insert(files.end(), in_dir.begin(), in_dir.end());
      } else {
        files.push_back(t);
      }
    }
    if (!opt->out.empty() && files.size() > 1)
      throw InputError("--out", "", "--out names one directory; with several tasks use each task's output.directory");
    RunContext rc{opt->overrides, opt->package_path, opt->device, opt->out, files.size() > 1, 0, opt->seed};
    // On the GPU the tasks share the device through their own streams; on the CPU concurrent
    // tasks split the cores (each its share of OpenMP threads).
    const bool on_gpu = opt->device != "cpu" && files.size() > 1 && gpu_available();
    int jobs = opt->jobs > 0 ? opt->jobs : (on_gpu ? 16 : 1);
    jobs = std::max(1, std::min<int>(jobs, static_cast<int>(files.size())));
    if (jobs > 1) rc.threads_per_task = std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / jobs);

    g_stop.store(false);
    auto previous = std::signal(SIGINT, on_sigint);
    std::vector<int> codes(files.size(), exit_code::kSuccess);
    std::atomic<size_t> next{0};
    const auto t0 = std::chrono::steady_clock::now();
    const auto worker = [&]() {
      for (size_t k = next++; k < files.size(); k = next++) {
        if (g_stop.load()) {
          codes[k] = exit_code::kInterrupted;
          continue;
        }
        try {
          codes[k] = run_one(files[k], rc);
        } catch (const InputError& e) {
          if (!rc.batch) throw;
          spdlog::error("{}", e.what());
          codes[k] = exit_code::kBadInput;
        } catch (const std::exception& e) {
          if (!rc.batch) throw;
          spdlog::error("{}: internal error: {}", files[k], e.what());
          codes[k] = exit_code::kInternalError;
        }
      }
    };
    try {
      if (jobs == 1) {
        worker();
      } else {
        std::vector<std::thread> pool;
        for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);
        for (auto& th : pool) th.join();
      }
    } catch (...) {
      std::signal(SIGINT, previous);
      throw;
    }
    std::signal(SIGINT, previous);
    if (rc.batch) {
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const auto converged = std::count(codes.begin(), codes.end(), exit_code::kSuccess);
      spdlog::info("batch: {} tasks ({} converged) in {:.1f} s with {} at a time: {:.3f} tasks/s", files.size(), converged,
                   wall, jobs, static_cast<double>(files.size()) / wall);
    }
    if (std::find(codes.begin(), codes.end(), exit_code::kInterrupted) != codes.end()) return exit_code::kInterrupted;
    // Worst first: bad input, then internal error, then not converged.
    for (int c : {exit_code::kBadInput, exit_code::kInternalError, exit_code::kNotConverged})
      if (std::find(codes.begin(), codes.end(), c) != codes.end()) return c;
    return exit_code::kSuccess;
  };
}

}  // namespace trajopt::app
