// `trajopt bench-dynamics [--robot URDF]... [--frames LIST] [--threads LIST] [--repeat N]
// [--json FILE]`: times one evaluation of the dynamics stages on the CPU backend, i.e.
// forward_kinematics (stage 1) + evaluate_dynamics with derivatives (stages 2 and 3), for all
// frames of a smooth random motion of a floating-base robot whose feet stay near a flat ground
// (contacts = leaf_contact_spheres, so the contact terms are evaluated on every frame).
// Prints, per robot, frame count and thread count, the median wall time over --repeat runs
// (after one untimed warm-up run) and the cost per frame and link.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "apps/commands.hpp"
#include "apps/exit_codes.hpp"
#include "core/dynamics/contact_spheres.hpp"
#include "core/dynamics/dynamics_residual.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "io/input_error.hpp"
#include "io/urdf_reader.hpp"

namespace trajopt::app {

namespace {

namespace fs = std::filesystem;

struct BenchOptions {
  std::vector<std::string> robots;
  std::vector<int> frames = {100, 1000, 10000};
  std::vector<int> threads;  // default: 1 and the number of cores
  int repeat = 5;
  double dt = 0.01;
  unsigned seed = 1;
  std::string json;
  std::vector<std::string> package_path;
};

// The checkout this executable was built from (apps/ is one level below it).
fs::path source_dir() {
  const fs::path here(__FILE__);
  return here.is_absolute() ? here.parent_path().parent_path() : fs::path();
}

// A robot path as given, else relative to the checkout the executable was built from, else
// relative to a folder above the executable (a build folder inside the checkout).
std::string resolve_robot(const std::string& path) {
  if (fs::exists(path)) return path;
  const fs::path p(path);
  if (p.is_relative()) {
    const fs::path src = source_dir();
    if (!src.empty() && fs::exists(src / p)) return (src / p).string();
    std::error_code ec;
    fs::path dir = fs::read_symlink("/proc/self/exe", ec).parent_path();
    for (int up = 0; !ec && up < 4 && !dir.empty(); ++up, dir = dir.parent_path())
      if (fs::exists(dir / p)) return (dir / p).string();
  }
  throw InputError(path, "--robot", "robot file not found (relative paths are tried in the current folder, in " +
                                        source_dir().string() + " and above the executable)");
}

// Smooth random motion, F frames: a random pose inside the joint limits, the root lowered so
// that the lowest contact sphere just touches z = 0, then small sinusoids on every coordinate
// (joints 0.15 rad, root height 1 cm, root tilt 0.03 rad), so some spheres are in contact,
// others hover a few millimetres above the ground.
Eigen::MatrixXd smooth_motion(const RobotModel& m, const std::vector<ContactSphere>& spheres, int F, double dt,
                              unsigned seed) {
  const int n = m.num_coords(), nr = m.num_root();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), u01(0.0, 1.0);
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(n);
  for (int j = nr; j < n; ++j) {
    const JointLimits& lim = m.limits[static_cast<size_t>(j)];
    if (lim.limited && lim.upper > lim.lower) {
      const double mid = 0.5 * (lim.lower + lim.upper), half = 0.5 * (lim.upper - lim.lower);
      x0(j) = std::clamp(0.2 * u(rng), mid - 0.5 * half, mid + 0.5 * half);
    } else {
      x0(j) = 0.2 * u(rng);
    }
  }
  if (nr && !spheres.empty()) {
    const LinkPoses poses = link_poses(m, x0);
    double lowest = 1e300;
    for (const ContactSphere& s : spheres) {
      const auto k = static_cast<size_t>(s.link);
      lowest = std::min(lowest, (poses.R[k] * s.p + poses.t[k]).z() - s.radius);
    }
    x0(2) -= lowest;
  }
  Eigen::VectorXd amp(n), w(n), ph(n);
  for (int j = 0; j < n; ++j) {
    amp(j) = j < nr ? (j == 2 ? 0.01 : j < 2 ? 0.02 : 0.03) : 0.15;
    w(j) = 2.0 + 4.0 * u01(rng);  // [rad/s]
    ph(j) = 2.0 * M_PI * u01(rng);
  }
  Eigen::MatrixXd X(n, F);
  for (int f = 0; f < F; ++f)
    for (int j = 0; j < n; ++j) X(j, f) = x0(j) + amp(j) * (std::sin(w(j) * f * dt + ph(j)) - std::sin(ph(j)));
  return X;
}

struct Row {
  std::string robot;
  int dof = 0, links = 0, contacts = 0, frames = 0, threads = 0;
  double ms = 0.0, ns_per_frame_link = 0.0;
  std::vector<double> samples_ms;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t h = v.size() / 2;
  return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

}  // namespace

Runner add_bench_dynamics(CLI::App& app) {
  auto opt = std::make_shared<BenchOptions>();
  app.add_option("--robot", opt->robots, "Robot URDF (repeatable; default robots/spider.urdf robots/humanoid.urdf)");
  app.add_option("--frames", opt->frames, "Frame counts, comma-separated")->delimiter(',')->capture_default_str();
  app.add_option("--threads", opt->threads, "Thread counts, comma-separated (default: 1 and the number of cores)")
      ->delimiter(',');
  app.add_option("--repeat", opt->repeat, "Timed runs per case; the median is reported")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--dt", opt->dt, "Time step [s]")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--seed", opt->seed, "Seed of the random motion")->capture_default_str();
  app.add_option("--json", opt->json, "Also write the results as JSON to this file");
  app.add_option("--package-path", opt->package_path, "Folders holding ROS packages for package:// URIs");
  return [opt]() {
    std::vector<std::string> robots = opt->robots;
    if (robots.empty()) robots = {"robots/spider.urdf", "robots/humanoid.urdf"};
    std::vector<int> threads = opt->threads;
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    if (threads.empty()) threads = cores > 1 ? std::vector<int>{1, cores} : std::vector<int>{1};
    for (int t : threads)
      if (t < 1) throw InputError("", "--threads", "thread counts must be at least 1");
    for (int f : opt->frames)
      if (f < 3) throw InputError("", "--frames", "frame counts must be at least 3");

    std::vector<Row> rows;
    for (const std::string& given : robots) {
      UrdfOptions uo;
      uo.package_path = opt->package_path;
      const std::string path = resolve_robot(given);
      const RobotModel m = load_robot(path, BaseType::Floating, uo);
      DynamicsModel dm;
      dm.robot = &m;
      dm.contacts = leaf_contact_spheres(m);
      dm.dt = opt->dt;  // flat terrain at z = 0, default contact and joint-limit parameters
      dm.finalize();
      for (int F : opt->frames) {
        const Eigen::MatrixXd X = smooth_motion(m, dm.contacts, F, opt->dt, opt->seed);
        KinematicsBatch kin;
        DynamicsBatch out;
        for (int nt : threads) {
          const auto evaluate = [&]() {
            forward_kinematics(m, X, kin, nt);
            evaluate_dynamics(dm, X, kin, out, true, nt);
          };
          evaluate();  // warm-up: first-touch allocation, thread pool start
          Row r{m.name, m.num_coords(), m.num_links(), static_cast<int>(dm.contacts.size()), F, nt, 0.0, 0.0, {}};
          for (int rep = 0; rep < opt->repeat; ++rep) {
            const auto t0 = std::chrono::steady_clock::now();
            evaluate();
            const auto t1 = std::chrono::steady_clock::now();
            r.samples_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
          }
          r.ms = median(r.samples_ms);
          r.ns_per_frame_link = r.ms * 1e6 / (static_cast<double>(F) * m.num_links());
          spdlog::debug("{} F={} threads={}: {:.3f} ms", m.name, F, nt, r.ms);
          rows.push_back(r);
        }
      }
    }

    std::printf("%-12s %5s %6s %8s %7s %8s %14s %16s\n", "robot", "DOF", "links", "contacts", "frames", "threads",
                "ms/eval", "ns/(frame*link)");
    for (const Row& r : rows)
      std::printf("%-12s %5d %6d %8d %7d %8d %14.3f %16.1f\n", r.robot.c_str(), r.dof, r.links, r.contacts, r.frames,
                  r.threads, r.ms, r.ns_per_frame_link);
    std::fflush(stdout);

    if (!opt->json.empty()) {
      nlohmann::json j;
      j["benchmark"] = "dynamics";
      j["what"] = "forward_kinematics + evaluate_dynamics(derivatives = true), CPU backend";
      j["dt_s"] = opt->dt;
      j["repeat"] = opt->repeat;
      j["hardware_threads"] = cores;
      j["results"] = nlohmann::json::array();
      for (const Row& r : rows)
        j["results"].push_back({{"robot", r.robot},
                                {"dof", r.dof},
                                {"links", r.links},
                                {"contacts", r.contacts},
                                {"frames", r.frames},
                                {"threads", r.threads},
                                {"ms_per_eval", r.ms},
                                {"ns_per_frame_link", r.ns_per_frame_link},
                                {"samples_ms", r.samples_ms}});
      std::ofstream f(opt->json);
      if (!f) throw InputError(opt->json, "--json", "cannot open for writing");
      f << j.dump(2) << "\n";
    }
    return exit_code::kSuccess;
  };
}

}  // namespace trajopt::app
