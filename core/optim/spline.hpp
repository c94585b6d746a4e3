#pragma once
// Spline parameterization (method.md section 4): an open-uniform (clamped) cubic B-spline over
// the horizon. Frames x_i = sum_j S_ij c_j with at most 4 non-zeros per row of S; clamping makes
// c_1 the start pose and (c_2 - c_1) the start velocity direction, so a start state fixes c_1 and
// c_2 and a final state the last two.
#include <Eigen/Core>
#include <array>
#include <vector>

namespace trajopt {

class CubicBSpline {
 public:
  // num_frames = N + 1 frames at t_i = i dt covering [0, duration]; spans knot spans.
  CubicBSpline(int num_frames, int spans);
  // The number of spans giving at least `frames_per_span` frame intervals per span.
  static int spans_for(int num_frames, int frames_per_span);

  [[nodiscard]] int num_frames() const { return frames_; }
  [[nodiscard]] int num_spans() const { return spans_; }
  [[nodiscard]] int num_control_points() const { return spans_ + 3; }
  // Row i of S: the first control point index and the 4 weights (c_first .. c_first+3).
  [[nodiscard]] int first(int i) const { return first_[static_cast<size_t>(i)]; }
  [[nodiscard]] const std::array<double, 4>& weights(int i) const { return w_[static_cast<size_t>(i)]; }
  // Greville abscissa of control point j as a fraction of the horizon: where the spline
  // "is" c_j; a line of control points at these abscissae gives a line of frames.
  [[nodiscard]] double greville(int j) const;
  // Frames from control points: X (n x frames) = C (n x Z) S^T.
  [[nodiscard]] Eigen::MatrixXd evaluate(const Eigen::MatrixXd& C) const;
  // The dense basis matrix S (frames x Z), for tests and small problems.
  [[nodiscard]] Eigen::MatrixXd dense() const;
  // Least-squares control points reproducing given frames (n x frames).
  [[nodiscard]] Eigen::MatrixXd fit(const Eigen::MatrixXd& X) const;

 private:
  int frames_, spans_;
  std::vector<int> first_;
  std::vector<std::array<double, 4>> w_;
};

}  // namespace trajopt
