// `trajopt inspect URDF_OR_TASK [--json]`: what the tool makes of a robot or a task: coordinates,
// links with their masses, total mass and centre of mass, contact spheres and joint limits.
#include <spdlog/spdlog.h>

#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "apps/exit_codes.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "io/input_error.hpp"
#include "io/task_setup.hpp"
#include "io/urdf_reader.hpp"

namespace trajopt::app {

namespace {

struct InspectOptions {
  std::string path;
  bool json = false;
  bool fixed = false;
  std::vector<std::string> package_path;
  std::vector<std::string> overrides;
};

nlohmann::json describe(const RobotModel& m, const std::vector<ContactSphere>& spheres, const Eigen::VectorXd& x0) {
  nlohmann::json j;
  j["name"] = m.name;
  j["source"] = m.source;
  j["base"] = m.base == BaseType::Floating ? "floating" : "fixed";
  j["dof"] = m.num_coords();
  j["actuated"] = m.num_actuated();
  j["total_mass_kg"] = m.total_mass();
  const LinkPoses poses = link_poses(m, x0);
  const Eigen::Vector3d com = center_of_mass(m, poses);
  j["com_m"] = {com.x(), com.y(), com.z()};
  for (int k = 0; k < m.num_links(); ++k) {
    const Link& l = m.links[static_cast<size_t>(k)];
    nlohmann::json lj{{"name", l.name}, {"mass_kg", l.moments.m}, {"parent", l.parent < 0 ? "" : m.links[static_cast<size_t>(l.parent)].name},
                      {"joint", l.joint_name}, {"merged", l.merged}};
    j["links"].push_back(lj);
  }
  for (int c = 0; c < m.num_coords(); ++c) {
    const JointLimits& lim = m.limits[static_cast<size_t>(c)];
    nlohmann::json cj{{"name", m.coord_names[static_cast<size_t>(c)]}, {"limited", lim.limited}};
    if (lim.limited) cj["range"] = {lim.lower, lim.upper};
    cj["effort"] = lim.effort;
    cj["velocity"] = lim.velocity;
    cj["initial"] = x0(c);
    j["coordinates"].push_back(cj);
  }
  for (const ContactSphere& s : spheres)
    j["contact_spheres"].push_back({{"name", s.name}, {"link", m.links[static_cast<size_t>(s.link)].name},
                                    {"position_m", {s.p.x(), s.p.y(), s.p.z()}}, {"radius_m", s.radius}});
  if (spheres.empty()) j["contact_spheres"] = nlohmann::json::array();
  return j;
}

void print_text(const nlohmann::json& j) {
  std::cout << fmt::format("robot {} ({}), {} base\n", j["name"].get<std::string>(), j["source"].get<std::string>(),
                           j["base"].get<std::string>());
  std::cout << fmt::format("  DOF {} ({} actuated), {} links, total mass {:.3f} kg, centre of mass ({:.3f}, {:.3f}, {:.3f}) m\n",
                           j["dof"].get<int>(), j["actuated"].get<int>(), j["links"].size(), j["total_mass_kg"].get<double>(),
                           j["com_m"][0].get<double>(), j["com_m"][1].get<double>(), j["com_m"][2].get<double>());
  std::cout << "  links:\n";
  for (const auto& l : j["links"]) {
    std::string merged;
    for (const auto& m : l["merged"]) merged += (merged.empty() ? "" : ", ") + m.get<std::string>();
    std::cout << fmt::format("    {:<24} {:>9.4f} kg  parent {:<20} joint {:<20}{}\n", l["name"].get<std::string>(),
                             l["mass_kg"].get<double>(), l["parent"].get<std::string>(), l["joint"].get<std::string>(),
                             merged.empty() ? "" : "  merged: " + merged);
  }
  std::cout << "  coordinates:\n";
  for (const auto& c : j["coordinates"]) {
    std::string range = c["limited"].get<bool>()
                            ? fmt::format("[{:+.3f}, {:+.3f}]", c["range"][0].get<double>(), c["range"][1].get<double>())
                            : std::string("unlimited");
    std::cout << fmt::format("    {:<24} {:<20} effort {:>8.2f}  velocity {:>7.2f}  initial {:+.4f}\n",
                             c["name"].get<std::string>(), range, c["effort"].get<double>(), c["velocity"].get<double>(),
                             c["initial"].get<double>());
  }
  std::cout << fmt::format("  contact spheres: {}\n", j["contact_spheres"].size());
  for (const auto& s : j["contact_spheres"])
    std::cout << fmt::format("    {:<28} on {:<20} at ({:+.4f}, {:+.4f}, {:+.4f}) m  radius {:.4f} m\n",
                             s["name"].get<std::string>(), s["link"].get<std::string>(), s["position_m"][0].get<double>(),
                             s["position_m"][1].get<double>(), s["position_m"][2].get<double>(), s["radius_m"].get<double>());
}

bool is_task_file(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  return ext == ".yaml" || ext == ".yml";
}

}  // namespace

Runner add_inspect(CLI::App& app) {
  auto opt = std::make_shared<InspectOptions>();
  app.add_option("file", opt->path, "A URDF file or a task file (.yaml)")->required();
  app.add_flag("--json", opt->json, "Print JSON instead of text");
  app.add_flag("--fixed-base", opt->fixed, "For a URDF: treat the base as fixed to the world");
  app.add_option("--package-path", opt->package_path, "Folders holding ROS packages for package:// URIs");
  app.add_option("--set", opt->overrides, "For a task: override a key, key.path=value");
  return [opt]() {
    nlohmann::json j;
    if (is_task_file(opt->path)) {
      const TaskSetup setup = load_task_setup(opt->path, opt->overrides, opt->package_path);
      j = describe(setup.model, setup.contacts, setup.x_initial);
      j["task"] = setup.task.name;
    } else {
      UrdfOptions uo;
      uo.package_path = opt->package_path;
      const RobotModel m = load_robot(opt->path, opt->fixed ? BaseType::Fixed : BaseType::Floating, uo);
      // Without a task, list the spheres on links that end a chain (feet, hands): the usual contacts.
      const std::vector<ContactSphere> spheres = leaf_contact_spheres(m);
      j = describe(m, spheres, Eigen::VectorXd::Zero(m.num_coords()));
    }
    if (opt->json)
      std::cout << j.dump(2) << "\n";
    else
      print_text(j);
    return exit_code::kSuccess;
  };
}

}  // namespace trajopt::app
