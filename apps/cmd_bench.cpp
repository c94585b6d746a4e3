// `trajopt bench TASK [--device cpu|cuda]... [--iterations K] [--threads T]... [--frames F]...
// [--json FILE]`: measured per-iteration cost of the optimizer and its parts through the backend
// interface the solver drives (evaluation = kinematics + dynamics + residuals with derivatives,
// KKT assembly, BCR factorize + solve, the line-search trials), so the CPU and the GPU are timed
// doing the same work; on the CPU, Eigen's SparseLU on the same KKT matrix is timed beside BCR.
// "solves" is the BCR solves per KKT step (refinement included), "resid" the relative residual
// |b - K x| / |b| the step's solve ended with: the two together say whether a faster solve mode
// kept the steps' accuracy.
// A benchmark, not a test: it prints a table and JSON.
#include <spdlog/spdlog.h>

#include <Eigen/SparseLU>
#include <chrono>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "apps/backend_factory.hpp"
#include "apps/commands.hpp"
#include "apps/device_choice.hpp"
#include "apps/exit_codes.hpp"
#include "core/optim/cpu_backend.hpp"
#include "core/optim/kkt_assembly.hpp"
#include "core/optim/problem_builder.hpp"
#include "io/task_setup.hpp"
#ifdef TRAJOPT_HAVE_CUDA
#include "gpu/device_info.hpp"
#endif

namespace trajopt::app {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return 1e3 * std::chrono::duration<double>(Clock::now() - t0).count(); }

template <class F>
double median_ms(int repeat, F&& f) {
  std::vector<double> t;
  for (int r = 0; r < repeat; ++r) {
    const auto t0 = Clock::now();
    f();
    t.push_back(ms_since(t0));
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

Eigen::SparseMatrix<double> to_sparse(const SbtMatrix& A) {
  std::vector<Eigen::Triplet<double>> trip;
  const Eigen::Index B = A.block_size(), D = A.num_blocks();
  for (Eigen::Index d = 0; d < D; ++d) {
    const auto Ad = A.diag(d);
    for (Eigen::Index c = 0; c < B; ++c)
      for (Eigen::Index r = 0; r < B; ++r)
        if (Ad(r, c) != 0.0) trip.emplace_back(d * B + r, d * B + c, Ad(r, c));
    if (d + 1 < D) {
      const auto L = A.lower(d);
      for (Eigen::Index c = 0; c < B; ++c)
        for (Eigen::Index r = 0; r < B; ++r)
          if (L(r, c) != 0.0) {
            trip.emplace_back((d + 1) * B + r, d * B + c, L(r, c));
            trip.emplace_back(d * B + c, (d + 1) * B + r, L(r, c));
          }
    }
  }
  Eigen::SparseMatrix<double> S(D * B, D * B);
  S.setFromTriplets(trip.begin(), trip.end());
  return S;
}

}  // namespace

double median(std::vector<double> t) {
  if (t.empty()) return 0.0;
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

// Device memory in use on GPU 0 [bytes] (0 without a GPU), to measure a backend's footprint.
std::size_t device_memory_used() {
#ifdef TRAJOPT_HAVE_CUDA
  std::size_t free_b = 0, total_b = 0;
  if (gpu::device_memory(0, &free_b, &total_b)) return total_b - free_b;
#endif
  return 0;
}

Runner add_bench(CLI::App& app) {
  struct Options {
    std::string task;
    std::vector<std::string> overrides, package_path, devices{"cpu"};
    std::vector<int> threads{1, 2};
    std::vector<double> durations;
    std::vector<int> frames;
    int iterations = 5;
    bool sparse = true;
    std::string json;
  };
  auto opt = std::make_shared<Options>();
  app.add_option("task", opt->task, "Task file (.yaml)")->required();
  app.add_option("--set", opt->overrides, "Override a task key: key.path=value (repeatable)");
  app.add_option("--package-path", opt->package_path, "Folders holding ROS packages");
  app.add_option("--device", opt->devices, "Backends to time: cpu, cuda (repeatable; default cpu)")
      ->check(CLI::IsMember({"cpu", "cuda"}));
  app.add_option("--threads", opt->threads, "CPU thread counts to time (default 1 2)");
  app.add_option("--frames", opt->frames, "Frame counts to time (horizon = (frames - 1) dt); default the task's");
  app.add_option("--duration", opt->durations, "Horizon durations [s] to time, instead of --frames");
  app.add_option("--iterations,--repeat", opt->iterations, "Timed iterations per measurement (median reported)")
      ->check(CLI::PositiveNumber);
  app.add_flag("!--no-sparse", opt->sparse, "Skip the SparseLU comparison");
  app.add_option("--json", opt->json, "Also write the results as JSON to this file");
  return [opt]() {
    nlohmann::json out = nlohmann::json::array();
    std::cout << fmt::format("{:<16} {:>4} {:>7} {:>4} {:<6} {:>3} | {:>9} {:>9} {:>9} {:>9} {:>6} {:>7} {:>9} {:>10} | {:>10} {:>9}\n",
                             "task", "dof", "frames", "Z", "device", "thr", "eval ms", "assem ms", "bcr ms", "fact ms",
                             "solves", "resid", "trial ms", "iter ms", "sparseLU ms", "dev MiB");
    std::vector<std::string> horizons;  // --set overrides, one per measured size
    for (double d : opt->durations) horizons.push_back(fmt::format("horizon.duration={}", d));
    if (horizons.empty() && opt->frames.empty()) horizons.emplace_back();
    // The task's dt fixes the duration of F frames.
    const double dt = opt->frames.empty() ? 0.0 : load_task_setup(opt->task, opt->overrides, opt->package_path).task.horizon.dt;
    for (const std::string& device_name : opt->devices) {
      const Device device = parse_device(device_name);
      for (size_t h = 0; h < horizons.size() + opt->frames.size(); ++h) {
        std::vector<std::string> ov = opt->overrides;
        if (h < horizons.size()) {
          if (!horizons[h].empty()) ov.push_back(horizons[h]);
        } else {
          const int F = opt->frames[h - horizons.size()];
          ov.push_back(fmt::format("horizon.duration={:.10g}", (F - 1) * dt));
        }
        const TaskSetup setup = load_task_setup(opt->task, ov, opt->package_path);
        const ProblemInputs in = setup.problem_inputs();
        const std::vector<int> thread_counts = device == Device::Cpu ? opt->threads : std::vector<int>{0};
        for (int th : thread_counts) {
          TrajectoryProblem p = build_problem(in);
          p.threads = th;
          const std::size_t mem0 = device == Device::Cuda ? device_memory_used() : 0;
          BackendChoice choice = make_backend(device, p, setup.task.name);
          SolverBackend& backend = *choice.backend;
          // One untimed warm-up iteration (allocations, cuBLAS handles, caches), then K timed
          // ones of what the solver does: evaluate with derivatives, build and solve the KKT
          // system, two line-search trials; the iterate does not move, so every one is alike.
          std::vector<double> t_eval, t_asm, t_bcr, t_fact, t_trial, t_iter, n_solves;
          for (int k = 0; k <= opt->iterations; ++k) {
            const BackendTimings b0 = backend.timings();
            const auto t0 = Clock::now();
            backend.evaluate();
            const StepInfo step = backend.compute_step(1e-3, 1e-9);
            if (!step.ok) throw std::runtime_error("bench: the KKT solve failed: " + step.failure);
            backend.trial(1.0);
            backend.trial(0.5);
            const double total = ms_since(t0);
            const BackendTimings b1 = backend.timings();
            if (k == 0) continue;
            t_eval.push_back(1e3 * (b1.evaluate - b0.evaluate));
            t_asm.push_back(1e3 * (b1.assemble - b0.assemble));
            t_bcr.push_back(1e3 * (b1.solve - b0.solve));
            t_fact.push_back(1e3 * (b1.factorize - b0.factorize));
            n_solves.push_back(static_cast<double>(b1.bcr_solves - b0.bcr_solves));
            t_trial.push_back(0.5e3 * (b1.line_search - b0.line_search));
            t_iter.push_back(total);
          }
          const double mem_mib = device == Device::Cuda ? static_cast<double>(device_memory_used() - mem0) / 1048576.0 : 0.0;
          double t_sparse = -1.0;
          if (opt->sparse && device == Device::Cpu && th == thread_counts.front()) {
            const auto& cpu = dynamic_cast<const CpuBackend&>(backend);
            const Eigen::SparseMatrix<double> S = to_sparse(cpu.kkt().K);
            Eigen::VectorXd x;
            t_sparse = median_ms(2, [&] {
              Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
              lu.compute(S);
              x = lu.solve(cpu.kkt().rhs);
            });
          }
          const std::string thr = device == Device::Cpu ? std::to_string(th) : std::string("-");
          std::cout << fmt::format("{:<16} {:>4} {:>7} {:>4} {:<6} {:>3} | {:>9.3f} {:>9.3f} {:>9.3f} {:>9.3f} {:>6.0f} {:>7.1e} {:>9.3f} {:>10.3f} | {:>10} {:>9}\n",
                                   setup.task.name, p.n(), p.num_frames(), p.num_control_points(), device_name, thr,
                                   median(t_eval), median(t_asm), median(t_bcr), median(t_fact), median(n_solves),
                                   backend.timings().worst_kkt_residual, median(t_trial), median(t_iter),
                                   t_sparse >= 0 ? fmt::format("{:.2f}", t_sparse) : std::string("-"),
                                   device == Device::Cuda ? fmt::format("{:.0f}", mem_mib) : std::string("-"));
          out.push_back({{"task", setup.task.name}, {"dof", p.n()}, {"frames", p.num_frames()},
                         {"control_points", p.num_control_points()}, {"device", device_name},
                         {"device_name", choice.device_name}, {"threads", th}, {"evaluate_ms", median(t_eval)},
                         {"assemble_ms", median(t_asm)}, {"bcr_ms", median(t_bcr)}, {"factorize_ms", median(t_fact)},
                         {"bcr_solves", median(n_solves)},
                         {"kkt_residual", backend.timings().worst_kkt_residual}, {"trial_ms", median(t_trial)},
                         {"iteration_ms", median(t_iter)}, {"sparse_lu_ms", t_sparse}, {"device_memory_mib", mem_mib},
                         {"kkt_block", p.kkt_block()}, {"kkt_blocks", p.kkt_blocks()}, {"iterations", opt->iterations}});
        }
      }
    }
    if (!opt->json.empty()) std::ofstream(opt->json) << out.dump(2) << "\n";
    return exit_code::kSuccess;
  };
}

}  // namespace trajopt::app
