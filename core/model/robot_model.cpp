#include "core/model/robot_model.hpp"

namespace trajopt {

double RobotModel::total_mass() const {
  double m = 0.0;
  for (const Link& l : links) m += l.moments.m;
  return m;
}

int RobotModel::find_link(const std::string& wanted) const {
  for (int k = 0; k < num_links(); ++k)
    if (links[static_cast<size_t>(k)].name == wanted) return k;
  return -1;
}

int RobotModel::find_frame(const std::string& wanted) const {
  for (size_t f = 0; f < frames.size(); ++f)
    if (frames[f].name == wanted) return static_cast<int>(f);
  return -1;
}

int RobotModel::find_coord(const std::string& wanted) const {
  for (size_t j = 0; j < coord_names.size(); ++j)
    if (coord_names[j] == wanted) return static_cast<int>(j);
  return -1;
}

bool RobotModel::is_ancestor_or_self(int a, int b) const {
  // Parents precede children, so walking up from b can stop once below a's index.
  for (int k = b; k >= a; k = links[static_cast<size_t>(k)].parent) {
    if (k == a) return true;
    if (k < 0) break;
  }
  return false;
}

}  // namespace trajopt
