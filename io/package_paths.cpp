#include "io/package_paths.hpp"

#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace trajopt {

namespace fs = std::filesystem;

std::vector<std::string> package_search_path(const std::vector<std::string>& given) {
  std::vector<std::string> out = given;
  if (const char* env = std::getenv("ROS_PACKAGE_PATH")) {
    std::stringstream ss(env);
    std::string item;
    while (std::getline(ss, item, ':'))
      if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::optional<std::string> resolve_resource(const std::string& uri, const std::string& base_dir,
                                            const std::vector<std::string>& package_path) {
  std::error_code ec;
  const auto existing = [&](const fs::path& p) -> std::optional<std::string> {
    if (fs::is_regular_file(p, ec)) return fs::absolute(p, ec).lexically_normal().string();
    return std::nullopt;
  };
  constexpr std::string_view kPackage = "package://";
  constexpr std::string_view kFile = "file://";
  if (uri.starts_with(kPackage)) {
    const std::string rest = uri.substr(kPackage.size());
    const auto slash = rest.find('/');
    if (slash == std::string::npos) return std::nullopt;
    const std::string name = rest.substr(0, slash), inner = rest.substr(slash + 1);
    for (const std::string& dir : package_path) {
      if (auto p = existing(fs::path(dir) / name / inner)) return p;
      if (fs::path(dir).filename() == name)  // the package folder itself was listed
        if (auto p = existing(fs::path(dir) / inner)) return p;
    }
    return std::nullopt;
  }
  if (uri.starts_with(kFile)) return existing(fs::path(uri.substr(kFile.size())));
  const fs::path p(uri);
  return existing(p.is_absolute() ? p : fs::path(base_dir) / p);
}

}  // namespace trajopt
