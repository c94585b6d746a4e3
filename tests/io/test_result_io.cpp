// Result files (io/result_writer, io/result_reader, docs/output-format.md): what write_result
// writes reads back exactly (configurations from result.json, torques from trajectory.csv),
// files are replaced atomically (no .tmp left), bad torque tables and foreign results are
// InputErrors naming file, line, column or key; and `trajopt simulate` end to end, closing the
// loop through its own trajectory.csv.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/sim/simulator.hpp"
#include "io/input_error.hpp"
#include "io/result_reader.hpp"
#include "io/result_writer.hpp"
#include "cli_support.hpp"
#include "io/task_setup.hpp"
#include "test_support.hpp"

namespace trajopt {
namespace {

namespace fs = std::filesystem;

const char* kQuadrupedJoints =
    "{FL_hip_roll: 0.0, FL_hip_pitch: 0.8, FL_knee: -1.6, FR_hip_roll: 0.0, FR_hip_pitch: 0.8, FR_knee: -1.6,"
    " RL_hip_roll: 0.0, RL_hip_pitch: 0.8, RL_knee: -1.6, RR_hip_roll: 0.0, RR_hip_pitch: 0.8, RR_knee: -1.6}";

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, ',')) out.push_back(f);
  return out;
}

class ResultIo : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("trajopt_resio_" + std::to_string(getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    task_ = (dir_ / "drop.yaml").string();
    std::ofstream(task_) << "schema_version: 1\nname: drop\nrobot:\n  urdf: " << testing::source_dir()
                         << "/robots/quadruped.urdf\n  initial:\n    root_position: [0, 0, 0.4]\n    joints: "
                         << kQuadrupedJoints << "\nhorizon: {duration: 0.3, dt: 0.005}\n"
                         << "contacts:\n  links: [FL_foot, FR_foot, RL_foot, RR_foot]\n"
                         << "output: {directory: " << (dir_ / "default_out").string() << "}\n";
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A short PD-hold drop of the quadruped.
  Simulation simulate_drop(const TaskSetup& s) {
    const DynamicsModel dm = s.dynamics_model();
    return simulate(dm, s.x_initial, s.task.horizon.num_frames(), TorqueSource::pd_hold(s.x_initial));
  }

  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }

  fs::path dir_;
  std::string task_;
};

TEST_F(ResultIo, WrittenResultReadsBackExactly) {
  const TaskSetup s = load_task_setup(task_);
  const Simulation sim = simulate_drop(s);
  const Trajectory& tr = sim.trajectory;
  const fs::path out = dir_ / "a" / "b";  // created with its parent
  write_result(out.string(), s, tr, {{"method", "test"}, {"iterations", 3}}, true, true);
  ASSERT_TRUE(fs::exists(out / "trajectory.csv"));
  ASSERT_TRUE(fs::exists(out / "result.json"));
  for (const auto& e : fs::directory_iterator(out)) EXPECT_NE(e.path().extension(), ".tmp") << e.path();

  // Configurations and dt from result.json, bit for bit.
  const ResultConfigurations rc = read_result_configurations((out / "result.json").string(), s.model);
  EXPECT_EQ(rc.dt, tr.dt);
  ASSERT_EQ(rc.X.rows(), tr.X.rows());
  ASSERT_EQ(rc.X.cols(), tr.X.cols());
  EXPECT_EQ((rc.X - tr.X).cwiseAbs().maxCoeff(), 0.0);

  // Torques from trajectory.csv as it is (the other columns skipped), with and without time.
  const TorqueTable t = read_torque_table((out / "trajectory.csv").string(), s.model, tr.dt);
  ASSERT_EQ(static_cast<int>(t.joints.size()), s.model.num_actuated());
  EXPECT_EQ(t.joints.front(), s.model.coord_names[6]);
  ASSERT_EQ(t.tau.rows(), tr.num_frames());
  EXPECT_EQ((t.tau - tr.U.transpose()).cwiseAbs().maxCoeff(), 0.0);

  // The JSON document's structure (docs/output-format.md).
  const nlohmann::json doc = nlohmann::json::parse(slurp(out / "result.json"));
  EXPECT_EQ(doc["schema_version"], 1);
  EXPECT_EQ(doc["solver"]["method"], "test");
  EXPECT_EQ(doc["task"]["name"], "drop");
  EXPECT_EQ(doc["task"]["horizon"]["frames"], tr.num_frames());
  EXPECT_EQ(doc["robot"]["dof"], 18);
  EXPECT_EQ(doc["robot"]["link_names"].size(), static_cast<size_t>(s.model.num_links()));
  EXPECT_NEAR(doc["robot"]["total_mass"].get<double>(), s.model.total_mass(), 1e-12);
  EXPECT_EQ(doc["robot"]["contacts"].size(), 4u);
  ASSERT_EQ(doc["frames"].size(), static_cast<size_t>(tr.num_frames()));
  const nlohmann::json& f = doc["frames"][10];
  EXPECT_NEAR(f["time"].get<double>(), 10 * tr.dt, 1e-15);
  EXPECT_EQ(f["torques"].size(), 12u);
  EXPECT_EQ(f["root_residual"].size(), 6u);
  EXPECT_EQ(f["link_positions"].size(), static_cast<size_t>(s.model.num_links()));
  EXPECT_EQ(f["contact_forces"].size(), 4u);
  EXPECT_EQ(f["penetrations"].size(), 4u);
  // The root link's pose is the root coordinates; quaternions are unit, w >= 0.
  EXPECT_NEAR(f["link_positions"][0][2].get<double>(), tr.X(2, 10), 1e-15);
  for (const auto& q : f["link_quaternions"]) {
    const double w = q[0], x = q[1], y = q[2], z = q[3];
    EXPECT_NEAR(w * w + x * x + y * y + z * z, 1.0, 1e-12);
    EXPECT_GE(w, 0.0);
  }

  // The CSV: the documented header, one row per frame, every row complete.
  std::ifstream csv(out / "trajectory.csv");
  std::string line;
  std::getline(csv, line);
  const std::vector<std::string> header = split(line);
  EXPECT_EQ(header, trajectory_csv_columns(s));
  EXPECT_EQ(header.size(), 13u + 3u * 12u + 7u * 4u + 3u);
  int rows = 0;
  while (std::getline(csv, line)) {
    EXPECT_EQ(split(line).size(), header.size()) << "row " << rows;
    ++rows;
  }
  EXPECT_EQ(rows, tr.num_frames());

  // Rewriting replaces the files in place, again without leftovers.
  write_result(out.string(), s, tr, nlohmann::json::object(), true, false);
  for (const auto& e : fs::directory_iterator(out)) EXPECT_NE(e.path().extension(), ".tmp") << e.path();
}

TEST_F(ResultIo, AnOutputPathThatIsAFileIsAnInputError) {
  const TaskSetup s = load_task_setup(task_);
  const Simulation sim = simulate_drop(s);
  const std::string file = write("occupied", "x");
  EXPECT_THROW(write_result(file, s, sim.trajectory, {}, true, true), InputError);
}

TEST_F(ResultIo, TorqueTableNamesAndTimeResampling) {
  const TaskSetup s = load_task_setup(task_);
  // Plain and tau_ names mixed, a time column at 0.1 s spacing resampled to dt = 0.05 s.
  const std::string p = write("t.csv", "time, FL_knee ,tau_RR_hip_pitch\r\n0,1,-2\r\n\r\n0.1,3,-4\r\n0.2,5,-6\r\n");
  const TorqueTable t = read_torque_table(p, s.model, 0.05);
  ASSERT_EQ(t.joints, (std::vector<std::string>{"FL_knee", "RR_hip_pitch"}));
  ASSERT_EQ(t.tau.rows(), 5);
  const double expect_knee[5] = {1, 2, 3, 4, 5};
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(t.tau(i, 0), expect_knee[i], 1e-12) << i;
    EXPECT_NEAR(t.tau(i, 1), -expect_knee[i] - 1, 1e-12) << i;
  }
  // Without time, row r is frame r.
  const TorqueTable u = read_torque_table(write("u.csv", "FL_knee\n1\n2\n+3e0\n"), s.model, 0.01);
  ASSERT_EQ(u.tau.rows(), 3);
  EXPECT_EQ(u.tau(2, 0), 3.0);
}

// The message of the InputError `f` throws.
template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST_F(ResultIo, BadTorqueTablesNameFileLineColumn) {
  const TaskSetup s = load_task_setup(task_);
  const RobotModel& m = s.model;
  const std::string unknown = write("unknown.csv", "time,FL_knee,FL_kne\n0,1,2\n");
  std::string msg = input_error([&] { (void)read_torque_table(unknown, m, 0.01); });
  EXPECT_NE(msg.find(unknown + ":1:14: FL_kne: unknown column 'FL_kne'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'FL_knee'"), std::string::npos) << msg;

  const std::string bad = write("bad.csv", "FL_knee,RL_knee\n1,2\n3, 4x\n");
  msg = input_error([&] { (void)read_torque_table(bad, m, 0.01); });
  EXPECT_NE(msg.find(bad + ":3:4: RL_knee: malformed number '4x'"), std::string::npos) << msg;

  msg = input_error([&] { (void)read_torque_table(write("root.csv", "tau_root_z\n1\n"), m, 0.01); });
  EXPECT_NE(msg.find("not actuated"), std::string::npos) << msg;
  msg = input_error([&] { (void)read_torque_table(write("dup.csv", "FL_knee,tau_FL_knee\n1,2\n"), m, 0.01); });
  EXPECT_NE(msg.find("two torque columns"), std::string::npos) << msg;
  msg = input_error([&] { (void)read_torque_table(write("short.csv", "FL_knee,RL_knee\n1\n"), m, 0.01); });
  EXPECT_NE(msg.find(":2:1: 1 fields where the header has 2 columns"), std::string::npos) << msg;
  msg = input_error([&] { (void)read_torque_table(write("order.csv", "time,FL_knee\n0,1\n0,2\n"), m, 0.01); });
  EXPECT_NE(msg.find(":3:1: time: times must increase strictly"), std::string::npos) << msg;
  msg = input_error([&] { (void)read_torque_table(write("nan.csv", "FL_knee\nnan\n"), m, 0.01); });
  EXPECT_NE(msg.find("not a finite number"), std::string::npos) << msg;
  msg = input_error([&] { (void)read_torque_table((dir_ / "missing.csv").string(), m, 0.01); });
  EXPECT_NE(msg.find("cannot open"), std::string::npos) << msg;
  msg = input_error([&] { (void)read_torque_table(write("only_time.csv", "time\n0\n"), m, 0.01); });
  EXPECT_NE(msg.find("no torque columns"), std::string::npos) << msg;
}

TEST_F(ResultIo, ForeignOrBrokenResultsAreInputErrors) {
  const TaskSetup s = load_task_setup(task_);
  const Simulation sim = simulate_drop(s);
  write_result(dir_.string(), s, sim.trajectory, {}, false, true);
  const std::string good = (dir_ / "result.json").string();
  // Another robot's coordinates.
  RobotModel other = s.model;
  other.coord_names[7] = "renamed";
  std::string msg = input_error([&] { (void)read_result_configurations(good, other); });
  EXPECT_NE(msg.find("robot.coordinate_names"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'renamed'"), std::string::npos) << msg;
  // Malformed JSON names a line and column.
  const std::string broken = write("broken.json", "{\n  \"schema_version\": 1,\n  \"robot\": [,\n}\n");
  msg = input_error([&] { (void)read_result_configurations(broken, s.model); });
  EXPECT_NE(msg.find(broken + ":3:"), std::string::npos) << msg;
  // A wrong version, a short frame.
  msg = input_error([&] { (void)read_result_configurations(write("v2.json", "{\"schema_version\": 2}"), s.model); });
  EXPECT_NE(msg.find("schema_version"), std::string::npos) << msg;
  nlohmann::json doc = nlohmann::json::parse(slurp(good));
  doc["frames"][3]["x"].erase(0);
  msg = input_error([&] { (void)read_result_configurations(write("short.json", doc.dump()), s.model); });
  EXPECT_NE(msg.find("frames.3.x"), std::string::npos) << msg;
}

// ---- `trajopt simulate` end to end ---------------------------------------------------------
TEST_F(ResultIo, SimulateCommandWritesAndClosesTheLoop) {
  const fs::path a = dir_ / "hold", b = dir_ / "replay";
  testing::CliResult r = testing::run_trajopt({"simulate", task_, "--hold", "--out", a.string()});
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("simulated 61 frames"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("max penetration"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("final root height"), std::string::npos) << r.output;
  const nlohmann::json doc = nlohmann::json::parse(slurp(a / "result.json"));
  EXPECT_EQ(doc["solver"]["method"], "simulate");
  EXPECT_EQ(doc["solver"]["torques"]["mode"], "pd_hold");
  EXPECT_EQ(doc["solver"]["history"]["iterations"].size(), 61u);

  // Replaying its trajectory.csv as a torque table reproduces the motion.
  r = testing::run_trajopt({"simulate", task_, "--torques", (a / "trajectory.csv").string(), "--out", b.string()});
  ASSERT_EQ(r.rc, 0) << r.output;
  const TaskSetup s = load_task_setup(task_);
  const Eigen::MatrixXd Xa = read_result_configurations((a / "result.json").string(), s.model).X;
  const Eigen::MatrixXd Xb = read_result_configurations((b / "result.json").string(), s.model).X;
  EXPECT_LT((Xa - Xb).cwiseAbs().maxCoeff(), 1e-8);

  // --one-step checks the hold result frame by frame against its own torques: every frame
  // reproduced, one_step.csv with a row per frame from 2 on.
  r = testing::run_trajopt({"simulate", task_, "--torques", (a / "trajectory.csv").string(), "--start",
                            (a / "result.json").string(), "--one-step", "--out", (dir_ / "one").string()});
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("reproduces 59 of 59 frames"), std::string::npos) << r.output;
  const std::string one_step = slurp(dir_ / "one" / "one_step.csv");
  EXPECT_EQ(std::count(one_step.begin(), one_step.end(), '\n'), 60) << one_step;
  // --track follows the hold result with its own torques: no feedback needed.
  r = testing::run_trajopt({"simulate", task_, "--torques", (a / "trajectory.csv").string(), "--start",
                            (a / "result.json").string(), "--track", "--kp", "5", "--out", (dir_ / "tracked").string()});
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("tracking: root within 0.0 mm"), std::string::npos) << r.output;
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "tracked" / "result.json"))["solver"]["torques"]["mode"], "tracking");
  r = testing::run_trajopt({"simulate", task_, "--torques", (a / "trajectory.csv").string(), "--track"});
  EXPECT_EQ(r.rc, 2) << r.output;
  r = testing::run_trajopt({"simulate", task_, "--torques", (a / "trajectory.csv").string(), "--one-step"});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find("--one-step"), std::string::npos) << r.output;

  // Zero torques into the task's own output.directory, with --duration and --set.
  r = testing::run_trajopt({"simulate", task_, "--duration", "0.1", "--set", "horizon.dt=0.01"});
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("simulated 11 frames"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir_ / "default_out" / "trajectory.csv"));
}

// --start takes a result's first two frames (pose and velocity): a PD hold continued from frames
// 10 and 11 of a hold simulation, in motion there, reproduces its frames 12 on; a result of
// another dt is refused (its start velocity would be wrong).
TEST_F(ResultIo, SimulateStartsFromAResultsFirstTwoFrames) {
  const fs::path a = dir_ / "hold", b = dir_ / "continued";
  testing::CliResult r = testing::run_trajopt({"simulate", task_, "--hold", "--out", a.string()});
  ASSERT_EQ(r.rc, 0) << r.output;
  nlohmann::json doc = nlohmann::json::parse(slurp(a / "result.json"));
  nlohmann::json& frames = doc["frames"];
  ASSERT_EQ(frames.size(), 61u);
  frames.erase(frames.begin(), frames.begin() + 10);  // frames 10.. of the hold become 0..
  const std::string start = write("start.json", doc.dump());
  r = testing::run_trajopt({"simulate", task_, "--hold", "--start", start, "--duration", "0.1", "--out", b.string()});
  ASSERT_EQ(r.rc, 0) << r.output;
  const TaskSetup s = load_task_setup(task_);
  const Eigen::MatrixXd Xa = read_result_configurations((a / "result.json").string(), s.model).X;
  const Eigen::MatrixXd Xb = read_result_configurations((b / "result.json").string(), s.model).X;
  ASSERT_EQ(Xb.cols(), 21);
  EXPECT_GT((Xa.col(11) - Xa.col(10)).cwiseAbs().maxCoeff(), 1e-5) << "the hold is at rest by frame 10: a weak test";
  EXPECT_LT((Xa.middleCols(10, 21) - Xb).cwiseAbs().maxCoeff(), 1e-8);

  doc["dt"] = 2.0 * doc["dt"].get<double>();
  const std::string other = write("other_dt.json", doc.dump());
  r = testing::run_trajopt({"simulate", task_, "--hold", "--start", other, "--out", b.string()});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find("dt"), std::string::npos) << r.output;
}

TEST_F(ResultIo, SimulateCommandExitCodes) {
  const std::string unknown = write("unknown.csv", "FL_kne\n1\n");
  testing::CliResult r = testing::run_trajopt({"simulate", task_, "--torques", unknown, "--out", (dir_ / "x").string()});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find("unknown column 'FL_kne'"), std::string::npos) << r.output;
  r = testing::run_trajopt({"simulate", task_, "--torques", unknown, "--hold"});
  EXPECT_EQ(r.rc, 2) << r.output;
  r = testing::run_trajopt({"simulate", task_, "--duration", "0.0123"});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find("--duration"), std::string::npos) << r.output;
  r = testing::run_trajopt({"simulate", (dir_ / "nope.yaml").string()});
  EXPECT_EQ(r.rc, 2) << r.output;
  r = testing::run_trajopt({"simulate", task_, "--kp", "50"});
  EXPECT_EQ(r.rc, 2) << r.output;
}

}  // namespace
}  // namespace trajopt
