#pragma once
// Running the built `trajopt` executable from a test: its exit status and what it printed.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>
#include <vector>

namespace trajopt::testing {

struct CliResult {
  int rc = -1;         // the exit status, or -1 when the program did not exit normally
  std::string output;  // what it printed (stdout, and stderr unless asked otherwise)
};

// Single-quotes `s` for /bin/sh.
inline std::string shell_quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

// Runs `exe` with `args` (each quoted), capturing stdout and, unless `with_stderr` is false
// (then it is discarded), stderr.
inline CliResult run_program(const std::string& exe, const std::vector<std::string>& args, bool with_stderr = true) {
  std::string cmd = shell_quoted(exe);
  for (const std::string& a : args) {
    cmd += ' ';
    cmd += shell_quoted(a);  // (not " " + quoted(a): GCC 12 warns falsely about that, -Wrestrict)
  }
  cmd += with_stderr ? " 2>&1" : " 2>/dev/null";
  CliResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  if (status != -1 && WIFEXITED(status)) r.rc = WEXITSTATUS(status);
  return r;
}

// Runs the project's own trajopt executable (TRAJOPT_TRAJOPT_EXE, defined for every test target).
inline CliResult run_trajopt(const std::vector<std::string>& args, bool with_stderr = true) {
  return run_program(TRAJOPT_TRAJOPT_EXE, args, with_stderr);
}

}  // namespace trajopt::testing
