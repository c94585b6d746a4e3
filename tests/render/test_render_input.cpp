// What the renderer reads: a result.json gives the same robot, terrain and motion as the
// trajectory it was written from (link poses, centre of mass, contacts, scales), and a result
// of another robot model is refused naming the links.
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/trajectory/trajectory.hpp"
#include "io/input_error.hpp"
#include "io/render/render_input.hpp"
#include "io/result_writer.hpp"
#include "io/task_setup.hpp"
#include "test_support.hpp"

namespace trajopt::render {
namespace {

namespace fs = std::filesystem;

class RenderInputs : public ::testing::Test {
 protected:
  void SetUp() override {
    // The quadruped on stairs and a box, swaying: something in every field.
    setup_ = load_task_setup(trajopt::testing::source_dir() + "/configs/quadruped_trot.yaml",
                             {"environment.stairs=[{start: [0.8, 0], heading_deg: 10, step_height: 0.05, step_depth: 0.2, num_steps: 2}]",
                              "environment.boxes=[{center: [0, 0.7, 0.05], size: [0.3, 0.3, 0.1], yaw_deg: 30}]"});
    const int F = 6;
    Eigen::MatrixXd X(setup_.model.num_coords(), F);
    for (int i = 0; i < F; ++i) {
      X.col(i) = setup_.x_initial;
      X(0, i) += 0.01 * i;
      X(2, i) -= 0.002 * i;  // sinking into the ground: contact forces
      X(5, i) += 0.02 * i;   // turning
    }
    traj_ = make_trajectory(setup_.dynamics_model(), X);
    dir_ = (fs::path(::testing::TempDir()) / ("render_input_" + std::to_string(::getpid()))).string();
    write_result(dir_, setup_, traj_, nlohmann::json::object());
  }
  TaskSetup setup_;
  Trajectory traj_;
  std::string dir_;
};

TEST_F(RenderInputs, ResultFileAndTrajectoryGiveTheSameScene) {
  const RenderInput a = render_input_from_trajectory(setup_, traj_);
  const RenderInput b = render_input_from_result(dir_ + "/result.json");
  ASSERT_EQ(a.motion.frames.size(), b.motion.frames.size());
  EXPECT_DOUBLE_EQ(a.motion.dt, b.motion.dt);
  EXPECT_EQ(a.motion.name, "quadruped_trot");
  EXPECT_EQ(b.motion.name, a.motion.name);
  EXPECT_NEAR(a.motion.weight, b.motion.weight, 1e-9 * a.motion.weight);
  EXPECT_EQ(a.motion.contact_radius, b.motion.contact_radius);
  double force = 0.0;
  for (size_t i = 0; i < a.motion.frames.size(); ++i) {
    const MotionFrame &fa = a.motion.frames[i], &fb = b.motion.frames[i];
    ASSERT_EQ(fa.link_p.size(), fb.link_p.size());
    for (size_t k = 0; k < fa.link_p.size(); ++k) {
      EXPECT_TRUE(fa.link_p[k].isApprox(fb.link_p[k], 1e-12)) << i << " " << k;
      EXPECT_NEAR(fa.link_q[k].angularDistance(fb.link_q[k]), 0.0, 1e-9) << i << " " << k;
    }
    EXPECT_TRUE(fa.com.isApprox(fb.com, 1e-12));
    ASSERT_EQ(fa.contact_f.size(), fb.contact_f.size());
    for (size_t c = 0; c < fa.contact_f.size(); ++c) {
      EXPECT_TRUE(fa.contact_p[c].isApprox(fb.contact_p[c], 1e-12));
      EXPECT_EQ(fa.contact_f[c], fb.contact_f[c]);
      EXPECT_EQ(fa.penetration[c], fb.penetration[c]);
      force += fa.contact_f[c].norm();
    }
  }
  EXPECT_GT(force, 0.0) << "the test motion should press the feet into the ground";
  // The same terrain, height for height.
  ASSERT_EQ(b.terrain.stairs.size(), 1u);
  ASSERT_EQ(b.terrain.boxes.size(), 1u);
  for (const Eigen::Vector2d& xy : {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.95, 0.1), Eigen::Vector2d(0.05, 0.72)})
    EXPECT_NEAR(terrain_height(a.terrain, xy).z, terrain_height(b.terrain, xy).z, 1e-12);
  // The robot, link for link.
  ASSERT_EQ(a.model.num_links(), b.model.num_links());
  for (int k = 0; k < a.model.num_links(); ++k)
    EXPECT_EQ(a.model.links[static_cast<size_t>(k)].visual.size(), b.model.links[static_cast<size_t>(k)].visual.size());
}

TEST_F(RenderInputs, ResultOfAnotherModelIsRefusedNamingTheLinks) {
  std::ifstream in(dir_ + "/result.json");
  nlohmann::json doc = nlohmann::json::parse(in);
  doc["robot"]["link_names"][1] = "renamed_link";
  const std::string path = dir_ + "/other.json";
  std::ofstream(path) << doc.dump();
  try {
    render_input_from_result(path);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "robot.link_names");
    EXPECT_NE(std::string(e.what()).find("renamed_link"), std::string::npos) << e.what();
  }
  doc = nlohmann::json::parse(std::ifstream(dir_ + "/result.json"));
  doc["frames"][2]["link_positions"][0] = {1.0, 2.0};
  std::ofstream(path) << doc.dump();
  try {
    render_input_from_result(path);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "frames.2.link_positions.0");
  }
}

}  // namespace
}  // namespace trajopt::render
