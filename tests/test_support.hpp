#pragma once
// Shared helpers for the test suites: where the project's and the shared robots are, and a
// skip with a clear message when ../shared is absent.
#include <gtest/gtest.h>

#include <cstdlib>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace trajopt::testing {

// The repository root: $TRAJOPT_SOURCE_DIR when set (test binaries carried to another machine,
// such as the GPU machine, run against its copy of the tree), else where this build came from.
inline std::string source_dir() {
  const char* env = std::getenv("TRAJOPT_SOURCE_DIR");
  return env != nullptr && *env != '\0' ? std::string(env) : std::string(TRAJOPT_SOURCE_DIR);
}
inline std::string shared_robots_dir() { return std::string(TRAJOPT_SHARED_DIR) + "/robots"; }
inline bool have_shared() {
  return std::filesystem::is_directory(shared_robots_dir() + "/example-robot-data/robots");
}

struct RobotCase {
  std::string name;
  std::string urdf;    // absolute path
  bool shared = false; // from ../shared (skipped when absent)
};

// The project's own robots.
inline std::vector<RobotCase> own_robots() {
  std::vector<RobotCase> out;
  for (const char* n : {"spider", "quadruped", "biped", "hexapod", "humanoid"})
    out.push_back({n, source_dir() + "/robots/" + n + ".urdf", false});
  return out;
}

// The stems of the shipped configs/*.yaml whose robot is part of this project (not ../shared).
inline std::vector<std::string> own_configs() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(source_dir() + "/configs")) {
    if (e.path().extension() != ".yaml") continue;
    std::ifstream f(e.path());
    std::stringstream text;
    text << f.rdbuf();
    if (text.str().find("shared/robots") != std::string::npos) continue;
    out.push_back(e.path().stem().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Real robots from example-robot-data, by short name.
inline RobotCase shared_robot(const std::string& name) {
  const std::string erd = shared_robots_dir() + "/example-robot-data/robots/";
  if (name == "solo12") return {name, erd + "solo_description/robots/solo12.urdf", true};
  if (name == "hyq") return {name, erd + "hyq_description/robots/hyq_no_sensors.urdf", true};
  if (name == "talos_reduced") return {name, erd + "talos_data/robots/talos_reduced.urdf", true};
  if (name == "ur5") return {name, erd + "ur_description/urdf/ur5_robot.urdf", true};
  if (name == "bolt") return {name, erd + "bolt_description/robots/bolt.urdf", true};
  if (name == "a1") return {name, erd + "a1_description/urdf/a1.urdf", true};
  if (name == "double_pendulum") return {name, erd + "double_pendulum_description/urdf/double_pendulum.urdf", true};
  return {name, "", true};
}

#define TRAJOPT_SKIP_IF_NO_SHARED(robot_case)                                                              \
  do {                                                                                                     \
    if ((robot_case).shared && !::trajopt::testing::have_shared())                                         \
      GTEST_SKIP() << "../shared/robots/example-robot-data is absent: skipping " << (robot_case).name;     \
  } while (0)

}  // namespace trajopt::testing
