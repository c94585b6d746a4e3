// `trajopt validate TASK`: reads the task and its robot, checks every name and setting, and
// prints the size of the problem it defines. Exit code 0 when valid, 2 with the first error.
#include <spdlog/spdlog.h>

#include <iostream>

#include "apps/commands.hpp"
#include "apps/exit_codes.hpp"
#include "apps/problem_summary.hpp"
#include "io/task_setup.hpp"

namespace trajopt::app {

Runner add_validate(CLI::App& app) {
  struct Options {
    std::string task;
    std::vector<std::string> overrides, package_path;
  };
  auto opt = std::make_shared<Options>();
  app.add_option("task", opt->task, "Task file (.yaml)")->required();
  app.add_option("--set", opt->overrides, "Override a task key: key.path=value (repeatable)");
  app.add_option("--package-path", opt->package_path, "Folders holding ROS packages for package:// URIs");
  return [opt]() {
    const TaskSetup setup = load_task_setup(opt->task, opt->overrides, opt->package_path);
    std::cout << problem_summary(setup) << "\n" << opt->task << ": valid\n";
    return exit_code::kSuccess;
  };
}

}  // namespace trajopt::app
