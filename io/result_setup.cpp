#include "io/result_setup.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/input_error.hpp"
#include "io/result_reader.hpp"

namespace trajopt {

namespace {

using nlohmann::json;

const json& need(const std::string& file, const json& parent, const std::string& where, const char* key) {
  const std::string at = where.empty() ? key : where + "." + key;
  if (!parent.is_object() || !parent.contains(key)) throw InputError(file, at, "missing key: not a trajopt result.json");
  return parent.at(key);
}

double number(const std::string& file, const json& v, const std::string& where) {
  if (!v.is_number()) throw InputError(file, where, "expected a number, got " + v.dump());
  return v.get<double>();
}

}  // namespace

ResultSetup load_result_setup(const std::string& path_in, const std::vector<std::string>& package_path) {
  namespace fs = std::filesystem;
  std::string path = path_in;
  if (fs::is_directory(path)) path = (fs::path(path) / "result.json").string();
  if (!fs::is_regular_file(path)) throw InputError(path, "", "no such result file");
  std::ifstream f(path, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  json doc;
  try {
    doc = json::parse(ss.str());
  } catch (const json::parse_error& e) {
    throw InputError(path, "", fmt::format("invalid JSON: {}", e.what()));
  }
  const json& task = need(path, doc, "", "task");
  const json& src = need(path, task, "task", "source");
  if (!src.is_string() || src.get<std::string>().empty())
    throw InputError(path, "task.source", "expected the path of the task file the result was solved from");
  const std::string source = src.get<std::string>();
  if (!fs::is_regular_file(source))
    throw InputError(path, "task.source",
                     fmt::format("the task file {} is gone: the report rebuilds the robot and contacts from it", source));

  ResultSetup rs;
  rs.setup = load_task_setup(source, {}, package_path);
  TaskSetup& s = rs.setup;
  const ResultConfigurations cfg = read_result_configurations(path, s.model);
  rs.X = cfg.X;
  s.task.horizon.dt = cfg.dt;

  // The result's contact model and spheres: those the motion was solved with.
  const json& contact = need(path, need(path, task, "task", "environment"), "task.environment", "contact");
  ContactModelSpec& cm = s.task.environment.contact;
  const std::string cw = "task.environment.contact";
  cm.stiffness = number(path, need(path, contact, cw, "stiffness"), cw + ".stiffness");
  cm.smoothing = number(path, need(path, contact, cw, "smoothing"), cw + ".smoothing");
  cm.friction = number(path, need(path, contact, cw, "friction"), cw + ".friction");
  cm.friction_smoothing = number(path, need(path, contact, cw, "friction_smoothing"), cw + ".friction_smoothing");
  cm.damping = number(path, need(path, contact, cw, "damping"), cw + ".damping");
  const json& spheres = need(path, need(path, doc, "", "robot"), "robot", "contacts");
  if (!spheres.is_array()) throw InputError(path, "robot.contacts", "expected a list");
  s.contacts.clear();
  for (size_t c = 0; c < spheres.size(); ++c) {
    const std::string k = fmt::format("robot.contacts.{}", c);
    const json& sp = spheres[c];
    ContactSphere cs;
    const json& name = need(path, sp, k, "name");
    const json& link = need(path, sp, k, "link");
    const json& pos = need(path, sp, k, "position");
    if (!name.is_string()) throw InputError(path, k + ".name", "expected a string");
    if (!link.is_string()) throw InputError(path, k + ".link", "expected a string");
    if (!pos.is_array() || pos.size() != 3) throw InputError(path, k + ".position", "expected a list of 3 numbers");
    cs.name = name.get<std::string>();
    cs.link = s.model.find_link(link.get<std::string>());
    if (cs.link < 0)
      throw InputError(path, k + ".link", fmt::format("no link '{}' in {}: the URDF changed since the run", link.get<std::string>(),
                                                      s.model.source));
    for (int a = 0; a < 3; ++a)
      cs.p(a) = number(path, pos[static_cast<size_t>(a)], fmt::format("{}.position.{}", k, a));
    cs.radius = number(path, need(path, sp, k, "radius"), k + ".radius");
    s.contacts.push_back(cs);
  }
  return rs;
}

Trajectory result_trajectory(const ResultSetup& rs, int threads) {
  return make_trajectory(rs.setup.dynamics_model(), rs.X, threads);
}

}  // namespace trajopt
