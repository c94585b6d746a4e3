// validate_task_names (declared in io/task_reader.hpp): the checks that need the loaded robot.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <string>
#include <string_view>
#include <vector>

#include "io/input_error.hpp"
#include "io/name_suggestion.hpp"
#include "io/task_reader.hpp"

namespace trajopt {

namespace {

constexpr std::size_t kMaxListed = 30;  // more names than this help nobody read the message

// "did you mean 'x'? The robot's joints: a, b, ... (and 12 more)".
std::string suggest(const std::string& name, const std::vector<std::string>& valid, std::string_view what) {
  std::string out;
  if (const auto best = closest_name(name, valid)) out += fmt::format("did you mean '{}'? ", *best);
  if (valid.empty()) return out + fmt::format("the robot has no {}", what);
  out += fmt::format("the robot's {}: ", what);
  for (std::size_t i = 0; i < valid.size() && i < kMaxListed; ++i) {
    if (i > 0) out += ", ";
    out += valid[i];
  }
  if (valid.size() > kMaxListed) out += fmt::format(" (and {} more)", valid.size() - kMaxListed);
  return out;
}

class NameChecker {
 public:
  NameChecker(const Task& task, const RobotModel& model) : task_(task), model_(model) {
    for (int c = model.num_root(); c < model.num_coords(); ++c) {
      joints_.push_back(model.coord_names[static_cast<std::size_t>(c)]);
    }
    // Frames cover every URDF link, merged ones included; the reduced links are added in case a
    // model lists them only once.
    for (const auto& f : model.frames) frames_.push_back(f.name);
    for (const auto& l : model.links) {
      if (std::find(frames_.begin(), frames_.end(), l.name) == frames_.end()) frames_.push_back(l.name);
    }
  }

  void joints(const std::map<std::string, double>& values, const std::string& prefix) const {
    for (const auto& entry : values) {
      const std::string& name = entry.first;
      const int c = model_.find_coord(name);
      // Root coordinates ("root_x", ...) are set through root_position / root_rpy, not as joints.
      if (c < model_.num_root()) {
        fail(prefix + "." + name,
             fmt::format("unknown joint '{}'; {}", name, suggest(name, joints_, "moving joints")));
      }
    }
  }

  // Every URDF link is a frame (merged ones included), so frames are the names to accept;
  // reduced links are accepted too unless the caller needs a frame index.
  void frame(const std::string& name, const std::string& key, bool frame_only = false) const {
    const bool known = model_.find_frame(name) >= 0 || (!frame_only && model_.find_link(name) >= 0);
    if (!known) {
      fail(key, fmt::format("unknown link or frame '{}'; {}", name, suggest(name, frames_, "links and frames")));
    }
  }

 private:
  [[noreturn]] void fail(const std::string& key, const std::string& message) const {
    const auto it = task_.locations.find(key);
    if (it == task_.locations.end()) throw InputError(task_.source, key, message);
    throw InputError(it->second.file, it->second.line, it->second.column, key, message);
  }

  const Task& task_;
  const RobotModel& model_;
  std::vector<std::string> joints_;
  std::vector<std::string> frames_;
};

}  // namespace

void validate_task_names(const Task& task, const RobotModel& model) {
  const NameChecker check(task, model);
  check.joints(task.robot.initial.joints, "robot.initial.joints");
  // A final pose without its own joints copies the initial ones: checked above already.
  if (task.robot.final && task.locations.count("robot.final.joints") != 0) {
    check.joints(task.robot.final->joints, "robot.final.joints");
  }
  for (std::size_t i = 0; i < task.contacts.links.size(); ++i) {
    check.frame(task.contacts.links[i], fmt::format("contacts.links.{}", i));
  }
  for (std::size_t i = 0; i < task.contacts.spheres.size(); ++i) {
    // io/task_setup.cpp places listed spheres through the frame index.
    check.frame(task.contacts.spheres[i].link, fmt::format("contacts.spheres.{}.link", i), true);
  }
  for (std::size_t i = 0; i < task.contacts.self_collision_exclude.size(); ++i) {
    const auto& [a, b] = task.contacts.self_collision_exclude[i];
    check.frame(a, fmt::format("contacts.self_collision_exclude.{}.0", i));
    check.frame(b, fmt::format("contacts.self_collision_exclude.{}.1", i));
  }
  for (std::size_t i = 0; i < task.objectives.size(); ++i) {
    const ObjectiveSpec& o = task.objectives[i];
    const std::string key = fmt::format("objectives.{}", i);
    if (o.type == "frame_target") check.frame(o.frame, key + ".frame");
    // Defaulted nominal joints are the initial pose's, checked above.
    if (o.type == "nominal_pose" && task.locations.count(key + ".joints") != 0)
      check.joints(o.joints, key + ".joints");
  }
}

}  // namespace trajopt
