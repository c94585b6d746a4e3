#include "io/render/primitive_meshes.hpp"

#include <cmath>

namespace trajopt::render {

namespace {
constexpr float kPi = 3.14159265358979f;
}

TriangleMesh box_mesh(const Eigen::Vector3f& size, const Eigen::Vector4f& rgba) {
  TriangleMesh m;
  const Eigen::Vector3f h = 0.5f * size;
  // Each face: its outward axis a (sign s), and two in-plane axes u, v with u x v = s e_a.
  for (int a = 0; a < 3; ++a)
    for (float s : {-1.0f, 1.0f}) {
      const int u = (a + 1) % 3, v = (a + 2) % 3;
      const auto corner = [&](float cu, float cv) {
        Eigen::Vector3f p;
        p(a) = s * h(a);
        p(u) = cu * h(u);
        p(v) = cv * h(v);
        return p;
      };
      const Eigen::Vector3f p00 = corner(-1, -1), p10 = corner(1, -1), p11 = corner(1, 1), p01 = corner(-1, 1);
      if (s > 0) {
        m.add_triangle(p00, p10, p11, rgba);
        m.add_triangle(p00, p11, p01, rgba);
      } else {
        m.add_triangle(p00, p11, p10, rgba);
        m.add_triangle(p00, p01, p11, rgba);
      }
    }
  return m;
}

TriangleMesh cylinder_mesh(float radius, float length, const Eigen::Vector4f& rgba, int segments) {
  TriangleMesh m;
  const float h = 0.5f * length;
  for (int i = 0; i < segments; ++i) {
    const float a0 = 2.0f * kPi * static_cast<float>(i) / static_cast<float>(segments);
    const float a1 = 2.0f * kPi * static_cast<float>(i + 1) / static_cast<float>(segments);
    const Eigen::Vector3f n0(std::cos(a0), std::sin(a0), 0.0f), n1(std::cos(a1), std::sin(a1), 0.0f);
    const Eigen::Vector3f b0 = radius * n0 - Eigen::Vector3f(0, 0, h), b1 = radius * n1 - Eigen::Vector3f(0, 0, h);
    const Eigen::Vector3f t0 = radius * n0 + Eigen::Vector3f(0, 0, h), t1 = radius * n1 + Eigen::Vector3f(0, 0, h);
    // Side with smooth normals.
    m.add_vertex(b0, n0, rgba);
    m.add_vertex(b1, n1, rgba);
    m.add_vertex(t1, n1, rgba);
    m.add_vertex(b0, n0, rgba);
    m.add_vertex(t1, n1, rgba);
    m.add_vertex(t0, n0, rgba);
    // Caps.
    m.add_triangle(Eigen::Vector3f(0, 0, h), t0, t1, rgba);
    m.add_triangle(Eigen::Vector3f(0, 0, -h), b1, b0, rgba);
  }
  return m;
}

TriangleMesh sphere_mesh(float radius, const Eigen::Vector4f& rgba, int segments) {
  TriangleMesh m;
  const int rings = std::max(3, segments / 2);
  const auto point = [&](int ring, int seg) {
    const float th = kPi * static_cast<float>(ring) / static_cast<float>(rings);
    const float ph = 2.0f * kPi * static_cast<float>(seg) / static_cast<float>(segments);
    return Eigen::Vector3f(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
  };
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const Eigen::Vector3f a = point(r, s), b = point(r + 1, s), c = point(r + 1, s + 1), d = point(r, s + 1);
      if (r > 0) {
        m.add_vertex(radius * a, a, rgba);
        m.add_vertex(radius * b, b, rgba);
        m.add_vertex(radius * d, d, rgba);
      }
      if (r + 1 < rings) {
        m.add_vertex(radius * d, d, rgba);
        m.add_vertex(radius * b, b, rgba);
        m.add_vertex(radius * c, c, rgba);
      }
    }
  return m;
}

TriangleMesh cone_mesh(float radius, float length, const Eigen::Vector4f& rgba, int segments) {
  TriangleMesh m;
  const Eigen::Vector3f apex(0, 0, length);
  const float slant = std::atan2(radius, length);
  for (int i = 0; i < segments; ++i) {
    const float a0 = 2.0f * kPi * static_cast<float>(i) / static_cast<float>(segments);
    const float a1 = 2.0f * kPi * static_cast<float>(i + 1) / static_cast<float>(segments);
    const Eigen::Vector3f r0(std::cos(a0), std::sin(a0), 0.0f), r1(std::cos(a1), std::sin(a1), 0.0f);
    const auto normal = [&](const Eigen::Vector3f& r) {
      return Eigen::Vector3f(std::cos(slant) * r + std::sin(slant) * Eigen::Vector3f::UnitZ());
    };
    m.add_vertex(radius * r0, normal(r0), rgba);
    m.add_vertex(radius * r1, normal(r1), rgba);
    m.add_vertex(apex, normal(0.5f * (r0 + r1)).normalized(), rgba);
    m.add_triangle(Eigen::Vector3f::Zero(), radius * r1, radius * r0, rgba);
  }
  return m;
}

TriangleMesh disc_mesh(float radius, const Eigen::Vector4f& rgba, int segments) {
  TriangleMesh m;
  for (int i = 0; i < segments; ++i) {
    const float a0 = 2.0f * kPi * static_cast<float>(i) / static_cast<float>(segments);
    const float a1 = 2.0f * kPi * static_cast<float>(i + 1) / static_cast<float>(segments);
    m.add_triangle(Eigen::Vector3f::Zero(), radius * Eigen::Vector3f(std::cos(a0), std::sin(a0), 0),
                   radius * Eigen::Vector3f(std::cos(a1), std::sin(a1), 0), rgba);
  }
  return m;
}

Eigen::Matrix3f rotation_from_z(const Eigen::Vector3f& dir) {
  return Eigen::Quaternionf::FromTwoVectors(Eigen::Vector3f::UnitZ(), dir).toRotationMatrix();
}

TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Affine3f& T) {
  TriangleMesh out = mesh;
  const Eigen::Matrix3f N = T.linear().inverse().transpose();
  for (Vertex& v : out.vertices) {
    const Eigen::Vector3f p = T * Eigen::Vector3f(v.position[0], v.position[1], v.position[2]);
    Eigen::Vector3f n = N * Eigen::Vector3f(v.normal[0], v.normal[1], v.normal[2]);
    if (n.norm() > 0.0f) n.normalize();
    for (int i = 0; i < 3; ++i) {
      v.position[i] = p(i);
      v.normal[i] = n(i);
    }
  }
  return out;
}

TriangleMesh segment_mesh(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float radius, const Eigen::Vector4f& rgba,
                          int segments) {
  const Eigen::Vector3f d = b - a;
  const float len = d.norm();
  if (len <= 0.0f) return {};
  Eigen::Affine3f T = Eigen::Affine3f::Identity();
  T.linear() = rotation_from_z(d / len);
  T.translation() = 0.5f * (a + b);
  return transformed(cylinder_mesh(radius, len, rgba, segments), T);
}

TriangleMesh arrow_mesh(const Eigen::Vector3f& from, const Eigen::Vector3f& to, float radius, const Eigen::Vector4f& rgba) {
  const Eigen::Vector3f d = to - from;
  const float len = d.norm();
  if (len <= 0.0f) return {};
  // The head: a quarter of the arrow, but no longer than 8 shaft radii, so long arrows keep
  // a readable head and short ones are mostly head.
  const float head = std::min(0.25f * len, 8.0f * radius);
  Eigen::Affine3f T = Eigen::Affine3f::Identity();
  T.linear() = rotation_from_z(d / len);
  T.translation() = from;
  TriangleMesh m;
  Eigen::Affine3f shaft = T;
  shaft.translate(Eigen::Vector3f(0, 0, 0.5f * (len - head)));
  m.append(transformed(cylinder_mesh(radius, len - head, rgba, 12), shaft));
  Eigen::Affine3f tip = T;
  tip.translate(Eigen::Vector3f(0, 0, len - head));
  m.append(transformed(cone_mesh(3.0f * radius, head, rgba, 16), tip));
  return m;
}

}  // namespace trajopt::render
