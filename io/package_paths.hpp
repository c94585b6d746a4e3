#pragma once
// Resolution of resource URIs in robot descriptions: package://NAME/rest through a list of
// package folders (each holds package folders NAME/), file:///abs, and paths relative to the
// file that names them.
#include <optional>
#include <string>
#include <vector>

namespace trajopt {

// The package path for a run: the given folders first, then those of ROS_PACKAGE_PATH.
std::vector<std::string> package_search_path(const std::vector<std::string>& given);

// The absolute path an URI names, when it resolves to an existing file; std::nullopt otherwise.
std::optional<std::string> resolve_resource(const std::string& uri, const std::string& base_dir,
                                            const std::vector<std::string>& package_path);

}  // namespace trajopt
