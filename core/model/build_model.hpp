#pragma once
// Reduces a RobotDescription to a RobotModel: picks the tree's root, merges fixed joints into
// their parents (moments, geometry, frames), orders links topologically and numbers the
// coordinates. Throws ModelError on loops, several roots, unknown links or bad joints.
#include <stdexcept>
#include <string>

#include "core/model/robot_description.hpp"
#include "core/model/robot_model.hpp"

namespace trajopt {

class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

RobotModel build_model(const RobotDescription& desc, BaseType base);

}  // namespace trajopt
