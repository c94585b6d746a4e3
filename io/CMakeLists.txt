# trajopt_io: everything that reads or writes files: URDF, YAML tasks, CSV/JSON results,
# meshes and rendering. It parses into core's plain structs and writes core's results.
file(GLOB_RECURSE TRAJOPT_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(trajopt_io STATIC ${TRAJOPT_IO_SOURCES})
target_link_libraries(trajopt_io
  PUBLIC trajopt_core spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json
  PRIVATE trajopt_warnings urdfdom::urdfdom_model tinyxml2::tinyxml2 yaml-cpp assimp::assimp PkgConfig::OSMESA PNG::PNG)
