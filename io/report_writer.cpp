#include "io/report_writer.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "core/report/outcome_checks.hpp"

namespace trajopt {

namespace {

using nlohmann::json;

json worst(const WorstValue& w, const char* unit) {
  return {{"value", w.value}, {"unit", unit}, {"frame", w.frame}, {"time", w.time}};
}

json peak(const JointPeak& p, const char* unit) {
  return {{"value", p.value}, {"unit", unit}, {"limit", p.limit}, {"ratio", p.ratio},
          {"joint", p.joint}, {"frame", p.frame}, {"time", p.time}};
}

std::string where(int frame, double time) { return frame < 0 ? "-" : fmt::format("{} ({:.3f} s)", frame, time); }

}  // namespace

std::string gait_row_text(const std::vector<char>& loaded, int columns) {
  const int F = static_cast<int>(loaded.size());
  const int W = std::max(1, std::min(F, columns));
  std::string out;
  for (int k = 0; k < W && F > 0; ++k) {
    const int a = static_cast<int>(static_cast<long long>(k) * F / W);
    const int b = std::max(a + 1, static_cast<int>(static_cast<long long>(k + 1) * F / W));
    int on = 0;
    for (int i = a; i < b; ++i) on += loaded[static_cast<size_t>(i)] ? 1 : 0;
    out += 2 * on >= b - a ? '#' : '.';
  }
  return out;
}

namespace {

json checks_json(const std::vector<ThresholdCheck>& checks) {
  json cs = json::array();
  for (const ThresholdCheck& c : checks)
    cs.push_back({{"name", c.name},
                  {"measured", c.measured},
                  {"relation", c.relation},
                  {"threshold", c.threshold},
                  {"unit", c.unit},
                  {"pass", c.pass}});
  return cs;
}

std::string checks_text(const std::vector<ThresholdCheck>& checks) {
  std::string out;
  for (const ThresholdCheck& c : checks)
    out += fmt::format("  {:<4} {:<28} {:>12.4g} {:<2} {:<8.4g} [{}]\n", c.pass ? "pass" : "FAIL", c.name, c.measured,
                       c.relation, c.threshold, c.unit);
  return out;
}

}  // namespace

json report_json(const ValidityReport& r, const std::vector<ThresholdCheck>& checks,
                 const std::vector<ThresholdCheck>& expectations) {
  json gait = json::array();
  for (const GaitRow& g : r.gait) {
    std::string row;
    for (char l : g.loaded) row += l ? '#' : '.';
    gait.push_back({{"contact", g.contact}, {"link", g.link}, {"duty_factor", g.duty_factor},
                    {"touchdowns", g.touchdowns}, {"loaded", row}});
  }
  return {
      {"frames", r.frames},
      {"dt", r.dt},
      {"duration", r.duration},
      {"body_weight", r.body_weight},
      {"lever_arm", r.lever_arm},
      {"load_threshold", r.load_threshold},
      {"floating_base", r.floating_base},
      {"root_force_residual", worst(r.root_force_residual, "body weight")},
      {"root_torque_residual", worst(r.root_torque_residual, "body weight x lever arm")},
      {"root_force_residual_abs", worst(r.root_force_residual_abs, "N")},
      {"root_torque_residual_abs", worst(r.root_torque_residual_abs, "N m")},
      {"max_penetration", worst(r.max_penetration, "m")},
      {"mean_penetration", {{"value", r.mean_penetration}, {"unit", "m"}}},
      {"max_slip", [&] {
         json j = worst(r.max_slip, "m/s");
         j["contact"] = r.slip_contact;
         return j;
       }()},
      {"peak_torque", peak(r.peak_torque, "N m")},
      {"peak_speed", peak(r.peak_speed, "rad/s")},
      {"joint_limit_excursion", peak(r.joint_limit_excursion, "rad")},
      {"self_collision", r.self_collision},
      {"self_penetration", worst(r.self_penetration, "m")},
      {"energy", {{"value", r.energy}, {"unit", "J"}}},
      {"gait", gait},
      {"checks", checks_json(checks)},
      {"all_pass", all_pass(checks)},
      {"expectations", checks_json(expectations)},
      {"expectations_met", all_pass(expectations)},
  };
}

json validity_report_json(const TaskSetup& setup, const Trajectory& trajectory) {
  const DynamicsModel model = setup.dynamics_model();
  const ValidityReport r = validity_report(model, trajectory);
  return report_json(r, threshold_checks(r), outcome_checks(setup.task.expect, trajectory, r));
}

std::string report_text(const ValidityReport& r, const std::vector<ThresholdCheck>& checks, int gait_columns,
                        const std::vector<ThresholdCheck>& expectations) {
  std::string out = fmt::format("Validity report: {} frames, dt {} s ({:.3f} s); body weight {:.3f} N\n\n", r.frames, r.dt,
                                r.duration, r.body_weight);
  out += fmt::format("{:<28} {:>12}  {:<24} {:<18} {}\n", "figure", "value", "unit", "worst frame", "detail");
  const auto line = [&out](const std::string& name, double v, const std::string& unit, const std::string& w,
                           const std::string& detail) {
    out += fmt::format("{:<28} {:>12.4g}  {:<24} {:<18} {}\n", name, v, unit, w, detail);
  };
  if (r.floating_base) {
    line("root force residual", r.root_force_residual.value, "body weight",
         where(r.root_force_residual.frame, r.root_force_residual.time),
         fmt::format("{:.4g} N", r.root_force_residual_abs.value));
    line("root torque residual", r.root_torque_residual.value, "body weight x lever arm",
         where(r.root_torque_residual.frame, r.root_torque_residual.time),
         fmt::format("{:.4g} N m; lever arm {:.3f} m", r.root_torque_residual_abs.value, r.lever_arm));
  } else {
    out += fmt::format("{:<28} {:>12}  (fixed base: no root residual)\n", "root residual", "-");
  }
  line("max penetration", r.max_penetration.value, "m", where(r.max_penetration.frame, r.max_penetration.time), "");
  line("mean penetration", r.mean_penetration, "m", "-", "over penetrating samples");
  line("max slip (loaded)", r.max_slip.value, "m/s", where(r.max_slip.frame, r.max_slip.time), r.slip_contact);
  const auto joint = [&](const std::string& name, const JointPeak& p, const std::string& unit) {
    line(name, p.value, unit, where(p.frame, p.time),
         p.limit > 0.0 ? fmt::format("{}: {:.3g} of limit {:.4g}", p.joint, p.ratio, p.limit)
                       : fmt::format("{} (no limit given)", p.joint));
  };
  joint("peak |torque|", r.peak_torque, "N m");
  joint("peak |joint speed|", r.peak_speed, "rad/s");
  line("joint-limit excursion", r.joint_limit_excursion.value, "rad",
       where(r.joint_limit_excursion.frame, r.joint_limit_excursion.time), r.joint_limit_excursion.joint);
  line("self-penetration", r.self_penetration.value, "m", where(r.self_penetration.frame, r.self_penetration.time),
       r.self_collision ? "" : "self-collision off");
  line("energy |torque x speed|", r.energy, "J", "-", "");

  out += fmt::format("\nGait ('#' normal force > {:.3f} N = 5% of body weight, '.' not; {} frames in {} columns)\n",
                     r.load_threshold, r.frames, std::min(r.frames, gait_columns));
  size_t width = 7;
  for (const GaitRow& g : r.gait) width = std::max(width, g.contact.size());
  for (const GaitRow& g : r.gait)
    out += fmt::format("{:<{}} |{}| duty {:.2f}, {} touch-downs\n", g.contact, width, gait_row_text(g.loaded, gait_columns),
                       g.duty_factor, g.touchdowns);

  out += "\nThresholds\n" + checks_text(checks);
  out += all_pass(checks) ? "All thresholds met.\n" : "Some thresholds are not met.\n";
  if (!expectations.empty()) {
    out += "\nExpected outcome (the task's expect section)\n" + checks_text(expectations);
    out += all_pass(expectations) ? "Every expectation met.\n" : "Some expectations are not met.\n";
  }
  return out;
}

}  // namespace trajopt
