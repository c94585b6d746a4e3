// trajopt: contact-aware trajectory optimization for legged robots and characters.
// Dispatches to one subcommand; maps errors to the documented exit codes.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <map>

#include "apps/commands.hpp"
#include "apps/exit_codes.hpp"
#include "io/input_error.hpp"

int main(int argc, char** argv) {
  using namespace trajopt;
  CLI::App app{"trajopt: plans physically valid, contact-rich motions for legged robots and characters"};
  app.set_version_flag("--version", std::string("trajopt ") + TRAJOPT_VERSION);
  app.require_subcommand(1);
  int verbosity = 0;
  bool quiet = false;
  app.add_flag("-v,--verbose", verbosity, "More log output (-v debug, -vv trace)");
  app.add_flag("-q,--quiet", quiet, "Only warnings and errors");

  std::map<CLI::App*, app::Runner> runners;
  const auto sub = [&](const char* name, const char* help, app::Runner (*add)(CLI::App&)) {
    CLI::App* s = app.add_subcommand(name, help);
    runners[s] = add(*s);
  };
  sub("run", "Optimize the motion a task file asks for and write the trajectory", app::add_run);
  sub("inspect", "Print a robot's (URDF) or a task's model: DOFs, links, masses, contacts, limits",
      app::add_inspect);
  sub("bench", "Time one optimizer iteration and its parts (evaluation, assembly, BCR, line search)", app::add_bench);
  sub("validate", "Check a task file and its robot without solving", app::add_validate);
  sub("bench-dynamics", "Time the CPU dynamics stages (kinematics, residual, derivatives) per frame and link",
      app::add_bench_dynamics);
  sub("simulate", "Simulate a task's robot forward through the dynamics and write the trajectory", app::add_simulate);
  sub("render", "Render a result off-screen into PNG frames (for a video: scripts/frames_to_mp4.sh)", app::add_render);
  sub("report", "Print a result's physical validity: residual, penetration, slip, limits, energy, gait", app::add_report);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? exit_code::kSuccess : exit_code::kBadInput;
  }

  auto logger = spdlog::stderr_color_mt("trajopt");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  spdlog::set_level(quiet ? spdlog::level::warn
                          : verbosity >= 2 ? spdlog::level::trace
                          : verbosity == 1 ? spdlog::level::debug
                                           : spdlog::level::info);
  try {
    for (auto& [s, run] : runners)
      if (s->parsed()) return run();
  } catch (const InputError& e) {
    spdlog::error("{}", e.what());
    return exit_code::kBadInput;
  } catch (const std::exception& e) {
    spdlog::error("internal error: {}", e.what());
    return exit_code::kInternalError;
  }
  return exit_code::kInternalError;
}
