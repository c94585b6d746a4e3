#include "io/render/osmesa_context.hpp"

#include <GL/osmesa.h>

#include <stdexcept>
#include <string>

namespace trajopt::render {

OsMesaContext::OsMesaContext(int width, int height)
    : width_(width), height_(height), buffer_(static_cast<size_t>(width) * static_cast<size_t>(height) * 4, 0) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("OsMesaContext: the image size must be positive");
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 0,
                         OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                         OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  context_ = OSMesaCreateContextAttribs(attribs, nullptr);
  if (context_ == nullptr)
    throw std::runtime_error("OSMesa could not create an OpenGL 3.3 core context (is libosmesa6 the gallium/llvmpipe build?)");
  make_current();
}

OsMesaContext::~OsMesaContext() {
  if (context_ != nullptr) OSMesaDestroyContext(static_cast<OSMesaContext>(context_));
}

void OsMesaContext::make_current() {
  if (!OSMesaMakeCurrent(static_cast<OSMesaContext>(context_), buffer_.data(), GL_UNSIGNED_BYTE, width_, height_))
    throw std::runtime_error("OSMesaMakeCurrent failed for a " + std::to_string(width_) + "x" + std::to_string(height_) + " buffer");
}

}  // namespace trajopt::render
