#pragma once
// Each subcommand registers its options on the CLI11 app and returns the function that runs it.
#include <CLI/CLI.hpp>
#include <functional>

namespace trajopt::app {

using Runner = std::function<int()>;

Runner add_inspect(CLI::App& app);
Runner add_validate(CLI::App& app);
Runner add_bench_dynamics(CLI::App& app);
Runner add_run(CLI::App& app);
Runner add_bench(CLI::App& app);
Runner add_simulate(CLI::App& app);
Runner add_render(CLI::App& app);
Runner add_report(CLI::App& app);

}  // namespace trajopt::app
