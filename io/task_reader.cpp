#include "io/task_reader.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>
#include <system_error>
#include <utility>

#include "core/optim/multiplier_update.hpp"  // augmentable
#include "io/input_error.hpp"
#include "io/render/render_options.hpp"

namespace trajopt {

namespace {

namespace fs = std::filesystem;
using Keys = std::vector<std::string_view>;

constexpr double kDegree = 3.14159265358979323846 / 180.0;
constexpr const char* kSetFile = "--set";
// Bounds that catch typos (a dt of 1e-9 s) before they turn into absurd allocations.
constexpr double kMaxFrames = 1.0e6;

std::string join_path(const std::string& parent, std::string_view key) {
  return parent.empty() ? std::string(key) : parent + "." + std::string(key);
}

std::string join_names(const Keys& keys) {
  std::string out;
  for (const auto& k : keys) {
    if (!out.empty()) out += ", ";
    out += k;
  }
  return out;
}

bool contains(const Keys& keys, std::string_view key) {
  return std::find(keys.begin(), keys.end(), key) != keys.end();
}

// How a node looks, for "expected X, got Y" messages.
std::string describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      return "nothing (null)";
    case YAML::NodeType::Sequence:
      return fmt::format("a list of {} entries", n.size());
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Scalar:
      break;
  }
  if (n.Tag() == "!") return fmt::format("the quoted string \"{}\"", n.Scalar());
  return fmt::format("'{}'", n.Scalar());
}

// A plain scalar, or one explicitly tagged with one of the given core-schema types; a quoted
// "0.5" is a string in YAML and is not taken for a number.
bool plain_or_tagged(const YAML::Node& n, std::initializer_list<std::string_view> tags) {
  const std::string& tag = n.Tag();
  if (tag == "?") return true;
  return std::any_of(tags.begin(), tags.end(),
                     [&](std::string_view t) { return tag == fmt::format("tag:yaml.org,2002:{}", t); });
}

// YAML core-schema floats plus what std::from_chars takes; nullopt when not a number at all.
std::optional<double> parse_number(std::string_view s) {
  static const std::set<std::string_view> pos_inf = {".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF"};
  static const std::set<std::string_view> neg_inf = {"-.inf", "-.Inf", "-.INF"};
  static const std::set<std::string_view> nan = {".nan", ".NaN", ".NAN"};
  if (pos_inf.count(s) != 0) return std::numeric_limits<double>::infinity();
  if (neg_inf.count(s) != 0) return -std::numeric_limits<double>::infinity();
  if (nan.count(s) != 0) return std::numeric_limits<double>::quiet_NaN();
  if (!s.empty() && s.front() == '+') {
    s.remove_prefix(1);
    if (!s.empty() && (s.front() == '+' || s.front() == '-')) return std::nullopt;
  }
  if (s.empty()) return std::nullopt;
  double x = 0.0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  if (ptr != s.data() + s.size()) return std::nullopt;
  if (ec == std::errc::result_out_of_range) return std::numeric_limits<double>::infinity();
  if (ec != std::errc()) return std::nullopt;
  return x;
}

// One key of a mapping with its value, or one entry of a list (then key_node is the entry).
struct Entry {
  std::string key;
  std::string path;
  YAML::Node key_node;
  YAML::Node value;
};

class Reader {
 public:
  Reader(std::string file, fs::path dir, Task& task) : file_(std::move(file)), dir_(std::move(dir)), task_(task) {}

  void add_overridden(std::string path) { overridden_.push_back(std::move(path)); }

  // Where a node was written: the file's 1-based line and column, or "--set" for anything an
  // override set or created (its marks would point into the override's text, not the file).
  [[nodiscard]] SourceLocation locate(const YAML::Node& n, const std::string& path) const {
    for (const auto& o : overridden_) {
      if (path == o || (path.size() > o.size() && path.compare(0, o.size(), o) == 0 && path[o.size()] == '.')) {
        return {kSetFile, 0, 0};
      }
    }
    const YAML::Mark m = n.Mark();
    if (m.is_null()) return {kSetFile, 0, 0};
    return {file_, m.line + 1, m.column + 1};
  }

  [[noreturn]] void fail(const YAML::Node& n, const std::string& path, const std::string& message) const {
    const SourceLocation loc = locate(n, path);
    throw InputError(loc.file, loc.line, loc.column, path, message);
  }
  [[noreturn]] void fail_value(const Entry& e, const std::string& message) const {
    fail(e.value, e.path, message);
  }
  [[noreturn]] void fail_key(const Entry& e, const std::string& message) const {
    fail(e.key_node, e.path, message);
  }

  // Walks the whole tree once: records every key's and list entry's location, and rejects
  // duplicate keys (yaml-cpp keeps both silently) and keys that are not plain names.
  void record(const YAML::Node& n, const std::string& path) {
    if (n.IsMap()) {
      std::map<std::string, YAML::Node> seen;
      for (auto it = n.begin(); it != n.end(); ++it) {
        const YAML::Node key = it->first;
        if (!key.IsScalar() || key.Scalar().empty()) {
          fail(key, path, fmt::format("a key must be a name, got {}", describe(key)));
        }
        const std::string child = join_path(path, key.Scalar());
        if (const auto prev = seen.find(key.Scalar()); prev != seen.end()) {
          const SourceLocation first = locate(prev->second, child);
          fail(key, child, fmt::format("duplicate key '{}' (first given at line {})", key.Scalar(), first.line));
        }
        seen.emplace(key.Scalar(), key);
        task_.locations[child] = locate(key, child);
        record(it->second, child);
      }
    } else if (n.IsSequence()) {
      for (std::size_t i = 0; i < n.size(); ++i) {
        const std::string child = join_path(path, std::to_string(i));
        task_.locations[child] = locate(n[i], child);
        record(n[i], child);
      }
    }
  }

  [[nodiscard]] double number(const Entry& e) const {
    const YAML::Node& n = e.value;
    if (!n.IsScalar()) fail_value(e, fmt::format("expected a number, got {}", describe(n)));
    if (!plain_or_tagged(n, {"float", "int"})) {
      fail_value(e, fmt::format("expected a number, got {}", describe(n)));
    }
    const auto x = parse_number(n.Scalar());
    if (!x) fail_value(e, fmt::format("expected a number, got '{}'", n.Scalar()));
    if (!std::isfinite(*x)) fail_value(e, fmt::format("must be a finite number, got '{}'", n.Scalar()));
    return *x;
  }

  [[nodiscard]] int integer(const Entry& e) const {
    if (e.value.IsScalar()) {
      const auto x = parse_number(e.value.Scalar());
      if (x && std::isfinite(*x) && std::floor(*x) != *x) {
        fail_value(e, fmt::format("expected an integer, got '{}'", e.value.Scalar()));
      }
    }
    const double x = number(e);
    if (std::abs(x) > static_cast<double>(std::numeric_limits<int>::max())) {
      fail_value(e, fmt::format("integer out of range, got '{}'", e.value.Scalar()));
    }
    return static_cast<int>(x);
  }

  [[nodiscard]] bool boolean(const Entry& e) const {
    const YAML::Node& n = e.value;
    if (n.IsScalar() && plain_or_tagged(n, {"bool"})) {
      const std::string& s = n.Scalar();
      if (s == "true" || s == "True" || s == "TRUE") return true;
      if (s == "false" || s == "False" || s == "FALSE") return false;
    }
    fail_value(e, fmt::format("expected true or false, got {}", describe(n)));
  }

  [[nodiscard]] std::string string(const Entry& e) const {
    if (!e.value.IsScalar()) fail_value(e, fmt::format("expected a string, got {}", describe(e.value)));
    return e.value.Scalar();
  }

  [[nodiscard]] std::string name(const Entry& e) const {
    std::string s = string(e);
    if (s.empty()) fail_value(e, "expected a name, got an empty string");
    return s;
  }

  [[nodiscard]] std::vector<Entry> list(const Entry& e, std::string_view of) const {
    if (!e.value.IsSequence()) fail_value(e, fmt::format("expected a list of {}, got {}", of, describe(e.value)));
    std::vector<Entry> out;
    for (std::size_t i = 0; i < e.value.size(); ++i) {
      const std::string index = std::to_string(i);
      out.push_back({index, join_path(e.path, index), e.value[i], e.value[i]});
    }
    return out;
  }

  template <int N>
  [[nodiscard]] Eigen::Matrix<double, N, 1> vector(const Entry& e, std::string_view layout) const {
    if (!e.value.IsSequence() || e.value.size() != static_cast<std::size_t>(N)) {
      fail_value(e, fmt::format("expected a list of {} numbers {}, got {}", N, layout, describe(e.value)));
    }
    Eigen::Matrix<double, N, 1> v;
    const std::vector<Entry> items = list(e, "numbers");
    for (int i = 0; i < N; ++i) v[i] = number(items[static_cast<std::size_t>(i)]);
    return v;
  }

  // Relative paths in the file are relative to the file's folder, not to the working directory.
  [[nodiscard]] std::string resolve(const std::string& p) const {
    fs::path q(p);
    if (q.is_relative()) q = dir_ / q;
    return q.lexically_normal().string();
  }

  [[nodiscard]] const std::string& file() const { return file_; }

 private:
  std::string file_;
  fs::path dir_;
  Task& task_;
  std::vector<std::string> overridden_;
};

// A mapping whose keys are checked against the allowed ones up front.
class Map {
 public:
  Map(const Reader& r, Entry e, const Keys& allowed, std::string_view context = {}) : r_(r), self_(std::move(e)) {
    const std::string where = self_.path.empty() ? "the task file" : fmt::format("'{}'", self_.path);
    if (!self_.value.IsMap()) {
      r_.fail_value(self_, fmt::format("expected a mapping with keys {}, got {}", join_names(allowed),
                                       describe(self_.value)));
    }
    for (auto it = self_.value.begin(); it != self_.value.end(); ++it) {
      const std::string key = it->first.Scalar();
      Entry child{key, join_path(self_.path, key), it->first, it->second};
      if (!contains(allowed, key)) {
        if (!context.empty())
          r_.fail_key(child, fmt::format("{} does not take the key '{}'; it takes: {}", context, key,
                                         join_names(allowed)));
        r_.fail_key(child,
                    fmt::format("unknown key '{}' in {}; allowed keys: {}", key, where, join_names(allowed)));
      }
      entries_.push_back(std::move(child));
    }
  }

  [[nodiscard]] const Entry* find(std::string_view key) const {
    for (const auto& e : entries_) {
      if (e.key == key) return &e;
    }
    return nullptr;
  }

  [[nodiscard]] const Entry& need(std::string_view key) const {
    if (const Entry* e = find(key)) return *e;
    const std::string where = self_.path.empty() ? "the task file" : fmt::format("'{}'", self_.path);
    r_.fail(self_.value, join_path(self_.path, key), fmt::format("missing required key '{}' in {}", key, where));
  }

  [[nodiscard]] const Entry& self() const { return self_; }

 private:
  const Reader& r_;
  Entry self_;
  std::vector<Entry> entries_;
};

// ---- value checks --------------------------------------------------------------------------

double positive(const Reader& r, const Entry& e) {
  const double v = r.number(e);
  if (!(v > 0.0)) r.fail_value(e, fmt::format("must be > 0, got '{}'", e.value.Scalar()));
  return v;
}

double non_negative(const Reader& r, const Entry& e) {
  const double v = r.number(e);
  if (v < 0.0) r.fail_value(e, fmt::format("must be >= 0, got '{}'", e.value.Scalar()));
  return v;
}

int int_at_least(const Reader& r, const Entry& e, int lo) {
  const int v = r.integer(e);
  if (v < lo) r.fail_value(e, fmt::format("must be an integer >= {}, got '{}'", lo, e.value.Scalar()));
  return v;
}

template <typename T>
T choice(const Reader& r, const Entry& e, const std::vector<std::pair<std::string_view, T>>& options) {
  Keys names;
  for (const auto& [n, v] : options) names.push_back(n);
  if (e.value.IsScalar()) {
    for (const auto& [n, v] : options) {
      if (e.value.Scalar() == n) return v;
    }
  }
  r.fail_value(e, fmt::format("expected one of {}, got {}", join_names(names), describe(e.value)));
}

// An angle given either as `key` [rad] or as `key_deg` [deg]; in radians, nullopt when absent.
std::optional<double> angle(const Reader& r, const Map& m, std::string_view key, const Entry** given = nullptr) {
  const std::string deg = std::string(key) + "_deg";
  const Entry* rad_e = m.find(key);
  const Entry* deg_e = m.find(deg);
  if (rad_e && deg_e) r.fail_key(*deg_e, fmt::format("give either '{}' [rad] or '{}' [deg], not both", key, deg));
  if (given) *given = rad_e ? rad_e : deg_e;
  if (rad_e) return r.number(*rad_e);
  if (deg_e) return r.number(*deg_e) * kDegree;
  return std::nullopt;
}

std::optional<Eigen::Vector3d> angles3(const Reader& r, const Map& m, std::string_view key) {
  const std::string deg = std::string(key) + "_deg";
  const Entry* rad_e = m.find(key);
  const Entry* deg_e = m.find(deg);
  if (rad_e && deg_e) r.fail_key(*deg_e, fmt::format("give either '{}' [rad] or '{}' [deg], not both", key, deg));
  if (rad_e) return r.vector<3>(*rad_e, "[roll, pitch, yaw]");
  if (deg_e) return Eigen::Vector3d(r.vector<3>(*deg_e, "[roll, pitch, yaw]") * kDegree);
  return std::nullopt;
}

// ---- sections ------------------------------------------------------------------------------

std::map<std::string, double> read_joint_values(const Reader& r, const Entry& e) {
  if (!e.value.IsMap()) {
    r.fail_value(e, fmt::format("expected a mapping of joint names to values, got {}", describe(e.value)));
  }
  std::map<std::string, double> joints;
  for (auto it = e.value.begin(); it != e.value.end(); ++it) {
    const std::string key = it->first.Scalar();
    const Entry j{key, join_path(e.path, key), it->first, it->second};
    joints[key] = r.number(j);
  }
  return joints;
}

const Keys kPoseKeys = {"root_position", "root_rpy", "root_rpy_deg", "joints"};

// A pose; keys left out keep the values of `base_pose` (the initial pose, for the final one).
PoseSpec read_pose(const Reader& r, const Entry& e, const PoseSpec& base_pose, bool fixed_root) {
  const Map m(r, e, kPoseKeys);
  PoseSpec p = base_pose;
  if (const Entry* x = m.find("root_position")) {
    if (fixed_root) r.fail_key(*x, "a fixed base cannot move: give the root pose in robot.initial only");
    p.root_position = r.vector<3>(*x, "[x, y, z]");
  }
  if (const auto rpy = angles3(r, m, "root_rpy")) {
    if (fixed_root) {
      const Entry* x = m.find("root_rpy") ? m.find("root_rpy") : m.find("root_rpy_deg");
      r.fail_key(*x, "a fixed base cannot move: give the root pose in robot.initial only");
    }
    p.root_rpy = *rpy;
  }
  if (const Entry* j = m.find("joints")) p.joints = read_joint_values(r, *j);
  return p;
}

RobotSpec read_robot(const Reader& r, const Entry& e) {
  const Map m(r, e, {"urdf", "package_paths", "base", "initial", "final"});
  RobotSpec robot;
  const Entry& urdf = m.need("urdf");
  robot.urdf = r.resolve(r.name(urdf));
  std::error_code ec;
  if (!fs::is_regular_file(robot.urdf, ec)) r.fail_value(urdf, fmt::format("URDF file not found: {}", robot.urdf));
  if (const Entry* pp = m.find("package_paths")) {
    for (const Entry& item : r.list(*pp, "folders")) {
      std::string dir = r.resolve(r.name(item));
      if (!fs::is_directory(dir, ec)) r.fail_value(item, fmt::format("package path is not a folder: {}", dir));
      robot.package_paths.push_back(std::move(dir));
    }
  }
  if (const Entry* b = m.find("base")) {
    robot.base = choice<BaseType>(r, *b, {{"floating", BaseType::Floating}, {"fixed", BaseType::Fixed}});
  }
  if (const Entry* init = m.find("initial")) robot.initial = read_pose(r, *init, PoseSpec{}, false);
  if (const Entry* fin = m.find("final")) {
    robot.final = read_pose(r, *fin, robot.initial, robot.base == BaseType::Fixed);
  }
  return robot;
}

HorizonSpec read_horizon(const Reader& r, const Entry& e) {
  const Map m(r, e, {"duration", "dt", "frames_per_span"});
  HorizonSpec h;
  const Entry& dur = m.need("duration");
  h.duration = positive(r, dur);
  const Entry* dt = m.find("dt");
  if (dt) h.dt = positive(r, *dt);
  if (const Entry* f = m.find("frames_per_span")) h.frames_per_span = int_at_least(r, *f, 2);
  // The frames are t_i = i dt up to the duration, so it must be a whole number of steps. Such
  // errors point at dt where it is given: it is the finer knob, and the one an override tries.
  const Entry& blame = dt ? *dt : dur;
  const double steps = h.duration / h.dt;
  if (steps > kMaxFrames) {
    r.fail_value(blame,
                 fmt::format("duration / dt = {:.0f} frames; at most {:.0f} are allowed", steps, kMaxFrames));
  }
  if (std::abs(steps - std::round(steps)) > 1e-6) {
    r.fail_value(blame, fmt::format("duration {} s is not a whole number of dt = {} s steps ({:.6g})", h.duration,
                                    h.dt, steps));
  }
  if (std::lround(steps) < h.frames_per_span) {
    r.fail_value(blame, fmt::format("the horizon must hold at least one knot span: duration / dt = {} steps is "
                                    "fewer than frames_per_span = {}",
                                    std::lround(steps), h.frames_per_span));
  }
  return h;
}

ContactModelSpec read_contact_model(const Reader& r, const Entry& e) {
  const Map m(r, e, {"stiffness", "smoothing", "friction", "friction_smoothing", "damping"});
  ContactModelSpec c;
  if (const Entry* x = m.find("stiffness")) c.stiffness = non_negative(r, *x);
  if (const Entry* x = m.find("smoothing")) c.smoothing = positive(r, *x);
  if (const Entry* x = m.find("friction")) c.friction = non_negative(r, *x);
  if (const Entry* x = m.find("friction_smoothing")) c.friction_smoothing = positive(r, *x);
  if (const Entry* x = m.find("damping")) c.damping = non_negative(r, *x);
  return c;
}

StairsSpec read_stairs(const Reader& r, const Entry& e) {
  const Map m(r, e, {"start", "heading", "heading_deg", "step_height", "step_depth", "num_steps", "smoothing"});
  StairsSpec s;
  if (const Entry* x = m.find("start")) s.start = r.vector<2>(*x, "[x, y]");
  if (const auto h = angle(r, m, "heading")) s.heading = *h;
  if (const Entry* x = m.find("step_height")) s.step_height = positive(r, *x);
  if (const Entry* x = m.find("step_depth")) s.step_depth = positive(r, *x);
  if (const Entry* x = m.find("num_steps")) s.num_steps = int_at_least(r, *x, 1);
  if (const Entry* x = m.find("smoothing")) s.smoothing = positive(r, *x);
  return s;
}

BoxSpec read_box(const Reader& r, const Entry& e) {
  const Map m(r, e, {"center", "size", "yaw", "yaw_deg"});
  BoxSpec b;
  b.center = r.vector<3>(m.need("center"), "[x, y, z]");
  const Entry& size = m.need("size");
  b.size = r.vector<3>(size, "[x, y, z]");
  if (!(b.size.minCoeff() > 0.0)) r.fail_value(size, "every edge length must be > 0");
  if (const auto y = angle(r, m, "yaw")) b.yaw = *y;
  return b;
}

HeightMapSpec read_height_map(const Reader& r, const Entry& e) {
  const Map m(r, e, {"file", "origin", "cell"});
  HeightMapSpec h;
  const Entry& file = m.need("file");
  h.file = r.resolve(r.name(file));
  std::error_code ec;
  if (!fs::is_regular_file(h.file, ec)) r.fail_value(file, fmt::format("height map file not found: {}", h.file));
  if (const Entry* x = m.find("origin")) h.origin = r.vector<2>(*x, "[x, y]");
  if (const Entry* x = m.find("cell")) h.cell = positive(r, *x);
  return h;
}

EnvironmentSpec read_environment(const Reader& r, const Entry& e) {
  const Map m(r, e, {"ground", "contact", "gravity", "stairs", "boxes", "height_map"});
  EnvironmentSpec env;
  if (const Entry* g = m.find("ground")) {
    const Map gm(r, *g, {"height", "tilt", "tilt_deg", "tilt_heading", "tilt_heading_deg", "enabled"});
    if (const Entry* x = gm.find("height")) env.ground_height = r.number(*x);
    const Entry* tilt_e = nullptr;
    if (const auto t = angle(r, gm, "tilt", &tilt_e)) {
      // A vertical or overhanging plane is not a ground; a downhill slope is a heading + 180 deg.
      if (!(std::abs(*t) < 90.0 * kDegree - 1e-12))
        r.fail_value(*tilt_e, "the slope must be less than 90 degrees");
      env.ground_tilt = *t;
    }
    if (const auto h = angle(r, gm, "tilt_heading")) env.ground_tilt_heading = *h;
    if (const Entry* x = gm.find("enabled")) env.ground = r.boolean(*x);
  }
  if (const Entry* c = m.find("contact")) env.contact = read_contact_model(r, *c);
  if (const Entry* g = m.find("gravity")) env.gravity = r.vector<3>(*g, "[x, y, z]");
  if (const Entry* s = m.find("stairs")) {
    for (const Entry& item : r.list(*s, "stairs")) env.stairs.push_back(read_stairs(r, item));
  }
  if (const Entry* b = m.find("boxes")) {
    for (const Entry& item : r.list(*b, "boxes")) env.boxes.push_back(read_box(r, item));
  }
  if (const Entry* h = m.find("height_map")) env.height_map = read_height_map(r, *h);
  return env;
}

ContactsSpec read_contacts(const Reader& r, const Entry& e) {
  const Map m(r, e, {"links", "spheres", "self_collision", "self_collision_exclude"});
  ContactsSpec c;
  if (const Entry* l = m.find("links")) {
    for (const Entry& item : r.list(*l, "link names")) {
      std::string n = r.name(item);
      if (std::find(c.links.begin(), c.links.end(), n) != c.links.end()) {
        r.fail_value(item, fmt::format("link '{}' is listed twice", n));
      }
      c.links.push_back(std::move(n));
    }
  }
  if (const Entry* s = m.find("spheres")) {
    for (const Entry& item : r.list(*s, "spheres")) {
      const Map sm(r, item, {"link", "position", "radius"});
      ListedSphere sphere;
      sphere.link = r.name(sm.need("link"));
      if (const Entry* x = sm.find("position")) sphere.position = r.vector<3>(*x, "[x, y, z]");
      if (const Entry* x = sm.find("radius")) sphere.radius = positive(r, *x);
      c.spheres.push_back(std::move(sphere));
    }
  }
  if (const Entry* x = m.find("self_collision")) c.self_collision = r.boolean(*x);
  if (const Entry* x = m.find("self_collision_exclude")) {
    for (const Entry& item : r.list(*x, "link pairs [a, b]")) {
      if (!item.value.IsSequence() || item.value.size() != 2) {
        r.fail_value(item, fmt::format("expected a pair of link names [a, b], got {}", describe(item.value)));
      }
      const std::vector<Entry> pair = r.list(item, "link names");
      std::string a = r.name(pair[0]);
      std::string b = r.name(pair[1]);
      if (a == b) r.fail_value(item, fmt::format("a link is never checked against itself ('{}')", a));
      c.self_collision_exclude.emplace_back(std::move(a), std::move(b));
    }
  }
  return c;
}

// The extra keys each objective type takes besides `type` and `weight`.
const std::vector<std::pair<std::string_view, Keys>>& objective_kinds() {
  static const std::vector<std::pair<std::string_view, Keys>> kinds = {
      {"torque", {}},
      {"root_velocity", {"velocity", "yaw_rate", "yaw_rate_deg", "ramp"}},
      {"com_velocity", {"velocity", "ramp"}},
      {"root_height", {"height"}},
      {"upright", {}},
      {"heading", {"yaw", "yaw_deg", "ramp"}},
      {"frame_target", {"frame", "waypoints"}},
      {"nominal_pose", {"joints"}},
      {"smoothness", {}},
      {"torque_limit", {}},
      {"joint_limit", {}},
      {"speed_limit", {}},
      {"root_wrench", {}},
      {"contact_slip", {}},
      {"slip_limit", {"speed"}},
  };
  return kinds;
}

ObjectiveSpec read_objective(const Reader& r, const Entry& e, const Task& task) {
  if (!e.value.IsMap()) {
    r.fail_value(e, fmt::format("expected a mapping with keys type, weight, ..., got {}", describe(e.value)));
  }
  // The type decides which keys are allowed, so read it before checking the others.
  const YAML::Node type_node = e.value["type"];
  if (!type_node.IsDefined()) {
    r.fail(e.value, join_path(e.path, "type"), "missing required key 'type' in the objective");
  }
  YAML::Node type_key;
  for (auto it = e.value.begin(); it != e.value.end(); ++it) {
    if (it->first.Scalar() == "type") type_key = it->first;
  }
  const Entry type_e{"type", join_path(e.path, "type"), type_key, type_node};
  const std::string type = r.name(type_e);
  const auto& kinds = objective_kinds();
  const auto kind = std::find_if(kinds.begin(), kinds.end(), [&](const auto& k) { return k.first == type; });
  if (kind == kinds.end()) {
    Keys names;
    for (const auto& k : kinds) names.push_back(k.first);
    r.fail_value(type_e, fmt::format("unknown objective type '{}'; known types: {}", type, join_names(names)));
  }
  Keys allowed = {"type", "weight", "schedule", "augmented"};
  allowed.insert(allowed.end(), kind->second.begin(), kind->second.end());
  const Map m(r, e, allowed, fmt::format("objective type '{}'", type));

  ObjectiveSpec o;
  o.type = type;
  o.where = r.locate(e.value, e.path);
  if (const Entry* w = m.find("weight")) o.weight = non_negative(r, *w);
  if (const Entry* x = m.find("schedule")) {
    if (m.find("weight")) r.fail_value(*x, "give either 'weight' or 'schedule' (the weights of successive solves), not both");
    const std::vector<Entry> items = r.list(*x, "weights");
    if (items.empty()) r.fail_value(*x, "expected at least one weight");
    for (const Entry& item : items) o.schedule.push_back(non_negative(r, item));
    o.weight = o.schedule.front();
    // One weight per solve: every schedule of the task has the same length (the objectives read so far).
    for (const ObjectiveSpec& earlier : task.objectives)
      if (!earlier.schedule.empty() && earlier.schedule.size() != o.schedule.size())
        r.fail_value(*x, fmt::format("every schedule gives one weight per solve: this one has {}, an earlier one (line {}) {}",
                                     o.schedule.size(), earlier.where.line, earlier.schedule.size()));
  }
  if (const Entry* x = m.find("augmented")) {
    o.augmented = r.boolean(*x);
    if (o.augmented && !augmentable(type))
      r.fail_value(*x, fmt::format("only the limit objectives (torque_limit, joint_limit, speed_limit, slip_limit) may be augmented, not '{}'"
                                   " (core/optim/multiplier_update.hpp says why)", type));
  }
  if (const Entry* x = m.find("ramp")) {
    o.ramp = non_negative(r, *x);
    if (o.ramp > task.horizon.duration)
      r.fail_value(*x, fmt::format("the start-up ramp ({} s) is longer than the horizon ({} s)", o.ramp, task.horizon.duration));
  }

  // Terms on the root's motion mean nothing when the root is bolted to the world.
  const bool root_term =
      type == "root_velocity" || type == "root_height" || type == "upright" || type == "heading";
  if (root_term && task.robot.base == BaseType::Fixed) {
    r.fail_value(type_e, fmt::format("objective type '{}' needs a floating base (robot.base is fixed)", type));
  }
  const PoseSpec& init = task.robot.initial;
  if (type == "root_velocity" || type == "com_velocity") {
    o.velocity = r.vector<3>(m.need("velocity"), "[x, y, z] in m/s");
    if (const auto rate = angle(r, m, "yaw_rate")) {
      o.yaw_rate = *rate;
      o.has_yaw_rate = true;
    }
  } else if (type == "root_height") {
    o.height = init.root_position.z();
    if (const Entry* h = m.find("height")) o.height = r.number(*h);
  } else if (type == "heading") {
    o.yaw = init.root_rpy.z();
    if (const auto y = angle(r, m, "yaw")) o.yaw = *y;
  } else if (type == "frame_target") {
    o.frame = r.name(m.need("frame"));
    const Entry& wps = m.need("waypoints");
    const std::vector<Entry> items = r.list(wps, "waypoints {time, position}");
    if (items.empty()) r.fail_value(wps, "expected at least one waypoint {time, position}");
    for (const Entry& item : items) {
      const Map wm(r, item, {"time", "position"});
      Waypoint w;
      const Entry& t = wm.need("time");
      w.time = r.number(t);
      if (w.time < 0.0 || w.time > task.horizon.duration + 1e-9) {
        r.fail_value(t, fmt::format("must lie within the horizon [0, {}] s, got '{}'", task.horizon.duration,
                                    t.value.Scalar()));
      }
      if (!o.waypoints.empty() && !(w.time > o.waypoints.back().time)) {
        r.fail_value(t, "waypoint times must increase strictly");
      }
      w.position = r.vector<3>(wm.need("position"), "[x, y, z]");
      o.waypoints.push_back(w);
    }
  } else if (type == "nominal_pose") {
    o.joints = init.joints;
    if (const Entry* j = m.find("joints")) o.joints = read_joint_values(r, *j);
  } else if (type == "slip_limit") {
    if (const Entry* x = m.find("speed")) o.slip_speed = positive(r, *x);
  }
  return o;
}

SolverSpec read_solver(const Reader& r, const Entry& e) {
  const Map m(r, e,
              {"max_iterations", "tol_constraint", "tol_stationarity", "tol_relative_decrease", "initial_damping",
               "device", "threads", "warm_start", "seed", "initial_noise", "continuation_stages", "augmented_rounds",
               "continuation_factor", "dynamics_constraint", "initial_guess", "step_length", "second_order_correction"});
  SolverSpec s;
  if (const Entry* x = m.find("max_iterations")) s.max_iterations = int_at_least(r, *x, 0);
  if (const Entry* x = m.find("tol_constraint")) s.tol_constraint = non_negative(r, *x);
  if (const Entry* x = m.find("tol_stationarity")) s.tol_stationarity = non_negative(r, *x);
  if (const Entry* x = m.find("tol_relative_decrease")) s.tol_relative_decrease = non_negative(r, *x);
  if (const Entry* x = m.find("initial_damping")) s.initial_damping = non_negative(r, *x);
  if (const Entry* x = m.find("device")) {
    s.device = choice<Device>(r, *x, {{"auto", Device::Auto}, {"cpu", Device::Cpu}, {"cuda", Device::Cuda}});
  }
  if (const Entry* x = m.find("threads")) s.threads = int_at_least(r, *x, 0);
  if (const Entry* x = m.find("warm_start")) {
    const std::string p = r.string(*x);
    if (!p.empty()) {
      s.warm_start = r.resolve(p);
      std::error_code ec;
      if (!fs::is_regular_file(s.warm_start, ec)) {
        r.fail_value(*x, fmt::format("warm-start file not found: {}", s.warm_start));
      }
    }
  }
  if (const Entry* x = m.find("seed")) s.seed = int_at_least(r, *x, 0);
  if (const Entry* x = m.find("initial_noise")) {
    s.initial_noise = non_negative(r, *x);
    s.initial_noise_given = true;
  }
  if (const Entry* x = m.find("continuation_stages")) s.continuation_stages = int_at_least(r, *x, 1);
  if (const Entry* x = m.find("augmented_rounds")) s.augmented_rounds = int_at_least(r, *x, 0);
  if (const Entry* x = m.find("continuation_factor")) {
    s.continuation_factor = non_negative(r, *x);
    if (s.continuation_factor < 1.0) r.fail_value(*x, "the continuation factor must be at least 1");
  }
  if (const Entry* x = m.find("dynamics_constraint")) {
    s.dynamics_constraint =
        choice<ConstraintForm>(r, *x, {{"per_frame", ConstraintForm::PerFrame}, {"galerkin", ConstraintForm::Galerkin}});
  }
  if (const Entry* x = m.find("initial_guess")) {
    s.initial_guess = choice<InitialGuess>(
        r, *x, {{"pose", InitialGuess::Pose}, {"stepping", InitialGuess::Stepping}});
  }
  if (const Entry* x = m.find("step_length")) s.step_length = non_negative(r, *x);
  if (const Entry* x = m.find("second_order_correction")) s.second_order_correction = r.boolean(*x);
  return s;
}

ExpectSpec read_expect(const Reader& r, const Entry& e) {
  const Map m(r, e,
              {"min_distance", "max_distance", "final_yaw", "final_yaw_deg", "yaw_tolerance", "yaw_tolerance_deg",
               "min_height_gain", "min_apex", "flight", "final_position", "position_tolerance"});
  ExpectSpec x;
  if (const Entry* v = m.find("min_distance")) x.min_distance = non_negative(r, *v);
  if (const Entry* v = m.find("max_distance")) x.max_distance = non_negative(r, *v);
  x.final_yaw = angle(r, m, "final_yaw");
  const Entry* tol_e = nullptr;
  if (const auto t = angle(r, m, "yaw_tolerance", &tol_e)) {
    if (!(*t > 0.0)) r.fail_value(*tol_e, "must be > 0");
    x.yaw_tolerance = *t;
  }
  if (const Entry* v = m.find("min_height_gain")) x.min_height_gain = r.number(*v);
  if (const Entry* v = m.find("min_apex")) x.min_apex = r.number(*v);
  if (const Entry* v = m.find("flight")) x.flight = r.boolean(*v);
  if (const Entry* v = m.find("final_position")) x.final_position = r.vector<3>(*v, "[x, y, z]");
  if (const Entry* v = m.find("position_tolerance")) {
    x.position_tolerance = non_negative(r, *v);
    if (!(x.position_tolerance > 0.0)) r.fail_value(*v, "must be > 0");
  }
  return x;
}

OutputSpec read_output(const Reader& r, const Entry* e, const std::string& task_name) {
  OutputSpec out;
  // Results of a task land under the working directory by default, not beside the task file,
  // so that running the examples never writes into the source tree.
  out.directory = (fs::current_path() / "out" / task_name).lexically_normal().string();
  if (!e) return out;
  const Map m(r, *e, {"directory", "csv", "json", "render"});
  if (const Entry* x = m.find("directory")) out.directory = r.resolve(r.name(*x));
  if (const Entry* x = m.find("csv")) out.csv = r.boolean(*x);
  if (const Entry* x = m.find("json")) out.json = r.boolean(*x);
  if (const Entry* x = m.find("render")) {
    const Map rm(r, *x, {"enabled", "fps", "width", "height", "camera", "overlays"});
    if (const Entry* y = rm.find("enabled")) out.render.enabled = r.boolean(*y);
    if (const Entry* y = rm.find("fps")) out.render.fps = positive(r, *y);
    for (const char* key : {"width", "height"})
      if (const Entry* y = rm.find(key)) {
        const int v = int_at_least(r, *y, 16);
        if (v > 8192) r.fail_value(*y, fmt::format("at most 8192 pixels, got {}", v));
        (std::string(key) == "width" ? out.render.width : out.render.height) = v;
      }
    if (const Entry* y = rm.find("camera")) {
      out.render.camera = r.name(*y);
      try {
        render::parse_camera_mode(out.render.camera);
      } catch (const std::invalid_argument& ex) {
        r.fail_value(*y, ex.what());
      }
    }
    if (const Entry* y = rm.find("overlays")) {
      // A list of names, or one comma-separated name.
      if (y->value.IsSequence()) {
        out.render.overlays.clear();
        for (const Entry& item : r.list(*y, "overlay names"))
          out.render.overlays += (out.render.overlays.empty() ? "" : ",") + r.name(item);
        if (out.render.overlays.empty()) out.render.overlays = "none";
      } else {
        out.render.overlays = r.name(*y);
      }
      try {
        render::parse_overlays(out.render.overlays);
      } catch (const std::invalid_argument& ex) {
        r.fail_value(*y, ex.what());
      }
    }
  }
  return out;
}

// Task names become folder names: keep them to a portable alphabet.
bool valid_task_name(const std::string& s) {
  if (s.empty() || s.front() == '.' || s.front() == '-') return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
           c == '.';
  });
}

std::string sanitized_name(const std::string& stem) {
  std::string s = stem;
  for (char& c : s) {
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
          c == '.')) {
      c = '_';
    }
  }
  if (s.empty() || s.front() == '.' || s.front() == '-') s = "task" + s;
  return s;
}

// ---- overrides -----------------------------------------------------------------------------

[[noreturn]] void override_error(const std::string& key, const std::string& message) {
  throw InputError(kSetFile, key, message);
}

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t");
  return std::string(s.substr(b, e - b + 1));
}

std::optional<std::size_t> parse_index(const std::string& seg) {
  if (seg.empty() || seg.size() > 9 ||
      !std::all_of(seg.begin(), seg.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return std::nullopt;
  }
  return static_cast<std::size_t>(std::stoul(seg));
}

// Applies one "a.b.c=VALUE" to the tree, creating missing mappings on the way; returns the
// canonical key path it set.
std::string apply_override(YAML::Node& root, const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos) {
    override_error(trim(text), fmt::format("expected KEY.PATH=VALUE (e.g. horizon.dt=0.005), got '{}'", text));
  }
  const std::string key = trim(std::string_view(text).substr(0, eq));
  const std::string value_text = trim(std::string_view(text).substr(eq + 1));
  if (key.empty()) override_error(key, fmt::format("missing the key path before '=' in '{}'", text));
  std::vector<std::string> segs;
  std::stringstream ss(key);
  for (std::string seg; std::getline(ss, seg, '.');) segs.push_back(seg);
  if (key.back() == '.') segs.emplace_back();
  for (const auto& seg : segs) {
    if (seg.empty()) override_error(key, "the key path has an empty part (two dots, or a dot at an end)");
  }
  if (value_text.empty()) override_error(key, "missing the value after '=' (write '' for an empty string)");
  YAML::Node value;
  try {
    value = YAML::Load(value_text);
  } catch (const YAML::Exception& ex) {
    override_error(key, fmt::format("the value '{}' is not valid YAML: {}", value_text, ex.msg));
  }

  // reset() rebinds the handle; plain assignment between yaml-cpp nodes would overwrite the
  // node it refers to.
  YAML::Node cur;
  cur.reset(root);
  std::string path;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const std::string& seg = segs[i];
    const bool last = i + 1 == segs.size();
    const std::string here = path.empty() ? "the task file" : fmt::format("'{}'", path);
    if (cur.IsSequence()) {
      const auto idx = parse_index(seg);
      if (!idx) override_error(key, fmt::format("{} is a list: index it by number, not '{}'", here, seg));
      const std::size_t n = cur.size();
      if (*idx > n || (*idx == n && !last)) {
        override_error(key, fmt::format("index {} is out of range: {} has {} entries{}", *idx, here, n,
                                        last ? fmt::format(" (index {} appends)", n) : std::string()));
      }
      path = join_path(path, std::to_string(*idx));
      if (last) {
        if (*idx == n) {
          cur.push_back(value);
        } else {
          cur[*idx] = value;
        }
        return path;
      }
      YAML::Node next = cur[*idx];
      cur.reset(next);
    } else if (cur.IsMap() || cur.IsNull()) {
      // A key written with nothing after it (`final:`) is an empty mapping to fill.
      if (cur.IsNull()) cur = YAML::Node(YAML::NodeType::Map);
      path = join_path(path, seg);
      if (last) {
        cur[seg] = value;
        return path;
      }
      if (!cur[seg].IsDefined()) cur[seg] = YAML::Node(YAML::NodeType::Map);
      YAML::Node next = cur[seg];
      cur.reset(next);
    } else {
      override_error(
          key, fmt::format("cannot set a key inside {}: it holds {}, not a mapping or list", here, describe(cur)));
    }
  }
  return path;
}

YAML::Node load_file(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path, "", "is a folder, not a task file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open the task file (does it exist?)");
  std::stringstream buf;
  buf << in.rdbuf();
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(buf.str());
  } catch (const YAML::Exception& ex) {
    const int line = ex.mark.is_null() ? 0 : ex.mark.line + 1;
    const int column = ex.mark.is_null() ? 0 : ex.mark.column + 1;
    throw InputError(path, line, column, "", fmt::format("invalid YAML: {}", ex.msg));
  }
  if (docs.empty() || docs.front().IsNull()) throw InputError(path, "", "the task file is empty");
  if (docs.size() > 1) {
    throw InputError(path, "", fmt::format("the task file holds {} YAML documents; expected one", docs.size()));
  }
  return docs.front();
}

}  // namespace

Task read_task(const std::string& path, const std::vector<std::string>& overrides) {
  Task task;
  const fs::path abs = fs::absolute(fs::path(path)).lexically_normal();
  task.source = abs.string();
  Reader r(path, abs.parent_path(), task);

  YAML::Node root = load_file(path);
  const Entry root_e{"", "", root, root};
  if (!root.IsMap()) r.fail_value(root_e, fmt::format("a task file is a mapping of keys, got {}", describe(root)));
  for (const auto& o : overrides) r.add_overridden(apply_override(root, o));
  r.record(root, "");

  // The version first: a file of another version gets that message, not a list of unknown keys.
  const YAML::Node version = std::as_const(root)["schema_version"];
  if (!version.IsDefined()) {
    r.fail(root, "schema_version", "missing required key 'schema_version' (write 'schema_version: 1')");
  }
  const Entry version_e{"schema_version", "schema_version", version, version};
  task.schema_version = r.integer(version_e);
  if (task.schema_version != 1) {
    r.fail_value(version_e, fmt::format("unsupported schema version {}; this trajopt reads schema version 1",
                                        task.schema_version));
  }

  const Map m(r, root_e,
              {"schema_version", "name", "description", "robot", "horizon", "environment", "contacts",
               "objectives", "solver", "output", "expect"});
  if (const Entry* n = m.find("name")) {
    task.name = r.name(*n);
    if (!valid_task_name(task.name)) {
      r.fail_value(*n, fmt::format("'{}' is not a usable name: use letters, digits, '_', '-' and '.', not "
                                   "starting with '.' or '-' (it names the output folder)",
                                   task.name));
    }
  } else {
    task.name = sanitized_name(abs.stem().string());
  }
  if (const Entry* d = m.find("description")) task.description = r.string(*d);
  task.robot = read_robot(r, m.need("robot"));
  task.horizon = read_horizon(r, m.need("horizon"));
  if (const Entry* e = m.find("environment")) task.environment = read_environment(r, *e);
  if (const Entry* c = m.find("contacts")) task.contacts = read_contacts(r, *c);
  if (const Entry* o = m.find("objectives")) {
    for (const Entry& item : r.list(*o, "objectives {type, weight, ...}")) {
      task.objectives.push_back(read_objective(r, item, task));
    }
  }
  if (const Entry* s = m.find("solver")) task.solver = read_solver(r, *s);
  task.output = read_output(r, m.find("output"), task.name);
  if (const Entry* x = m.find("expect")) task.expect = read_expect(r, *x);
  return task;
}

}  // namespace trajopt
