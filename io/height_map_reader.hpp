#pragma once
// Height maps for the terrain: a CSV grid of heights [m], one row per y sample (row 0 at the
// map's origin y), one column per x sample, comma- or whitespace-separated. Bad files are
// InputError naming the file, the line and the column.
#include <string>

#include "core/dynamics/terrain.hpp"
#include "core/task/task.hpp"

namespace trajopt {

TerrainHeightMap read_height_map(const HeightMapSpec& spec);

}  // namespace trajopt
