#include "io/height_map_reader.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "io/input_error.hpp"

namespace trajopt {

TerrainHeightMap read_height_map(const HeightMapSpec& spec) {
  std::ifstream in(spec.file);
  if (!in) throw InputError(spec.file, "", "cannot open the height map");
  TerrainHeightMap m;
  m.origin = spec.origin;
  m.cell = spec.cell;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    for (char& c : line)
      if (c == ',' || c == ';' || c == '\t') c = ' ';
    std::istringstream ss(line);
    std::string tok;
    int col = 0;
    while (ss >> tok) {
      ++col;
      char* end = nullptr;
      const double v = std::strtod(tok.c_str(), &end);
      if (end == tok.c_str() || *end != '\0' || !std::isfinite(v))
        throw InputError(spec.file, line_no, col, "", "not a finite height: '" + tok + "'");
      m.z.push_back(v);
    }
    if (col == 0) continue;
    if (m.nx == 0) m.nx = col;
    if (col != m.nx)
      throw InputError(spec.file, line_no, 0, "", "row has " + std::to_string(col) + " values, the first had " +
                                                      std::to_string(m.nx));
    ++m.ny;
  }
  if (m.nx < 2 || m.ny < 2) throw InputError(spec.file, "", "a height map needs at least 2 x 2 samples");
  return m;
}

}  // namespace trajopt
