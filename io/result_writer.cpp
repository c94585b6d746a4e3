#include "io/result_writer.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "core/kinematics/forward_kinematics.hpp"
#include "core/kinematics/so3.hpp"
#include "io/input_error.hpp"

namespace trajopt {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Shortest text that reads back to the same double, so that CSV round trips are exact.
void append_number(std::string& out, double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  out.append(buf, res.ptr);
}

json vec(const Eigen::Ref<const Eigen::VectorXd>& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

json pose_json(const PoseSpec& p) {
  json joints = json::object();
  for (const auto& [name, value] : p.joints) joints[name] = value;
  return {{"root_position", vec(p.root_position)}, {"root_rpy", vec(p.root_rpy)}, {"joints", joints}};
}

// Root pose of frame f: the floating root's coordinates, or the fixed base's placement.
void root_pose(const RobotModel& model, const Eigen::VectorXd& x, Eigen::Vector3d& p, Eigen::Vector3d& w,
               Eigen::Matrix3d& R) {
  if (model.base == BaseType::Floating) {
    p = x.head<3>();
    w = x.segment<3>(3);
    R = so3::exp(w);
  } else {
    p = model.base_t;
    R = model.base_R;
    w = so3::log(R);
  }
}

// Indented JSON in which a list of plain values (numbers, names) stays on one line: readable
// for people, without one line per number.
void append_pretty(std::string& out, const json& v, int indent) {
  const std::string pad(static_cast<size_t>(indent) + 2, ' '), close(static_cast<size_t>(indent), ' ');
  if (v.is_object() && !v.empty()) {
    out += "{\n";
    size_t i = 0;
    for (auto it = v.begin(); it != v.end(); ++it, ++i) {
      out += pad;
      out += json(it.key()).dump();
      out += ": ";
      append_pretty(out, it.value(), indent + 2);
      out += i + 1 < v.size() ? ",\n" : "\n";
    }
    out += close + "}";
    return;
  }
  const bool flat = std::all_of(v.begin(), v.end(), [](const json& e) { return e.is_primitive(); });
  if (v.is_array() && !v.empty() && !flat) {
    out += "[\n";
    for (size_t i = 0; i < v.size(); ++i) {
      out += pad;
      append_pretty(out, v[i], indent + 2);
      out += i + 1 < v.size() ? ",\n" : "\n";
    }
    out += close + "]";
    return;
  }
  out += v.dump();  // a plain value, an empty container or a list of plain values
}

std::string csv_text(const TaskSetup& setup, const Trajectory& tr) {
  const RobotModel& model = setup.model;
  const int F = tr.num_frames(), n = model.num_coords(), nr = model.num_root(), C = tr.contacts;
  std::string out;
  out.reserve(static_cast<size_t>(F + 1) * static_cast<size_t>(16 + 3 * n + 7 * C) * 12);
  const std::vector<std::string> cols = trajectory_csv_columns(setup);
  for (size_t c = 0; c < cols.size(); ++c) {
    if (c) out += ',';
    out += cols[c];
  }
  out += '\n';
  const auto sep = [&out](double v) {
    out += ',';
    append_number(out, v);
  };
  for (int i = 0; i < F; ++i) {
    const Eigen::VectorXd x = tr.X.col(i);
    Eigen::Vector3d p, w;
    Eigen::Matrix3d R;
    root_pose(model, x, p, w, R);
    const Eigen::Vector3d rpy = so3::to_rpy(R);
    const Eigen::Vector3d vroot = nr ? Eigen::Vector3d(tr.V.col(i).head<3>()) : Eigen::Vector3d::Zero();
    append_number(out, i * tr.dt);
    for (int m = 0; m < 3; ++m) sep(p(m));
    for (int m = 0; m < 3; ++m) sep(rpy(m));
    for (int m = 0; m < 3; ++m) sep(w(m));
    for (int m = 0; m < 3; ++m) sep(vroot(m));
    for (int j = nr; j < n; ++j) sep(tr.X(j, i));
    for (int j = nr; j < n; ++j) sep(tr.V(j, i));
    for (int j = 0; j < n - nr; ++j) sep(tr.U(j, i));
    for (int c = 0; c < C; ++c) {
      const auto s = static_cast<size_t>(i) * static_cast<size_t>(C) + static_cast<size_t>(c);
      for (int m = 0; m < 3; ++m) sep(tr.contact_position[s](m));
      sep(tr.penetration[s]);
      for (int m = 0; m < 3; ++m) sep(tr.contact_force[s](m));
    }
    for (int m = 0; m < 3; ++m) sep(tr.com(m, i));
    out += '\n';
  }
  return out;
}

// result.json: the top-level sections indented for people, each frame one compact line.
std::string json_text(const TaskSetup& setup, const Trajectory& tr, const json& solver_info) {
  const RobotModel& model = setup.model;
  const int F = tr.num_frames(), nr = model.num_root(), C = tr.contacts;
  const int K = model.num_links();
  KinematicsBatch kin;
  forward_kinematics(model, tr.X, kin);

  std::string out = "{\n";
  const auto section = [&out](const char* key, const json& value) {
    out += "  \"";
    out += key;
    out += "\": ";
    append_pretty(out, value, 2);
    out += ",\n";
  };
  section("schema_version", kResultSchemaVersion);
  section("task", task_json(setup.task));
  section("robot", robot_json(model, setup.contacts));
  section("solver", solver_info.is_null() ? json::object() : solver_info);
  section("dt", tr.dt);
  section("num_frames", F);
  out += "  \"frames\": [\n";
  for (int i = 0; i < F; ++i) {
    json links_p = json::array(), links_q = json::array();
    for (int k = 0; k < K; ++k) {
      links_p.push_back(vec(kin.pos(i, k)));
      Eigen::Quaterniond q(kin.rot(i, k));
      if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // one of the two signs, w >= 0
      links_q.push_back({q.w(), q.x(), q.y(), q.z()});
    }
    json cp = json::array(), cf = json::array(), pen = json::array();
    for (int c = 0; c < C; ++c) {
      const auto s = static_cast<size_t>(i) * static_cast<size_t>(C) + static_cast<size_t>(c);
      cp.push_back(vec(tr.contact_position[s]));
      cf.push_back(vec(tr.contact_force[s]));
      pen.push_back(tr.penetration[s]);
    }
    const json frame = {
        {"time", i * tr.dt},
        {"x", vec(tr.X.col(i))},
        {"v", vec(tr.V.col(i))},
        {"torques", vec(tr.U.col(i))},
        {"root_residual", nr ? vec(tr.root_residual.col(i)) : json::array()},
        {"com", vec(tr.com.col(i))},
        {"link_positions", links_p},
        {"link_quaternions", links_q},
        {"contact_positions", cp},
        {"contact_forces", cf},
        {"penetrations", pen},
    };
    out += "    ";
    out += frame.dump();
    out += i + 1 < F ? ",\n" : "\n";
  }
  out += "  ]\n}\n";
  return out;
}

}  // namespace

std::vector<std::string> trajectory_csv_columns(const TaskSetup& setup) {
  const RobotModel& model = setup.model;
  std::vector<std::string> cols = {"time",      "root_x",     "root_y",   "root_z",  "root_roll",
                                   "root_pitch", "root_yaw",  "root_rx",  "root_ry", "root_rz",
                                   "root_vx",   "root_vy",    "root_vz"};
  const int n = model.num_coords(), nr = model.num_root();
  for (const char* prefix : {"q_", "dq_", "tau_"})
    for (int j = nr; j < n; ++j) cols.push_back(prefix + model.coord_names[static_cast<size_t>(j)]);
  for (const ContactSphere& c : setup.contacts)
    for (const char* suffix : {"_px", "_py", "_pz", "_pen", "_fx", "_fy", "_fz"}) cols.push_back(c.name + suffix);
  for (const char* c : {"com_x", "com_y", "com_z"}) cols.emplace_back(c);
  return cols;
}

// The task's expected outcome (docs/task-format.md, expect); {} when none.
json expect_json(const ExpectSpec& x) {
  json j = json::object();
  if (x.min_distance) j["min_distance"] = *x.min_distance;
  if (x.max_distance) j["max_distance"] = *x.max_distance;
  if (x.final_yaw) {
    j["final_yaw"] = *x.final_yaw;
    j["yaw_tolerance"] = x.yaw_tolerance;
  }
  if (x.min_height_gain) j["min_height_gain"] = *x.min_height_gain;
  if (x.min_apex) j["min_apex"] = *x.min_apex;
  if (x.flight) j["flight"] = *x.flight;
  if (x.final_position) {
    j["final_position"] = vec(*x.final_position);
    j["position_tolerance"] = x.position_tolerance;
  }
  return j;
}

json task_json(const Task& task) {
  const EnvironmentSpec& env = task.environment;
  json stairs = json::array(), boxes = json::array(), objectives = json::array();
  for (const StairsSpec& s : env.stairs)
    stairs.push_back({{"start", vec(s.start)},
                      {"heading", s.heading},
                      {"step_height", s.step_height},
                      {"step_depth", s.step_depth},
                      {"num_steps", s.num_steps},
                      {"smoothing", s.smoothing}});
  for (const BoxSpec& b : env.boxes) boxes.push_back({{"center", vec(b.center)}, {"size", vec(b.size)}, {"yaw", b.yaw}});
  for (const ObjectiveSpec& o : task.objectives) objectives.push_back({{"type", o.type}, {"weight", o.weight}});
  json height_map = nullptr;
  if (env.height_map)
    height_map = {{"file", env.height_map->file}, {"origin", vec(env.height_map->origin)}, {"cell", env.height_map->cell}};
  json package_paths = task.robot.package_paths;
  return {
      {"name", task.name},
      {"description", task.description},
      {"source", task.source},
      {"robot",
       {{"urdf", task.robot.urdf},
        {"package_paths", package_paths},
        {"base", task.robot.base == BaseType::Floating ? "floating" : "fixed"},
        {"initial", pose_json(task.robot.initial)},
        {"final", task.robot.final ? pose_json(*task.robot.final) : json(nullptr)}}},
      {"horizon",
       {{"duration", task.horizon.duration},
        {"dt", task.horizon.dt},
        {"frames", task.horizon.num_frames()},
        {"frames_per_span", task.horizon.frames_per_span}}},
      {"environment",
       {{"ground",
         {{"enabled", env.ground},
          {"height", env.ground_height},
          {"tilt", env.ground_tilt},
          {"tilt_heading", env.ground_tilt_heading}}},
        {"gravity", vec(env.gravity)},
        {"contact",
         {{"stiffness", env.contact.stiffness},
          {"smoothing", env.contact.smoothing},
          {"friction", env.contact.friction},
          {"friction_smoothing", env.contact.friction_smoothing},
          {"damping", env.contact.damping}}},
        {"stairs", stairs},
        {"boxes", boxes},
        {"height_map", height_map}}},
      {"objectives", objectives},
      {"output", {{"directory", task.output.directory}, {"csv", task.output.csv}, {"json", task.output.json}}},
      {"expect", expect_json(task.expect)},
  };
}

json robot_json(const RobotModel& model, const std::vector<ContactSphere>& contacts) {
  const int nr = model.num_root();
  json links = json::array(), masses = json::array(), joints = json::array(), cs = json::array();
  for (const Link& l : model.links) {
    links.push_back(l.name);
    masses.push_back(l.moments.m);
  }
  for (int j = nr; j < model.num_coords(); ++j) joints.push_back(model.coord_names[static_cast<size_t>(j)]);
  for (const ContactSphere& c : contacts)
    cs.push_back({{"name", c.name},
                  {"link", model.links[static_cast<size_t>(c.link)].name},
                  {"position", vec(c.p)},
                  {"radius", c.radius}});
  Eigen::Quaterniond qb(model.base_R);
  if (qb.w() < 0.0) qb.coeffs() = -qb.coeffs();
  return {
      {"name", model.name},
      {"source", model.source},
      {"base", model.base == BaseType::Floating ? "floating" : "fixed"},
      {"base_position", vec(model.base_t)},
      {"base_quaternion", {qb.w(), qb.x(), qb.y(), qb.z()}},
      {"dof", model.num_coords()},
      {"num_actuated", model.num_actuated()},
      {"coordinate_names", model.coord_names},
      {"joint_names", joints},
      {"link_names", links},
      {"link_masses", masses},
      {"total_mass", model.total_mass()},
      {"gravity", vec(model.gravity)},
      {"contacts", cs},
  };
}

void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw InputError(tmp, "", "cannot open for writing");
    f.write(text.data(), static_cast<std::streamsize>(text.size()));
    f.close();
    if (!f) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw std::runtime_error(tmp + ": writing failed (disk full?)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ec2;
    fs::remove(tmp, ec2);
    throw std::runtime_error(path + ": cannot rename " + tmp + " into place: " + ec.message());
  }
}

void write_result(const std::string& dir, const TaskSetup& setup, const Trajectory& trajectory,
                  const json& solver_info, bool csv, bool json_file) {
  if (trajectory.X.rows() != setup.model.num_coords())
    throw std::invalid_argument("write_result: the trajectory does not belong to this robot");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw InputError(dir, "output.directory",
                     "cannot create the output directory" + (ec ? ": " + ec.message() : std::string(": not a folder")));
  if (csv) write_file_atomically((fs::path(dir) / "trajectory.csv").string(), csv_text(setup, trajectory));
  if (json_file) write_file_atomically((fs::path(dir) / "result.json").string(), json_text(setup, trajectory, solver_info));
}

}  // namespace trajopt
