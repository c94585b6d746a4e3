#pragma once
// Triangle meshes of simple solids, in their own frame, with one colour: URDF primitives
// (box, cylinder along z, sphere; the URDF conventions) and the overlay shapes (arrows, tubes,
// discs). Smooth surfaces are tessellated finely enough for a 1280x720 frame.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "io/render/triangle_mesh.hpp"

namespace trajopt::render {

// A box of full edge lengths `size` [m], centred at the origin.
TriangleMesh box_mesh(const Eigen::Vector3f& size, const Eigen::Vector4f& rgba);
// A capped cylinder of `radius` and `length` [m] along z, centred at the origin.
TriangleMesh cylinder_mesh(float radius, float length, const Eigen::Vector4f& rgba, int segments = 32);
// A sphere of `radius` [m] at the origin.
TriangleMesh sphere_mesh(float radius, const Eigen::Vector4f& rgba, int segments = 24);
// A cone of base `radius` at z = 0 and apex at z = `length`.
TriangleMesh cone_mesh(float radius, float length, const Eigen::Vector4f& rgba, int segments = 24);
// A flat disc of `radius` in the z = 0 plane, facing +z.
TriangleMesh disc_mesh(float radius, const Eigen::Vector4f& rgba, int segments = 24);

// An arrow from `from` to `to` (world coordinates): a shaft of `radius` and a head three times
// as wide, a quarter of the length long but at most 8 shaft radii.
TriangleMesh arrow_mesh(const Eigen::Vector3f& from, const Eigen::Vector3f& to, float radius, const Eigen::Vector4f& rgba);
// A cylinder between two points (world coordinates), for polylines.
TriangleMesh segment_mesh(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float radius, const Eigen::Vector4f& rgba,
                          int segments = 8);

// `mesh` with every vertex moved by T (normals by its rotation part, re-normalized).
TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Affine3f& T);

// The rotation that takes +z to the unit vector `dir`.
Eigen::Matrix3f rotation_from_z(const Eigen::Vector3f& dir);

}  // namespace trajopt::render
