// The `trajopt` executable end to end: exit codes (apps/exit_codes.hpp) and messages of
// --version, --help, bad options, inspect (text and JSON) on every project robot, validate on
// the default task, and bad task files (unknown key, malformed URDF, missing file).
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "cli_support.hpp"

namespace {

namespace fs = std::filesystem;

const std::string kExe = TRAJOPT_TRAJOPT_EXE;
const std::string kSource = TRAJOPT_SOURCE_DIR;

using Result = trajopt::testing::CliResult;

using trajopt::testing::run_trajopt;  // stdout only when its with_stderr is false

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

// 1-based line and column of the first occurrence of `needle` in `text`.
std::pair<int, int> where(const std::string& text, const std::string& needle) {
  const std::size_t pos = text.find(needle);
  EXPECT_NE(pos, std::string::npos) << needle;
  if (pos == std::string::npos) return {0, 0};
  int line = 1;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < pos; ++i)
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  return {line, static_cast<int>(pos - line_start) + 1};
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fs::is_regular_file(kExe)) << "the trajopt executable is not built: " << kExe;
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) / fmt::format("trajopt_cli_{}_{}", info->test_suite_name(), info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  // A minimal valid task for the spider, with `extra` appended (YAML at the top level).
  std::string spider_task(const std::string& urdf, const std::string& horizon_extra = "") {
    return fmt::format(R"(schema_version: 1
name: cli_test
robot:
  urdf: {}
horizon:
  duration: 1.0
  dt: 0.01{}
contacts:
  links: [FL_foot, FR_foot, RL_foot, RR_foot]
objectives:
  - {{type: torque, weight: 1.0e-3}}
)",
                       urdf, horizon_extra);
  }
  fs::path dir_;
};

TEST_F(Cli, Version) {
  const Result r = run_trajopt({"--version"});
  EXPECT_EQ(r.rc, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "trajopt")) << r.output;
  EXPECT_TRUE(contains(r.output, "0.")) << r.output;
}

TEST_F(Cli, Help) {
  const Result r = run_trajopt({"--help"});
  EXPECT_EQ(r.rc, 0) << r.output;
  for (const char* word : {"run", "inspect", "validate"}) EXPECT_TRUE(contains(r.output, word)) << word << "\n" << r.output;
  const Result sub = run_trajopt({"inspect", "--help"});
  EXPECT_EQ(sub.rc, 0) << sub.output;
  EXPECT_TRUE(contains(sub.output, "--json")) << sub.output;
}

TEST_F(Cli, UnknownOptionIsBadInput) {
  // Alone, CLI11 first complains that the subcommand is missing; still bad input.
  const Result alone = run_trajopt({"--no-such-option"});
  EXPECT_EQ(alone.rc, 2) << alone.output;
  const Result r = run_trajopt({"--no-such-option", "inspect", kSource + "/robots/spider.urdf"});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "--no-such-option")) << r.output;
  const Result sub = run_trajopt({"inspect", kSource + "/robots/spider.urdf", "--no-such-option"});
  EXPECT_EQ(sub.rc, 2) << sub.output;
  EXPECT_TRUE(contains(sub.output, "--no-such-option")) << sub.output;
}

TEST_F(Cli, NoSubcommandIsBadInput) {
  const Result r = run_trajopt({});
  EXPECT_EQ(r.rc, 2) << r.output;
}

TEST_F(Cli, InspectSpider) {
  const Result r = run_trajopt({"inspect", kSource + "/robots/spider.urdf"});
  EXPECT_EQ(r.rc, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "DOF 18")) << r.output;
  EXPECT_TRUE(contains(r.output, "FL_knee")) << r.output;
}

TEST_F(Cli, InspectJson) {
  const Result r = run_trajopt({"inspect", "--json", kSource + "/robots/spider.urdf"}, /*with_stderr=*/false);
  ASSERT_EQ(r.rc, 0) << r.output;
  nlohmann::json j;
  ASSERT_NO_THROW(j = nlohmann::json::parse(r.output)) << r.output;
  EXPECT_EQ(j.at("dof").get<int>(), 18);
  EXPECT_EQ(j.at("actuated").get<int>(), 12);
  EXPECT_EQ(j.at("base").get<std::string>(), "floating");
  EXPECT_NEAR(j.at("total_mass_kg").get<double>(), 1.85, 1e-3);
  EXPECT_EQ(j.at("coordinates").size(), 18u);
  // Without a task, the spheres of the links that end a chain: at least one on each foot.
  for (const char* foot : {"FL_foot", "FR_foot", "RL_foot", "RR_foot"}) {
    bool found = false;
    for (const auto& s : j.at("contact_spheres"))
      if (s.at("name").get<std::string>().starts_with(std::string(foot) + "/")) found = true;
    EXPECT_TRUE(found) << "no contact sphere on " << foot;
  }
}

TEST_F(Cli, InspectEveryProjectRobot) {
  const std::vector<std::pair<std::string, int>> robots = {
      {"spider", 18}, {"quadruped", 18}, {"biped", 18}, {"hexapod", 24}, {"humanoid", 35}};
  for (const auto& [name, dof] : robots) {
    SCOPED_TRACE(name);
    const Result r = run_trajopt({"inspect", kSource + "/robots/" + name + ".urdf"});
    EXPECT_EQ(r.rc, 0) << r.output;
    EXPECT_TRUE(contains(r.output, fmt::format("DOF {} ", dof))) << r.output;
    const Result js = run_trajopt({"inspect", "--json", kSource + "/robots/" + name + ".urdf"}, false);
    ASSERT_EQ(js.rc, 0) << js.output;
    EXPECT_EQ(nlohmann::json::parse(js.output).at("dof").get<int>(), dof);
    const Result fixed = run_trajopt({"inspect", "--json", "--fixed-base", kSource + "/robots/" + name + ".urdf"}, false);
    ASSERT_EQ(fixed.rc, 0) << fixed.output;
    EXPECT_EQ(nlohmann::json::parse(fixed.output).at("dof").get<int>(), dof - 6);
  }
}

TEST_F(Cli, InspectTask) {
  const Result r = run_trajopt({"inspect", "--json", kSource + "/configs/default.yaml"}, false);
  ASSERT_EQ(r.rc, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j.at("dof").get<int>(), 18);
  EXPECT_EQ(j.at("contact_spheres").size(), 4u);
}

TEST_F(Cli, ValidateDefaultTask) {
  for (const char* task : {"/configs/default.yaml", "/configs/spider_walk.yaml"}) {
    SCOPED_TRACE(task);
    const Result r = run_trajopt({"validate", kSource + task});
    EXPECT_EQ(r.rc, 0) << r.output;
    EXPECT_TRUE(contains(r.output, "valid")) << r.output;
    EXPECT_TRUE(contains(r.output, "18 DOF")) << r.output;
  }
}

TEST_F(Cli, ValidateFromAnotherDirectory) {
  // Relative paths in a task are relative to the task file, not to the working directory.
  const std::string cmd = fmt::format("cd {} && {} validate {} >/dev/null 2>&1", trajopt::testing::shell_quoted(dir_.string()), trajopt::testing::shell_quoted(kExe),
                                      trajopt::testing::shell_quoted(kSource + "/configs/default.yaml"));
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

TEST_F(Cli, UnknownKeyInTask) {
  const std::string text = spider_task(kSource + "/robots/spider.urdf", "\n  dtt: 0.02");
  const std::string path = write("unknown_key.yaml", text);
  const auto [line, col] = where(text, "dtt");
  const Result r = run_trajopt({"validate", path});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_TRUE(contains(r.output, fmt::format("{}:{}:{}", path, line, col))) << "expected " << path << ":" << line
                                                                            << ":" << col << " in\n"
                                                                            << r.output;
  EXPECT_TRUE(contains(r.output, "dtt")) << r.output;
  // run reads the task the same way.
  const Result run = run_trajopt({"run", path});
  EXPECT_EQ(run.rc, 2) << run.output;
  EXPECT_TRUE(contains(run.output, "dtt")) << run.output;
}

TEST_F(Cli, TaskWithMalformedUrdf) {
  const std::string urdf = write("broken.urdf", "<?xml version=\"1.0\"?>\n<robot name=\"b\">\n  <link name=\"a\">\n</robot>\n");
  const std::string path = write("broken_robot.yaml", spider_task("broken.urdf"));
  for (const char* cmd : {"validate", "inspect", "run"}) {
    SCOPED_TRACE(cmd);
    const Result r = run_trajopt({cmd, path});
    EXPECT_EQ(r.rc, 2) << r.output;
    EXPECT_TRUE(contains(r.output, urdf)) << "the message does not name " << urdf << ":\n" << r.output;
  }
  const Result r = run_trajopt({"inspect", urdf});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_TRUE(contains(r.output, urdf + ":")) << r.output;
}

TEST_F(Cli, MissingTaskFile) {
  const std::string path = (dir_ / "no_such_task.yaml").string();
  for (const char* cmd : {"validate", "inspect", "run"}) {
    SCOPED_TRACE(cmd);
    const Result r = run_trajopt({cmd, path});
    EXPECT_EQ(r.rc, 2) << r.output;
    EXPECT_TRUE(contains(r.output, "no_such_task.yaml")) << r.output;
  }
  const Result urdf = run_trajopt({"inspect", (dir_ / "no_such_robot.urdf").string()});
  EXPECT_EQ(urdf.rc, 2) << urdf.output;
  EXPECT_TRUE(contains(urdf.output, "no_such_robot.urdf")) << urdf.output;
}

TEST_F(Cli, BadDeviceOptionIsBadInput) {
  const Result r = run_trajopt({"run", kSource + "/configs/default.yaml", "--device", "tpu"});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "tpu")) << r.output;
}

TEST_F(Cli, SetOverrideError) {
  const Result r = run_trajopt({"validate", kSource + "/configs/default.yaml", "--set", "horizon.dt=-1"});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "--set")) << r.output;
  EXPECT_TRUE(contains(r.output, "horizon.dt")) << r.output;
}

// A short spider task writing into `out` (a few iterations: these tests check plumbing, not
// convergence).
std::string short_task(const std::string& name, const std::string& out) {
  return fmt::format(R"(schema_version: 1
name: {}
robot:
  urdf: {}/robots/spider.urdf
horizon: {{duration: 0.2, dt: 0.01}}
contacts:
  links: [FL_foot, FR_foot, RL_foot, RR_foot]
objectives:
  - {{type: torque, weight: 1.0e-3}}
solver: {{max_iterations: 2, continuation_stages: 1, device: cpu}}
output: {{directory: {}}}
)",
                     name, kSource, out);
}

TEST_F(Cli, CudaAskedForWithoutGpuIsBadInput) {
  const std::string task = write("t.yaml", short_task("t", (dir_ / "out").string()));
  const Result r = run_trajopt({"run", task, "--device", "cuda"});
  if (contains(r.output, "on the cuda backend")) GTEST_SKIP() << "a usable GPU is present: the CUDA backend ran";
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "cuda was asked for")) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "out" / "result.json")) << "nothing is solved when the device cannot be honoured";
}

TEST_F(Cli, AutoDeviceSaysWhichBackendAndWhy) {
  const std::string task = write("t.yaml", short_task("t", (dir_ / "out").string()));
  const Result r = run_trajopt({"run", task, "--device", "auto"});
  EXPECT_TRUE(r.rc == 0 || r.rc == 3) << r.output;
  EXPECT_TRUE(contains(r.output, "device auto: using the CPU (") || contains(r.output, "device auto: using the GPU (")) << r.output;
  EXPECT_TRUE(fs::is_regular_file(dir_ / "out" / "result.json"));
}

TEST_F(Cli, BatchOfTasksRunsConcurrentlyAndKeepsGoingPastABadOne) {
  fs::create_directories(dir_ / "tasks");
  for (const char* name : {"a", "b", "c"})
    write(std::string("tasks/") + name + ".yaml", short_task(name, (dir_ / "out" / name).string()));
  std::string bad = short_task("d", (dir_ / "out" / "d").string());
  bad.replace(bad.find("spider.urdf"), 11, "no_such.urdf");
  write("tasks/d_bad.yaml", bad);
  const Result r = run_trajopt({"run", (dir_ / "tasks").string(), "--jobs", "2"});
  EXPECT_EQ(r.rc, 2) << "the worst exit code of the batch (a bad task): " << r.output;
  EXPECT_TRUE(contains(r.output, "no_such.urdf")) << r.output;
  EXPECT_TRUE(contains(r.output, "batch: 4 tasks")) << r.output;
  for (const char* name : {"a", "b", "c"}) {
    EXPECT_TRUE(fs::is_regular_file(dir_ / "out" / name / "result.json")) << name;
    EXPECT_TRUE(fs::is_regular_file(dir_ / "out" / name / "trajectory.csv")) << name;
  }
}

// --seed perturbs the initial guess: the same seed gives the same result, another seed another,
// and result.json records the seed and the noise (0.01 where the task names none; an explicit
// initial_noise, 0 included, is kept).
TEST_F(Cli, SeedPerturbsTheStartReproducibly) {
  const std::string task = kSource + "/tests/data/spider_walk_plain.yaml";
  // noise: an explicit solver.initial_noise, or empty for none.
  const auto run = [&](const std::string& seed, const std::string& out, const std::string& noise = "") {
    std::vector<std::string> args{"-q", "run", task, "--set", "horizon.duration=0.3", "--set", "solver.max_iterations=3",
                                  "--set", "solver.continuation_stages=1", "--set", "solver.threads=1", "--seed", seed,
                                  "--out", (dir_ / out).string()};
    if (!noise.empty()) args.insert(args.end(), {"--set", "solver.initial_noise=" + noise});
    const Result r = run_trajopt(args);
    EXPECT_TRUE(r.rc == 0 || r.rc == 3) << r.output;
    std::ifstream in(dir_ / out / "result.json");
    return nlohmann::json::parse(in);
  };
  const nlohmann::json a = run("1", "a"), b = run("1", "b"), c = run("2", "c");
  EXPECT_EQ(a["solver"]["seed"], 1);
  EXPECT_DOUBLE_EQ(a["solver"]["initial_noise"].get<double>(), 0.01);
  EXPECT_EQ(a["frames"], b["frames"]);
  EXPECT_NE(a["frames"], c["frames"]);
  const nlohmann::json unperturbed = run("2", "d", "0");
  EXPECT_DOUBLE_EQ(unperturbed["solver"]["initial_noise"].get<double>(), 0.0);
  EXPECT_NE(unperturbed["frames"], c["frames"]);  // seed 2 without noise is not seed 2 with it
  EXPECT_DOUBLE_EQ(run("2", "e", "0.02")["solver"]["initial_noise"].get<double>(), 0.02);
  EXPECT_EQ(run_trajopt({"run", task, "--seed", "-1"}).rc, 2);
}

// A weight schedule runs one solve per weight: the log names each solve, result.json lists them
// with their weights, and their iterations (and history) add up to the run's.
TEST_F(Cli, WeightScheduleSolvesOncePerWeightFromTheLastMotion) {
  const std::string task = kSource + "/tests/data/spider_walk_plain.yaml";
  const Result r = run_trajopt({"run", task, "--set", "horizon.duration=0.3", "--set", "solver.max_iterations=4", "--set",
                                "solver.continuation_stages=1", "--set", "solver.threads=1", "--set",
                                "objectives.8={type: contact_slip, schedule: [1.0e2, 1.0e3]}", "--out", (dir_ / "out").string()},
                               true);
  EXPECT_TRUE(r.rc == 0 || r.rc == 3) << r.output;
  EXPECT_TRUE(contains(r.output, "weight schedule, solve 1/2: contact_slip 100")) << r.output;
  EXPECT_TRUE(contains(r.output, "weight schedule, solve 2/2: contact_slip 1e+03")) << r.output;
  std::ifstream in(dir_ / "out" / "result.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  const nlohmann::json& ws = j["solver"]["weight_schedule"];
  ASSERT_EQ(ws.size(), 2u);
  EXPECT_DOUBLE_EQ(ws[0]["weights"]["contact_slip"].get<double>(), 100.0);
  EXPECT_DOUBLE_EQ(ws[1]["weights"]["contact_slip"].get<double>(), 1000.0);
  EXPECT_EQ(ws[0]["iterations"].get<int>() + ws[1]["iterations"].get<int>(), j["solver"]["iterations"].get<int>());
  // One history entry per accepted step; a rejected step counts as an iteration without one.
  EXPECT_LE(j["solver"]["history"].size(), j["solver"]["iterations"].get<size_t>());
  EXPECT_GE(j["solver"]["history"].size(), 2u);
}

// Two scheduled objectives of one type are told apart by their index, in the log and in
// result.json (objectives 7 and 8 below: the task's torque_limit and a second one).
TEST_F(Cli, WeightScheduleNamesTwoObjectivesOfOneTypeByIndex) {
  const std::string task = kSource + "/tests/data/spider_walk_plain.yaml";
  const Result r = run_trajopt({"run", task, "--set", "horizon.duration=0.3", "--set", "solver.max_iterations=3", "--set",
                                "solver.continuation_stages=1", "--set", "solver.threads=1", "--set",
                                "objectives.7={type: torque_limit, schedule: [10, 20]}", "--set",
                                "objectives.8={type: torque_limit, schedule: [30, 40]}", "--out", (dir_ / "out").string()},
                               true);
  EXPECT_TRUE(r.rc == 0 || r.rc == 3) << r.output;
  EXPECT_TRUE(contains(r.output, "weight schedule, solve 2/2: torque_limit[7] 20, torque_limit[8] 40")) << r.output;
  std::ifstream in(dir_ / "out" / "result.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  const nlohmann::json& ws = j["solver"]["weight_schedule"];
  ASSERT_EQ(ws.size(), 2u);
  EXPECT_DOUBLE_EQ(ws[0]["weights"]["torque_limit[7]"].get<double>(), 10.0);
  EXPECT_DOUBLE_EQ(ws[1]["weights"]["torque_limit[8]"].get<double>(), 40.0);
}

// An augmented limit objective adds solver.augmented_rounds solves, each from the last one's
// motion with its multipliers: the log names the rounds and each solve's worst excess, and
// result.json lists the solves, the rounds marked.
TEST_F(Cli, AugmentedObjectiveAddsMultiplierRounds) {
  const std::string task = kSource + "/tests/data/spider_walk_plain.yaml";
  const Result r = run_trajopt({"run", task, "--set", "horizon.duration=0.3", "--set", "solver.max_iterations=40", "--set",
                                "solver.continuation_stages=1", "--set", "solver.threads=1", "--set", "solver.augmented_rounds=2",
                                "--set", "objectives.8={type: nominal_pose, weight: 1000, joints: {FL_knee: 3.2}}", "--set",
                                "objectives.9={type: joint_limit, weight: 10, augmented: true}", "--out", (dir_ / "out").string()},
                               true);
  EXPECT_TRUE(r.rc == 0 || r.rc == 3) << r.output;
  EXPECT_TRUE(contains(r.output, "weight schedule, solve 1/3: joint_limit 10 (augmented)")) << r.output;
  EXPECT_TRUE(contains(r.output, "worst excess after solve 1: joint_limit ")) << r.output;
  EXPECT_TRUE(contains(r.output, "multiplier round 2/2, solve 3/3")) << r.output;
  std::ifstream in(dir_ / "out" / "result.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  const nlohmann::json& ws = j["solver"]["weight_schedule"];
  ASSERT_EQ(ws.size(), 3u);
  EXPECT_FALSE(ws[0]["multipliers"].get<bool>());
  EXPECT_TRUE(ws[1]["multipliers"].get<bool>());
  // The second round builds on the first, or where the first ended worse, restarts from the
  // better solve with the multipliers that one had.
  if (ws[2].contains("restarted_from")) {
    const int from = ws[2]["restarted_from"].get<int>();
    ASSERT_TRUE(from == 1 || from == 2) << ws.dump();
    EXPECT_EQ(ws[2]["multipliers"].get<bool>(), ws[static_cast<size_t>(from - 1)]["multipliers"].get<bool>());
  } else {
    EXPECT_TRUE(ws[2]["multipliers"].get<bool>());
  }
  EXPECT_GE(ws[2]["weights"]["joint_limit"].get<double>(), 10.0);
  int iterations = 0;
  for (const auto& s : ws) iterations += s["iterations"].get<int>();
  EXPECT_EQ(iterations, j["solver"]["iterations"].get<int>());
}

TEST_F(Cli, BatchMatchesSingleRuns) {
  // Solving tasks side by side must not change any of them: same objective as alone.
  const std::string a = write("a.yaml", short_task("a", (dir_ / "alone").string()));
  const Result alone = run_trajopt({"run", a});
  ASSERT_TRUE(alone.rc == 0 || alone.rc == 3) << alone.output;
  write("b.yaml", short_task("b", (dir_ / "batch_b").string()));
  write("c.yaml", short_task("c", (dir_ / "batch_c").string()));
  const std::string a2 = write("a2.yaml", short_task("a", (dir_ / "batch_a").string()));
  const Result batch = run_trajopt({"run", a2, (dir_ / "b.yaml").string(), (dir_ / "c.yaml").string(), "--jobs", "3"});
  ASSERT_TRUE(batch.rc == 0 || batch.rc == 3) << batch.output;
  const auto objective = [](const fs::path& dir) {
    std::ifstream in(dir / "result.json");
    const nlohmann::json j = nlohmann::json::parse(in);
    return j.at("solver").at("objective").get<double>();
  };
  EXPECT_NEAR(objective(dir_ / "batch_a"), objective(dir_ / "alone"), 1e-9 * std::abs(objective(dir_ / "alone")));
}

}  // namespace
