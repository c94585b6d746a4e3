#pragma once
// The spline of core/optim/spline.hpp on the device: frames X (n x F) = C (n x Z) S^T, each
// frame a combination of 4 consecutive control points with the CPU's weights, summed in the
// CPU's order without fused multiply-adds, so X is bit-identical to CubicBSpline::evaluate.
// Plain C++ header (the stream is a cudaStream_t passed as void*).
#include "core/optim/spline.hpp"
#include "gpu/util/device_buffer.hpp"

namespace trajopt::gpu {

class DeviceSpline {
 public:
  explicit DeviceSpline(const CubicBSpline& spline);   // uploads first(i) and the weights

  // X (device, n x F) from C (device, n x Z); asynchronous on `stream`.
  void evaluate(const double* C, double* X, int n, void* stream = nullptr) const;

  [[nodiscard]] int num_frames() const { return frames_; }
  [[nodiscard]] int num_control_points() const { return points_; }
  // Device arrays: first control point of each frame [F] and its 4 weights [4 F].
  [[nodiscard]] const int* first() const { return first_.data(); }
  [[nodiscard]] const double* weights() const { return weights_.data(); }

 private:
  int frames_ = 0, points_ = 0;
  DeviceBuffer<int> first_;
  DeviceBuffer<double> weights_;
};

}  // namespace trajopt::gpu
