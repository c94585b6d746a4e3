#include "io/gait_png.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "io/render/bitmap_font.hpp"
#include "io/render/png_io.hpp"

namespace trajopt {

namespace {

void fill(render::Image& img, int x0, int y0, int w, int h, std::array<std::uint8_t, 3> c) {
  for (int y = std::max(0, y0); y < std::min(img.height, y0 + h); ++y)
    for (int x = std::max(0, x0); x < std::min(img.width, x0 + w); ++x) std::copy(c.begin(), c.end(), img.at(x, y));
}

}  // namespace

render::Image gait_image(const ValidityReport& r, GaitPngLayout* out) {
  GaitPngLayout L;
  const int F = std::max(r.frames, 1), C = static_cast<int>(r.gait.size());
  L.frame_width = std::max(1, 1000 / F);  // about 1000 px of time axis
  int label = 0;
  for (const GaitRow& g : r.gait) label = std::max(label, render::text_width(g.contact, 1));
  L.label_width = label + 12;
  L.top = render::text_height(1) + 12;
  const int width = L.label_width + F * L.frame_width + 8;
  const int height = L.top + C * (L.row_height + L.row_gap) + render::text_height(1) + 12;
  render::Image img(width, height);
  fill(img, 0, 0, width, height, {255, 255, 255});
  render::draw_text(img, 4, 4, fmt::format("gait: {} frames, {:.2f} s, dark = loaded (over 5% of body weight)", r.frames, r.duration),
                    1);
  for (int c = 0; c < C; ++c) {
    const GaitRow& g = r.gait[static_cast<size_t>(c)];
    const int y = L.top + c * (L.row_height + L.row_gap);
    render::draw_text(img, 4, y + (L.row_height - render::text_height(1)) / 2, g.contact, 1);
    for (int i = 0; i < static_cast<int>(g.loaded.size()); ++i)
      fill(img, L.label_width + i * L.frame_width, y, L.frame_width, L.row_height,
           g.loaded[static_cast<size_t>(i)] ? std::array<std::uint8_t, 3>{30, 60, 140} : std::array<std::uint8_t, 3>{225, 225, 225});
  }
  // Time ticks under the rows: every second, or every 0.1 s for motions shorter than 2 s.
  const int axis = L.top + C * (L.row_height + L.row_gap);
  const double step = r.duration >= 2.0 ? 1.0 : 0.1;
  for (int s = 0; r.dt > 0.0 && s * step <= r.duration + 1e-9; ++s) {
    const int x = L.label_width + static_cast<int>(std::lround(s * step / r.dt)) * L.frame_width;
    fill(img, x, axis, 1, 4, {0, 0, 0});
    render::draw_text(img, x + 2, axis + 4, step >= 1.0 ? fmt::format("{}s", s) : fmt::format("{:.1f}s", s * step), 1);
  }
  if (out != nullptr) *out = L;
  return img;
}

void write_gait_png(const std::string& path, const ValidityReport& report) { render::write_png(path, gait_image(report)); }

}  // namespace trajopt
