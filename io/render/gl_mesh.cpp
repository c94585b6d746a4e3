#include "io/render/gl_mesh.hpp"

#include <cstddef>

namespace trajopt::render {

namespace {
const void* offset(std::size_t bytes) { return reinterpret_cast<const void*>(bytes); }
}  // namespace

GlMesh::GlMesh() {
  glGenVertexArrays(1, &vao_);
  glGenBuffers(1, &vbo_);
  glGenBuffers(1, &ibo_);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo_);  // part of the vertex array's state
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  constexpr auto stride = static_cast<GLsizei>(sizeof(Vertex));
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, offset(offsetof(Vertex, position)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, offset(offsetof(Vertex, normal)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, stride, offset(offsetof(Vertex, color)));
  glBindVertexArray(0);
}

GlMesh::~GlMesh() {
  glDeleteBuffers(1, &ibo_);
  glDeleteBuffers(1, &vbo_);
  glDeleteVertexArrays(1, &vao_);
}

void GlMesh::upload(const TriangleMesh& mesh) {
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.vertices.size() * sizeof(Vertex)),
               mesh.vertices.empty() ? nullptr : mesh.vertices.data(), GL_DYNAMIC_DRAW);
  indexed_ = !mesh.indices.empty();
  if (indexed_) {
    glBindVertexArray(vao_);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.indices.size() * sizeof(std::uint32_t)),
                 mesh.indices.data(), GL_DYNAMIC_DRAW);
    glBindVertexArray(0);
  }
  count_ = static_cast<GLsizei>(indexed_ ? mesh.indices.size() : mesh.vertices.size());
}

void GlMesh::draw() const {
  if (count_ == 0) return;
  glBindVertexArray(vao_);
  if (indexed_)
    glDrawElements(GL_TRIANGLES, count_, GL_UNSIGNED_INT, nullptr);
  else
    glDrawArrays(GL_TRIANGLES, 0, count_);
}

}  // namespace trajopt::render
