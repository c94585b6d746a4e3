#include "io/render/render_options.hpp"

#include <charconv>
#include <sstream>
#include <stdexcept>

namespace trajopt::render {

Overlays parse_overlays(const std::string& list) {
  Overlays o;
  o.time = false;
  std::stringstream ss(list);
  std::string item;
  bool any = false;
  while (std::getline(ss, item, ',')) {
    any = true;
    if (item == "forces") o.forces = true;
    else if (item == "com") o.com_path = true;
    else if (item == "footprints") o.footprints = true;
    else if (item == "time") o.time = true;
    else if (item == "all") o = {true, true, true, true};
    else if (item == "none") o = {false, false, false, false};
    else
      throw std::invalid_argument("unknown overlay '" + item + "': expected a comma-separated list of forces, com, footprints, time, or all, or none");
  }
  if (!any) throw std::invalid_argument("empty overlay list: name forces, com, footprints, time, all or none");
  return o;
}

std::string to_string(const Overlays& o) {
  std::string s;
  const auto add = [&s](bool on, const char* name) {
    if (!on) return;
    if (!s.empty()) s += ',';
    s += name;
  };
  add(o.forces, "forces");
  add(o.com_path, "com");
  add(o.footprints, "footprints");
  add(o.time, "time");
  return s.empty() ? "none" : s;
}

void parse_size(const std::string& text, int& width, int& height) {
  const size_t x = text.find('x');
  const auto number = [&](const std::string& part, int& out) {
    const auto r = std::from_chars(part.data(), part.data() + part.size(), out);
    return r.ec == std::errc() && r.ptr == part.data() + part.size() && out >= 16 && out <= 8192;
  };
  int w = 0, h = 0;
  if (x == std::string::npos || !number(text.substr(0, x), w) || !number(text.substr(x + 1), h))
    throw std::invalid_argument("size '" + text + "': expected WIDTHxHEIGHT in pixels, each 16 to 8192 (e.g. 1280x720)");
  width = w;
  height = h;
}

RenderOptions options_from_spec(const RenderSpec& spec, const std::string& out_dir) {
  RenderOptions o;
  o.out_dir = out_dir;
  o.fps = spec.fps;
  o.width = spec.width;
  o.height = spec.height;
  o.camera = parse_camera_mode(spec.camera);
  o.overlays = parse_overlays(spec.overlays);
  return o;
}

}  // namespace trajopt::render
