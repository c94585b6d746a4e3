// `trajopt report` end to end on a short run of the spider: the text table, the JSON (its
// figures checked against the result.json it reads), the gait PNG, and bad input (exit 2).
#include <unistd.h>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/gait_png.hpp"
#include "io/render/png_io.hpp"
#include "io/report_writer.hpp"
#include "io/result_setup.hpp"

#include "cli_support.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kSource = TRAJOPT_SOURCE_DIR;

using Result = trajopt::testing::CliResult;

using trajopt::testing::run_trajopt;  // stdout only when its with_stderr is false

bool contains(const std::string& s, const std::string& needle) { return s.find(needle) != std::string::npos; }

// One short run shared by the tests (a few seconds on the CPU).
class ReportCli : public ::testing::Test {
 protected:
  static fs::path dir_;
  static void SetUpTestSuite() {
    dir_ = fs::path(::testing::TempDir()) / ("trajopt_report_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "t.yaml") << fmt::format(R"(schema_version: 1
name: report_test
robot:
  urdf: {}/robots/spider.urdf
horizon: {{duration: 0.3, dt: 0.01}}
contacts:
  links: [FL_foot, FR_foot, RL_foot, RR_foot]
objectives:
  - {{type: torque, weight: 1.0e-3}}
solver: {{max_iterations: 3, continuation_stages: 1, device: cpu}}
output: {{directory: {}}}
)",
                                                  kSource, (dir_ / "out").string());
    const Result run = run_trajopt({"run", (dir_ / "t.yaml").string()});
    ASSERT_TRUE(run.rc == 0 || run.rc == 3) << run.output;
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  void SetUp() override { ASSERT_TRUE(fs::is_regular_file(dir_ / "out" / "result.json")) << "the run failed"; }
  static json read_json(const fs::path& p) {
    std::ifstream f(p);
    return json::parse(f);
  }
};
fs::path ReportCli::dir_;

TEST_F(ReportCli, JsonFiguresMatchTheResult) {
  const Result r = run_trajopt({"report", (dir_ / "out").string(), "--json"}, false);
  ASSERT_EQ(r.rc, 0) << r.output;
  const json rep = json::parse(r.output);
  const json res = read_json(dir_ / "out" / "result.json");
  const auto& frames = res["frames"];
  const double weight = res["robot"]["total_mass"].get<double>() * 9.81;
  EXPECT_NEAR(rep["body_weight"].get<double>(), weight, 1e-9 * weight);
  EXPECT_EQ(rep["frames"].get<int>(), static_cast<int>(frames.size()));
  // Max penetration and the worst root force residual, from the result's own frames (forces
  // from frame 2 on: frames 0 and 1 have no FD of their own).
  double pen = 0.0, res_f = 0.0;
  int res_frame = -1;
  for (size_t i = 0; i < frames.size(); ++i) {
    for (const json& p : frames[i]["penetrations"]) pen = std::max(pen, p.get<double>());
    if (i < 2) continue;
    const auto& rr = frames[i]["root_residual"];
    const double f = std::hypot(rr[0].get<double>(), rr[1].get<double>(), rr[2].get<double>());
    if (f > res_f) {
      res_f = f;
      res_frame = static_cast<int>(i);
    }
  }
  EXPECT_NEAR(rep["max_penetration"]["value"].get<double>(), pen, 1e-9);
  EXPECT_EQ(rep["max_penetration"]["unit"], "m");
  EXPECT_NEAR(rep["root_force_residual"]["value"].get<double>(), res_f / weight, 1e-6 * std::max(res_f / weight, 1e-6));
  EXPECT_EQ(rep["root_force_residual"]["frame"].get<int>(), res_frame);
  ASSERT_EQ(rep["gait"].size(), res["robot"]["contacts"].size());
  for (const json& g : rep["gait"]) {
    EXPECT_EQ(g["loaded"].get<std::string>().size(), frames.size());
    EXPECT_TRUE(contains(g["contact"].get<std::string>(), "_foot")) << g.dump();
  }
  ASSERT_EQ(rep["checks"].size(), 6u);
  bool all = true;
  for (const json& c : rep["checks"]) all = all && c["pass"].get<bool>();
  EXPECT_EQ(rep["all_pass"].get<bool>(), all);
}

// What `run` stores in result.json (validity_report_json) is what `report --json` prints.
TEST_F(ReportCli, LibraryJsonEqualsCliJson) {
  const Result r = run_trajopt({"report", (dir_ / "out").string(), "--json"}, false);
  ASSERT_EQ(r.rc, 0) << r.output;
  const trajopt::ResultSetup rs = trajopt::load_result_setup((dir_ / "out").string());
  const json lib = trajopt::validity_report_json(rs.setup, trajopt::result_trajectory(rs));
  EXPECT_EQ(json::parse(r.output), json::parse(lib.dump())) << "(compared after the same JSON round trip)";
}

TEST_F(ReportCli, TextTableGaitRowsAndPng) {
  const fs::path png = dir_ / "gait.png";
  const Result r = run_trajopt({"report", (dir_ / "out" / "result.json").string(), "--gait-png", png.string()});
  ASSERT_EQ(r.rc, 0) << r.output;
  for (const char* word : {"root force residual", "max penetration", "max slip", "peak |torque|", "energy", "Gait",
                           "Thresholds", "FL_foot"})
    EXPECT_TRUE(contains(r.output, word)) << word << "\n" << r.output;
  ASSERT_TRUE(fs::is_regular_file(png));
  const auto img = trajopt::render::read_png(png.string());
  EXPECT_GT(img.width, 100);
  EXPECT_GT(img.height, 40);
}

TEST_F(ReportCli, BadInputIsExitCode2) {
  const Result missing = run_trajopt({"report", (dir_ / "nope.json").string()});
  EXPECT_EQ(missing.rc, 2) << missing.output;
  EXPECT_TRUE(contains(missing.output, "nope.json")) << missing.output;
  std::ofstream(dir_ / "broken.json") << "{\"schema_version\": 1, \"task\": {}}";
  const Result broken = run_trajopt({"report", (dir_ / "broken.json").string()});
  EXPECT_EQ(broken.rc, 2) << broken.output;
  EXPECT_TRUE(contains(broken.output, "task.source")) << broken.output;
}

// The text gait row: at most `columns` characters, a column '#' when loaded in at least half its frames.
TEST(GaitText, ResampledToAtMostTheColumns) {
  std::vector<char> loaded(250, 0);
  for (size_t i = 0; i < 125; ++i) loaded[i] = 1;
  const std::string row = trajopt::gait_row_text(loaded, 100);
  EXPECT_EQ(row, std::string(50, '#') + std::string(50, '.'));
  const std::vector<char> few = {1, 0, 0, 1, 1};
  EXPECT_EQ(trajopt::gait_row_text(few, 100), "#..##") << "fewer frames than columns: one column per frame";
}

// The gait picture: dark cells exactly where the contact is loaded.
TEST(GaitPng, DarkWhereLoaded) {
  trajopt::ValidityReport r;
  r.frames = 40;
  r.dt = 0.01;
  r.duration = 0.39;
  trajopt::GaitRow g;
  g.contact = "foot/0";
  g.loaded.assign(40, 0);
  for (size_t i = 10; i < 30; ++i) g.loaded[i] = 1;
  r.gait = {g};
  trajopt::GaitPngLayout L;
  const auto img = trajopt::gait_image(r, &L);
  const int y = L.top + L.row_height / 2;
  for (int i = 0; i < 40; ++i) {
    const auto p = img.pixel(L.label_width + i * L.frame_width + L.frame_width / 2, y);
    EXPECT_EQ(p[0] < 100, i >= 10 && i < 30) << "frame " << i;
  }
}

}  // namespace
