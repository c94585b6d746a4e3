#pragma once
// A TriangleMesh in GPU buffers (one vertex array object, interleaved position, normal and
// colour, and an index buffer for indexed meshes), drawn with glDrawArrays or glDrawElements. Static meshes are uploaded once; the overlays' mesh is
// re-uploaded every frame.
#include "io/render/gl.hpp"
#include "io/render/triangle_mesh.hpp"

namespace trajopt::render {

class GlMesh {
 public:
  GlMesh();
  explicit GlMesh(const TriangleMesh& mesh) : GlMesh() { upload(mesh); }
  ~GlMesh();
  GlMesh(const GlMesh&) = delete;
  GlMesh& operator=(const GlMesh&) = delete;

  void upload(const TriangleMesh& mesh);
  void draw() const;
  [[nodiscard]] GLsizei count() const { return count_; }

 private:
  GLuint vao_ = 0, vbo_ = 0, ibo_ = 0;
  GLsizei count_ = 0;
  bool indexed_ = false;
};

}  // namespace trajopt::render
