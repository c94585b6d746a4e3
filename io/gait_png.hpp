#pragma once
// The gait diagram of a validity report as a picture: one horizontal bar per contact sphere over
// time, dark where the contact is loaded, light where not, named by its sphere on the left.
#include <string>

#include "core/report/validity_report.hpp"
#include "io/render/image.hpp"

namespace trajopt {

struct GaitPngLayout {
  int label_width = 0;   // [px] left margin holding the names
  int top = 0;           // [px] y of the first row
  int row_height = 14;   // [px] per contact, plus row_gap
  int row_gap = 4;       // [px]
  int frame_width = 1;   // [px] per frame
};

// The picture and where its cells are (for tests and captions).
render::Image gait_image(const ValidityReport& report, GaitPngLayout* layout = nullptr);

// Writes gait_image(report) to `path`. Throws std::runtime_error naming the file.
void write_gait_png(const std::string& path, const ValidityReport& report);

}  // namespace trajopt
