#pragma once
// Triangles ready for drawing: vertices with a position [m], a unit normal and an RGBA colour,
// either as a soup (three vertices per triangle) or indexed (three indices per triangle, for
// grids whose vertices are shared, like the terrain). Mesh files, URDF primitives, the terrain
// and the overlays all become one of these.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cstdint>
#include <vector>

namespace trajopt::render {

struct Vertex {
  float position[3];
  float normal[3];
  std::uint8_t color[4];
};

struct TriangleMesh {
  std::vector<Vertex> vertices;         // a soup: size is a multiple of 3
  std::vector<std::uint32_t> indices;   // when not empty: triangles by vertex index

  [[nodiscard]] bool empty() const { return vertices.empty(); }
  [[nodiscard]] size_t num_triangles() const { return (indices.empty() ? vertices.size() : indices.size()) / 3; }

  void add_vertex(const Eigen::Vector3f& p, const Eigen::Vector3f& n, const Eigen::Vector4f& rgba) {
    Vertex v{};
    for (int i = 0; i < 3; ++i) {
      v.position[i] = p(i);
      v.normal[i] = n(i);
    }
    for (int i = 0; i < 4; ++i) v.color[i] = static_cast<std::uint8_t>(std::clamp(rgba(i), 0.0f, 1.0f) * 255.0f + 0.5f);
    vertices.push_back(v);
  }
  // A flat triangle (the normal from its winding, counter-clockwise = front).
  void add_triangle(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c, const Eigen::Vector4f& rgba) {
    Eigen::Vector3f n = (b - a).cross(c - a);
    const float len = n.norm();
    n = len > 0.0f ? Eigen::Vector3f(n / len) : Eigen::Vector3f::UnitZ();
    add_vertex(a, n, rgba);
    add_vertex(b, n, rgba);
    add_vertex(c, n, rgba);
  }
  void append(const TriangleMesh& other) {
    if (indices.empty() && other.indices.empty()) {
      vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
      return;
    }
    // Mixed or indexed: index everything.
    for (size_t i = indices.empty() ? 0 : vertices.size(); i < vertices.size(); ++i) indices.push_back(static_cast<std::uint32_t>(i));
    const auto base = static_cast<std::uint32_t>(vertices.size());
    vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
    if (other.indices.empty())
      for (size_t i = 0; i < other.vertices.size(); ++i) indices.push_back(base + static_cast<std::uint32_t>(i));
    else
      for (std::uint32_t i : other.indices) indices.push_back(base + i);
  }

  // Axis-aligned bounds of the vertices (lo > hi when empty).
  void bounds(Eigen::Vector3f& lo, Eigen::Vector3f& hi) const {
    lo = Eigen::Vector3f::Constant(1e30f);
    hi = Eigen::Vector3f::Constant(-1e30f);
    for (const Vertex& v : vertices) {
      const Eigen::Vector3f p(v.position[0], v.position[1], v.position[2]);
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
};

}  // namespace trajopt::render
