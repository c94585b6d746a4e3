#include "core/optim/weight_schedule.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace trajopt {

int weight_stages(const Task& task) {
  size_t stages = 1;
  for (const ObjectiveSpec& o : task.objectives) stages = std::max(stages, o.schedule.size());
  return static_cast<int>(stages);
}

void set_weight_stage(Task& task, int s) {
  for (ObjectiveSpec& o : task.objectives) {
    if (o.schedule.empty()) continue;
    if (s < 0 || s >= static_cast<int>(o.schedule.size()))
      throw std::out_of_range("weight schedule of '" + o.type + "' has no solve " + std::to_string(s));
    o.weight = o.schedule[static_cast<size_t>(s)];
  }
}

}  // namespace trajopt
