#include "io/render/gl_program.hpp"

#include <stdexcept>
#include <vector>

namespace trajopt::render {

namespace {

GLuint compile(const std::string& program, GLenum type, const char* source) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = GL_FALSE;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    GLint len = 0;
    glGetShaderiv(s, GL_INFO_LOG_LENGTH, &len);
    std::vector<char> log(static_cast<size_t>(std::max(1, len)));
    glGetShaderInfoLog(s, len, nullptr, log.data());
    glDeleteShader(s);
    throw std::runtime_error("render: the " + std::string(type == GL_VERTEX_SHADER ? "vertex" : "fragment") +
                             " shader of '" + program + "' does not compile: " + log.data());
  }
  return s;
}

}  // namespace

GlProgram::GlProgram(const std::string& name, const char* vertex_source, const char* fragment_source) : name_(name) {
  const GLuint vs = compile(name, GL_VERTEX_SHADER, vertex_source);
  const GLuint fs = compile(name, GL_FRAGMENT_SHADER, fragment_source);
  program_ = glCreateProgram();
  glAttachShader(program_, vs);
  glAttachShader(program_, fs);
  glLinkProgram(program_);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = GL_FALSE;
  glGetProgramiv(program_, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    GLint len = 0;
    glGetProgramiv(program_, GL_INFO_LOG_LENGTH, &len);
    std::vector<char> log(static_cast<size_t>(std::max(1, len)));
    glGetProgramInfoLog(program_, len, nullptr, log.data());
    glDeleteProgram(program_);
    throw std::runtime_error("render: the shader program '" + name + "' does not link: " + log.data());
  }
}

GlProgram::~GlProgram() {
  if (program_ != 0) glDeleteProgram(program_);
}

void GlProgram::use() const { glUseProgram(program_); }

GLint GlProgram::location(const char* name) {
  const auto it = locations_.find(name);
  if (it != locations_.end()) return it->second;
  const GLint loc = glGetUniformLocation(program_, name);  // -1 (ignored by glUniform) when optimized out
  locations_.emplace(name, loc);
  return loc;
}

void GlProgram::set(const char* name, const Eigen::Matrix4f& m) { glUniformMatrix4fv(location(name), 1, GL_FALSE, m.data()); }
void GlProgram::set(const char* name, const Eigen::Matrix3f& m) { glUniformMatrix3fv(location(name), 1, GL_FALSE, m.data()); }
void GlProgram::set(const char* name, const Eigen::Vector2f& v) { glUniform2fv(location(name), 1, v.data()); }
void GlProgram::set(const char* name, const Eigen::Vector3f& v) { glUniform3fv(location(name), 1, v.data()); }
void GlProgram::set(const char* name, const Eigen::Vector4f& v) { glUniform4fv(location(name), 1, v.data()); }
void GlProgram::set(const char* name, float v) { glUniform1f(location(name), v); }
void GlProgram::set(const char* name, int v) { glUniform1i(location(name), v); }

}  // namespace trajopt::render
