// `trajopt render RESULT.json [--out DIR] [--fps F] [--size WxH] [--camera follow|fixed|side|top]
// [--overlays LIST] [--threads N] [--package-path DIR]...`: renders a result off-screen (OSMesa,
// no display or GPU needed) into numbered PNG frames for scripts/frames_to_mp4.sh.
#include <spdlog/spdlog.h>

#include <filesystem>

#include "apps/commands.hpp"
#include "apps/exit_codes.hpp"
#include "io/input_error.hpp"
#include "io/render/render_input.hpp"
#include "io/render/video_renderer.hpp"

namespace trajopt::app {

Runner add_render(CLI::App& app) {
  struct Options {
    std::string result, out, size = "1280x720", camera = "follow", overlays = "time";
    double fps = 30.0;
    int threads = 0, samples = 4;
    bool compact = false;
    std::vector<std::string> package_path;
  };
  auto opt = std::make_shared<Options>();
  app.add_option("result", opt->result, "A result.json written by run or simulate (or the folder holding it)")->required();
  app.add_option("--out", opt->out, "Folder for the frames frame_00000.png, ... (default: frames/ beside the result)");
  app.add_option("--fps", opt->fps, "Video frames per second; the motion is resampled (default 30)")
      ->check(CLI::PositiveNumber);
  app.add_option("--size", opt->size, "Frame size WIDTHxHEIGHT in pixels (default 1280x720)");
  app.add_option("--camera", opt->camera, "follow (tracks the centre of mass), fixed, side or top (default follow)")
      ->check(CLI::IsMember(render::camera_mode_names()));
  app.add_option("--overlays", opt->overlays,
                 "Comma-separated: forces (contact force arrows), com (centre-of-mass path), footprints, time; "
                 "or all, or none (default time)");
  app.add_option("--threads", opt->threads, "Frames rendered in parallel (default 0 = one per core)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--samples", opt->samples, "Anti-aliasing samples per pixel: 1 (off), 2, 4 or 8 (default 4)")
      ->check(CLI::IsMember({1, 2, 4, 8}));
  app.add_flag("--compact", opt->compact, "Compress the PNGs fully (smaller files, slower; for pictures to keep)");
  app.add_option("--package-path", opt->package_path,
                 "Folders holding ROS packages for package:// URIs, after the result's own package paths");
  return [opt]() {
    namespace fs = std::filesystem;
    std::string result = opt->result;
    if (fs::is_directory(result)) result = (fs::path(result) / "result.json").string();
    if (!fs::is_regular_file(result)) throw InputError(result, "", "no such result file");
    render::RenderOptions ro;
    try {
      render::parse_size(opt->size, ro.width, ro.height);
    } catch (const std::invalid_argument& e) {
      throw InputError("--size", "", e.what());
    }
    try {
      ro.overlays = render::parse_overlays(opt->overlays);
    } catch (const std::invalid_argument& e) {
      throw InputError("--overlays", "", e.what());
    }
    ro.camera = render::parse_camera_mode(opt->camera);
    ro.fps = opt->fps;
    ro.threads = opt->threads;
    ro.msaa = opt->samples;
    ro.fast_png = !opt->compact;
    ro.out_dir = opt->out.empty() ? (fs::path(result).parent_path() / "frames").string() : opt->out;
    const render::RenderInput input = render::render_input_from_result(result, opt->package_path);
    render::render_video_frames(input, ro);
    return exit_code::kSuccess;
  };
}

}  // namespace trajopt::app
