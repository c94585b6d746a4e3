#include "io/task_setup.hpp"

#include <spdlog/spdlog.h>

#include "core/dynamics/terrain_from_task.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "io/height_map_reader.hpp"
#include "core/kinematics/so3.hpp"
#include "io/input_error.hpp"
#include "io/task_reader.hpp"
#include "io/urdf_reader.hpp"

namespace trajopt {

namespace {

SourceLocation where(const Task& task, const std::string& key) {
  const auto it = task.locations.find(key);
  return it == task.locations.end() ? SourceLocation{task.source, 0, 0} : it->second;
}

}  // namespace

Eigen::VectorXd pose_configuration(const RobotModel& model, const PoseSpec& pose) {
  std::vector<std::pair<int, double>> joints;
  for (const auto& [name, value] : pose.joints) {
    const int c = model.find_coord(name);
    if (c >= model.num_root()) joints.emplace_back(c, value);
  }
  return configuration(model, pose.root_position, pose.root_rpy, joints);
}

ProblemInputs TaskSetup::problem_inputs() const {
  ProblemInputs in;
  in.task = &task;
  in.dynamics = dynamics_model();
  in.x_initial = x_initial;
  in.x_final = x_final;
  return in;
}

DynamicsModel TaskSetup::dynamics_model() const {
  DynamicsModel dm;
  dm.robot = &model;
  dm.contacts = contacts;
  dm.terrain = terrain;
  const ContactModelSpec& c = task.environment.contact;
  dm.contact.stiffness = c.stiffness;
  dm.contact.smoothing = c.smoothing;
  dm.contact.friction = c.friction;
  dm.contact.friction_smoothing = c.friction_smoothing;
  dm.contact.damping = c.damping;
  dm.dt = task.horizon.dt;
  if (task.contacts.self_collision) {
    // Exclusions name links or frames (validated); both map to the reduced link they move with.
    std::vector<std::pair<int, int>> excluded;
    for (const auto& [a, b] : task.contacts.self_collision_exclude) {
      const int fa = model.find_frame(a), fb = model.find_frame(b);
      if (fa >= 0 && fb >= 0)
        excluded.emplace_back(model.frames[static_cast<size_t>(fa)].link, model.frames[static_cast<size_t>(fb)].link);
    }
    dm.self_spheres = self_collision_spheres(model);
    dm.self_pairs = self_collision_pairs(model, dm.self_spheres, excluded);
    dm.self_collision.enabled = true;
  }
  dm.finalize();
  return dm;
}

TaskSetup load_task_setup(const std::string& task_path, const std::vector<std::string>& overrides,
                          const std::vector<std::string>& package_path) {
  TaskSetup s;
  s.task = read_task(task_path, overrides);
  UrdfOptions uo;
  uo.package_path = s.task.robot.package_paths;
  uo.package_path.insert(uo.package_path.end(), package_path.begin(), package_path.end());
  s.model = load_robot(s.task.robot.urdf, s.task.robot.base, uo);
  s.model.gravity = s.task.environment.gravity;
  if (s.model.base == BaseType::Fixed) {
    s.model.base_R = so3::from_rpy(s.task.robot.initial.root_rpy);
    s.model.base_t = s.task.robot.initial.root_position;
  }
  validate_task_names(s.task, s.model);

  for (size_t i = 0; i < s.task.contacts.links.size(); ++i) {
    const std::string& name = s.task.contacts.links[i];
    auto spheres = spheres_from_collision(s.model, name);
    if (spheres.empty()) {
      const SourceLocation loc = where(s.task, "contacts.links." + std::to_string(i));
      throw InputError(loc.file, loc.line, loc.column, "contacts.links." + std::to_string(i),
                       "link '" + name + "' has no collision geometry to place contact spheres on; list spheres under contacts.spheres instead");
    }
    s.contacts.insert(s.contacts.end(), spheres.begin(), spheres.end());
  }
  for (size_t i = 0; i < s.task.contacts.spheres.size(); ++i) {
    const ListedSphere& ls = s.task.contacts.spheres[i];
    const int f = s.model.find_frame(ls.link);
    const Frame& fr = s.model.frames[static_cast<size_t>(f)];
    ContactSphere cs;
    cs.name = ls.link + "/listed" + std::to_string(i);
    cs.link = fr.link;
    cs.p = fr.R * ls.position + fr.t;
    cs.radius = ls.radius;
    s.contacts.push_back(cs);
  }
  std::vector<TerrainHeightMap> maps;
  if (s.task.environment.height_map) maps.push_back(read_height_map(*s.task.environment.height_map));
  s.terrain = terrain_from_task(s.task.environment, maps);
  s.x_initial = pose_configuration(s.model, s.task.robot.initial);
  if (s.task.robot.final) s.x_final = pose_configuration(s.model, *s.task.robot.final);
  return s;
}

}  // namespace trajopt
