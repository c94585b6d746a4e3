// `trajopt report RESULT.json|DIR [--json] [--gait-png FILE] [--package-path DIR]...`: the
// physical validity of a result (docs/report.md): its task setup rebuilt from the task file it
// records, its trajectory recomputed, the figures and threshold checks printed as a table or
// as JSON, and optionally the gait diagram as a PNG.
#include <spdlog/spdlog.h>

#include <iostream>

#include "apps/commands.hpp"
#include "apps/exit_codes.hpp"
#include "core/report/validity_report.hpp"
#include "core/report/outcome_checks.hpp"
#include "core/report/validity_thresholds.hpp"
#include "io/gait_png.hpp"
#include "io/input_error.hpp"
#include "io/report_writer.hpp"
#include "io/result_setup.hpp"

namespace trajopt::app {

Runner add_report(CLI::App& app) {
  struct Options {
    std::string result, gait_png;
    bool json = false;
    std::vector<std::string> package_path;
  };
  auto opt = std::make_shared<Options>();
  app.add_option("result", opt->result, "A result.json written by run or simulate (or the folder holding it)")->required();
  app.add_flag("--json", opt->json, "Print the report as JSON instead of a table");
  app.add_option("--gait-png", opt->gait_png, "Also draw the gait diagram into this PNG file");
  app.add_option("--package-path", opt->package_path,
                 "Folders holding ROS packages for package:// URIs, after the task's own package paths");
  return [opt]() {
    const ResultSetup rs = load_result_setup(opt->result, opt->package_path);
    const Trajectory tr = result_trajectory(rs);
    const ValidityReport report = validity_report(rs.setup.dynamics_model(), tr);
    const std::vector<ThresholdCheck> checks = threshold_checks(report);
    const std::vector<ThresholdCheck> expected = outcome_checks(rs.setup.task.expect, tr, report);
    if (opt->json)
      std::cout << report_json(report, checks, expected).dump(2) << '\n';
    else
      std::cout << report_text(report, checks, 100, expected);
    if (!opt->gait_png.empty()) {
      try {
        write_gait_png(opt->gait_png, report);
      } catch (const std::runtime_error& e) {
        throw InputError(opt->gait_png, "", e.what());  // an unwritable path is the user's to fix
      }
      spdlog::info("gait diagram written to {}", opt->gait_png);
    }
    return exit_code::kSuccess;
  };
}

}  // namespace trajopt::app
