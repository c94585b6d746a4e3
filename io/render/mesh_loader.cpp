#include "io/render/mesh_loader.hpp"

#include <assimp/config.h>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>

namespace trajopt::render {

namespace {

// Assimp gives colourless formats (STL, PLY without colours) one material of this name.
bool is_default_material(const aiMaterial* m) {
  aiString name;
  return m == nullptr || (m->Get(AI_MATKEY_NAME, name) == AI_SUCCESS && std::string(name.C_Str()) == AI_DEFAULT_MATERIAL_NAME);
}

Eigen::Vector4f material_color(const aiMaterial* m) {
  aiColor4D c(0.7f, 0.7f, 0.7f, 1.0f);
  if (m == nullptr) return {c.r, c.g, c.b, c.a};
  if (m->Get(AI_MATKEY_COLOR_DIFFUSE, c) != AI_SUCCESS) c = aiColor4D(0.7f, 0.7f, 0.7f, 1.0f);
  float opacity = 1.0f;
  if (m->Get(AI_MATKEY_OPACITY, opacity) == AI_SUCCESS) c.a = opacity;
  // Exporters write a black diffuse for textured materials; textures are not drawn, so such a
  // material gets a neutral grey instead of a black hole.
  if (c.r + c.g + c.b < 0.02f && m->GetTextureCount(aiTextureType_DIFFUSE) > 0) c = aiColor4D(0.7f, 0.7f, 0.7f, c.a);
  return {c.r, c.g, c.b, c.a <= 0.0f ? 1.0f : c.a};
}

void collect(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, bool use_materials, TriangleMesh& out) {
  const aiMatrix4x4 T = parent * node->mTransformation;
  aiMatrix3x3 N(T);  // normals: inverse transpose of the linear part
  N.Inverse().Transpose();
  for (unsigned i = 0; i < node->mNumMeshes; ++i) {
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[i]];
    if ((mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) == 0) continue;
    const Eigen::Vector4f base = use_materials ? material_color(scene->mMaterials[mesh->mMaterialIndex])
                                               : Eigen::Vector4f(1.0f, 1.0f, 1.0f, 1.0f);
    const bool vertex_colors = use_materials && mesh->HasVertexColors(0);
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines left over by triangulation
      for (unsigned k = 0; k < 3; ++k) {
        const unsigned idx = face.mIndices[k];
        const aiVector3D p = T * mesh->mVertices[idx];
        aiVector3D n = mesh->HasNormals() ? N * mesh->mNormals[idx] : aiVector3D(0, 0, 1);
        n.NormalizeSafe();
        Eigen::Vector4f rgba = base;
        if (vertex_colors) {
          const aiColor4D& c = mesh->mColors[0][idx];
          rgba = {c.r, c.g, c.b, c.a};
        }
        out.add_vertex({p.x, p.y, p.z}, {n.x, n.y, n.z}, rgba);
      }
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) collect(scene, node->mChildren[c], T, use_materials, out);
}

}  // namespace

std::optional<LoadedMesh> load_mesh_file(const std::string& path, std::string& error) {
  Assimp::Importer importer;
  // Smooth normals across edges sharper than this angle would round off the machined edges
  // of CAD parts; below it, tessellated curved surfaces look curved. [degrees]
  importer.SetPropertyFloat(AI_CONFIG_PP_GSN_MAX_SMOOTHING_ANGLE, 40.0f);
  // COLLADA's up axis: assimp would rotate Z_UP files to its Y-up convention; ROS tools (RViz)
  // ignore the tag, and URDF visual origins are written for that. The unit is still applied.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  // Drop the files' own normals: many STL exporters write zero or flipped ones.
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS, aiComponent_NORMALS);
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_RemoveComponent |
                                                     aiProcess_JoinIdenticalVertices | aiProcess_GenSmoothNormals |
                                                     aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0) {
    error = importer.GetErrorString();
    if (error.empty()) error = "assimp returned no scene";
    return std::nullopt;
  }
  bool materials = false;
  for (unsigned i = 0; i < scene->mNumMaterials; ++i) materials = materials || !is_default_material(scene->mMaterials[i]);
  LoadedMesh out;
  out.has_materials = materials;
  collect(scene, scene->mRootNode, aiMatrix4x4(), materials, out.mesh);
  if (out.mesh.empty()) {
    error = "the file holds no triangles";
    return std::nullopt;
  }
  return out;
}

MeshCache::Entry MeshCache::get(const std::string& path) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (const auto it = meshes_.find(path); it != meshes_.end()) return {it->second.mesh, it->second.error, false};
  }
  std::string error;
  std::optional<LoadedMesh> m = load_mesh_file(path, error);
  std::shared_ptr<const LoadedMesh> p = m ? std::make_shared<const LoadedMesh>(std::move(*m)) : nullptr;
  std::lock_guard<std::mutex> lock(mutex_);
  const auto [it, fresh] = meshes_.emplace(path, Stored{p, p ? std::string() : error});
  return {it->second.mesh, it->second.error, fresh && !it->second.mesh};
}

}  // namespace trajopt::render
