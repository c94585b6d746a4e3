#pragma once
// Continuation on objective weights (docs/optimizer.md, "Weight schedules"). A penalty that must
// act like a constraint (contact_slip above all) needs a weight so large that a cold solve at it
// ends in a poor local minimum (the quadruped's turn at 1e7 from the start: penetration 17.5 mm,
// torque 1.17x the limit), while solving at a moderate weight and raising it in steps, each
// solve warm-started from the last, keeps the motion and tightens the penalty (the same turn
// through 1e5, 1e6, 3e6, 1e7, 3e7 meets every validity threshold). An objective's `schedule`
// lists its weights, one per solve; all schedules of a task have the same length, and an
// objective without one keeps its weight throughout.
#include "core/task/task.hpp"

namespace trajopt {

// The number of solves the task's schedules ask for: 1 when no objective has one.
int weight_stages(const Task& task);

// Gives every scheduled objective its weight of solve s (0-based, < weight_stages).
void set_weight_stage(Task& task, int s);

}  // namespace trajopt
