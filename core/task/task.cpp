#include "core/task/task.hpp"

#include <cmath>

namespace trajopt {

int HorizonSpec::num_frames() const {
  return static_cast<int>(std::lround(duration / dt)) + 1;
}

}  // namespace trajopt
