// Robots as their URDF draws them: a mesh that is missing or unreadable still renders (as the
// link's collision geometry or a box) with one warning naming the file, and solo12 and
// talos_reduced from ../shared/robots render with their real meshes (STL, scaled and placed
// by the URDF's visual origins, package:// resolved through the package path).
#include <unistd.h>

#include <gtest/gtest.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <fstream>

#include "io/render/mesh_loader.hpp"
#include "io/render/png_io.hpp"
#include "io/render/robot_scene.hpp"
#include "io/urdf_reader.hpp"
#include "render_test_support.hpp"
#include "test_support.hpp"

namespace trajopt::render {
namespace {

namespace fs = std::filesystem;
using namespace trajopt::render::testing;

// Captures what spdlog's default logger says while alive.
class LogCapture {
 public:
  LogCapture() : sink_(std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(1000)) {
    previous_ = spdlog::default_logger();
    auto logger = std::make_shared<spdlog::logger>("capture", sink_);
    logger->set_level(spdlog::level::warn);
    spdlog::set_default_logger(logger);
  }
  ~LogCapture() { spdlog::set_default_logger(previous_); }
  // Warnings whose text contains `needle`.
  [[nodiscard]] int count(const std::string& needle) const {
    int n = 0;
    for (const std::string& line : sink_->last_formatted())
      if (line.find(needle) != std::string::npos && line.find("warn") != std::string::npos) ++n;
    return n;
  }

 private:
  std::shared_ptr<spdlog::sinks::ringbuffer_sink_mt> sink_;
  std::shared_ptr<spdlog::logger> previous_;
};

// Two links, each with a mesh visual (`mesh_a`, `mesh_b`) over a box collision and coloured.
std::string two_link_urdf(const std::string& mesh_a, const std::string& mesh_b) {
  return R"(<robot name="meshy">
  <material name="red"><color rgba="0.8 0.1 0.1 1"/></material>
  <link name="base">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><geometry><mesh filename=")" + mesh_a + R"("/></geometry><material name="red"/></visual>
    <collision><geometry><box size="0.3 0.2 0.1"/></geometry></collision>
  </link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0.2 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <link name="arm">
    <inertial><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><geometry><mesh filename=")" + mesh_b + R"("/></geometry></visual>
    <collision><origin xyz="0.1 0 0"/><geometry><cylinder radius="0.03" length="0.2"/></geometry></collision>
  </link>
</robot>
)";
}

class MeshFallback : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("render_mesh_fallback_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "meshes");
  }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream((dir_ / name).string()) << text;
    return (dir_ / name).string();
  }
  Renders render(const RobotModel& model) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(model.num_coords());
    x(2) = 0.3;
    Terrain flat;
    RenderOptions o;
    o.width = 160;
    o.height = 90;
    return render_three(still_input(model, flat, x), o);
  }
  fs::path dir_;
};

TEST_F(MeshFallback, MissingMeshRendersAsCollisionGeometryWithOneWarning) {
  const std::string urdf = write("robot.urdf", two_link_urdf("meshes/missing_base.stl", "meshes/missing_arm.stl"));
  LogCapture log;
  const RobotModel model = load_robot(urdf, BaseType::Floating);
  MeshCache cache;
  const RobotScene scene = build_robot_scene(model, cache);
  // Drawn as the box and the cylinder the links collide with, coloured as the visual says.
  ASSERT_EQ(scene.parts.size(), 2u);
  EXPECT_EQ(scene.num_placeholders(), 2);
  EXPECT_NEAR(scene.parts[0].tint.x(), 0.8f, 1e-6f);
  const Renders r = render(model);
  EXPECT_GT(silhouette(r).fraction(r.sky), 0.01);
  // One warning per missing file, from the URDF reader; nothing more from the renderer.
  EXPECT_EQ(log.count("missing_base.stl"), 1);
  EXPECT_EQ(log.count("missing_arm.stl"), 1);
}

TEST_F(MeshFallback, UnreadableMeshIsReportedOnceAndDrawnAsItsCollisionGeometry) {
  write("meshes/garbage.stl", "this is not a mesh\n");
  const std::string urdf = write("robot.urdf", two_link_urdf("meshes/garbage.stl", "meshes/garbage.stl"));
  UrdfOptions uo;
  uo.read_mesh_bounds = false;  // as `trajopt render` reads the robot
  LogCapture log;
  const RobotModel model = load_robot(urdf, BaseType::Floating, uo);
  MeshCache cache;
  const RobotScene scene = build_robot_scene(model, cache);
  EXPECT_EQ(scene.num_placeholders(), 2);
  EXPECT_EQ(log.count("garbage.stl"), 1);  // two links use it: one warning
  const Renders r = render(model);
  EXPECT_GT(silhouette(r).fraction(r.sky), 0.01);
}

TEST_F(MeshFallback, ReadableMeshIsDrawnItselfTintedByTheUrdfColour) {
  // A 0.1 m tetrahedron in ASCII STL.
  write("meshes/tetra.stl", R"(solid t
facet normal 0 0 -1
 outer loop
  vertex 0 0 0
  vertex 0 0.1 0
  vertex 0.1 0 0
 endloop
endfacet
facet normal 0 -1 0
 outer loop
  vertex 0 0 0
  vertex 0.1 0 0
  vertex 0 0 0.1
 endloop
endfacet
facet normal -1 0 0
 outer loop
  vertex 0 0 0
  vertex 0 0 0.1
  vertex 0 0.1 0
 endloop
endfacet
facet normal 1 1 1
 outer loop
  vertex 0.1 0 0
  vertex 0 0.1 0
  vertex 0 0 0.1
 endloop
endfacet
endsolid t
)");
  const std::string urdf = write("robot.urdf", two_link_urdf("meshes/tetra.stl", "meshes/tetra.stl"));
  LogCapture log;
  const RobotModel model = load_robot(urdf, BaseType::Floating);
  MeshCache cache;
  const RobotScene scene = build_robot_scene(model, cache);
  ASSERT_EQ(scene.parts.size(), 2u);
  EXPECT_EQ(scene.num_placeholders(), 0);
  EXPECT_EQ(scene.parts[0].mesh, scene.parts[1].mesh);  // one file, loaded and uploaded once
  EXPECT_EQ(scene.meshes[static_cast<size_t>(scene.parts[0].mesh)]->num_triangles(), 4u);
  EXPECT_NEAR(scene.parts[0].tint.x(), 0.8f, 1e-6f);                 // the URDF's red
  EXPECT_EQ(scene.parts[1].tint, default_robot_color());             // no material given
  EXPECT_EQ(log.count("tetra.stl"), 0);
}

// A real robot with its meshes: every visual loads (no placeholder) and the render shows it
// where its geometry projects.
void expect_real_meshes(const std::string& name, double min_fraction) {
  const trajopt::testing::RobotCase rc = trajopt::testing::shared_robot(name);
  if (rc.shared && !trajopt::testing::have_shared())
    GTEST_SKIP() << "../shared/robots/example-robot-data is absent: skipping " << rc.name;
  UrdfOptions uo;
  uo.package_path = {trajopt::testing::shared_robots_dir()};
  uo.read_mesh_bounds = false;
  LogCapture log;
  const RobotModel model = load_robot(rc.urdf, BaseType::Floating, uo);
  MeshCache cache;
  const RobotScene scene = build_robot_scene(model, cache);
  size_t visuals = 0;
  for (const Link& l : model.links) visuals += l.visual.size();
  EXPECT_EQ(scene.parts.size(), visuals);
  EXPECT_EQ(scene.num_placeholders(), 0);
  EXPECT_EQ(log.count("mesh"), 0);
  size_t triangles = 0;
  for (const auto& m : scene.meshes) triangles += m->num_triangles();
  EXPECT_GT(triangles, 1000u) << "real meshes have far more triangles than primitives would";

  Eigen::VectorXd x = Eigen::VectorXd::Zero(model.num_coords());
  Terrain flat;
  flat.enabled = false;  // the zero pose is not standing on anything: draw the robot alone
  RenderOptions o;
  o.width = 240;
  o.height = 240;
  const RenderInput in = still_input(model, flat, x);
  const Renders r = render_three(in, o);
  if (const char* dump = std::getenv("TRAJOPT_RENDER_TEST_DUMP")) write_png(std::string(dump) + "/" + name + ".png", r.full);
  const Silhouette s = silhouette(r);
  EXPECT_GT(s.fraction(r.sky), min_fraction);
  EXPECT_LT(s.fraction(r.sky), 0.6);
  const VideoPlan plan(in, o);
  const Projected p = project_parts(plan.assets(), r.state, o.width, o.height);
  EXPECT_GE(s.x0, p.lo.x() - 2);
  EXPECT_LE(s.x1, p.hi.x() + 2);
  EXPECT_GE(s.y0, p.lo.y() - 2);
  EXPECT_LE(s.y1, p.hi.y() + 2);
  EXPECT_GT(distinct_colors(r.full), 100);
}

TEST(RealRobotMeshes, Solo12) { expect_real_meshes("solo12", 0.03); }

// COLLADA visuals (Z_UP files, with materials) must sit where the STL collision meshes of the
// same links are: the up-axis tag is ignored as in RViz, the materials give the colours.
TEST(RealRobotMeshes, Ur5ColladaVisualsMatchTheirCollisionMeshes) {
  const trajopt::testing::RobotCase rc = trajopt::testing::shared_robot("ur5");
  TRAJOPT_SKIP_IF_NO_SHARED(rc);
  UrdfOptions uo;
  uo.package_path = {trajopt::testing::shared_robots_dir()};
  uo.read_mesh_bounds = false;
  const RobotModel model = load_robot(rc.urdf, BaseType::Fixed, uo);
  MeshCache cache;
  int compared = 0;
  for (const Link& l : model.links)
    for (const Geometry& v : l.visual) {
      if (v.mesh_path.size() < 4 || v.mesh_path.substr(v.mesh_path.size() - 4) != ".dae") continue;
      for (const Geometry& c : l.collision) {
        if (c.owner != v.owner || c.kind != Geometry::Kind::Mesh) continue;
        const MeshCache::Entry ve = cache.get(v.mesh_path), ce = cache.get(c.mesh_path);
        ASSERT_TRUE(ve.mesh) << v.mesh_path << ": " << ve.error;
        ASSERT_TRUE(ce.mesh) << c.mesh_path << ": " << ce.error;
        EXPECT_TRUE(ve.mesh->has_materials) << v.mesh_path;
        Eigen::Vector3f vlo, vhi, clo, chi;
        ve.mesh->mesh.bounds(vlo, vhi);
        ce.mesh->mesh.bounds(clo, chi);
        // Same origins in the URDF: the boxes agree to a couple of centimetres (the collision
        // meshes are simplified hulls of the visual ones); a 90 degree turn would not.
        EXPECT_LT((vlo - clo).cwiseAbs().maxCoeff(), 0.02f) << v.mesh_path;
        EXPECT_LT((vhi - chi).cwiseAbs().maxCoeff(), 0.02f) << v.mesh_path;
        ++compared;
      }
    }
  EXPECT_GE(compared, 5);
}
TEST(RealRobotMeshes, TalosReduced) { expect_real_meshes("talos_reduced", 0.03); }

}  // namespace
}  // namespace trajopt::render
