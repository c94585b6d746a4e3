#pragma once
// The objective terms of a TrajectoryProblem as flat arrays for the device (plain C++): one
// DeviceTerm per term (from ResidualTerm::spec()), the term of each residual row, the per-frame
// preparation tasks, the terms' variable-length parameters, and the robot constants the terms
// read. Built once per problem; DeviceEvaluation uploads it, the host tests read it directly.
#include <vector>

#include "core/optim/trajectory_problem.hpp"
#include "gpu/optim/device_terms.cuh"

namespace trajopt::gpu {

struct TermTable {
  std::vector<DeviceTerm> terms;
  std::vector<int> row_term;      // [m] the term of each row of r_i
  std::vector<int> tasks;         // preparation tasks, (term, part) pairs
  std::vector<int> aux_i;
  std::vector<double> aux_d;
  int m = 0;                      // residual rows per frame
  int scratch = 0;                // scratch doubles per frame
  // A term reads the dynamics model (FrameData::model and contact_smoothing: contact_slip), which
  // the caller provides: DeviceEvaluation uploads p.dynamics, host tests pack it (pack_model).
  bool needs_model = false;
  // Robot constants (FrameData's model fields).
  int n = 0, K = 0, nr = 0;
  double dt = 0.0;                // [s]
  std::vector<int> coord_link, parent;
  std::vector<double> mass, first_moment;  // [K] [kg], [3 K] [kg m]
};

// Throws std::invalid_argument on a term the device cannot read (a frame_target on an unknown frame).
TermTable build_term_table(const TrajectoryProblem& p);

// FrameData with the table's constants and host pointers to its arrays; the caller sets the
// frame i and the batches, and with needs_model the model and contact smoothing (host tests; the
// device fills its own copy).
FrameData host_frame_data(const TermTable& t);

}  // namespace trajopt::gpu
