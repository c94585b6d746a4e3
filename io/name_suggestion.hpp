#pragma once
// "Did you mean ...?" for misspelt names in input files: the closest valid name by
// case-insensitive edit distance, when it is close enough to be a plausible typo.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace trajopt {

// Levenshtein distance, letters compared case-insensitively.
std::size_t edit_distance(std::string_view a, std::string_view b);

// The candidate closest to `name` within max(2, |name|/3) edits, if any.
std::optional<std::string> closest_name(std::string_view name, const std::vector<std::string>& candidates);

}  // namespace trajopt
