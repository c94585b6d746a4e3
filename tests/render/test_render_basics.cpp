// The render's CPU-side pieces: PNG round trips, the bitmap font, option parsing, frame times
// and interpolation of a motion, the camera's projection and smoothing, primitive meshes, the
// terrain mesh, and mesh files with their own materials (OBJ + MTL).
#include <unistd.h>

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "core/dynamics/terrain.hpp"
#include "io/render/bitmap_font.hpp"
#include "io/render/camera.hpp"
#include "io/render/mesh_loader.hpp"
#include "io/render/motion.hpp"
#include "io/render/png_io.hpp"
#include "io/render/primitive_meshes.hpp"
#include "io/render/render_options.hpp"
#include "io/render/terrain_mesh.hpp"

namespace trajopt::render {
namespace {

namespace fs = std::filesystem;

Image random_image(int w, int h, unsigned seed) {
  Image img(w, h);
  std::mt19937 rng(seed);
  for (auto& v : img.rgb) v = static_cast<std::uint8_t>(rng() & 0xff);
  return img;
}

TEST(Png, RoundTripIsExactFastOrCompact) {
  const std::string dir = ::testing::TempDir() + "/png_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  for (const bool fast : {true, false}) {
    const Image img = random_image(37, 21, fast ? 1u : 2u);
    const std::string path = dir + (fast ? "/fast.png" : "/compact.png");
    write_png(path, img, fast);
    const Image back = read_png(path);
    EXPECT_EQ(back.width, 37);
    EXPECT_EQ(back.height, 21);
    EXPECT_EQ(back.rgb, img.rgb);
  }
}

TEST(Png, ErrorsNameTheFile) {
  try {
    write_png("/nonexistent-dir/x.png", Image(4, 4));
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.png"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_png("/nonexistent-dir/x.png"), std::runtime_error);
}

TEST(BitmapFont, DrawsInsideItsBoxOnly) {
  Image img(200, 40);
  std::fill(img.rgb.begin(), img.rgb.end(), std::uint8_t{128});
  const std::string text = "t = 1.25 s";
  draw_text(img, 10, 5, text, 2);
  const int w = text_width(text, 2), h = text_height(2);
  int white = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const auto p = img.pixel(x, y);
      const bool inside = x >= 10 && x < 10 + w && y >= 5 && y < 5 + h;
      if (!inside) {
        ASSERT_EQ(p[0], 128) << x << "," << y;
        continue;
      }
      white += p[0] == 255 ? 1 : 0;
      EXPECT_TRUE(p[0] == 255 || p[0] == 51) << x << "," << y;  // text or darkened background
    }
  EXPECT_GT(white, 40);
  // Different text, different pixels; clipping at the border does not crash.
  Image other(200, 40);
  std::fill(other.rgb.begin(), other.rgb.end(), std::uint8_t{128});
  draw_text(other, 10, 5, "t = 1.26 s", 2);
  EXPECT_NE(other.rgb, img.rgb);
  draw_text(other, 190, 35, "clipped", 3);
}

TEST(RenderOptions, ParsesOverlaysSizesAndCameras) {
  const Overlays o = parse_overlays("forces,footprints");
  EXPECT_TRUE(o.forces);
  EXPECT_TRUE(o.footprints);
  EXPECT_FALSE(o.com_path);
  EXPECT_FALSE(o.time);
  EXPECT_EQ(to_string(parse_overlays("all")), "forces,com,footprints,time");
  EXPECT_EQ(to_string(parse_overlays("none")), "none");
  EXPECT_THROW(parse_overlays("forces,arrows"), std::invalid_argument);
  EXPECT_THROW(parse_overlays(""), std::invalid_argument);
  int w = 0, h = 0;
  parse_size("640x360", w, h);
  EXPECT_EQ(w, 640);
  EXPECT_EQ(h, 360);
  for (const char* bad : {"640", "640x", "x360", "640x360x2", "8x8", "640X360", "-640x360", "99999x10"})
    EXPECT_THROW(parse_size(bad, w, h), std::invalid_argument) << bad;
  for (const std::string& name : camera_mode_names()) EXPECT_EQ(to_string(parse_camera_mode(name)), name);
  EXPECT_THROW(parse_camera_mode("orbit"), std::invalid_argument);
  RenderSpec spec;
  spec.camera = "side";
  spec.overlays = "com";
  const RenderOptions ro = options_from_spec(spec, "/tmp/f");
  EXPECT_EQ(ro.camera, CameraMode::Side);
  EXPECT_TRUE(ro.overlays.com_path);
  EXPECT_EQ(ro.width, spec.width);
}

TEST(Motion, VideoTimesCoverTheMotion) {
  const std::vector<double> t = video_times(4.0, 30.0);
  ASSERT_EQ(t.size(), 121u);
  EXPECT_DOUBLE_EQ(t.back(), 4.0);
  EXPECT_DOUBLE_EQ(t[1], 1.0 / 30.0);
  EXPECT_EQ(video_times(0.01, 50.0).size(), 1u);
  EXPECT_EQ(video_times(1.0, 24.0).size(), 25u);
  EXPECT_THROW(video_times(1.0, 0.0), std::invalid_argument);
}

TEST(Motion, SampleInterpolatesPositionsAndSlerpsOrientations) {
  Motion m;
  m.dt = 0.1;
  MotionFrame a, b;
  a.link_p = {Eigen::Vector3d(0, 0, 0)};
  b.link_p = {Eigen::Vector3d(1, 2, 3)};
  a.link_q = {Eigen::Quaterniond::Identity()};
  b.link_q = {Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()))};
  a.com = Eigen::Vector3d::Zero();
  b.com = Eigen::Vector3d(2, 0, 0);
  a.contact_p = b.contact_p = {Eigen::Vector3d::Zero()};
  a.contact_f = {Eigen::Vector3d(0, 0, 10)};
  b.contact_f = {Eigen::Vector3d(0, 0, 30)};
  a.penetration = {0.0};
  b.penetration = {0.002};
  b.time = 0.1;
  m.frames = {a, b};
  const MotionFrame h = m.sample(0.025);
  EXPECT_TRUE(h.link_p[0].isApprox(Eigen::Vector3d(0.25, 0.5, 0.75)));
  EXPECT_NEAR(Eigen::AngleAxisd(h.link_q[0]).angle(), M_PI / 8, 1e-12);
  EXPECT_NEAR(h.com.x(), 0.5, 1e-12);
  EXPECT_NEAR(h.contact_f[0].z(), 15.0, 1e-12);
  EXPECT_NEAR(h.penetration[0], 0.0005, 1e-15);
  EXPECT_DOUBLE_EQ(h.time, 0.025);
  // Clamped outside the motion.
  EXPECT_TRUE(m.sample(-1.0).link_p[0].isApprox(a.link_p[0]));
  EXPECT_TRUE(m.sample(5.0).link_p[0].isApprox(b.link_p[0]));
  // Quaternions of opposite sign are the same rotation: no detour through 360 degrees.
  m.frames[1].link_q[0].coeffs() *= -1.0;
  EXPECT_NEAR(Eigen::AngleAxisd(m.sample(0.05).link_q[0]).angle(), M_PI / 4, 1e-12);
}

TEST(Camera, TargetProjectsToTheImageCentre) {
  Motion m;
  m.dt = 0.01;
  for (int i = 0; i < 300; ++i) {
    MotionFrame f;
    f.time = i * m.dt;
    f.com = Eigen::Vector3d(0.5 * f.time, 0.0, 0.3);
    f.link_p = {f.com};
    f.link_q = {Eigen::Quaterniond::Identity()};
    m.frames.push_back(f);
  }
  for (const std::string& name : camera_mode_names()) {
    const CameraTrack track(m, parse_camera_mode(name), 0.5, 16.0 / 9.0);
    const CameraPose c = track.at(1.5);
    Eigen::Vector2d px;
    ASSERT_TRUE(c.project(c.target, 640, 360, px)) << name;
    EXPECT_NEAR(px.x(), 320.0, 1e-3) << name;
    EXPECT_NEAR(px.y(), 180.0, 1e-3) << name;
    // Up is up: a point above the target is higher in the image (smaller y), except from the
    // top, where +y is up.
    const Eigen::Vector3d above = c.target + (name == "top" ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ()) * 0.1;
    ASSERT_TRUE(c.project(above, 640, 360, px)) << name;
    EXPECT_LT(px.y(), 180.0) << name;
    // A point behind the camera does not project.
    EXPECT_FALSE(c.project(c.eye + (c.eye - c.target), 640, 360, px)) << name;
  }
}

TEST(Camera, FollowIgnoresGaitBobbingButTracksTheWalk) {
  Motion m;
  m.dt = 0.01;
  for (int i = 0; i <= 400; ++i) {
    MotionFrame f;
    f.time = i * m.dt;
    f.com = Eigen::Vector3d(0.5 * f.time, 0.0, 0.3 + 0.05 * std::sin(2.0 * M_PI * 2.0 * f.time));  // 2 Hz bob
    f.link_p = {f.com};
    f.link_q = {Eigen::Quaterniond::Identity()};
    m.frames.push_back(f);
  }
  const CameraTrack track(m, CameraMode::Follow, 0.5, 16.0 / 9.0);
  double zmin = 1e9, zmax = -1e9;
  for (double t = 1.5; t <= 2.5; t += 0.01) {
    const Eigen::Vector3d c = track.smoothed_com(t);
    zmin = std::min(zmin, c.z());
    zmax = std::max(zmax, c.z());
    EXPECT_NEAR(c.x(), 0.5 * t, 1e-3);  // a straight walk is kept (symmetric kernel)
  }
  EXPECT_LT(zmax - zmin, 0.01 * 0.1);  // the 0.1 m peak-to-peak bob is gone
  // The fixed camera frames the whole walk: both ends project inside the image.
  const CameraPose fixed = CameraTrack(m, CameraMode::Fixed, 0.5, 16.0 / 9.0).at(0.0);
  for (const Eigen::Vector3d& p : {m.frames.front().com, m.frames.back().com}) {
    Eigen::Vector2d px;
    ASSERT_TRUE(fixed.project(p, 640, 360, px));
    EXPECT_GT(px.x(), 0.0);
    EXPECT_LT(px.x(), 640.0);
    EXPECT_GT(px.y(), 0.0);
    EXPECT_LT(px.y(), 360.0);
  }
}

// Every triangle of a closed convex solid centred at the origin faces outwards.
void expect_outward(const TriangleMesh& m, const char* what) {
  ASSERT_FALSE(m.empty()) << what;
  ASSERT_EQ(m.vertices.size() % 3, 0u) << what;
  for (size_t i = 0; i < m.vertices.size(); i += 3) {
    Eigen::Vector3f c = Eigen::Vector3f::Zero(), n = Eigen::Vector3f::Zero();
    Eigen::Vector3f p[3];
    for (int k = 0; k < 3; ++k) {
      const Vertex& v = m.vertices[i + static_cast<size_t>(k)];
      p[k] = Eigen::Vector3f(v.position[0], v.position[1], v.position[2]);
      c += p[k] / 3.0f;
      n += Eigen::Vector3f(v.normal[0], v.normal[1], v.normal[2]);
    }
    const Eigen::Vector3f winding = (p[1] - p[0]).cross(p[2] - p[0]);
    if (winding.norm() < 1e-12f) continue;  // degenerate (at a pole)
    EXPECT_GT(winding.dot(c), 0.0f) << what << " triangle " << i / 3;
    EXPECT_GT(n.dot(c), 0.0f) << what << " triangle " << i / 3;
  }
}

TEST(PrimitiveMeshes, ClosedOutwardAndOfTheRightSize) {
  const Eigen::Vector4f c(1, 0, 0, 1);
  Eigen::Vector3f lo, hi;
  const TriangleMesh box = box_mesh({0.2f, 0.4f, 0.6f}, c);
  EXPECT_EQ(box.num_triangles(), 12u);
  expect_outward(box, "box");
  box.bounds(lo, hi);
  EXPECT_TRUE(hi.isApprox(Eigen::Vector3f(0.1f, 0.2f, 0.3f)));
  EXPECT_TRUE(lo.isApprox(-hi));
  const TriangleMesh cyl = cylinder_mesh(0.05f, 0.3f, c);
  expect_outward(cyl, "cylinder");
  cyl.bounds(lo, hi);
  EXPECT_NEAR(hi.z(), 0.15f, 1e-6f);
  EXPECT_NEAR(hi.x(), 0.05f, 1e-6f);
  const TriangleMesh sph = sphere_mesh(0.1f, c);
  expect_outward(sph, "sphere");
  for (const Vertex& v : sph.vertices)
    EXPECT_NEAR(Eigen::Vector3f(v.position[0], v.position[1], v.position[2]).norm(), 0.1f, 1e-6f);
  const TriangleMesh arrow = arrow_mesh({1, 1, 0}, {1, 1, 2}, 0.01f, c);
  arrow.bounds(lo, hi);
  EXPECT_NEAR(lo.z(), 0.0f, 1e-5f);
  EXPECT_NEAR(hi.z(), 2.0f, 1e-5f);
  EXPECT_NEAR(0.5f * (lo.x() + hi.x()), 1.0f, 1e-5f);
  EXPECT_TRUE(arrow_mesh({0, 0, 0}, {0, 0, 0}, 0.01f, c).empty());
  // The colour is stored as 8-bit RGBA.
  EXPECT_EQ(box.vertices[0].color[0], 255);
  EXPECT_EQ(box.vertices[0].color[1], 0);
}

TEST(TerrainMesh, FollowsTheHeightFieldAndIsEmptyWithoutEnvironment) {
  Terrain t;
  t.ground_height = 0.1;
  t.slope = Eigen::Vector2d(0.1, 0.0);
  t.stairs.push_back({Eigen::Vector2d(0.5, 0.0), Eigen::Vector2d(1.0, 0.0), 0.1, 0.3, 0.01, 3});
  TerrainMeshOptions o;
  o.lo = Eigen::Vector2d(-1, -1);
  o.hi = Eigen::Vector2d(2, 1);
  o.far = 10.0;
  const TriangleMesh m = terrain_mesh(t, o);
  ASSERT_FALSE(m.empty());
  Eigen::Vector3f lo, hi;
  m.bounds(lo, hi);
  EXPECT_LT(lo.x(), -10.0f);  // out to the horizon
  EXPECT_GT(hi.y(), 10.0f);
  for (size_t i = 0; i < m.vertices.size(); i += 997) {
    const Vertex& v = m.vertices[i];
    const HeightSample h = terrain_height(t, Eigen::Vector2d(v.position[0], v.position[1]));
    EXPECT_NEAR(v.position[2], h.z, 1e-5 * (1.0 + std::abs(h.z)));
    const Eigen::Vector3d n = Eigen::Vector3d(-h.grad.x(), -h.grad.y(), 1.0).normalized();
    EXPECT_NEAR(v.normal[0], n.x(), 1e-5);
    EXPECT_NEAR(v.normal[2], n.z(), 1e-5);
  }
  // Fine enough over the region to resolve a 1 cm step edge: vertices 1 cm or closer in x.
  std::vector<float> xs;
  for (const Vertex& v : m.vertices)
    if (v.position[0] > 0.0f && v.position[0] < 1.0f) xs.push_back(v.position[0]);
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  ASSERT_GT(xs.size(), 2u);
  for (size_t i = 1; i < xs.size(); ++i) EXPECT_LE(xs[i] - xs[i - 1], 0.0101f) << xs[i];
  t.enabled = false;
  EXPECT_TRUE(terrain_mesh(t, o).empty());
}

TEST(MeshLoader, KeepsTheFilesMaterialColours) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("render_obj_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "part.mtl") << "newmtl green\nKd 0.1 0.8 0.2\n";
  std::ofstream(dir / "part.obj") << "mtllib part.mtl\nusemtl green\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                                     "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
  std::string error;
  const auto m = load_mesh_file((dir / "part.obj").string(), error);
  ASSERT_TRUE(m) << error;
  EXPECT_TRUE(m->has_materials);
  EXPECT_EQ(m->mesh.num_triangles(), 4u);
  for (const Vertex& v : m->mesh.vertices) {
    EXPECT_NEAR(v.color[0], 0.1 * 255, 1.0);
    EXPECT_NEAR(v.color[1], 0.8 * 255, 1.0);
    EXPECT_NEAR(v.color[2], 0.2 * 255, 1.0);
  }
  EXPECT_FALSE(load_mesh_file((dir / "absent.obj").string(), error));
  EXPECT_FALSE(error.empty());
}

}  // namespace
}  // namespace trajopt::render
