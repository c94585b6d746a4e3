#pragma once
// A tiny built-in 5x7 bitmap font for the frame captions (time, task name): no font files and
// no font library for a few characters of text on a video frame.
#include <array>
#include <cstdint>
#include <string>

#include "io/render/image.hpp"

namespace trajopt::render {

// Pixel size of `text` at integer `scale` (each font pixel a scale x scale square).
int text_width(const std::string& text, int scale);
int text_height(int scale);

// Draws `text` with its top-left corner at (x, y) on a darkened box (so it reads on any
// background), clipped to the image. Characters the font lacks are drawn as '?'.
void draw_text(Image& image, int x, int y, const std::string& text, int scale,
               std::array<std::uint8_t, 3> color = {255, 255, 255});

}  // namespace trajopt::render
