#include "io/render/frame_renderer.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <stdexcept>
#include <string>

#include "io/render/gl.hpp"
#include "io/render/gl_mesh.hpp"
#include "io/render/gl_program.hpp"
#include "io/render/osmesa_context.hpp"
#include "io/render/shaders.hpp"

namespace trajopt::render {

namespace {

constexpr int kShadowSize = 1024;  // shadow map texels per side
const Eigen::Vector3f kHorizon(0.86f, 0.89f, 0.93f), kZenith(0.55f, 0.68f, 0.85f);

Eigen::Matrix4f ortho(float r, float n, float f) {
  Eigen::Matrix4f P = Eigen::Matrix4f::Identity();
  P(0, 0) = 1.0f / r;
  P(1, 1) = 1.0f / r;
  P(2, 2) = -2.0f / (f - n);
  P(2, 3) = -(f + n) / (f - n);
  return P;
}

void check_gl(const char* where) {
  const GLenum e = glGetError();
  if (e != GL_NO_ERROR) throw std::runtime_error(std::string("render: OpenGL error ") + std::to_string(e) + " in " + where);
}

}  // namespace

Eigen::Vector3d sun_direction() { return Eigen::Vector3d(-0.25, -0.45, 1.0).normalized(); }

struct FrameRenderer::Gl {
  OsMesaContext context;
  GlProgram shadow, scene, sky;
  std::vector<std::unique_ptr<GlMesh>> robot_meshes;
  GlMesh terrain, overlay_solid, overlay_decals;
  GLuint empty_vao = 0;
  GLuint shadow_fbo = 0, shadow_tex = 0;
  GLuint fbo = 0, color_rb = 0, depth_rb = 0;

  Gl(const SceneAssets& a, int w, int h, int msaa)
      : context(w, h),
        shadow("shadow", shaders::kShadowVertex, shaders::kShadowFragment),
        scene("scene", shaders::kSceneVertex, shaders::kSceneFragment),
        sky("sky", shaders::kSkyVertex, shaders::kSkyFragment),
        terrain(a.terrain) {
    for (const auto& m : a.robot.meshes) robot_meshes.push_back(std::make_unique<GlMesh>(*m));
    glGenVertexArrays(1, &empty_vao);

    glGenTextures(1, &shadow_tex);
    glBindTexture(GL_TEXTURE_2D, shadow_tex);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, kShadowSize, kShadowSize, 0, GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
    glGenFramebuffers(1, &shadow_fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, shadow_fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, shadow_tex, 0);
    glDrawBuffer(GL_NONE);
    glReadBuffer(GL_NONE);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("render: the shadow map framebuffer is incomplete");

    GLint max_samples = 1;
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    const GLsizei samples = msaa > 1 ? std::min<GLsizei>(msaa, max_samples) : 0;
    glGenRenderbuffers(1, &color_rb);
    glBindRenderbuffer(GL_RENDERBUFFER, color_rb);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, w, h);
    glGenRenderbuffers(1, &depth_rb);
    glBindRenderbuffer(GL_RENDERBUFFER, depth_rb);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, w, h);
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_rb);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("render: the " + std::to_string(samples) + "-sample framebuffer is incomplete");
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    check_gl("set-up");
  }

  ~Gl() {
    glDeleteFramebuffers(1, &fbo);
    glDeleteRenderbuffers(1, &color_rb);
    glDeleteRenderbuffers(1, &depth_rb);
    glDeleteFramebuffers(1, &shadow_fbo);
    glDeleteTextures(1, &shadow_tex);
    glDeleteVertexArrays(1, &empty_vao);
  }
};

FrameRenderer::FrameRenderer(const SceneAssets& assets, int width, int height, int msaa)
    : assets_(assets), width_(width), height_(height), gl_(std::make_unique<Gl>(assets, width, height, msaa)) {}

FrameRenderer::~FrameRenderer() {
  try {
    gl_->context.make_current();  // the GL objects belong to this context
  } catch (const std::exception&) {
    // Nothing to free into: the context itself goes with gl_.
  }
}

Image FrameRenderer::render(const FrameState& s) {
  Gl& g = *gl_;
  g.context.make_current();
  g.overlay_solid.upload(s.overlays.solid);
  g.overlay_decals.upload(s.overlays.decals);

  // The sun's view: an orthographic box around the robot, large enough for its shadow.
  const Eigen::Vector3f sun = sun_direction().cast<float>();
  const auto radius = static_cast<float>(1.2 * assets_.robot_size + 0.3);
  CameraPose light;
  light.target = s.focus;
  light.eye = s.focus + static_cast<double>(10.0f * radius) * sun.cast<double>();
  light.up = Eigen::Vector3d::UnitX();
  const Eigen::Matrix4f light_vp = ortho(radius, 0.1f * radius, 20.0f * radius) * light.view();

  const auto draw_robot = [&](GlProgram& p, bool shading) {
    for (const RobotPart& part : assets_.robot.parts) {
      const Eigen::Matrix4f M = s.links[static_cast<size_t>(part.link)] * part.local;
      p.set("u_model", M);
      if (shading) {
        p.set("u_normal_matrix", Eigen::Matrix3f(M.topLeftCorner<3, 3>().inverse().transpose()));
        p.set("u_tint", part.tint);
      }
      g.robot_meshes[static_cast<size_t>(part.mesh)]->draw();
    }
  };

  // 1. Shadow map.
  glBindFramebuffer(GL_FRAMEBUFFER, g.shadow_fbo);
  glViewport(0, 0, kShadowSize, kShadowSize);
  glEnable(GL_DEPTH_TEST);
  glDepthMask(GL_TRUE);
  glClear(GL_DEPTH_BUFFER_BIT);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(2.0f, 4.0f);  // against shadow acne
  g.shadow.use();
  g.shadow.set("u_light_view_proj", light_vp);
  draw_robot(g.shadow, false);
  g.shadow.set("u_model", Eigen::Matrix4f(Eigen::Matrix4f::Identity()));
  g.overlay_solid.draw();
  glDisable(GL_POLYGON_OFFSET_FILL);

  // 2. The image, multisampled.
  glBindFramebuffer(GL_FRAMEBUFFER, g.fbo);
  glViewport(0, 0, width_, height_);
  glClearColor(kHorizon.x(), kHorizon.y(), kHorizon.z(), 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glDisable(GL_DEPTH_TEST);
  glDepthMask(GL_FALSE);
  g.sky.use();
  g.sky.set("u_horizon", kHorizon);
  g.sky.set("u_zenith", kZenith);
  glBindVertexArray(g.empty_vao);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glEnable(GL_DEPTH_TEST);
  glDepthMask(GL_TRUE);

  const double aspect = static_cast<double>(width_) / height_;
  const double dist = (s.camera.target - s.camera.eye).norm();
  GlProgram& p = g.scene;
  p.use();
  p.set("u_view_proj", s.camera.view_projection(aspect));
  p.set("u_light_view_proj", light_vp);
  p.set("u_sun", sun);
  p.set("u_eye", Eigen::Vector3f(s.camera.eye.cast<float>()));
  p.set("u_shadow_texel", 1.0f / kShadowSize);
  p.set("u_grid_cell", static_cast<float>(assets_.grid_cell));
  p.set("u_fog_color", kHorizon);
  // Fog from 4 to 12 target distances: the ground fades into the horizon, never ends.
  p.set("u_fog_range", Eigen::Vector2f(static_cast<float>(4.0 * dist), static_cast<float>(12.0 * dist)));
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, g.shadow_tex);
  p.set("u_shadow_map", 0);

  const Eigen::Matrix4f I = Eigen::Matrix4f::Identity();
  const Eigen::Vector4f white(1, 1, 1, 1);
  p.set("u_model", I);
  p.set("u_normal_matrix", Eigen::Matrix3f(Eigen::Matrix3f::Identity()));
  p.set("u_tint", white);
  p.set("u_specular", 0.0f);
  p.set("u_grid", 1);
  g.terrain.draw();
  p.set("u_grid", 0);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(-1.0f, -2.0f);  // footprints lie on the terrain
  g.overlay_decals.draw();
  glDisable(GL_POLYGON_OFFSET_FILL);
  p.set("u_specular", 0.25f);
  draw_robot(p, true);
  p.set("u_model", I);
  p.set("u_normal_matrix", Eigen::Matrix3f(Eigen::Matrix3f::Identity()));
  p.set("u_tint", white);
  g.overlay_solid.draw();

  // 3. Resolve into the context's own buffer and read it back, top row first.
  glBindFramebuffer(GL_READ_FRAMEBUFFER, g.fbo);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  glBlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glFinish();
  check_gl("frame");
  Image out(width_, height_);
  const std::uint8_t* src = g.context.pixels();
  for (int y = 0; y < height_; ++y) {
    const std::uint8_t* row = src + static_cast<size_t>(height_ - 1 - y) * static_cast<size_t>(width_) * 4;
    std::uint8_t* dst = out.at(0, y);
    for (int x = 0; x < width_; ++x) {
      dst[3 * x] = row[4 * x];
      dst[3 * x + 1] = row[4 * x + 1];
      dst[3 * x + 2] = row[4 * x + 2];
    }
  }
  return out;
}

}  // namespace trajopt::render
