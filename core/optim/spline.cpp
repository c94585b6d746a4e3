#include "core/optim/spline.hpp"

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <stdexcept>
#include <vector>

namespace trajopt {

namespace {
// Cox-de Boor on the clamped knot vector 0,0,0,0,1,2,..,S-1,S,S,S,S (parameter u in [0, S]).
double knot(int i, int spans) { return std::clamp(static_cast<double>(i - 3), 0.0, static_cast<double>(spans)); }

double basis(int j, int p, double u, int spans) {
  if (p == 0) {
    const double a = knot(j, spans), b = knot(j + 1, spans);
    // The last span is closed on the right so that u = S belongs to it.
    return (u >= a && (u < b || (u == b && b == spans && a < b))) ? 1.0 : 0.0;
  }
  double out = 0.0;
  const double a = knot(j, spans), b = knot(j + p, spans), c = knot(j + 1, spans), d = knot(j + p + 1, spans);
  if (b > a) out += (u - a) / (b - a) * basis(j, p - 1, u, spans);
  if (d > c) out += (d - u) / (d - c) * basis(j + 1, p - 1, u, spans);
  return out;
}
}  // namespace

int CubicBSpline::spans_for(int num_frames, int frames_per_span) {
  return std::max(1, (num_frames - 1) / std::max(1, frames_per_span));
}

CubicBSpline::CubicBSpline(int num_frames, int spans) : frames_(num_frames), spans_(spans) {
  if (num_frames < 2 || spans < 1) throw std::invalid_argument("spline: need at least 2 frames and 1 span");
  if (num_frames - 1 < 2 * spans)
    throw std::invalid_argument("spline: fewer than 2 frames per knot span");
  first_.resize(static_cast<size_t>(num_frames));
  w_.resize(static_cast<size_t>(num_frames));
  for (int i = 0; i < num_frames; ++i) {
    const double u = static_cast<double>(spans) * i / (num_frames - 1);
    const int s = std::min(spans - 1, static_cast<int>(u));  // span index
    first_[static_cast<size_t>(i)] = s;
    for (int q = 0; q < 4; ++q) w_[static_cast<size_t>(i)][static_cast<size_t>(q)] = basis(s + q, 3, u, spans);
  }
}

double CubicBSpline::greville(int j) const {
  return (knot(j + 1, spans_) + knot(j + 2, spans_) + knot(j + 3, spans_)) / (3.0 * spans_);
}

Eigen::MatrixXd CubicBSpline::evaluate(const Eigen::MatrixXd& C) const {
  Eigen::MatrixXd X(C.rows(), frames_);
  for (int i = 0; i < frames_; ++i) {
    const auto& w = weights(i);
    X.col(i) = w[0] * C.col(first(i)) + w[1] * C.col(first(i) + 1) + w[2] * C.col(first(i) + 2) +
               w[3] * C.col(first(i) + 3);
  }
  return X;
}

Eigen::MatrixXd CubicBSpline::dense() const {
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(frames_, num_control_points());
  for (int i = 0; i < frames_; ++i)
    for (int q = 0; q < 4; ++q) S(i, first(i) + q) = weights(i)[static_cast<size_t>(q)];
  return S;
}

Eigen::MatrixXd CubicBSpline::fit(const Eigen::MatrixXd& X) const {
  // Least squares through the normal equations S^T S C^T = S^T X^T: S has four nonzeros per row,
  // so S^T S is banded (seven diagonals) and SPD once there are at least as many frames as
  // control points (2 or more frames per span and 2 or more spans), and a sparse LDL^T solves it
  // in O(frames). A dense QR of S
  // took minutes at 10000 frames (O(frames Z^2)); the B-spline basis is well conditioned, so the
  // normal equations lose nothing that matters here.
  const int Z = num_control_points();
  if (frames_ < Z) {  // one knot span at 2 frames per span: fewer frames than control points
    const Eigen::MatrixXd S = dense();
    return S.colPivHouseholderQr().solve(X.transpose()).transpose();
  }
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(static_cast<size_t>(frames_) * 4);
  for (int i = 0; i < frames_; ++i)
    for (int q = 0; q < 4; ++q) t.emplace_back(i, first(i) + q, weights(i)[static_cast<size_t>(q)]);
  Eigen::SparseMatrix<double> S(frames_, Z);
  S.setFromTriplets(t.begin(), t.end());
  const Eigen::SparseMatrix<double> St = S.transpose();
  const Eigen::SparseMatrix<double> N = St * S;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(N);
  if (ldlt.info() != Eigen::Success) throw std::runtime_error("CubicBSpline::fit: the basis has dependent columns");
  const Eigen::MatrixXd rhs = St * X.transpose();
  return ldlt.solve(rhs).transpose();
}

}  // namespace trajopt
