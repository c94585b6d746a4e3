#pragma once
// An 8-bit RGB image in memory, row 0 at the top: what the renderer produces, the font draws
// on and the PNG writer stores.
#include <array>
#include <cstdint>
#include <vector>

namespace trajopt::render {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // width * height * 3, row-major, top row first

  Image() = default;
  Image(int w, int h) : width(w), height(h), rgb(static_cast<size_t>(w) * static_cast<size_t>(h) * 3, 0) {}
  [[nodiscard]] std::uint8_t* at(int x, int y) {
    return rgb.data() + (static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)) * 3;
  }
  [[nodiscard]] const std::uint8_t* at(int x, int y) const {
    return rgb.data() + (static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)) * 3;
  }
  [[nodiscard]] std::array<std::uint8_t, 3> pixel(int x, int y) const {
    const std::uint8_t* p = at(x, y);
    return {p[0], p[1], p[2]};
  }
};

}  // namespace trajopt::render
