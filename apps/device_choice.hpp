#pragma once
// The --device option's values: `cpu`, `cuda` or `auto` (backend_factory.hpp turns the choice
// into a backend, with the fallbacks).
#include <string>

#include "core/task/task.hpp"

namespace trajopt::app {

// Throws InputError (exit code 2) for anything else.
Device parse_device(const std::string& name);

}  // namespace trajopt::app
