#include <fmt/format.h>
#include <fmt/ranges.h>

#include <Eigen/Geometry>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/dynamics/terrain_from_task.hpp"
#include "io/height_map_reader.hpp"
#include "io/input_error.hpp"
#include "io/render/render_input.hpp"
#include "io/urdf_reader.hpp"

namespace trajopt::render {

namespace {

using nlohmann::json;

// Typed access to a result.json with errors that name the file and the key path.
class Doc {
 public:
  explicit Doc(std::string path) : path_(std::move(path)) {}

  const json& need(const json& parent, const std::string& key, const std::string& where) const {
    if (!parent.is_object()) fail(where, "expected a mapping");
    const auto it = parent.find(key);
    if (it == parent.end()) fail(join(where, key), "missing key: not a trajopt result.json (schema version 1)");
    return *it;
  }
  double number(const json& v, const std::string& where) const {
    if (!v.is_number()) fail(where, "expected a number, got " + v.dump());
    return v.get<double>();
  }
  std::string text(const json& v, const std::string& where) const {
    if (!v.is_string()) fail(where, "expected a string, got " + v.dump());
    return v.get<std::string>();
  }
  bool boolean(const json& v, const std::string& where) const {
    if (!v.is_boolean()) fail(where, "expected true or false, got " + v.dump());
    return v.get<bool>();
  }
  template <int N>
  Eigen::Matrix<double, N, 1> vec(const json& v, const std::string& where) const {
    if (!v.is_array() || v.size() != N) fail(where, fmt::format("expected a list of {} numbers", N));
    Eigen::Matrix<double, N, 1> out;
    for (int i = 0; i < N; ++i) out(i) = number(v[static_cast<size_t>(i)], fmt::format("{}.{}", where, i));
    return out;
  }
  const json& list(const json& v, const std::string& where) const {
    if (!v.is_array()) fail(where, "expected a list");
    return v;
  }
  [[noreturn]] void fail(const std::string& where, const std::string& msg) const { throw InputError(path_, where, msg); }
  static std::string join(const std::string& a, const std::string& b) { return a.empty() ? b : a + "." + b; }

 private:
  std::string path_;
};

json parse_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path, "", "cannot open the result file");
  std::ostringstream ss;
  ss << f.rdbuf();
  try {
    return json::parse(ss.str());
  } catch (const json::parse_error& e) {
    throw InputError(path, "", fmt::format("invalid JSON: {}", e.what()));
  }
}

EnvironmentSpec environment(const Doc& d, const json& env) {
  EnvironmentSpec e;
  const std::string w = "task.environment";
  const json& ground = d.need(env, "ground", w);
  e.ground = d.boolean(d.need(ground, "enabled", w + ".ground"), w + ".ground.enabled");
  e.ground_height = d.number(d.need(ground, "height", w + ".ground"), w + ".ground.height");
  e.ground_tilt = d.number(d.need(ground, "tilt", w + ".ground"), w + ".ground.tilt");
  e.ground_tilt_heading = d.number(d.need(ground, "tilt_heading", w + ".ground"), w + ".ground.tilt_heading");
  const json& stairs = d.list(d.need(env, "stairs", w), w + ".stairs");
  for (size_t i = 0; i < stairs.size(); ++i) {
    const std::string k = fmt::format("{}.stairs.{}", w, i);
    StairsSpec s;
    s.start = d.vec<2>(d.need(stairs[i], "start", k), k + ".start");
    s.heading = d.number(d.need(stairs[i], "heading", k), k + ".heading");
    s.step_height = d.number(d.need(stairs[i], "step_height", k), k + ".step_height");
    s.step_depth = d.number(d.need(stairs[i], "step_depth", k), k + ".step_depth");
    s.num_steps = static_cast<int>(d.number(d.need(stairs[i], "num_steps", k), k + ".num_steps"));
    s.smoothing = d.number(d.need(stairs[i], "smoothing", k), k + ".smoothing");
    e.stairs.push_back(s);
  }
  const json& boxes = d.list(d.need(env, "boxes", w), w + ".boxes");
  for (size_t i = 0; i < boxes.size(); ++i) {
    const std::string k = fmt::format("{}.boxes.{}", w, i);
    BoxSpec b;
    b.center = d.vec<3>(d.need(boxes[i], "center", k), k + ".center");
    b.size = d.vec<3>(d.need(boxes[i], "size", k), k + ".size");
    b.yaw = d.number(d.need(boxes[i], "yaw", k), k + ".yaw");
    e.boxes.push_back(b);
  }
  const json& hm = d.need(env, "height_map", w);
  if (!hm.is_null()) {
    const std::string k = w + ".height_map";
    HeightMapSpec h;
    h.file = d.text(d.need(hm, "file", k), k + ".file");
    h.origin = d.vec<2>(d.need(hm, "origin", k), k + ".origin");
    h.cell = d.number(d.need(hm, "cell", k), k + ".cell");
    e.height_map = h;
  }
  return e;
}

}  // namespace

RenderInput render_input_from_result(const std::string& path, const std::vector<std::string>& package_path) {
  const json doc = parse_file(path);
  const Doc d(path);
  const json& version = d.need(doc, "schema_version", "");
  if (!version.is_number_integer() || version.get<int>() != 1)
    d.fail("schema_version", fmt::format("unsupported schema version {}; expected 1", version.dump()));
  const json& task = d.need(doc, "task", "");
  const json& robot_task = d.need(task, "robot", "task");
  const json& robot = d.need(doc, "robot", "");

  RenderInput in;
  UrdfOptions uo;
  for (const json& p : d.list(d.need(robot_task, "package_paths", "task.robot"), "task.robot.package_paths"))
    uo.package_path.push_back(d.text(p, "task.robot.package_paths"));
  uo.package_path.insert(uo.package_path.end(), package_path.begin(), package_path.end());
  // The renderer reads every mesh itself and reports the unreadable ones; reading them for
  // their bounds as well would report each twice.
  uo.read_mesh_bounds = false;
  const std::string base = d.text(d.need(robot, "base", "robot"), "robot.base");
  const std::string urdf = d.text(d.need(robot_task, "urdf", "task.robot"), "task.robot.urdf");
  in.model = load_robot(urdf, base == "fixed" ? BaseType::Fixed : BaseType::Floating, uo);

  const json& names = d.list(d.need(robot, "link_names", "robot"), "robot.link_names");
  std::vector<std::string> links;
  for (const json& n : names) links.push_back(d.text(n, "robot.link_names"));
  std::vector<std::string> model_links;
  for (const Link& l : in.model.links) model_links.push_back(l.name);
  if (links != model_links)
    d.fail("robot.link_names", fmt::format("the result's links ({}) are not those of {} ({}): the URDF changed since the run",
                                           fmt::join(links, ", "), urdf, fmt::join(model_links, ", ")));

  const EnvironmentSpec env = environment(d, d.need(task, "environment", "task"));
  std::vector<TerrainHeightMap> maps;
  if (env.height_map) maps.push_back(read_height_map(*env.height_map));
  in.terrain = terrain_from_task(env, maps);

  Motion& m = in.motion;
  m.name = d.text(d.need(task, "name", "task"), "task.name");
  m.dt = d.number(d.need(doc, "dt", ""), "dt");
  if (!(m.dt > 0.0)) d.fail("dt", "expected a number > 0");
  const json& contacts = d.list(d.need(robot, "contacts", "robot"), "robot.contacts");
  for (size_t c = 0; c < contacts.size(); ++c)
    m.contact_radius.push_back(d.number(d.need(contacts[c], "radius", fmt::format("robot.contacts.{}", c)),
                                        fmt::format("robot.contacts.{}.radius", c)));
  const double mass = d.number(d.need(robot, "total_mass", "robot"), "robot.total_mass");
  const double g = d.vec<3>(d.need(robot, "gravity", "robot"), "robot.gravity").norm();
  m.weight = mass * (g > 0.0 ? g : 9.81);

  const json& frames = d.list(d.need(doc, "frames", ""), "frames");
  if (frames.empty()) d.fail("frames", "expected a non-empty list of frames");
  const size_t K = links.size(), C = contacts.size();
  m.frames.resize(frames.size());
  for (size_t i = 0; i < frames.size(); ++i) {
    const std::string k = fmt::format("frames.{}", i);
    const json& fr = frames[i];
    MotionFrame& f = m.frames[i];
    f.time = static_cast<double>(i) * m.dt;
    const json& lp = d.list(d.need(fr, "link_positions", k), k + ".link_positions");
    const json& lq = d.list(d.need(fr, "link_quaternions", k), k + ".link_quaternions");
    if (lp.size() != K || lq.size() != K)
      d.fail(k + ".link_positions", fmt::format("expected {} link poses (robot.link_names)", K));
    for (size_t l = 0; l < K; ++l) {
      f.link_p.push_back(d.vec<3>(lp[l], fmt::format("{}.link_positions.{}", k, l)));
      const Eigen::Vector4d q = d.vec<4>(lq[l], fmt::format("{}.link_quaternions.{}", k, l));
      if (!(q.norm() > 0.5)) d.fail(fmt::format("{}.link_quaternions.{}", k, l), "not a unit quaternion");
      f.link_q.push_back(Eigen::Quaterniond(q(0), q(1), q(2), q(3)).normalized());
    }
    f.com = d.vec<3>(d.need(fr, "com", k), k + ".com");
    const json& cp = d.list(d.need(fr, "contact_positions", k), k + ".contact_positions");
    const json& cf = d.list(d.need(fr, "contact_forces", k), k + ".contact_forces");
    const json& pen = d.list(d.need(fr, "penetrations", k), k + ".penetrations");
    if (cp.size() != C || cf.size() != C || pen.size() != C)
      d.fail(k + ".contact_positions", fmt::format("expected {} contacts (robot.contacts)", C));
    for (size_t c = 0; c < C; ++c) {
      f.contact_p.push_back(d.vec<3>(cp[c], fmt::format("{}.contact_positions.{}", k, c)));
      f.contact_f.push_back(d.vec<3>(cf[c], fmt::format("{}.contact_forces.{}", k, c)));
      f.penetration.push_back(d.number(pen[c], fmt::format("{}.penetrations.{}", k, c)));
    }
  }
  return in;
}

}  // namespace trajopt::render
