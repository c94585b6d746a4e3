// `trajopt bench TASK [--iterations K] [--threads T]... [--frames F]... [--json FILE]`: measured
// per-iteration cost of the optimizer and its parts (evaluation = kinematics + dynamics +
// residuals, KKT assembly, BCR factorize + solve, one line-search trial), with Eigen's SparseLU
// on the same KKT matrix timed beside BCR. A benchmark, not a test: it prints a table and JSON.
#include <spdlog/spdlog.h>

#include <Eigen/SparseLU>
#include <chrono>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "apps/exit_codes.hpp"
#include "core/linalg/block_cyclic_reduction.hpp"
#include "core/linalg/iterative_refinement.hpp"
#include "core/optim/kkt_assembly.hpp"
#include "core/optim/problem_builder.hpp"
#include "core/optim/problem_evaluation.hpp"
#include "io/task_setup.hpp"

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

Runner add_bench(CLI::App& app) {
  struct Options {
    std::string task;
    std::vector<std::string> overrides, package_path;
    std::vector<int> threads{1, 2};
    std::vector<double> durations;
    int repeat = 3;
    bool sparse = true;
    std::string json;
  };
  auto opt = std::make_shared<Options>();
  app.add_option("task", opt->task, "Task file (.yaml)")->required();
  app.add_option("--set", opt->overrides, "Override a task key: key.path=value (repeatable)");
  app.add_option("--package-path", opt->package_path, "Folders holding ROS packages");
  app.add_option("--threads", opt->threads, "Thread counts to time (default 1 2)");
  app.add_option("--duration", opt->durations, "Horizon durations [s] to time (frames = duration/dt + 1); default the task's");
  app.add_option("--repeat", opt->repeat, "Repetitions per measurement (median reported)")->check(CLI::PositiveNumber);
  app.add_flag("!--no-sparse", opt->sparse, "Skip the SparseLU comparison");
  app.add_option("--json", opt->json, "Also write the results as JSON to this file");
  return [opt]() {
    nlohmann::json out = nlohmann::json::array();
    std::cout << fmt::format("{:<16} {:>4} {:>7} {:>4} {:>3} | {:>9} {:>9} {:>9} {:>9} {:>10} | {:>10}\n", "task", "dof", "frames",
                             "Z", "thr", "eval ms", "assem ms", "bcr ms", "trial ms", "iter ms", "sparseLU ms");
    std::vector<double> durations = opt->durations;
    if (durations.empty()) durations.push_back(-1.0);
    for (double dur : durations) {
      std::vector<std::string> ov = opt->overrides;
      if (dur > 0) ov.push_back(fmt::format("horizon.duration={}", dur));
      const TaskSetup setup = load_task_setup(opt->task, ov, opt->package_path);
      ProblemInputs in;
      in.task = &setup.task;
      in.dynamics = setup.dynamics_model();
      in.x_initial = setup.x_initial;
      in.x_final = setup.x_final;
      for (int th : opt->threads) {
        TrajectoryProblem p = build_problem(in);
        p.threads = th;
        ProblemEvaluation e, trial;
        KktSystem kkt;
        BcrOptions bo;
        bo.threads = th;
        bo.min_rcond = 0.0;
        BlockCyclicReduction bcr(bo);
        const double t_eval = median_ms(opt->repeat, [&] { evaluate_problem(p, p.C0, e, true); });
        const double t_asm = median_ms(opt->repeat, [&] { assemble_kkt(p, e, 1e-3, 1e-9, kkt); });
        Eigen::VectorXd x;
        const double t_bcr = median_ms(opt->repeat, [&] {
          bcr.factorize(kkt.K);
          x = solve_refined(bcr, kkt.K, kkt.rhs).x;
        });
        const double t_trial = median_ms(opt->repeat, [&] { evaluate_problem(p, p.C0, trial, false); });
        double t_sparse = -1.0;
        if (opt->sparse && th == opt->threads.front()) {
          const Eigen::SparseMatrix<double> S = to_sparse(kkt.K);
          t_sparse = median_ms(std::min(opt->repeat, 2), [&] {
            Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
            lu.compute(S);
            x = lu.solve(kkt.rhs);
          });
        }
        // An iteration: one evaluation with derivatives, assembly, BCR and (typically) 2 trials.
        const double t_iter = t_eval + t_asm + t_bcr + 2.0 * t_trial;
        std::cout << fmt::format("{:<16} {:>4} {:>7} {:>4} {:>3} | {:>9.2f} {:>9.2f} {:>9.2f} {:>9.2f} {:>10.2f} | {:>10}\n",
                                 setup.task.name, p.n(), p.num_frames(), p.num_control_points(), th, t_eval, t_asm, t_bcr,
                                 t_trial, t_iter, t_sparse >= 0 ? fmt::format("{:.2f}", t_sparse) : std::string("-"));
        out.push_back({{"task", setup.task.name}, {"dof", p.n()}, {"frames", p.num_frames()},
                       {"control_points", p.num_control_points()}, {"threads", th}, {"evaluate_ms", t_eval},
                       {"assemble_ms", t_asm}, {"bcr_ms", t_bcr}, {"trial_ms", t_trial}, {"iteration_ms", t_iter},
                       {"sparse_lu_ms", t_sparse}, {"kkt_block", p.kkt_block()}, {"kkt_blocks", p.kkt_blocks()}});
      }
    }
    if (!opt->json.empty()) std::ofstream(opt->json) << out.dump(2) << "\n";
    return exit_code::kSuccess;
  };
}

}  // namespace trajopt::app
