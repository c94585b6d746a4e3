#pragma once
// Mesh files (STL, COLLADA .dae, OBJ and whatever else assimp reads) as TriangleMeshes in the
// file's own coordinates (COLLADA's unit applied, its up axis ignored as RViz does), with smooth normals below a
// crease angle and the file's material colours. A cache loads each file once and can be shared
// by the render threads.
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>

#include "io/render/triangle_mesh.hpp"

namespace trajopt::render {

struct LoadedMesh {
  TriangleMesh mesh;
  // True when the file defines its own materials (COLLADA, OBJ with .mtl): its colours are
  // then kept; false for files without colour (STL), whose vertices are white so that the
  // URDF material colour can tint them.
  bool has_materials = false;
};

// Loads `path`; on failure returns std::nullopt and puts assimp's reason into `error`.
std::optional<LoadedMesh> load_mesh_file(const std::string& path, std::string& error);

class MeshCache {
 public:
  struct Entry {
    std::shared_ptr<const LoadedMesh> mesh;  // nullptr when the file cannot be read
    std::string error;                       // why, when it cannot
    bool first_failure = false;              // true only for the first request of a bad file
  };
  // The mesh of `path`, loading it on first use. `first_failure` lets the caller warn once
  // per file however many links use it.
  Entry get(const std::string& path);

 private:
  struct Stored {
    std::shared_ptr<const LoadedMesh> mesh;
    std::string error;
  };
  std::mutex mutex_;
  std::unordered_map<std::string, Stored> meshes_;
};

}  // namespace trajopt::render
