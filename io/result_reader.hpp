#pragma once
// Reads back what io/result_writer writes (docs/output-format.md): a torque table for
// `trajopt simulate --torques`, and the configurations of a result.json for warm starts.
// Every mistake is an InputError naming the file (and line:column or the key path).
#include <Eigen/Core>
#include <string>

#include "core/model/robot_model.hpp"
#include "core/sim/simulator.hpp"

namespace trajopt {

// A CSV torque table: a header row, then one row per sample, comma-separated. Columns:
//   <joint> or tau_<joint>   torque of an actuated joint [N m or N] (each joint at most once)
//   time                     optional sample times [s], strictly increasing: the table is then
//                            resampled at t_i = i dt by linear interpolation (held constant
//                            before the first and after the last sample); without it row r is
//                            frame r
// and, so that a trajectory.csv written by trajopt can be passed as it is, the other columns
// trajopt writes there (root_*, q_*, dq_*, com_*, contact columns) are skipped. Any other
// column name is an error naming the file and the column; a malformed number names
// file:line:column. Blank lines are skipped; spaces around fields are allowed.
TorqueTable read_torque_table(const std::string& path, const RobotModel& model, double dt);

struct ResultConfigurations {
  Eigen::MatrixXd X;  // n x F configurations
  double dt = 0.0;    // [s]
};

// The configurations of a result.json (schema version 1), checking that its coordinate names
// are the model's, in order.
ResultConfigurations read_result_configurations(const std::string& path, const RobotModel& model);

}  // namespace trajopt
