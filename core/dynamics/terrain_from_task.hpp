#pragma once
// Builds the Terrain of a task's environment (core/task/task.hpp) in the form the dynamics
// evaluate. Height-map samples are read by io (io/height_map_reader.hpp) and passed in.
#include "core/dynamics/terrain.hpp"
#include "core/task/task.hpp"

namespace trajopt {

Terrain terrain_from_task(const EnvironmentSpec& env, const std::vector<TerrainHeightMap>& height_maps = {});

}  // namespace trajopt
