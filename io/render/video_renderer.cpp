#include "io/render/video_renderer.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <filesystem>
#include <mutex>
#include <regex>
#include <thread>

#include "io/input_error.hpp"
#include "io/render/bitmap_font.hpp"
#include "io/render/png_io.hpp"

namespace trajopt::render {

namespace fs = std::filesystem;

std::string frame_file_name(int k) { return fmt::format("frame_{:05d}.png", k); }

VideoPlan::VideoPlan(const RenderInput& input, const RenderOptions& options)
    : input_(input),
      options_(options),
      assets_(build_scene_assets(input, cache_)),
      camera_(input.motion, options.camera, assets_.robot_size, static_cast<double>(options.width) / options.height),
      times_(video_times(input.motion.duration(), options.fps)) {}

FrameState VideoPlan::state(double t) const {
  const MotionFrame now = input_.motion.sample(t);
  FrameState s;
  s.time = t;
  s.links = link_transforms(now);
  s.camera = camera_.at(t);
  s.focus = now.com;
  s.overlays = build_overlays(input_.motion, now, input_.terrain, options_.overlays, assets_.robot_size);
  return s;
}

Image VideoPlan::image(FrameRenderer& renderer, double t) const {
  Image img = renderer.render(state(t));
  if (options_.overlays.time) {
    const int scale = std::max(1, options_.height / 240);
    draw_text(img, 2 * scale, 2 * scale, caption(input_.motion, t), scale);
  }
  return img;
}

RenderStats render_video_frames(const RenderInput& input, const RenderOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (input.motion.frames.empty()) throw InputError(options.out_dir, "", "the motion has no frames to render");
  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (ec || !fs::is_directory(options.out_dir))
    throw InputError(options.out_dir, "", "cannot create the frame directory" + (ec ? ": " + ec.message() : std::string()));

  const VideoPlan plan(input, options);
  const int frames = static_cast<int>(plan.times().size());
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = std::clamp(options.threads > 0 ? options.threads : cores, 1, frames);
  spdlog::info("rendering {} frames of {}x{} at {} fps ({} camera, overlays {}) on {} thread{} into {}", frames,
               options.width, options.height, options.fps, to_string(options.camera), to_string(options.overlays), threads,
               threads == 1 ? "" : "s", options.out_dir);

  std::atomic<int> next{0}, done{0};
  std::mutex time_mutex;
  double render_seconds = 0.0, png_seconds = 0.0;  // summed over threads
  std::exception_ptr error;
  std::mutex error_mutex;
  const auto worker = [&] {
    try {
      FrameRenderer renderer(plan.assets(), options.width, options.height, options.msaa);
      double r = 0.0, w = 0.0;
      for (int k = next++; k < frames; k = next++) {
        const auto t0 = std::chrono::steady_clock::now();
        const Image img = plan.image(renderer, plan.times()[static_cast<size_t>(k)]);
        const auto t1 = std::chrono::steady_clock::now();
        write_png((fs::path(options.out_dir) / frame_file_name(k)).string(), img, options.fast_png);
        r += std::chrono::duration<double>(t1 - t0).count();
        w += std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
        const int d = ++done;
        if (d % 30 == 0 || d == frames) spdlog::debug("rendered {}/{} frames", d, frames);
      }
      std::lock_guard<std::mutex> lock(time_mutex);
      render_seconds += r;
      png_seconds += w;
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      next = frames;  // the others stop after their current frame
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);

  // Stale frames of an earlier, longer render would become part of the video.
  const std::regex name(R"(frame_(\d{5,})\.png)");
  for (const auto& e : fs::directory_iterator(options.out_dir)) {
    std::smatch m;
    const std::string file = e.path().filename().string();
    if (std::regex_match(file, m, name) && std::stol(m[1].str()) >= frames) fs::remove(e.path(), ec);
  }

  RenderStats st;
  st.frames = frames;
  st.threads = threads;
  st.out_dir = options.out_dir;
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  spdlog::info("rendered {} frames in {:.1f} s ({:.0f} ms per frame; per frame and thread {:.0f} ms drawing, {:.0f} ms "
               "PNG) into {}",
               frames, st.seconds, 1e3 * st.seconds / frames, 1e3 * render_seconds / frames, 1e3 * png_seconds / frames,
               options.out_dir);
  return st;
}

}  // namespace trajopt::render
