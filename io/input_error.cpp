#include "io/input_error.hpp"

#include <fmt/format.h>

namespace trajopt {

namespace {
std::string format_message(const std::string& file, int line, int column, const std::string& key,
                           const std::string& message) {
  std::string where = file;
  if (line > 0) where += fmt::format(":{}", line);
  if (line > 0 && column > 0) where += fmt::format(":{}", column);
  if (!key.empty()) return fmt::format("{}: {}: {}", where, key, message);
  return fmt::format("{}: {}", where, message);
}
}  // namespace

InputError::InputError(std::string file, int line, int column, std::string key, const std::string& message)
    : std::runtime_error(format_message(file, line, column, key, message)),
      file_(std::move(file)),
      line_(line),
      column_(column),
      key_(std::move(key)) {}

}  // namespace trajopt
