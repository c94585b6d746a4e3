#pragma once
// PNG files of Images through libpng's simplified API (8-bit RGB).
#include <string>

#include "io/render/image.hpp"

namespace trajopt::render {

// Writes `image` to `path`. `fast` trades file size for speed (video frames); the default
// compresses fully (pictures that are committed). Throws std::runtime_error naming the file.
void write_png(const std::string& path, const Image& image, bool fast = false);

// Reads an 8-bit RGB image (any PNG is converted). Throws std::runtime_error naming the file.
Image read_png(const std::string& path);

}  // namespace trajopt::render
