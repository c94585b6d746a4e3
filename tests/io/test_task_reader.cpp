// Task files (schema version 1): reading, defaults, unit conversion, path resolution, every
// kind of input error with its file:line:column and key path, --set overrides, and the name
// checks against a robot model.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/optim/multiplier_update.hpp"
#include "core/optim/weight_schedule.hpp"
#include "io/input_error.hpp"
#include "io/task_reader.hpp"

namespace trajopt {
namespace {

namespace fs = std::filesystem;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

const char* const kMinimal = R"(schema_version: 1
robot:
  urdf: robot.urdf
horizon:
  duration: 1.0
)";

// 1-based line and column of the character `offset` into the first match of `needle`; the
// expected locations are computed from the text itself so the tests say what they mean.
std::pair<int, int> where(const std::string& text, const std::string& needle, std::size_t offset = 0) {
  const std::size_t pos = text.find(needle);
  EXPECT_NE(pos, std::string::npos) << needle;
  if (pos == std::string::npos) return {0, 0};
  const std::size_t at = pos + offset;
  int line = 1;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < at; ++i) {
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  }
  return {line, static_cast<int>(at - line_start) + 1};
}

class TaskReader : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = fmt::format("trajopt_task_reader_{}_{}", info->test_suite_name(), info->name());
    for (char& c : name) {
      if (c == '/') c = '_';
    }
    dir_ = fs::path(::testing::TempDir()) / name;
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    write("robot.urdf", "<robot name=\"dummy\"/>\n");
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p.string();
  }

  // Expects read_task to throw an InputError whose message starts with "file:line:col: key: "
  // and contains `message`.
  void expect_error(const std::string& text, const std::string& needle, std::size_t offset, const std::string& key,
                    const std::string& message, const std::vector<std::string>& overrides = {}) const {
    const std::string file = write("task.yaml", text);
    const auto [line, column] = where(text, needle, offset);
    expect_error_at(file, overrides, fmt::format("{}:{}:{}: {}: ", file, line, column, key), message);
  }

  static void expect_error_at(const std::string& file, const std::vector<std::string>& overrides,
                              const std::string& prefix, const std::string& message) {
    try {
      (void)read_task(file, overrides);
      ADD_FAILURE() << "no InputError; expected " << prefix << message;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(prefix, 0), 0u) << "what(): " << what << "\nexpected prefix: " << prefix;
      EXPECT_NE(what.find(message), std::string::npos) << "what(): " << what << "\nexpected: " << message;
    }
  }

  fs::path dir_;
};

TEST_F(TaskReader, FullFileRoundTrips) {
  const std::string text = R"(schema_version: 1
name: spider_walk
description: "The spider walks 2 m forward in 4 s"
robot:
  urdf: ../robots/robot.urdf
  package_paths: [pkgs, /]
  base: floating
  initial:
    root_position: [0, 0, 0.12]
    root_rpy_deg: [0, 0, 90]
    joints: {hip: 0.5, knee: -1.0}
  final:
    root_position: [2, 0, 0.12]
horizon: {duration: 4.0, dt: 0.01, frames_per_span: 5}
environment:
  ground: {height: 0.05, tilt_deg: 10, tilt_heading_deg: 90, enabled: true}
  contact: {stiffness: 3.0e4, smoothing: 0.004, friction: 0.7, friction_smoothing: 0.03, damping: 0.5}
  gravity: [0, 0, -9.8]
  stairs:
    - {start: [1, 0.5], heading_deg: 180, step_height: 0.12, step_depth: 0.25, num_steps: 3, smoothing: 0.02}
  boxes:
    - {center: [3, 0, 0.1], size: [0.4, 0.5, 0.2], yaw: 0.5}
  height_map: {file: terrain.csv, origin: [-1, -2], cell: 0.1}
contacts:
  links: [foot, shin]
  spheres:
    - {link: shin, position: [0, 0, -0.1], radius: 0.03}
  self_collision: true
  self_collision_exclude: [[thigh, shin]]
objectives:
  - {type: torque, weight: 1.0e-3}
  - {type: root_velocity, weight: 10, velocity: [0.5, 0, 0], yaw_rate_deg: 10}
  - {type: com_velocity, velocity: [0.2, 0, 0], ramp: 0.25}
  - {type: root_height, weight: 1, height: 0.15}
  - {type: upright, weight: 2}
  - {type: heading, weight: 3, yaw_deg: -90}
  - type: frame_target
    weight: 100
    frame: foot
    waypoints:
      - {time: 1.0, position: [0.1, 0.2, 0.3]}
      - {time: 2.5, position: [0.4, 0.5, 0.6]}
  - {type: nominal_pose, weight: 0.1, joints: {knee: -0.5}}
  - {type: nominal_pose, weight: 0.2}
  - {type: smoothness, weight: 1e-4}
  - {type: torque_limit, weight: 10}
solver: {max_iterations: 50, tol_constraint: 1e-4, tol_stationarity: 1e-7, tol_relative_decrease: 1e-9,
         initial_damping: 1e-2, device: cpu, threads: 4, warm_start: prev/result.json, seed: 7, initial_noise: 0.01}
output:
  directory: results/walk
  csv: false
  json: true
  render: {enabled: true, fps: 60, width: 640, height: 480, camera: fixed}
)";
  write("robots/robot.urdf", "<robot name=\"dummy\"/>\n");
  write("tasks/terrain.csv", "0,0\n0,0\n");
  write("tasks/prev/result.json", "{}\n");
  fs::create_directories(dir_ / "tasks" / "pkgs");
  const std::string file = write("tasks/walk.yaml", text);
  const Task t = read_task(file);
  const fs::path tasks = fs::absolute(dir_ / "tasks").lexically_normal();

  EXPECT_EQ(t.schema_version, 1);
  EXPECT_EQ(t.name, "spider_walk");
  EXPECT_EQ(t.description, "The spider walks 2 m forward in 4 s");
  EXPECT_EQ(t.source, (tasks / "walk.yaml").string());

  EXPECT_EQ(t.robot.urdf, fs::absolute(dir_ / "robots" / "robot.urdf").lexically_normal().string());
  ASSERT_EQ(t.robot.package_paths.size(), 2u);
  EXPECT_EQ(t.robot.package_paths[0], (tasks / "pkgs").string());
  EXPECT_EQ(t.robot.package_paths[1], "/");
  EXPECT_EQ(t.robot.base, BaseType::Floating);
  EXPECT_EQ(t.robot.initial.root_position, Eigen::Vector3d(0, 0, 0.12));
  EXPECT_NEAR(t.robot.initial.root_rpy.z(), std::numbers::pi / 2, 1e-12);
  EXPECT_EQ(t.robot.initial.root_rpy.x(), 0.0);
  EXPECT_EQ(t.robot.initial.joints.size(), 2u);
  EXPECT_EQ(t.robot.initial.joints.at("hip"), 0.5);
  EXPECT_EQ(t.robot.initial.joints.at("knee"), -1.0);
  // The final pose keeps what it does not restate from the initial one.
  ASSERT_TRUE(t.robot.final.has_value());
  EXPECT_EQ(t.robot.final->root_position, Eigen::Vector3d(2, 0, 0.12));
  EXPECT_NEAR(t.robot.final->root_rpy.z(), std::numbers::pi / 2, 1e-12);
  EXPECT_EQ(t.robot.final->joints, t.robot.initial.joints);

  EXPECT_EQ(t.horizon.duration, 4.0);
  EXPECT_EQ(t.horizon.dt, 0.01);
  EXPECT_EQ(t.horizon.frames_per_span, 5);
  EXPECT_EQ(t.horizon.num_frames(), 401);

  const EnvironmentSpec& env = t.environment;
  EXPECT_EQ(env.ground_height, 0.05);
  EXPECT_NEAR(env.ground_tilt, 10 * kDeg, 1e-15);
  EXPECT_NEAR(env.ground_tilt_heading, 90 * kDeg, 1e-15);
  EXPECT_TRUE(env.ground);
  EXPECT_EQ(env.contact.stiffness, 3.0e4);
  EXPECT_EQ(env.contact.smoothing, 0.004);
  EXPECT_EQ(env.contact.friction, 0.7);
  EXPECT_EQ(env.contact.friction_smoothing, 0.03);
  EXPECT_EQ(env.contact.damping, 0.5);
  EXPECT_EQ(env.gravity, Eigen::Vector3d(0, 0, -9.8));
  ASSERT_EQ(env.stairs.size(), 1u);
  EXPECT_EQ(env.stairs[0].start, Eigen::Vector2d(1, 0.5));
  EXPECT_NEAR(env.stairs[0].heading, std::numbers::pi, 1e-12);
  EXPECT_EQ(env.stairs[0].step_height, 0.12);
  EXPECT_EQ(env.stairs[0].step_depth, 0.25);
  EXPECT_EQ(env.stairs[0].num_steps, 3);
  EXPECT_EQ(env.stairs[0].smoothing, 0.02);
  ASSERT_EQ(env.boxes.size(), 1u);
  EXPECT_EQ(env.boxes[0].center, Eigen::Vector3d(3, 0, 0.1));
  EXPECT_EQ(env.boxes[0].size, Eigen::Vector3d(0.4, 0.5, 0.2));
  EXPECT_EQ(env.boxes[0].yaw, 0.5);  // given in radians: no conversion
  ASSERT_TRUE(env.height_map.has_value());
  EXPECT_EQ(env.height_map->file, (tasks / "terrain.csv").string());
  EXPECT_EQ(env.height_map->origin, Eigen::Vector2d(-1, -2));
  EXPECT_EQ(env.height_map->cell, 0.1);

  EXPECT_EQ(t.contacts.links, (std::vector<std::string>{"foot", "shin"}));
  ASSERT_EQ(t.contacts.spheres.size(), 1u);
  EXPECT_EQ(t.contacts.spheres[0].link, "shin");
  EXPECT_EQ(t.contacts.spheres[0].position, Eigen::Vector3d(0, 0, -0.1));
  EXPECT_EQ(t.contacts.spheres[0].radius, 0.03);
  EXPECT_TRUE(t.contacts.self_collision);
  ASSERT_EQ(t.contacts.self_collision_exclude.size(), 1u);
  EXPECT_EQ(t.contacts.self_collision_exclude[0], (std::pair<std::string, std::string>{"thigh", "shin"}));

  ASSERT_EQ(t.objectives.size(), 11u);
  const auto& o = t.objectives;
  EXPECT_EQ(o[0].type, "torque");
  EXPECT_EQ(o[0].weight, 1e-3);
  EXPECT_EQ(o[1].type, "root_velocity");
  EXPECT_EQ(o[1].weight, 10.0);
  EXPECT_EQ(o[1].velocity, Eigen::Vector3d(0.5, 0, 0));
  EXPECT_TRUE(o[1].has_yaw_rate);
  EXPECT_NEAR(o[1].yaw_rate, 10 * kDeg, 1e-15);
  EXPECT_EQ(o[1].ramp, kDefaultVelocityRamp);  // default
  EXPECT_EQ(o[2].type, "com_velocity");
  EXPECT_EQ(o[2].ramp, 0.25);
  EXPECT_EQ(o[2].weight, 1.0);  // default
  EXPECT_EQ(o[2].velocity, Eigen::Vector3d(0.2, 0, 0));
  EXPECT_FALSE(o[2].has_yaw_rate);
  EXPECT_EQ(o[3].height, 0.15);
  EXPECT_EQ(o[4].type, "upright");
  EXPECT_EQ(o[4].weight, 2.0);
  EXPECT_NEAR(o[5].yaw, -std::numbers::pi / 2, 1e-12);
  EXPECT_EQ(o[6].type, "frame_target");
  EXPECT_EQ(o[6].frame, "foot");
  ASSERT_EQ(o[6].waypoints.size(), 2u);
  EXPECT_EQ(o[6].waypoints[1].time, 2.5);
  EXPECT_EQ(o[6].waypoints[1].position, Eigen::Vector3d(0.4, 0.5, 0.6));
  EXPECT_EQ(o[7].joints, (std::map<std::string, double>{{"knee", -0.5}}));
  EXPECT_EQ(o[8].joints, t.robot.initial.joints);  // default: the initial pose
  EXPECT_EQ(o[9].type, "smoothness");
  EXPECT_EQ(o[9].weight, 1e-4);
  EXPECT_EQ(o[10].type, "torque_limit");
  const auto [ol, oc] = where(text, "type: frame_target");
  EXPECT_EQ(o[6].where.line, ol);
  EXPECT_EQ(o[6].where.column, oc);
  EXPECT_EQ(o[6].where.file, file);

  EXPECT_EQ(t.solver.max_iterations, 50);
  EXPECT_EQ(t.solver.tol_constraint, 1e-4);
  EXPECT_EQ(t.solver.tol_stationarity, 1e-7);
  EXPECT_EQ(t.solver.tol_relative_decrease, 1e-9);
  EXPECT_EQ(t.solver.initial_damping, 1e-2);
  EXPECT_EQ(t.solver.device, Device::Cpu);
  EXPECT_EQ(t.solver.threads, 4);
  EXPECT_EQ(t.solver.warm_start, (tasks / "prev" / "result.json").string());
  EXPECT_EQ(t.solver.seed, 7);
  EXPECT_EQ(t.solver.initial_noise, 0.01);

  EXPECT_EQ(t.output.directory, (tasks / "results" / "walk").string());
  EXPECT_FALSE(t.output.csv);
  EXPECT_TRUE(t.output.json);
  EXPECT_TRUE(t.output.render.enabled);
  EXPECT_EQ(t.output.render.fps, 60.0);
  EXPECT_EQ(t.output.render.width, 640);
  EXPECT_EQ(t.output.render.height, 480);
  EXPECT_EQ(t.output.render.camera, "fixed");

  // Locations: 1-based, at the key for mapping entries and at the entry for list entries.
  const auto expect_at = [&](const std::string& key, const std::string& needle, std::size_t offset = 0) {
    const auto [line, column] = where(text, needle, offset);
    ASSERT_EQ(t.locations.count(key), 1u) << key;
    EXPECT_EQ(t.locations.at(key).file, file) << key;
    EXPECT_EQ(t.locations.at(key).line, line) << key;
    EXPECT_EQ(t.locations.at(key).column, column) << key;
  };
  expect_at("schema_version", "schema_version");
  expect_at("robot.initial.joints.knee", "knee: -1.0");
  expect_at("horizon.dt", "dt: 0.01");
  expect_at("contacts.links.1", "shin]");
  expect_at("objectives.6.waypoints.1.time", "time: 2.5");
  expect_at("objectives.7", "{type: nominal_pose, weight: 0.1");
  expect_at("contacts.self_collision_exclude.0.1", "shin]]");
  expect_at("output.render.camera", "camera: fixed");
}

// A weight schedule: one weight per solve, the first one also the objective's weight; objectives
// without one keep their weight (core/optim/weight_schedule.hpp applies the stages).
TEST_F(TaskReader, ReadsWeightSchedules) {
  Task t = read_task(write("sched.yaml", std::string(kMinimal) +
                                           "objectives:\n  - {type: torque, weight: 0.5}\n"
                                           "  - {type: smoothness, schedule: [1.0e3, 1.0e4, 3.0e4]}\n"));
  ASSERT_EQ(t.objectives.size(), 2u);
  EXPECT_TRUE(t.objectives[0].schedule.empty());
  EXPECT_EQ(t.objectives[1].schedule, (std::vector<double>{1e3, 1e4, 3e4}));
  EXPECT_EQ(t.objectives[1].weight, 1e3);
  EXPECT_EQ(weight_stages(t), 3);
  set_weight_stage(t, 2);
  EXPECT_EQ(t.objectives[1].weight, 3e4);
  EXPECT_EQ(t.objectives[0].weight, 0.5);
  EXPECT_THROW(set_weight_stage(t, 3), std::out_of_range);
  t.objectives[1].schedule.clear();
  EXPECT_EQ(weight_stages(t), 1) << "no schedule: one solve";
}

// An augmented limit objective (core/optim/multiplier_update.hpp) adds solver.augmented_rounds
// solves after its schedule; without one there are none, whatever the rounds say.
TEST_F(TaskReader, ReadsAugmentedObjectives) {
  Task t = read_task(write("aug.yaml", std::string(kMinimal) +
                                         "solver: {augmented_rounds: 2}\n"
                                         "objectives:\n  - {type: torque_limit, weight: 10, augmented: true}\n"
                                         "  - {type: joint_limit, schedule: [1, 10], augmented: false}\n"));
  ASSERT_EQ(t.objectives.size(), 2u);
  EXPECT_TRUE(t.objectives[0].augmented);
  EXPECT_FALSE(t.objectives[1].augmented);
  EXPECT_EQ(t.solver.augmented_rounds, 2);
  EXPECT_EQ(augmented_rounds(t), 2);
  t.objectives[0].augmented = false;
  EXPECT_EQ(augmented_rounds(t), 0);
  EXPECT_EQ(Task().solver.augmented_rounds, 8) << "the default";
}

TEST_F(TaskReader, ReadsTheSecondOrderCorrectionSwitch) {
  EXPECT_TRUE(Task().solver.second_order_correction) << "the default";
  const Task t = read_task(write("soc.yaml", std::string(kMinimal) + "solver: {second_order_correction: false}\n"));
  EXPECT_FALSE(t.solver.second_order_correction);
}

// slip_limit takes its allowed speed from `speed` (m/s), default half the report's threshold, and
// may be augmented.
TEST_F(TaskReader, ReadsSlipLimitsAllowedSpeed) {
  const Task t = read_task(write("slip.yaml", std::string(kMinimal) +
                                                "objectives:\n  - {type: slip_limit, weight: 10, speed: 0.04, augmented: true}\n"
                                                "  - {type: slip_limit, weight: 1}\n"));
  ASSERT_EQ(t.objectives.size(), 2u);
  EXPECT_EQ(t.objectives[0].slip_speed, 0.04);
  EXPECT_TRUE(t.objectives[0].augmented);
  EXPECT_EQ(t.objectives[1].slip_speed, kDefaultSlipSpeed);
  EXPECT_EQ(kDefaultSlipSpeed, 0.025);
}

TEST_F(TaskReader, Defaults) {
  const std::string file = write("my-task.yaml", kMinimal);
  const Task t = read_task(file);
  EXPECT_EQ(t.name, "my-task");  // the file's stem
  EXPECT_EQ(t.description, "");
  EXPECT_EQ(t.robot.base, BaseType::Floating);
  EXPECT_TRUE(t.robot.package_paths.empty());
  EXPECT_EQ(t.robot.initial.root_position, Eigen::Vector3d::Zero());
  EXPECT_EQ(t.robot.initial.root_rpy, Eigen::Vector3d::Zero());
  EXPECT_TRUE(t.robot.initial.joints.empty());
  EXPECT_FALSE(t.robot.final.has_value());
  EXPECT_EQ(t.horizon.duration, 1.0);
  EXPECT_EQ(t.horizon.dt, 0.01);
  EXPECT_EQ(t.horizon.frames_per_span, 4);
  const EnvironmentSpec env;
  EXPECT_EQ(t.environment.ground, true);
  EXPECT_EQ(t.environment.ground_height, 0.0);
  EXPECT_EQ(t.environment.ground_tilt, 0.0);
  EXPECT_EQ(t.environment.contact.stiffness, env.contact.stiffness);
  EXPECT_EQ(t.environment.contact.smoothing, env.contact.smoothing);
  EXPECT_EQ(t.environment.contact.friction, env.contact.friction);
  EXPECT_EQ(t.environment.gravity, Eigen::Vector3d(0, 0, -9.81));
  EXPECT_TRUE(t.environment.stairs.empty());
  EXPECT_TRUE(t.environment.boxes.empty());
  EXPECT_FALSE(t.environment.height_map.has_value());
  EXPECT_TRUE(t.contacts.links.empty());
  EXPECT_FALSE(t.contacts.self_collision);
  EXPECT_TRUE(t.objectives.empty());
  EXPECT_EQ(t.solver.max_iterations, 100);
  EXPECT_EQ(t.solver.device, Device::Auto);
  EXPECT_EQ(t.solver.threads, 0);
  EXPECT_EQ(t.solver.warm_start, "");
  // Results go under the working directory, not beside the task file.
  EXPECT_EQ(t.output.directory, (fs::current_path() / "out" / "my-task").lexically_normal().string());
  EXPECT_TRUE(t.output.csv);
  EXPECT_TRUE(t.output.json);
  EXPECT_FALSE(t.output.render.enabled);
  EXPECT_EQ(t.output.render.fps, 30.0);
  EXPECT_EQ(t.output.render.camera, "follow");
}

TEST_F(TaskReader, ObjectiveDefaultsFollowTheInitialPose) {
  const std::string file = write("task.yaml", std::string(kMinimal) + R"(  dt: 0.02
objectives:
  - {type: root_height}
  - {type: heading}
  - {type: nominal_pose}
)");
  const Task t = read_task(file, {"robot.initial.root_position=[0, 0, 0.3]",
                                  "robot.initial.root_rpy_deg=[0, 0, 30]", "robot.initial.joints={a: 0.25}"});
  ASSERT_EQ(t.objectives.size(), 3u);
  EXPECT_EQ(t.horizon.dt, 0.02);
  EXPECT_EQ(t.objectives[0].height, 0.3);
  EXPECT_NEAR(t.objectives[1].yaw, 30 * kDeg, 1e-15);
  EXPECT_EQ(t.objectives[2].joints, (std::map<std::string, double>{{"a", 0.25}}));
}

TEST_F(TaskReader, ExpectSection) {
  Task t = read_task(write("e.yaml", std::string(kMinimal) +
                                         "expect: {min_distance: 1.5, final_yaw_deg: 90, flight: true, "
                                         "final_position: [1, 2, 0.3], position_tolerance: 0.02}\n"));
  ASSERT_TRUE(t.expect.min_distance && t.expect.final_yaw && t.expect.flight && t.expect.final_position);
  EXPECT_EQ(*t.expect.min_distance, 1.5);
  EXPECT_NEAR(*t.expect.final_yaw, M_PI / 2, 1e-12);
  EXPECT_NEAR(t.expect.yaw_tolerance, 10.0 * M_PI / 180.0, 1e-12);  // the default
  EXPECT_TRUE(*t.expect.flight);
  EXPECT_EQ(*t.expect.final_position, Eigen::Vector3d(1, 2, 0.3));
  EXPECT_EQ(t.expect.position_tolerance, 0.02);
  EXPECT_FALSE(t.expect.max_distance || t.expect.min_height_gain || t.expect.min_apex);
  EXPECT_TRUE(read_task(write("none.yaml", kMinimal)).expect.empty());
}

TEST_F(TaskReader, NameFromAnUnusableStemIsSanitized) {
  const Task t = read_task(write("my task.yaml", kMinimal));
  EXPECT_EQ(t.name, "my_task");
}

TEST_F(TaskReader, QuotedAndTaggedScalars) {
  // A YAML number may carry an explicit tag; 1e3 is an integer where one is expected.
  const std::string file = write("task.yaml", std::string(kMinimal) + R"(  dt: !!float 0.02
solver: {max_iterations: 1e3, seed: +3}
name: '123'
)");
  const Task t = read_task(file);
  EXPECT_EQ(t.horizon.dt, 0.02);
  EXPECT_EQ(t.solver.max_iterations, 1000);
  EXPECT_EQ(t.solver.seed, 3);
  EXPECT_EQ(t.name, "123");
}

#ifdef TRAJOPT_SOURCE_DIR
// The complete example of docs/task-format.md must stay a valid task.
TEST_F(TaskReader, DocumentedExampleIsValid) {
  const fs::path source = TRAJOPT_SOURCE_DIR;
  std::ifstream in(source / "docs" / "task-format.md");
  ASSERT_TRUE(in) << "docs/task-format.md not found";
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string doc = buf.str();
  const std::size_t begin = doc.find("```yaml\n");
  ASSERT_NE(begin, std::string::npos);
  const std::size_t end = doc.find("```", begin + 8);
  ASSERT_NE(end, std::string::npos);
  const std::string file = write("tasks/example.yaml", doc.substr(begin + 8, end - begin - 8));
  const std::string urdf = (source / "robots" / "spider.urdf").string();
  ASSERT_TRUE(fs::exists(urdf));
  const Task t = read_task(file, {"robot.urdf=" + urdf});
  EXPECT_EQ(t.name, "spider_walk");
  EXPECT_EQ(t.horizon.num_frames(), 401);
  EXPECT_EQ(t.contacts.links.size(), 4u);
  EXPECT_EQ(t.objectives.size(), 8u);
  ASSERT_TRUE(t.robot.final.has_value());
  EXPECT_EQ(t.robot.final->joints, t.robot.initial.joints);
}
#endif

// ---- errors ----------------------------------------------------------------------------------

struct ErrorCase {
  const char* test;
  std::string yaml;
  std::string needle;  // the error points at this text ...
  std::size_t offset;  // ... this many characters in
  std::string key;
  std::string message;
};

std::string minimal_with(const std::string& extra) { return std::string(kMinimal) + extra; }

// kMinimal ends inside `horizon:`, so an appended indented key lands there.
std::vector<ErrorCase> error_cases() {
  return {
      {"UnknownRootKey", minimal_with("horizn: {dt: 0.1}\n"), "horizn", 0, "horizn",
       "unknown key 'horizn' in the task file; allowed keys: schema_version, name, description, robot, horizon"},
      {"UnknownNestedKey", minimal_with("  dtt: 0.1\n"), "dtt", 0, "horizon.dtt",
       "unknown key 'dtt' in 'horizon'; allowed keys: duration, dt, frames_per_span"},
      {"NotANumber", minimal_with("  dt: abc\n"), "abc", 0, "horizon.dt", "expected a number, got 'abc'"},
      {"QuotedNumber", minimal_with("  dt: \"0.1\"\n"), "\"0.1\"", 0, "horizon.dt",
       "expected a number, got the quoted string \"0.1\""},
      {"ListForNumber", minimal_with("  dt: [1, 2]\n"), "[1, 2]", 0, "horizon.dt",
       "expected a number, got a list of 2 entries"},
      {"NotABool", minimal_with("output: {csv: yes}\n"), "yes", 0, "output.csv",
       "expected true or false, got 'yes'"},
      {"NotAnInteger", minimal_with("  frames_per_span: 4.5\n"), "4.5", 0, "horizon.frames_per_span",
       "expected an integer, got '4.5'"},
      {"WrongVectorLength", minimal_with("environment: {gravity: [0, -9.81]}\n"), "[0, -9.81]", 0,
       "environment.gravity", "expected a list of 3 numbers [x, y, z], got a list of 2 entries"},
      {"BadVectorEntry", minimal_with("environment: {gravity: [0, 0, x]}\n"), "x]", 0, "environment.gravity.2",
       "expected a number, got 'x'"},
      {"NotAMapping", minimal_with("environment: 3\n"), "3\n", 0, "environment", "expected a mapping with keys"},
      {"ZeroDt", minimal_with("  dt: 0\n"), "dt: 0", 4, "horizon.dt", "must be > 0, got '0'"},
      {"NegativeDuration", "schema_version: 1\nrobot: {urdf: robot.urdf}\nhorizon: {duration: -2}\n", "-2", 0,
       "horizon.duration", "must be > 0, got '-2'"},
      {"DurationNotMultipleOfDt", minimal_with("  dt: 0.3\n"), "0.3", 0, "horizon.dt",
       "duration 1 s is not a whole number of dt = 0.3 s steps (3.33333)"},
      {"DurationNotMultipleOfDefaultDt",
       "schema_version: 1\nrobot: {urdf: robot.urdf}\nhorizon: {duration: 1.005}\n", "1.005", 0,
       "horizon.duration", "is not a whole number of dt = 0.01 s steps"},
      {"TooShortForOneSpan", minimal_with("  dt: 0.5\n"), "0.5", 0, "horizon.dt", "at least one knot span"},
      {"TooManyFrames", minimal_with("  dt: 1e-7\n"), "1e-7", 0, "horizon.dt", "at most 1000000 are allowed"},
      {"FramesPerSpanBelowTwo", minimal_with("  frames_per_span: 1\n"), "frames_per_span: 1", 17,
       "horizon.frames_per_span", "must be an integer >= 2, got '1'"},
      {"NegativeStiffness", minimal_with("environment:\n  contact: {stiffness: -1}\n"), "-1", 0,
       "environment.contact.stiffness", "must be >= 0, got '-1'"},
      {"NegativeFriction", minimal_with("environment:\n  contact: {friction: -0.5}\n"), "-0.5", 0,
       "environment.contact.friction", "must be >= 0, got '-0.5'"},
      {"ZeroSmoothing", minimal_with("environment:\n  contact: {smoothing: 0.0}\n"), "0.0}", 0,
       "environment.contact.smoothing", "must be > 0"},
      {"ZeroFps", minimal_with("output:\n  render: {fps: 0}\n"), "0}", 0, "output.render.fps", "must be > 0"},
      {"SteepGround", minimal_with("environment:\n  ground: {tilt_deg: 90}\n"), "90", 0,
       "environment.ground.tilt_deg", "less than 90 degrees"},
      {"BoxWithoutSize", minimal_with("environment:\n  boxes:\n    - {center: [1, 0, 0]}\n"), "{center", 0,
       "environment.boxes.0.size", "missing required key 'size' in 'environment.boxes.0'"},
      {"NaN", minimal_with("  dt: .nan\n"), ".nan", 0, "horizon.dt", "must be a finite number, got '.nan'"},
      {"Infinity", minimal_with("environment: {gravity: [0, 0, -.inf]}\n"), "-.inf", 0, "environment.gravity.2",
       "must be a finite number, got '-.inf'"},
      {"Overflow", minimal_with("  dt: 1e999\n"), "1e999", 0, "horizon.dt", "must be a finite number"},
      {"MissingUrdfKey", "schema_version: 1\nrobot:\n  base: fixed\nhorizon: {duration: 1}\n", "base", 0,
       "robot.urdf", "missing required key 'urdf' in 'robot'"},
      {"MissingHorizon", "schema_version: 1\nrobot: {urdf: robot.urdf}\n", "schema_version", 0, "horizon",
       "missing required key 'horizon' in the task file"},
      {"MissingDuration", "schema_version: 1\nrobot: {urdf: robot.urdf}\nhorizon: {dt: 0.1}\n", "{dt", 0,
       "horizon.duration", "missing required key 'duration' in 'horizon'"},
      {"MissingUrdfFile", "schema_version: 1\nrobot: {urdf: nowhere/robot.urdf}\nhorizon: {duration: 1}\n",
       "nowhere", 0, "robot.urdf", "URDF file not found: "},
      {"MissingHeightMapFile", minimal_with("environment:\n  height_map: {file: terrain.csv}\n"), "terrain.csv", 0,
       "environment.height_map.file", "height map file not found"},
      {"MissingWarmStart", minimal_with("solver: {warm_start: old.json}\n"), "old.json", 0, "solver.warm_start",
       "warm-start file not found"},
      {"UnknownObjective", minimal_with("objectives:\n  - {type: speed, weight: 1}\n"), "speed", 0,
       "objectives.0.type", "unknown objective type 'speed'; known types: torque, root_velocity"},
      {"ObjectiveWithoutType", minimal_with("objectives:\n  - {weight: 1}\n"), "{weight", 0, "objectives.0.type",
       "missing required key 'type'"},
      {"ObjectiveTakesNoSuchKey",
       minimal_with("objectives:\n  - {type: torque, weight: 1, velocity: [1, 0, 0]}\n"), "velocity", 0,
       "objectives.0.velocity",
       "objective type 'torque' does not take the key 'velocity'; it takes: type, weight"},
      {"ObjectiveMissingKey", minimal_with("objectives:\n  - {type: frame_target, frame: foot}\n"), "{type", 0,
       "objectives.0.waypoints", "missing required key 'waypoints'"},
      {"RampLongerThanTheHorizon",
       minimal_with("objectives:\n  - {type: root_velocity, velocity: [1, 0, 0], ramp: 1.5}\n"), "1.5", 0,
       "objectives.0.ramp", "the start-up ramp (1.5 s) is longer than the horizon (1 s)"},
      {"RampOnATermWithoutTarget", minimal_with("objectives:\n  - {type: torque, ramp: 0.2}\n"), "ramp", 0,
       "objectives.0.ramp", "objective type 'torque' does not take the key 'ramp'"},
      {"ScheduleAndWeight", minimal_with("objectives:\n  - {type: torque, weight: 1, schedule: [1, 2]}\n"), "[1, 2]", 0,
       "objectives.0.schedule", "give either 'weight' or 'schedule' (the weights of successive solves), not both"},
      {"EmptySchedule", minimal_with("objectives:\n  - {type: torque, schedule: []}\n"), "[]", 0, "objectives.0.schedule",
       "expected at least one weight"},
      {"NegativeScheduledWeight", minimal_with("objectives:\n  - {type: torque, schedule: [1, -2]}\n"), "-2", 0,
       "objectives.0.schedule.1", "must be >= 0"},
      {"SchedulesOfDifferentLengths",
       minimal_with("objectives:\n  - {type: torque, schedule: [1, 2]}\n  - {type: smoothness, schedule: [1, 2, 3]}\n"),
       "[1, 2, 3]", 0, "objectives.1.schedule",
       "every schedule gives one weight per solve: this one has 3, an earlier one (line 7) 2"},
      {"AugmentedSlip", minimal_with("objectives:\n  - {type: contact_slip, weight: 1, augmented: true}\n"), "true", 0,
       "objectives.0.augmented",
       "only the limit objectives (torque_limit, joint_limit, speed_limit, slip_limit) may be augmented, not 'contact_slip'"},
      {"ZeroSlipSpeed", minimal_with("objectives:\n  - {type: slip_limit, weight: 1, speed: 0}\n"), "0}", 0,
       "objectives.0.speed", "must be > 0, got '0'"},
      {"SpeedOnContactSlip", minimal_with("objectives:\n  - {type: contact_slip, weight: 1, speed: 0.1}\n"), "speed: 0.1", 0,
       "objectives.0.speed", "objective type 'contact_slip' does not take the key 'speed'"},
      {"SecondOrderCorrectionNotBoolean", minimal_with("solver: {second_order_correction: 1}\n"), "1}", 0,
       "solver.second_order_correction", "expected true or false"},
      {"NegativeAugmentedRounds", minimal_with("solver: {augmented_rounds: -1}\n"), "-1", 0, "solver.augmented_rounds",
       "must be an integer >= 0, got '-1'"},
      {"NegativeWeight", minimal_with("objectives:\n  - {type: torque, weight: -1}\n"), "-1", 0,
       "objectives.0.weight", "must be >= 0"},
      {"WaypointOutsideHorizon",
       minimal_with(
           "objectives:\n  - {type: frame_target, frame: foot, waypoints: [{time: 2, position: [0, 0, 0]}]}\n"),
       "2,", 0, "objectives.0.waypoints.0.time", "must lie within the horizon [0, 1] s"},
      {"RootObjectiveOnFixedBase",
       "schema_version: 1\nrobot: {urdf: robot.urdf, base: fixed}\nhorizon: {duration: 1}\nobjectives:\n"
       "  - {type: upright}\n",
       "upright", 0, "objectives.0.type", "needs a floating base"},
      {"UnknownBase", "schema_version: 1\nrobot: {urdf: robot.urdf, base: floaty}\nhorizon: {duration: 1}\n",
       "floaty", 0, "robot.base", "expected one of floating, fixed, got 'floaty'"},
      {"UnknownDevice", minimal_with("solver: {device: gpu}\n"), "gpu", 0, "solver.device",
       "expected one of auto, cpu, cuda, got 'gpu'"},
      {"SchemaVersion2", "schema_version: 2\nrobot: {urdf: robot.urdf}\nhorizon: {duration: 1}\n", "2", 0,
       "schema_version", "unsupported schema version 2; this trajopt reads schema version 1"},
      {"MissingSchemaVersion", "robot: {urdf: robot.urdf}\nhorizon: {duration: 1}\n", "robot", 0, "schema_version",
       "missing required key 'schema_version'"},
      {"DuplicateKey", minimal_with("  duration: 2.0\n"), "duration: 2.0", 0, "horizon.duration",
       "duplicate key 'duration' (first given at line 5)"},
      {"BothRadiansAndDegrees", minimal_with("objectives:\n  - {type: heading, yaw: 1, yaw_deg: 10}\n"), "yaw_deg",
       0, "objectives.0.yaw_deg", "give either 'yaw' [rad] or 'yaw_deg' [deg], not both"},
      {"FinalRootOfFixedBase",
       "schema_version: 1\nrobot:\n  urdf: robot.urdf\n  base: fixed\n  final: {root_position: [1, 0, 0]}\n"
       "horizon: {duration: 1}\n",
       "root_position", 0, "robot.final.root_position", "a fixed base cannot move"},
      {"DuplicateContactLink", minimal_with("contacts: {links: [foot, foot]}\n"), "foot]", 0, "contacts.links.1",
       "listed twice"},
      {"BadExcludePair", minimal_with("contacts: {self_collision_exclude: [[a, b, c]]}\n"), "[a, b, c]", 0,
       "contacts.self_collision_exclude.0", "expected a pair of link names [a, b]"},
      {"BadName", minimal_with("name: ../escape\n"), "../escape", 0, "name", "is not a usable name"},
      {"JointValueNotANumber",
       "schema_version: 1\nrobot:\n  urdf: robot.urdf\n  initial: {joints: {hip: abc}}\nhorizon: {duration: 1}\n",
       "abc", 0, "robot.initial.joints.hip", "expected a number, got 'abc'"},
      {"UnknownExpectKey", minimal_with("expect: {min_distanse: 1}\n"), "min_distanse", 0, "expect.min_distanse",
       "unknown key 'min_distanse' in 'expect'; allowed keys: min_distance, max_distance"},
      {"NegativeExpectedDistance", minimal_with("expect: {min_distance: -1}\n"), "-1", 0, "expect.min_distance",
       "must be >= 0"},
      {"ExpectFlightNotABool", minimal_with("expect: {flight: 1}\n"), "1}", 0, "expect.flight",
       "expected true or false"},
      {"JointsNotAMapping",
       "schema_version: 1\nrobot:\n  urdf: robot.urdf\n  initial: {joints: [hip, 1]}\nhorizon: {duration: 1}\n",
       "[hip", 0, "robot.initial.joints", "expected a mapping of joint names to values"},
  };
}

class TaskReaderError : public TaskReader, public ::testing::WithParamInterface<ErrorCase> {};

TEST_P(TaskReaderError, NamesFileLineColumnAndKey) {
  const ErrorCase& c = GetParam();
  expect_error(c.yaml, c.needle, c.offset, c.key, c.message);
}

INSTANTIATE_TEST_SUITE_P(Cases, TaskReaderError, ::testing::ValuesIn(error_cases()),
                         [](const ::testing::TestParamInfo<ErrorCase>& param) {
                           return std::string(param.param.test);
                         });

TEST_F(TaskReader, MalformedYamlNamesTheParserPosition) {
  // The flow mapping opened on line 2 never closes: yaml-cpp notices at the start of line 3.
  const std::string text = "schema_version: 1\nrobot: {urdf: robot.urdf\nhorizon: {duration: 1}\n";
  const std::string file = write("task.yaml", text);
  try {
    (void)read_task(file);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file);
    EXPECT_GE(e.line(), 2);
    EXPECT_GE(e.column(), 1);
    EXPECT_NE(std::string(e.what()).find(fmt::format("{}:{}:{}: invalid YAML: ", file, e.line(), e.column())),
              std::string::npos)
        << e.what();
  }
}

TEST_F(TaskReader, TabIndentationIsMalformed) {
  const std::string file = write("task.yaml", "schema_version: 1\nrobot:\n\turdf: robot.urdf\n");
  EXPECT_THROW((void)read_task(file), InputError);
}

TEST_F(TaskReader, FileLevelErrors) {
  expect_error_at((dir_ / "absent.yaml").string(), {}, (dir_ / "absent.yaml").string() + ": ", "cannot open");
  expect_error_at(write("empty.yaml", "# nothing\n"), {}, (dir_ / "empty.yaml").string() + ": ", "is empty");
  expect_error_at(write("list.yaml", "- 1\n- 2\n"), {},
                  (dir_ / "list.yaml").string() + ":1:1: ", "a task file is a mapping of keys");
  expect_error_at(write("two.yaml", std::string(kMinimal) + "---\na: 1\n"), {},
                  (dir_ / "two.yaml").string() + ": ", "holds 2 YAML documents");
}

TEST_F(TaskReader, LocationsOfABlockFile) {
  const std::string text = std::string(kMinimal) + "  dt: -0.01\n";
  // The value is at line 6, column 7; the key at column 3.
  expect_error(text, "-0.01", 0, "horizon.dt", "must be > 0");
  const auto [line, column] = where(text, "-0.01");
  EXPECT_EQ(line, 6);
  EXPECT_EQ(column, 7);
}

// ---- overrides -------------------------------------------------------------------------------

TEST_F(TaskReader, OverridesOfEveryKind) {
  const std::string file = write("task.yaml", std::string(kMinimal) + R"(environment:
  stairs:
    - {start: [1, 0]}
objectives:
  - {type: torque, weight: 1}
  - {type: smoothness, weight: 2}
)");
  const Task t = read_task(file, {
                                     "horizon.dt=0.005",                      // a number
                                     "objectives.1.weight=5",                 // into a list by index
                                     "robot.initial.joints.FL_knee=1.2",      // creates robot.initial.joints
                                     "environment.stairs=[]",                 // replaces a list
                                     "objectives.2={type: upright}",          // appends (index = size)
                                     "name = renamed",                        // spaces around '='
                                     "description='a: b = c'",                // '=' and ':' in a quoted value
                                     "environment.ground.tilt_deg=5",         // creates environment.ground
                                     "robot.final={joints: {FL_knee: 0.3}}",  // a mapping
                                 });
  EXPECT_EQ(t.horizon.dt, 0.005);
  ASSERT_EQ(t.objectives.size(), 3u);
  EXPECT_EQ(t.objectives[0].weight, 1.0);
  EXPECT_EQ(t.objectives[1].weight, 5.0);
  EXPECT_EQ(t.objectives[2].type, "upright");
  EXPECT_EQ(t.robot.initial.joints.at("FL_knee"), 1.2);
  EXPECT_TRUE(t.environment.stairs.empty());
  EXPECT_EQ(t.name, "renamed");
  EXPECT_EQ(t.description, "a: b = c");
  EXPECT_NEAR(t.environment.ground_tilt, 5 * kDeg, 1e-15);
  ASSERT_TRUE(t.robot.final.has_value());
  EXPECT_EQ(t.robot.final->joints.at("FL_knee"), 0.3);
  // What an override set is located at "--set"; the rest stays in the file.
  EXPECT_EQ(t.locations.at("horizon.dt").file, "--set");
  EXPECT_EQ(t.locations.at("objectives.1.weight").file, "--set");
  EXPECT_EQ(t.locations.at("robot.initial.joints.FL_knee").file, "--set");
  EXPECT_EQ(t.locations.at("objectives.1.type").file, file);
  EXPECT_EQ(t.locations.at("horizon.duration").file, file);
}

TEST_F(TaskReader, OverrideIntoANullKey) {
  const std::string file = write("task.yaml", std::string(kMinimal) + "environment:\n");
  const Task t = read_task(file, {"environment.gravity=[0, 0, -1.62]"});
  EXPECT_EQ(t.environment.gravity, Eigen::Vector3d(0, 0, -1.62));
}

TEST_F(TaskReader, LaterOverridesWin) {
  const Task t = read_task(write("task.yaml", kMinimal), {"horizon.dt=0.02", "horizon.dt=0.05"});
  EXPECT_EQ(t.horizon.dt, 0.05);
}

TEST_F(TaskReader, InvalidOverriddenValuesNameSet) {
  const std::string file = write("task.yaml", kMinimal);
  expect_error_at(file, {"horizon.dt=-1"}, "--set: horizon.dt: ", "must be > 0, got '-1'");
  expect_error_at(file, {"horizon.dt=abc"}, "--set: horizon.dt: ", "expected a number, got 'abc'");
  expect_error_at(file, {"horizon.dtt=0.1"}, "--set: horizon.dtt: ", "unknown key 'dtt' in 'horizon'");
  expect_error_at(file, {"horizon={dt: 0.1}"}, "--set: horizon.duration: ", "missing required key 'duration'");
  expect_error_at(file, {"robot.urdf=missing.urdf"}, "--set: robot.urdf: ", "URDF file not found");
}

TEST_F(TaskReader, MalformedOverrides) {
  const std::string file = write("task.yaml", std::string(kMinimal) + "objectives:\n  - {type: torque}\n");
  expect_error_at(file, {"horizon.dt"}, "--set: horizon.dt: ", "expected KEY.PATH=VALUE");
  expect_error_at(file, {"=3"}, "--set: ", "missing the key path before '='");
  expect_error_at(file, {"horizon..dt=3"}, "--set: horizon..dt: ", "empty part");
  expect_error_at(file, {"horizon.dt."}, "--set: horizon.dt.: ", "expected KEY.PATH=VALUE");
  expect_error_at(file, {"horizon.dt="}, "--set: horizon.dt: ", "missing the value after '='");
  expect_error_at(file, {"environment.stairs=[1, 2"}, "--set: environment.stairs: ", "is not valid YAML");
  expect_error_at(file, {"objectives.5.weight=1"},
                  "--set: objectives.5.weight: ", "index 5 is out of range: 'objectives' has 1 entries");
  expect_error_at(file, {"objectives.first.weight=1"},
                  "--set: objectives.first.weight: ", "'objectives' is a list: index it by number, not 'first'");
  expect_error_at(file, {"horizon.duration.x=1"},
                  "--set: horizon.duration.x: ", "cannot set a key inside 'horizon.duration': it holds '1.0'");
}

// ---- names against the robot ---------------------------------------------------------------------

// base -> thigh (joint hip) -> shin (joint knee); foot is merged into shin.
RobotModel tiny_model() {
  RobotModel m;
  m.name = "tiny";
  m.base = BaseType::Floating;
  m.links.resize(3);
  m.links[0].name = "base";
  m.links[1].name = "thigh";
  m.links[1].parent = 0;
  m.links[1].joint_name = "hip";
  m.links[1].coord = 6;
  m.links[2].name = "shin";
  m.links[2].parent = 1;
  m.links[2].joint_name = "knee";
  m.links[2].coord = 7;
  m.links[2].merged = {"foot"};
  for (const char* f : {"base", "thigh", "shin", "foot"}) {
    Frame fr;
    fr.name = f;
    m.frames.push_back(fr);
  }
  m.frames[3].link = 2;
  m.coord_names = {"root_x", "root_y", "root_z", "root_rx", "root_ry", "root_rz", "hip", "knee"};
  m.coord_link = {0, 0, 0, 0, 0, 0, 1, 2};
  m.limits.resize(8);
  return m;
}

const char* const kNamed = R"(schema_version: 1
robot:
  urdf: robot.urdf
  initial:
    joints: {hip: 0.1, knee: 0.2}
  final:
    joints: {knee: 0.3}
horizon: {duration: 1.0}
contacts:
  links: [foot, shin]
  spheres: [{link: foot, radius: 0.02}]
  self_collision_exclude: [[base, thigh]]
objectives:
  - {type: frame_target, frame: foot, waypoints: [{time: 0.5, position: [0, 0, 0]}]}
  - {type: nominal_pose, joints: {hip: 0.0}}
)";

class TaskNames : public TaskReader {
 protected:
  // Replaces `from` by `to` in kNamed and expects validate_task_names to fail at `to`.
  void expect_name_error(const std::string& from, const std::string& to, const std::string& key,
                         const std::string& message, std::size_t offset = 0) {
    std::string text = kNamed;
    const std::size_t pos = text.find(from);
    ASSERT_NE(pos, std::string::npos) << from;
    text.replace(pos, from.size(), to);
    const std::string file = write("task.yaml", text);
    const Task t = read_task(file);
    const auto [line, column] = where(text, to, offset);
    try {
      validate_task_names(t, tiny_model());
      ADD_FAILURE() << "no InputError for " << to;
    } catch (const InputError& e) {
      const std::string what = e.what();
      const std::string prefix = fmt::format("{}:{}:{}: {}: ", file, line, column, key);
      EXPECT_EQ(what.rfind(prefix, 0), 0u) << what << "\nexpected prefix: " << prefix;
      EXPECT_NE(what.find(message), std::string::npos) << what << "\nexpected: " << message;
    }
  }
};

TEST_F(TaskNames, ValidNamesPass) {
  const Task t = read_task(write("task.yaml", kNamed));
  EXPECT_NO_THROW(validate_task_names(t, tiny_model()));
}

TEST_F(TaskNames, UnknownNamesAreLocated) {
  expect_name_error("{hip: 0.1, knee: 0.2}", "{hip: 0.1, kne: 0.2}", "robot.initial.joints.kne",
                    "unknown joint 'kne'; did you mean 'knee'? the robot's moving joints: hip, knee", 11);
  expect_name_error("{knee: 0.3}", "{elbow: 0.3}", "robot.final.joints.elbow", "unknown joint 'elbow'", 1);
  expect_name_error("{hip: 0.1, knee: 0.2}", "{root_x: 0.1}", "robot.initial.joints.root_x",
                    "unknown joint 'root_x'", 1);
  expect_name_error(
      "[foot, shin]", "[foot, shinn]", "contacts.links.1",
      "unknown link or frame 'shinn'; did you mean 'shin'? the robot's links and frames: base, thigh, "
      "shin, foot",
      7);
  expect_name_error("{link: foot, radius", "{link: toe, radius", "contacts.spheres.0.link",
                    "unknown link or frame 'toe'", 1);
  expect_name_error("[[base, thigh]]", "[[base, tigh]]", "contacts.self_collision_exclude.0.1", "'tigh'", 8);
  expect_name_error("frame: foot", "frame: tool0", "objectives.0.frame", "unknown link or frame 'tool0'");
  expect_name_error("{hip: 0.0}", "{ankle: 0.0}", "objectives.1.joints.ankle", "unknown joint 'ankle'", 1);
}

TEST_F(TaskNames, OverriddenNamesPointAtSet) {
  const Task t = read_task(write("task.yaml", kNamed), {"robot.initial.joints.wrist=1"});
  try {
    validate_task_names(t, tiny_model());
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("--set: robot.initial.joints.wrist: unknown joint 'wrist'", 0), 0u)
        << e.what();
  }
}

TEST_F(TaskNames, LongNameListsAreTruncated) {
  RobotModel m = tiny_model();
  for (int i = 0; i < 40; ++i) m.coord_names.push_back(fmt::format("extra_joint_{}", i));
  const Task t = read_task(write("task.yaml", kNamed), {"robot.initial.joints.zzz=1"});
  try {
    validate_task_names(t, m);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("extra_joint_27"), std::string::npos) << what;
    EXPECT_EQ(what.find("extra_joint_28"), std::string::npos) << what;
    EXPECT_NE(what.find("(and 12 more)"), std::string::npos) << what;
    EXPECT_EQ(what.find("did you mean"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace trajopt
