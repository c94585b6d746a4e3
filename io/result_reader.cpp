#include "io/result_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string_view>
#include <vector>

#include "io/input_error.hpp"
#include "io/name_suggestion.hpp"

namespace trajopt {

namespace {

using nlohmann::json;

std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path, "", "cannot open the file");
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}


// One CSV field: its text (spaces trimmed) and 1-based column of its first character.
struct Field {
  std::string_view text;
  int column = 1;
};

std::vector<Field> split_line(std::string_view line) {
  std::vector<Field> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = std::min(line.find(',', start), line.size());
    std::size_t b = start, e = end;
    while (b < e && std::isspace(static_cast<unsigned char>(line[b]))) ++b;
    while (e > b && std::isspace(static_cast<unsigned char>(line[e - 1]))) --e;
    out.push_back({line.substr(b, e - b), static_cast<int>(b) + 1});
    if (end == line.size()) break;
    start = end + 1;
  }
  return out;
}

bool is_blank(std::string_view s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return std::isspace(static_cast<unsigned char>(c)); });
}

// Columns of a trajopt trajectory.csv other than torques (docs/output-format.md): skipped.
bool is_trajopt_column(std::string_view name, const RobotModel& model) {
  static const char* fixed[] = {"root_x",  "root_y",  "root_z",  "root_roll", "root_pitch", "root_yaw", "root_rx",
                                "root_ry", "root_rz", "root_vx", "root_vy",   "root_vz",    "com_x",    "com_y",
                                "com_z"};
  for (const char* f : fixed)
    if (name == f) return true;
  for (std::string_view prefix : {std::string_view("q_"), std::string_view("dq_")})
    if (name.substr(0, prefix.size()) == prefix && model.find_coord(std::string(name.substr(prefix.size()))) >= 0)
      return true;
  // Contact sphere columns: "<link>/<index>_<quantity>" (sphere names contain a '/').
  for (std::string_view suffix : {"_px", "_py", "_pz", "_pen", "_fx", "_fy", "_fz"})
    if (name.size() > suffix.size() && name.substr(name.size() - suffix.size()) == suffix &&
        name.substr(0, name.size() - suffix.size()).find('/') != std::string_view::npos)
      return true;
  return false;
}

double parse_number(const std::string& path, int line, const Field& f, const std::string& column) {
  double v = 0.0;
  const char* b = f.text.data();
  const char* e = b + f.text.size();
  if (!f.text.empty() && *b == '+') ++b;  // from_chars rejects a leading '+'
  const auto res = std::from_chars(b, e, v);
  if (f.text.empty() || res.ec != std::errc() || res.ptr != e)
    throw InputError(path, line, f.column, column, fmt::format("malformed number '{}'", f.text));
  if (!std::isfinite(v)) throw InputError(path, line, f.column, column, fmt::format("not a finite number: '{}'", f.text));
  return v;
}

// Line and column (1-based) of a byte offset, for JSON parse errors.
std::pair<int, int> line_column(const std::string& text, std::size_t byte) {
  int line = 1, col = 1;
  for (std::size_t i = 0; i < std::min(byte, text.size()); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return {line, col};
}

}  // namespace

TorqueTable read_torque_table(const std::string& path, const RobotModel& model, double dt) {
  if (!(dt > 0.0)) throw std::invalid_argument("read_torque_table: dt must be > 0");
  const std::string text = read_text(path);
  std::vector<std::string> actuated;
  for (int j = model.num_root(); j < model.num_coords(); ++j) actuated.push_back(model.coord_names[static_cast<size_t>(j)]);

  // Lines with their numbers, blank ones dropped, CR of CRLF files removed.
  std::vector<std::pair<int, std::string_view>> lines;
  {
    std::string_view all(text);
    int number = 0;
    std::size_t start = 0;
    while (start <= all.size()) {
      const std::size_t end = std::min(all.find('\n', start), all.size());
      std::string_view l = all.substr(start, end - start);
      ++number;
      if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
      if (!is_blank(l)) lines.emplace_back(number, l);
      if (end == all.size()) break;
      start = end + 1;
    }
  }
  if (lines.empty()) throw InputError(path, "", "empty torque table: expected a header row of joint names");

  // Header.
  const int header_line = lines[0].first;
  const std::vector<Field> header = split_line(lines[0].second);
  std::optional<std::size_t> time_col;
  std::vector<std::pair<std::size_t, int>> joint_cols;  // (field index, table column)
  TorqueTable table;
  for (std::size_t c = 0; c < header.size(); ++c) {
    const Field& h = header[c];
    const std::string name(h.text);
    if (name.empty()) throw InputError(path, header_line, h.column, "", "empty column name in the header");
    if (name == "time") {
      if (time_col) throw InputError(path, header_line, h.column, name, "the column 'time' appears twice");
      time_col = c;
      continue;
    }
    std::string joint = name.rfind("tau_", 0) == 0 ? name.substr(4) : name;
    if (std::find(actuated.begin(), actuated.end(), joint) == actuated.end() &&
        std::find(actuated.begin(), actuated.end(), name) != actuated.end())
      joint = name;  // a joint whose own name starts with tau_
    if (std::find(actuated.begin(), actuated.end(), joint) != actuated.end()) {
      if (std::find(table.joints.begin(), table.joints.end(), joint) != table.joints.end())
        throw InputError(path, header_line, h.column, name, fmt::format("joint '{}' has two torque columns", joint));
      joint_cols.emplace_back(c, static_cast<int>(table.joints.size()));
      table.joints.push_back(joint);
      continue;
    }
    if (is_trajopt_column(name, model)) continue;
    std::string msg = fmt::format("unknown column '{}': expected an actuated joint name, tau_<joint> or time", name);
    // Suggest the joint itself for a misspelt `tau_<joint>` too.
    const std::string bare = name.rfind("tau_", 0) == 0 ? name.substr(4) : name;
    if (const auto best = closest_name(bare, actuated)) msg += fmt::format("; did you mean '{}'?", *best);
    if (model.find_coord(joint) >= 0)
      msg = fmt::format("column '{}' names the root coordinate '{}', which is not actuated", name, joint);
    throw InputError(path, header_line, h.column, name, msg);
  }
  if (table.joints.empty())
    throw InputError(path, header_line, 1, "", "no torque columns: name actuated joints (or tau_<joint>) in the header");

  // Rows.
  std::vector<double> times;
  std::vector<std::vector<double>> rows;
  for (std::size_t r = 1; r < lines.size(); ++r) {
    const auto& [number, l] = lines[r];
    const std::vector<Field> fields = split_line(l);
    if (fields.size() != header.size())
      throw InputError(path, number, 1, "",
                       fmt::format("{} fields where the header has {} columns", fields.size(), header.size()));
    if (time_col) {
      const double t = parse_number(path, number, fields[*time_col], "time");
      if (!times.empty() && !(t > times.back()))
        throw InputError(path, number, fields[*time_col].column, "time",
                         fmt::format("times must increase strictly: {} after {}", t, times.back()));
      times.push_back(t);
    }
    std::vector<double> row(table.joints.size());
    for (const auto& [c, j] : joint_cols)
      row[static_cast<size_t>(j)] = parse_number(path, number, fields[c], std::string(header[c].text));
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw InputError(path, "", "the torque table has a header but no rows");
  const auto J = static_cast<Eigen::Index>(table.joints.size());

  if (!time_col) {
    table.tau.resize(static_cast<Eigen::Index>(rows.size()), J);
    for (size_t r = 0; r < rows.size(); ++r)
      for (Eigen::Index j = 0; j < J; ++j) table.tau(static_cast<Eigen::Index>(r), j) = rows[r][static_cast<size_t>(j)];
    return table;
  }
  // Resample at t_i = i dt up to the last sample (later frames hold the last row anyway).
  const double t_end = times.back();
  const auto frames = static_cast<Eigen::Index>(std::max(0.0, std::floor(t_end / dt + 1e-9)) + 1.0);
  table.tau.resize(frames, J);
  size_t seg = 0;
  for (Eigen::Index i = 0; i < frames; ++i) {
    const double t = static_cast<double>(i) * dt;
    const double snap = 1e-9 * dt;  // times written as i dt land exactly on their row
    while (seg + 1 < times.size() && times[seg + 1] <= t + snap) ++seg;
    double w = 0.0;
    if (seg + 1 < times.size() && t > times[seg] + snap) w = (t - times[seg]) / (times[seg + 1] - times[seg]);
    const size_t next = std::min(seg + 1, times.size() - 1);
    for (Eigen::Index j = 0; j < J; ++j) {
      const double a = rows[seg][static_cast<size_t>(j)], b = rows[next][static_cast<size_t>(j)];
      table.tau(i, j) = w == 0.0 ? a : (1.0 - w) * a + w * b;
    }
  }
  return table;
}

ResultConfigurations read_result_configurations(const std::string& path, const RobotModel& model) {
  const std::string text = read_text(path);
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    const auto [line, col] = line_column(text, e.byte > 0 ? e.byte - 1 : 0);
    throw InputError(path, line, col, "", fmt::format("invalid JSON: {}", e.what()));
  }
  if (!doc.is_object()) throw InputError(path, "", "not a trajopt result (the top level is not an object)");
  const auto need = [&](const json& parent, const char* key, const std::string& where) -> const json& {
    const auto it = parent.find(key);
    if (it == parent.end()) throw InputError(path, where + key, "missing key: not a trajopt result.json");
    return *it;
  };
  const json& version = need(doc, "schema_version", "");
  if (!version.is_number_integer() || version.get<int>() != 1)
    throw InputError(path, "schema_version", fmt::format("unsupported schema version {}; expected 1", version.dump()));
  const json& robot = need(doc, "robot", "");
  const json& names = need(robot, "coordinate_names", "robot.");
  if (!names.is_array()) throw InputError(path, "robot.coordinate_names", "expected a list of names");
  const int n = model.num_coords();
  std::vector<std::string> got;
  for (const json& v : names) got.push_back(v.is_string() ? v.get<std::string>() : v.dump());
  if (got != model.coord_names) {
    std::string why;
    if (got.size() != model.coord_names.size())
      why = fmt::format("it has {} coordinates, the robot {}", got.size(), model.coord_names.size());
    for (size_t j = 0; why.empty() && j < got.size(); ++j)
      if (got[j] != model.coord_names[j])
        why = fmt::format("coordinate {} is '{}' there and '{}' in the robot", j, got[j], model.coord_names[j]);
    throw InputError(path, "robot.coordinate_names",
                     fmt::format("the result is of another robot or model ({}: {})", model.name, why));
  }
  ResultConfigurations out;
  const json& dt = need(doc, "dt", "");
  if (!dt.is_number() || !(dt.get<double>() > 0.0)) throw InputError(path, "dt", "expected a number > 0");
  out.dt = dt.get<double>();
  const json& frames = need(doc, "frames", "");
  if (!frames.is_array() || frames.empty()) throw InputError(path, "frames", "expected a non-empty list of frames");
  out.X.resize(n, static_cast<Eigen::Index>(frames.size()));
  for (size_t i = 0; i < frames.size(); ++i) {
    const std::string key = fmt::format("frames.{}.x", i);
    const json& fr = frames[i];
    if (!fr.is_object() || !fr.contains("x")) throw InputError(path, key, "missing key");
    const json& x = fr["x"];
    if (!x.is_array() || static_cast<int>(x.size()) != n)
      throw InputError(path, key, fmt::format("expected a list of {} numbers", n));
    for (int j = 0; j < n; ++j) {
      const json& v = x[static_cast<size_t>(j)];
      if (!v.is_number()) throw InputError(path, fmt::format("{}.{}", key, j), fmt::format("not a number: {}", v.dump()));
      out.X(j, static_cast<Eigen::Index>(i)) = v.get<double>();
    }
  }
  return out;
}

}  // namespace trajopt
