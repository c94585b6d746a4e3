// `trajopt render` and `trajopt run` with output.render end to end: frames numbered for ffmpeg
// at the requested rate and size, the defaults (frames/ beside the result), and bad options or
// files rejected with exit code 2 and a message naming them.
#include <unistd.h>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "io/render/png_io.hpp"

#include "cli_support.hpp"

namespace {

namespace fs = std::filesystem;

const std::string kSource = TRAJOPT_SOURCE_DIR;

using Result = trajopt::testing::CliResult;

using trajopt::testing::run_trajopt;  // stdout only when its with_stderr is false

std::vector<std::string> frames_in(const fs::path& dir) {
  std::vector<std::string> out;
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

class RenderCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::path(::testing::TempDir()) / ("render_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    // A short simulated motion: 0.3 s of the quadruped holding its pose.
    const Result r = run_trajopt({"-q", "simulate", kSource + "/configs/quadruped_trot.yaml", "--hold", "--duration", "0.3",
                              "--out", (dir_ / "sim").string()});
    ASSERT_EQ(r.rc, 0) << r.output;
  }
  static fs::path dir_;
};
fs::path RenderCli::dir_;

TEST_F(RenderCli, WritesNumberedFramesAtTheRequestedRateAndSize) {
  const fs::path out = dir_ / "frames_a";
  const Result r = run_trajopt({"render", (dir_ / "sim" / "result.json").string(), "--out", out.string(), "--fps", "10",
                            "--size", "160x90", "--overlays", "all", "--camera", "side"});
  ASSERT_EQ(r.rc, 0) << r.output;
  // 0.3 s at 10 fps: t = 0, 0.1, 0.2, 0.3.
  EXPECT_EQ(frames_in(out), (std::vector<std::string>{"frame_00000.png", "frame_00001.png", "frame_00002.png",
                                                        "frame_00003.png"}));
  const trajopt::render::Image img = trajopt::render::read_png((out / "frame_00003.png").string());
  EXPECT_EQ(img.width, 160);
  EXPECT_EQ(img.height, 90);
  EXPECT_NE(r.output.find("4 frames"), std::string::npos) << r.output;
}

TEST_F(RenderCli, DefaultsToFramesBesideTheResultAndAcceptsItsFolder) {
  const Result r = run_trajopt({"-q", "render", (dir_ / "sim").string(), "--fps", "5", "--size", "64x36"});
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_EQ(frames_in(dir_ / "sim" / "frames").size(), 2u);  // t = 0 and 0.2 s
}

TEST_F(RenderCli, BadOptionsAndFilesExitWithTwo) {
  const std::string result = (dir_ / "sim" / "result.json").string();
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  const std::vector<Case> cases = {
      {{"render", result, "--size", "12x"}, "--size"},
      {{"render", result, "--size", "640x360x1"}, "WIDTHxHEIGHT"},
      {{"render", result, "--camera", "orbit"}, "orbit"},
      {{"render", result, "--overlays", "forces,arrows"}, "arrows"},
      {{"render", result, "--fps", "0"}, "--fps"},
      {{"render", (dir_ / "absent.json").string()}, "absent.json"},
  };
  for (const Case& c : cases) {
    const Result r = run_trajopt(c.args);
    EXPECT_EQ(r.rc, 2) << c.args.back() << ": " << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << r.output;
  }
  // A JSON file that is not a result: the missing key is named.
  const std::string bogus = (dir_ / "bogus.json").string();
  std::ofstream(bogus) << R"({"schema_version": 1, "task": {}})";
  const Result r = run_trajopt({"render", bogus});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find("task.robot"), std::string::npos) << r.output;
}

TEST_F(RenderCli, RunRendersWhenTheTaskAsksForIt) {
  // A very short, unconverged solve of the spider's walk: what matters is that the frames come.
  const fs::path out = dir_ / "run";
  const Result r = run_trajopt({"-q", "run", kSource + "/tests/data/spider_walk_plain.yaml", "--out", out.string(), "--set",
                            "horizon.duration=0.2", "--set", "solver.max_iterations=2", "--set",
                            "solver.continuation_stages=1", "--set", "output.render.enabled=true", "--set",
                            "output.render.width=64", "--set", "output.render.height=36", "--set",
                            "output.render.fps=10", "--set", "output.render.overlays=[forces, footprints]"});
  ASSERT_TRUE(r.rc == 0 || r.rc == 3) << r.output;
  EXPECT_EQ(frames_in(out / "frames").size(), 3u);  // t = 0, 0.1, 0.2 s
  // Rendering stays off unless asked.
  const Result off = run_trajopt({"-q", "run", kSource + "/tests/data/spider_walk_plain.yaml", "--out", (dir_ / "run_off").string(),
                              "--set", "horizon.duration=0.2", "--set", "solver.max_iterations=1", "--set",
                              "solver.continuation_stages=1"});
  ASSERT_TRUE(off.rc == 0 || off.rc == 3) << off.output;
  EXPECT_FALSE(fs::exists(dir_ / "run_off" / "frames"));
}

TEST_F(RenderCli, TaskRenderSettingsAreChecked) {
  const std::string task = kSource + "/configs/default.yaml";
  for (const auto& [set, says] : std::vector<std::pair<std::string, std::string>>{
           {"output.render.camera=orbit", "output.render.camera"},
           {"output.render.overlays=arrows", "output.render.overlays"},
           {"output.render.width=8", "output.render.width"},
           {"output.render.fpss=3", "fpss"}}) {
    const Result r = run_trajopt({"validate", task, "--set", set});
    EXPECT_EQ(r.rc, 2) << set << ": " << r.output;
    EXPECT_NE(r.output.find(says), std::string::npos) << r.output;
  }
  const Result ok = run_trajopt({"validate", task, "--set", "output.render.overlays=forces,com", "--set",
                             "output.render.camera=top"});
  EXPECT_EQ(ok.rc, 0) << ok.output;
}

}  // namespace
