#pragma once
// A linked GLSL program and typed uniform setters (looked up by name, cached).
#include <Eigen/Core>
#include <string>
#include <unordered_map>

#include "io/render/gl.hpp"

namespace trajopt::render {

class GlProgram {
 public:
  // Compiles and links; throws std::runtime_error with the driver's log on failure.
  GlProgram(const std::string& name, const char* vertex_source, const char* fragment_source);
  ~GlProgram();
  GlProgram(const GlProgram&) = delete;
  GlProgram& operator=(const GlProgram&) = delete;

  void use() const;
  void set(const char* name, const Eigen::Matrix4f& m);
  void set(const char* name, const Eigen::Matrix3f& m);
  void set(const char* name, const Eigen::Vector2f& v);
  void set(const char* name, const Eigen::Vector3f& v);
  void set(const char* name, const Eigen::Vector4f& v);
  void set(const char* name, float v);
  void set(const char* name, int v);

 private:
  GLint location(const char* name);
  std::string name_;
  GLuint program_ = 0;
  std::unordered_map<std::string, GLint> locations_;
};

}  // namespace trajopt::render
