#include "core/kinematics/forward_kinematics.hpp"

#include <Eigen/Geometry>

#include "core/kinematics/so3.hpp"
#include "core/util/parallel.hpp"

namespace trajopt {

void KinematicsBatch::resize(int num_frames, int num_links, int num_coords) {
  frames = num_frames;
  links = num_links;
  coords = num_coords;
  const auto nl = static_cast<size_t>(num_frames) * static_cast<size_t>(num_links);
  const auto nc = static_cast<size_t>(num_frames) * static_cast<size_t>(num_coords);
  R.resize(nl);
  t.resize(nl);
  a.resize(nc);
  v.resize(nc);
}

void forward_kinematics_frame(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& x,
                              Eigen::Matrix3d* R, Eigen::Vector3d* t, Eigen::Vector3d* a, Eigen::Vector3d* v) {
  if (model.base == BaseType::Floating) {
    const Eigen::Vector3d p = x.head<3>();
    const Eigen::Vector3d w = x.segment<3>(3);
    R[0] = so3::exp(w);
    t[0] = p;
    const Eigen::Matrix3d Jl = so3::left_jacobian(w);
    for (int m = 0; m < 3; ++m) {
      a[m].setZero();
      v[m] = Eigen::Vector3d::Unit(m);
      a[3 + m] = Jl.col(m);
      v[3 + m] = p.cross(a[3 + m]);
    }
  } else {
    R[0] = model.base_R;
    t[0] = model.base_t;
  }
  for (int k = 1; k < model.num_links(); ++k) {
    const Link& l = model.links[static_cast<size_t>(k)];
    const auto p = static_cast<size_t>(l.parent);
    const Eigen::Matrix3d Rj = R[p] * l.R_origin;       // joint frame in the world
    const Eigen::Vector3d oj = R[p] * l.t_origin + t[p];
    const Eigen::Vector3d axis = Rj * l.axis;
    const double q = x(l.coord);
    if (l.prismatic) {
      R[k] = Rj;
      t[k] = oj + axis * q;
      a[l.coord].setZero();
      v[l.coord] = axis;
    } else {
      R[k] = Rj * Eigen::AngleAxisd(q, l.axis).toRotationMatrix();
      t[k] = oj;
      a[l.coord] = axis;
      v[l.coord] = oj.cross(axis);
    }
  }
}

void forward_kinematics(const RobotModel& model, const Eigen::Ref<const Eigen::MatrixXd>& X,
                        KinematicsBatch& out, int threads) {
  const int F = static_cast<int>(X.cols());
  const int K = model.num_links(), n = model.num_coords();
  out.resize(F, K, n);
  parallel_for(F, threads, [&](int f) {
    const auto fk = static_cast<size_t>(f) * static_cast<size_t>(K);
    const auto fn = static_cast<size_t>(f) * static_cast<size_t>(n);
    forward_kinematics_frame(model, X.col(f), &out.R[fk], &out.t[fk], &out.a[fn], &out.v[fn]);
  });
}

LinkPoses link_poses(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& x) {
  LinkPoses lp;
  const auto K = static_cast<size_t>(model.num_links());
  const auto n = static_cast<size_t>(model.num_coords());
  lp.R.resize(K);
  lp.t.resize(K);
  std::vector<Eigen::Vector3d> a(n), v(n);
  forward_kinematics_frame(model, x, lp.R.data(), lp.t.data(), a.data(), v.data());
  return lp;
}

Eigen::Vector3d frame_point(const RobotModel& model, const LinkPoses& poses, int frame, const Eigen::Vector3d& p) {
  const Frame& fr = model.frames[static_cast<size_t>(frame)];
  const auto k = static_cast<size_t>(fr.link);
  return poses.R[k] * (fr.R * p + fr.t) + poses.t[k];
}

Eigen::Vector3d center_of_mass(const RobotModel& model, const LinkPoses& poses) {
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  double m = 0.0;
  for (size_t k = 0; k < model.links.size(); ++k) {
    const MassMoments& mm = model.links[k].moments;
    s += poses.R[k] * mm.s + mm.m * poses.t[k];
    m += mm.m;
  }
  return m > 0.0 ? Eigen::Vector3d(s / m) : Eigen::Vector3d::Zero();
}

Eigen::VectorXd configuration(const RobotModel& model, const Eigen::Vector3d& root_position,
                              const Eigen::Vector3d& root_rpy, const std::vector<std::pair<int, double>>& joints) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(model.num_coords());
  if (model.base == BaseType::Floating) {
    x.head<3>() = root_position;
    x.segment<3>(3) = so3::log(so3::from_rpy(root_rpy));
  }
  for (const auto& [j, value] : joints) x(j) = value;
  return x;
}

}  // namespace trajopt
