#pragma once
// The one error type for bad input (exit code 2): it names the file, the line and column where
// known, and the key path or element, so that the user can go straight to the mistake.
#include <stdexcept>
#include <string>

namespace trajopt {

class InputError : public std::runtime_error {
 public:
  InputError(std::string file, int line, int column, std::string key, const std::string& message);
  InputError(std::string file, std::string key, const std::string& message)
      : InputError(std::move(file), 0, 0, std::move(key), message) {}

  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] int line() const { return line_; }
  [[nodiscard]] int column() const { return column_; }
  [[nodiscard]] const std::string& key() const { return key_; }

 private:
  std::string file_;
  int line_, column_;
  std::string key_;
};

}  // namespace trajopt
