// Renders a shipped robot in a known pose (the quadruped standing, as configs/quadruped_trot.yaml
// starts) into small images and checks them by pixel statistics: the silhouette covers a
// plausible part of the image, lies where the projected geometry says and contains the
// projected link origins; the ground is visible; the image is neither blank nor one colour;
// the robot's shadow darkens the ground where the sun casts it.
#include <unistd.h>

#include <gtest/gtest.h>

#include "io/render/png_io.hpp"
#include "io/task_setup.hpp"
#include "render_test_support.hpp"
#include "test_support.hpp"

namespace trajopt::render {
namespace {

using namespace trajopt::render::testing;

class StandingQuadruped : public ::testing::Test {
 protected:
  void SetUp() override {
    setup_ = load_task_setup(trajopt::testing::source_dir() + "/configs/quadruped_trot.yaml");
    input_ = still_input(setup_.model, setup_.terrain, setup_.x_initial);
    options_.width = 320;
    options_.height = 180;
  }
  TaskSetup setup_;
  RenderInput input_;
  RenderOptions options_;
};

TEST_F(StandingQuadruped, SilhouetteIsWhereTheGeometryProjects) {
  for (const CameraMode mode : {CameraMode::Follow, CameraMode::Fixed, CameraMode::Side, CameraMode::Top}) {
    SCOPED_TRACE(to_string(mode));
    options_.camera = mode;
    const Renders r = render_three(input_, options_);
    const Silhouette s = silhouette(r);
    // The tracking cameras frame the robot to about half the image height.
    EXPECT_GT(s.fraction(r.sky), 0.02);
    EXPECT_LT(s.fraction(r.sky), 0.5);
    const VideoPlan plan(input_, options_);
    const Projected p = project_parts(plan.assets(), r.state, options_.width, options_.height);
    // Inside the projected bounds of the parts (a pixel of anti-aliasing slack), and not much
    // smaller than them (bounding boxes of cylinders and spheres exceed their outline a little).
    EXPECT_GE(s.x0, p.lo.x() - 2);
    EXPECT_GE(s.y0, p.lo.y() - 2);
    EXPECT_LE(s.x1, p.hi.x() + 2);
    EXPECT_LE(s.y1, p.hi.y() + 2);
    EXPECT_GT(s.x1 - s.x0, 0.6 * (p.hi.x() - p.lo.x()));
    EXPECT_GT(s.y1 - s.y0, 0.6 * (p.hi.y() - p.lo.y()));
    // Every link origin of this robot lies inside its geometry, so inside the silhouette's box.
    for (int k = 0; k < setup_.model.num_links(); ++k) {
      Eigen::Vector2d px;
      ASSERT_TRUE(r.camera.project(input_.motion.frames[0].link_p[static_cast<size_t>(k)], options_.width,
                                   options_.height, px));
      EXPECT_GE(px.x(), s.x0 - 1) << setup_.model.links[static_cast<size_t>(k)].name;
      EXPECT_LE(px.x(), s.x1 + 1) << setup_.model.links[static_cast<size_t>(k)].name;
      EXPECT_GE(px.y(), s.y0 - 1) << setup_.model.links[static_cast<size_t>(k)].name;
      EXPECT_LE(px.y(), s.y1 + 1) << setup_.model.links[static_cast<size_t>(k)].name;
    }
  }
}

TEST_F(StandingQuadruped, GroundIsVisibleAndTheImageIsNotBlank) {
  const Renders r = render_three(input_, options_);
  // Ground: pixels outside the robot where the full scene differs from the sky alone.
  long ground = 0, outside = 0;
  for (int y = 0; y < r.sky.height; ++y)
    for (int x = 0; x < r.sky.width; ++x) {
      if (differs(r.sky, r.robot, x, y)) continue;
      ++outside;
      ground += differs(r.sky, r.full, x, y) ? 1 : 0;
    }
  EXPECT_GT(static_cast<double>(ground) / outside, 0.3);
  EXPECT_GT(distinct_colors(r.full), 200);
  double mean = 0.0, sq = 0.0;
  for (std::uint8_t v : r.full.rgb) {
    mean += v;
    sq += static_cast<double>(v) * v;
  }
  mean /= static_cast<double>(r.full.rgb.size());
  const double stddev = std::sqrt(sq / static_cast<double>(r.full.rgb.size()) - mean * mean);
  EXPECT_GT(stddev, 10.0);
  EXPECT_GT(mean, 40.0);
  EXPECT_LT(mean, 240.0);
}

TEST_F(StandingQuadruped, ShadowDarkensTheGroundBesideTheRobot) {
  for (const CameraMode mode : {CameraMode::Follow, CameraMode::Top}) {
    SCOPED_TRACE(to_string(mode));
    options_.camera = mode;
    const Renders r = render_three(input_, options_);
    // Shadow: ground pixels outside the robot that the robot's presence makes darker.
    long shadow = 0;
    int x0 = options_.width, x1 = -1, y0 = options_.height, y1 = -1;
    for (int y = 0; y < options_.height; ++y)
      for (int x = 0; x < options_.width; ++x) {
        if (differs(r.sky, r.robot, x, y)) continue;
        const auto a = r.full.pixel(x, y), b = r.terrain.pixel(x, y);
        if (a[0] + a[1] + a[2] + 60 >= b[0] + b[1] + b[2]) continue;
        ++shadow;
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
      }
    EXPECT_GT(static_cast<double>(shadow) / (options_.width * options_.height), 0.003);
    // It falls where the sun puts it: the centre of mass's shadow point on z = 0 is inside the
    // shadow's box (it may be hidden behind the robot, but the box spans the shadow).
    const Eigen::Vector3d com = input_.motion.frames[0].com, sun = sun_direction();
    Eigen::Vector2d px;
    ASSERT_TRUE(r.camera.project(com - com.z() / sun.z() * sun, options_.width, options_.height, px));
    EXPECT_GE(px.x(), x0);
    EXPECT_LE(px.x(), x1);
    EXPECT_GE(px.y(), y0);
    EXPECT_LE(px.y(), y1);
  }
}

TEST_F(StandingQuadruped, FramesAreWrittenAsPngsAndReadBack) {
  const std::string dir = ::testing::TempDir() + "render_frames_test_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  options_.out_dir = dir;
  options_.fps = 50.0;  // the still motion lasts 0.01 s: one frame, at t = 0
  std::filesystem::create_directories(dir);
  // A stale frame of a longer earlier render must go.
  write_png(dir + "/frame_00007.png", Image(16, 16));
  const RenderStats st = render_video_frames(input_, options_);
  EXPECT_EQ(st.frames, 1);
  EXPECT_TRUE(std::filesystem::exists(dir + "/frame_00000.png"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/frame_00007.png"));
  const Image img = read_png(dir + "/frame_00000.png");
  EXPECT_EQ(img.width, options_.width);
  EXPECT_EQ(img.height, options_.height);
  EXPECT_GT(distinct_colors(img), 200);
}

}  // namespace
}  // namespace trajopt::render
