#include "core/optim/stepping_guess.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "core/kinematics/forward_kinematics.hpp"
#include "core/kinematics/so3.hpp"

namespace trajopt {

namespace {

struct Foot {
  int link = 0;
  std::vector<char> moved_by;  // per coordinate: the foot's link is in its subtree
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // tracked point in the link frame
  Eigen::Vector3d home = Eigen::Vector3d::Zero();  // in the root's yaw frame, relative to the root
  Eigen::Vector3d planted = Eigen::Vector3d::Zero();
  bool swinging = false;
  double t0 = 0.0;  // swing start [s]
  Eigen::Vector3d from = Eigen::Vector3d::Zero(), to = Eigen::Vector3d::Zero();
};

double yaw_of(const Eigen::Vector3d& w) { return so3::to_rpy(so3::exp(w)).z(); }

bool in_subtree(const RobotModel& robot, int link, int ancestor) {
  for (int k = link; k >= 0; k = robot.links[static_cast<size_t>(k)].parent)
    if (k == ancestor) return true;
  return false;
}

// Damped Gauss-Newton on the joint coordinates of x so that every foot's point reaches its target.
void solve_ik(const RobotModel& robot, const std::vector<Foot>& feet, const std::vector<Eigen::Vector3d>& targets,
              Eigen::VectorXd& x) {
  const int n = robot.num_coords(), nr = robot.num_root(), K = robot.num_links(), na = n - nr;
  std::vector<Eigen::Matrix3d> R(static_cast<size_t>(K));
  std::vector<Eigen::Vector3d> t(static_cast<size_t>(K)), a(static_cast<size_t>(n)), v(static_cast<size_t>(n));
  const auto rows = static_cast<Eigen::Index>(3 * feet.size());
  Eigen::MatrixXd J(rows, na);
  Eigen::VectorXd e(rows);
  for (int it = 0; it < 20; ++it) {
    forward_kinematics_frame(robot, x, R.data(), t.data(), a.data(), v.data());
    J.setZero();
    for (size_t f = 0; f < feet.size(); ++f) {
      const auto k = static_cast<size_t>(feet[f].link);
      const Eigen::Vector3d P = R[k] * feet[f].p + t[k];
      e.segment<3>(static_cast<Eigen::Index>(3 * f)) = targets[f] - P;
      for (int j = nr; j < n; ++j)
        if (feet[f].moved_by[static_cast<size_t>(j)])
          J.block<3, 1>(static_cast<Eigen::Index>(3 * f), j - nr) =
              a[static_cast<size_t>(j)].cross(P) + v[static_cast<size_t>(j)];
    }
    if (e.cwiseAbs().maxCoeff() < 1e-6) break;
    const Eigen::MatrixXd A = J.transpose() * J + 1e-4 * Eigen::MatrixXd::Identity(na, na);
    Eigen::VectorXd dq = A.ldlt().solve(J.transpose() * e);
    const double m = dq.cwiseAbs().maxCoeff();
    if (m > 0.2) dq *= 0.2 / m;  // at most 0.2 rad a step: the guess follows the previous frame
    x.tail(na) += dq;
    for (int j = nr; j < n; ++j) {  // stay inside the joint limits
      const JointLimits& l = robot.limits[static_cast<size_t>(j)];
      if (l.lower < l.upper) x(j) = std::clamp(x(j), l.lower, l.upper);
    }
  }
}

}  // namespace

Eigen::MatrixXd stepping_guess(const RobotModel& robot, const std::vector<ContactSphere>& contacts,
                               const Terrain& terrain, const Eigen::VectorXd& x0, const Eigen::MatrixXd& root, double dt,
                               SteppingParams prm) {
  const int n = robot.num_coords(), F = static_cast<int>(root.cols());
  Eigen::MatrixXd X(n, F);
  const LinkPoses pose0 = link_poses(robot, x0);
  const Eigen::Vector3d r0 = x0.head<3>();
  const double yaw0 = yaw_of(x0.segment<3>(3));
  const Eigen::Matrix3d Rz0 = Eigen::AngleAxisd(yaw0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std::vector<Foot> feet;
  for (const ContactSphere& c : contacts) {
    if (std::any_of(feet.begin(), feet.end(), [&](const Foot& f) { return f.link == c.link; })) continue;
    Foot f;
    f.link = c.link;
    f.moved_by.resize(static_cast<size_t>(n));
    for (int j = 0; j < n; ++j)
      f.moved_by[static_cast<size_t>(j)] = in_subtree(robot, c.link, robot.coord_link[static_cast<size_t>(j)]) ? 1 : 0;
    f.p = c.p;
    const Eigen::Vector3d P = pose0.R[static_cast<size_t>(c.link)] * c.p + pose0.t[static_cast<size_t>(c.link)];
    f.home = Rz0.transpose() * (P - r0);
    f.planted = P;
    feet.push_back(f);
  }
  if (feet.empty()) {  // nothing to step with: the root as planned, the joints as they start
    for (int i = 0; i < F; ++i) {
      X.col(i) = x0;
      X.col(i).head(robot.num_root()) = root.col(i).head(robot.num_root());
    }
    return X;
  }
  double height = 0.0;  // mean root height above the feet at the start [m]
  for (const Foot& f : feet) height += -f.home.z() / static_cast<double>(feet.size());
  const double speed = F > 1 ? (root.col(F - 1).head<2>() - root.col(0).head<2>()).norm() / ((F - 1) * dt) : 0.0;
  const double L = prm.step_length > 0.0 ? prm.step_length : std::max(height, 1e-3);
  const double Tsw = prm.swing_time > 0.0 ? prm.swing_time : std::clamp(0.4 * L / std::max(speed, 1e-6), 0.1, 0.4);
  const double lift = prm.lift > 0.0 ? prm.lift : 0.3 * L;
  const auto home_at = [&](const Foot& f, int i) {
    const int c = std::clamp(i, 0, F - 1);
    const Eigen::Matrix3d Rz = Eigen::AngleAxisd(yaw_of(root.col(c).segment<3>(3)), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    Eigen::Vector3d h = root.col(c).head<3>() + Rz * f.home;
    h.z() = terrain_height(terrain, h.head<2>()).z + (f.planted.z() - terrain_height(terrain, f.planted.head<2>()).z);
    return h;
  };
  const int swing_frames = std::max(2, static_cast<int>(std::lround(Tsw / dt)));
  Eigen::VectorXd x = x0;
  std::vector<Eigen::Vector3d> targets(feet.size());
  for (int i = 0; i < F; ++i) {
    const double t = i * dt;
    // Lift-offs: the feet furthest behind their homes first, at most half of them in the air.
    int airborne = static_cast<int>(std::count_if(feet.begin(), feet.end(), [](const Foot& f) { return f.swinging; }));
    std::vector<std::pair<double, size_t>> behind;
    for (size_t k = 0; k < feet.size(); ++k)
      if (!feet[k].swinging) behind.emplace_back((home_at(feet[k], i) - feet[k].planted).head<2>().norm(), k);
    std::sort(behind.rbegin(), behind.rend());
    for (const auto& [d, k] : behind) {
      if (d <= 0.5 * L || 2 * (airborne + 1) > static_cast<int>(feet.size())) break;
      Foot& f = feet[k];
      const Eigen::Vector3d h1 = home_at(f, i + swing_frames), h2 = home_at(f, i + swing_frames + 1);
      Eigen::Vector3d ahead = (h2 - h1) / dt;
      ahead.z() = 0.0;
      f.swinging = true;
      f.t0 = t;
      f.from = f.planted;
      f.to = h1 + (ahead.norm() > 1e-9 ? Eigen::Vector3d(0.5 * L * ahead.normalized()) : Eigen::Vector3d::Zero());
      f.to.z() = terrain_height(terrain, f.to.head<2>()).z + (f.planted.z() - terrain_height(terrain, f.planted.head<2>()).z);
      ++airborne;
    }
    for (size_t k = 0; k < feet.size(); ++k) {
      Foot& f = feet[k];
      if (f.swinging) {
        const double s = std::clamp((t - f.t0) / Tsw, 0.0, 1.0), w = s * s * (3.0 - 2.0 * s);
        targets[k] = f.from + w * (f.to - f.from);
        targets[k].z() += lift * std::sin(M_PI * s);
        if (s >= 1.0) {
          f.swinging = false;
          f.planted = f.to;
        }
      } else {
        targets[k] = f.planted;
      }
    }
    x.head(robot.num_root()) = root.col(i).head(robot.num_root());
    if (i > 0) solve_ik(robot, feet, targets, x);
    X.col(i) = x;
  }
  return X;
}

}  // namespace trajopt
