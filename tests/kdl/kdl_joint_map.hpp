#pragma once
// How trajopt's coordinates map onto KDL's joint numbering, shared by the KDL reference tests:
// by joint name, with the mimic joints trajopt froze held at their frozen value.
#include <kdl/tree.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/model/robot_model.hpp"

namespace trajopt::testing {

struct KdlJointMap {
  std::vector<int> index;                        // per trajopt coordinate: KDL's q number
  std::vector<std::pair<unsigned, double>> frozen;  // KDL q numbers of frozen mimic joints, value
  std::string error;                             // non-empty when the trees disagree
};

inline KdlJointMap map_kdl_joints(const RobotModel& m, const KDL::Tree& tree) {
  KdlJointMap map;
  map.index.assign(static_cast<size_t>(m.num_coords()), -1);
  for (const auto& [name, el] : tree.getSegments()) {
    const KDL::Joint& jt = GetTreeElementSegment(el).getJoint();
    if (jt.getType() == KDL::Joint::None) continue;
    bool frozen = false;
    for (const auto& [fname, value] : m.frozen_joints)
      if (fname == jt.getName()) {
        map.frozen.emplace_back(GetTreeElementQNr(el), value);
        frozen = true;
      }
    if (frozen) continue;
    const int c = m.find_coord(jt.getName());
    if (c < 0) {
      map.error = "KDL joint " + jt.getName() + " unknown to trajopt";
      return map;
    }
    map.index[static_cast<size_t>(c)] = static_cast<int>(GetTreeElementQNr(el));
  }
  for (size_t c = 0; c < map.index.size(); ++c)
    if (map.index[c] < 0) map.error = "trajopt coordinate " + m.coord_names[c] + " unknown to KDL";
  return map;
}

}  // namespace trajopt::testing
