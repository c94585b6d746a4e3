#pragma once
// The documented exit codes of every trajopt subcommand (README, docs/cli.md).
namespace trajopt::exit_code {
constexpr int kSuccess = 0;
constexpr int kInternalError = 1;  // a bug or an unexpected failure: please report it
constexpr int kBadInput = 2;       // malformed or invalid URDF, task, option or data file
constexpr int kNotConverged = 3;   // the solver stopped before its tolerances; best iterate written
constexpr int kInterrupted = 130;  // Ctrl-C; best iterate written
}  // namespace trajopt::exit_code
