// `trajopt run TASK... [--device] [--out DIR] [--set ...]`: optimizes the motion of each task.
#include <spdlog/spdlog.h>

#include <iostream>

#include "apps/commands.hpp"
#include "apps/exit_codes.hpp"
#include "apps/problem_summary.hpp"
#include "io/task_setup.hpp"

namespace trajopt::app {

Runner add_run(CLI::App& app) {
  struct Options {
    std::vector<std::string> tasks;
    std::vector<std::string> overrides, package_path;
    std::string device = "auto", out;
  };
  auto opt = std::make_shared<Options>();
  app.add_option("tasks", opt->tasks, "Task files (.yaml)")->required();
  app.add_option("--set", opt->overrides, "Override a task key: key.path=value (repeatable)");
  app.add_option("--package-path", opt->package_path, "Folders holding ROS packages for package:// URIs");
  app.add_option("--device", opt->device, "cpu, cuda or auto")->check(CLI::IsMember({"cpu", "cuda", "auto"}));
  app.add_option("--out", opt->out, "Output directory (overrides output.directory)");
  return [opt]() {
    for (const std::string& path : opt->tasks) {
      const TaskSetup setup = load_task_setup(path, opt->overrides, opt->package_path);
      std::cout << problem_summary(setup) << "\n";
      spdlog::warn("{}: loaded and validated; the optimizer is not built yet, so nothing was solved or written",
                   path);
    }
    return exit_code::kSuccess;
  };
}

}  // namespace trajopt::app
