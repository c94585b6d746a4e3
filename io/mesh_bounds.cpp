#include "io/mesh_bounds.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <limits>

namespace trajopt {

namespace {
void accumulate(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, Eigen::Vector3d& lo,
                Eigen::Vector3d& hi) {
  const aiMatrix4x4 T = parent * node->mTransformation;
  for (unsigned i = 0; i < node->mNumMeshes; ++i) {
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[i]];
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D p = T * mesh->mVertices[v];
      const Eigen::Vector3d q(p.x, p.y, p.z);
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) accumulate(scene, node->mChildren[c], T, lo, hi);
}
}  // namespace

std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> mesh_bounds(const std::string& path) {
  Assimp::Importer importer;
  // COLLADA files carry their own up-axis and unit; let assimp apply them as the node transform.
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  if (scene == nullptr || scene->mRootNode == nullptr) return std::nullopt;
  constexpr double inf = std::numeric_limits<double>::infinity();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(inf), hi = Eigen::Vector3d::Constant(-inf);
  accumulate(scene, scene->mRootNode, aiMatrix4x4(), lo, hi);
  if (!lo.allFinite() || !hi.allFinite()) return std::nullopt;
  return std::make_pair(lo, hi);
}

}  // namespace trajopt
