#include "io/render/motion.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace trajopt::render {

MotionFrame Motion::sample(double t) const {
  if (frames.empty()) throw std::logic_error("Motion::sample: no frames");
  const double u = std::clamp(t / dt, 0.0, static_cast<double>(frames.size() - 1));
  const size_t i = std::min(static_cast<size_t>(u), frames.size() - 1);
  const size_t j = std::min(i + 1, frames.size() - 1);
  const double w = u - static_cast<double>(i);
  const MotionFrame& a = frames[i];
  const MotionFrame& b = frames[j];
  if (w <= 0.0 || i == j) {
    MotionFrame out = a;
    out.time = t;
    return out;
  }
  MotionFrame out;
  out.time = t;
  const auto lerp = [w](const auto& x, const auto& y) { return (1.0 - w) * x + w * y; };
  out.link_p.resize(a.link_p.size());
  out.link_q.resize(a.link_q.size());
  for (size_t k = 0; k < a.link_p.size(); ++k) {
    out.link_p[k] = lerp(a.link_p[k], b.link_p[k]);
    out.link_q[k] = a.link_q[k].slerp(w, b.link_q[k]);
  }
  out.com = lerp(a.com, b.com);
  out.contact_p.resize(a.contact_p.size());
  out.contact_f.resize(a.contact_f.size());
  out.penetration.resize(a.penetration.size());
  for (size_t c = 0; c < a.contact_p.size(); ++c) {
    out.contact_p[c] = lerp(a.contact_p[c], b.contact_p[c]);
    out.contact_f[c] = lerp(a.contact_f[c], b.contact_f[c]);
    out.penetration[c] = lerp(a.penetration[c], b.penetration[c]);
  }
  return out;
}

std::vector<double> video_times(double duration, double fps) {
  if (!(fps > 0.0)) throw std::invalid_argument("video_times: the frame rate must be positive");
  // A small tolerance so that a 4 s motion at 30 fps has its last frame at exactly 4 s.
  const auto n = static_cast<long>(std::floor(duration * fps + 1e-6));
  std::vector<double> t;
  t.reserve(static_cast<size_t>(std::max(0L, n) + 1));
  for (long k = 0; k <= n; ++k) t.push_back(static_cast<double>(k) / fps);
  return t;
}

}  // namespace trajopt::render
