#pragma once
// An off-screen OpenGL 3.3 core context through OSMesa (Mesa's software rasterizer, llvmpipe):
// no display and no GPU needed. One per render thread; a context is current on the thread that
// made it current, and every thread can have its own.
#include <cstdint>
#include <vector>

namespace trajopt::render {

class OsMesaContext {
 public:
  // A context drawing into an RGBA8 buffer of width x height pixels. Throws std::runtime_error
  // when OSMesa cannot create a core profile context of at least 3.3.
  OsMesaContext(int width, int height);
  ~OsMesaContext();
  OsMesaContext(const OsMesaContext&) = delete;
  OsMesaContext& operator=(const OsMesaContext&) = delete;

  // Binds the context and its buffer to the calling thread.
  void make_current();
  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }
  // The default framebuffer's pixels, RGBA, bottom row first (valid after glFinish).
  [[nodiscard]] const std::uint8_t* pixels() const { return buffer_.data(); }

 private:
  void* context_ = nullptr;  // OSMesaContext, kept opaque so that callers need no GL headers
  int width_, height_;
  std::vector<std::uint8_t> buffer_;
};

}  // namespace trajopt::render
