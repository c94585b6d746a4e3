#pragma once
// Stages 2 and 3 of the three-stage algorithm (method.md section 2, seed section A): the
// forward-dynamics residual of every frame,
//   FD_i(x_i, x_{i-1}, x_{i-2}) = dE_i/dy|_{y=x_i} - sum_c J_c^T f_c,
// and its exact derivatives D_{i,s} = dFD_i/dx_{i-s}, s = 0, 1, 2.
//
// Stage 2 (per frame, per link): the link's wrench about the world origin, W_k = (tau_k, f_k),
// with tau_k = vee(G_R R^T - R G_R^T) + t x G_t and f_k = G_t from the closed-form partials
//   G_R = (DR M + Dt s^T)/dt^2 - g s^T,  G_t = (DR s + m Dt)/dt^2 - m g,
// plus each contact sphere's (-(P x f), -f) and, when self-collision is on, each sphere pair's
// (c_a x g, g) on link a and (-c_b x g, -g) on link b (g = dV/dc_a, self_collision.hpp); and,
// for derivatives, the 6x6 maps Phi_{k,s} from a world twist perturbing link k's pose at frame
// i-s to the change of W_k, and per self-collision link pair the cross map Psi_ab from a twist
// of link b to the change of W_a (frame i only).
// Stage 3 (per frame, backward over links): subtree sums of W and Phi, then
//   FD_i[j] = a_j . tau_sub(j) + v_j . f_sub(j)          (+ joint-limit gradient)
//   D_{i,s}[j, l] = S_j^T Phi_sub(deeper of j, l),s S_l(i-s) + [s = 0] (dS_j/dx_l) . W_sub(j)
//                 + [s = 0] sum_(a,b) (S_j^T Psi_ab S_l [j above a, l above b] + (j <-> l))
// where S = (a, v) are the twists of forward_kinematics.hpp and dS_j/dx_l is the Lie bracket
// of the twists (the left-Jacobian derivative for two root-rotation coordinates).
//
// Reads: DynamicsModel, X (n x F), KinematicsBatch of X. Writes: DynamicsBatch. Frames are
// independent: the loop over them is the data-parallel dimension.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "core/dynamics/dynamics_model.hpp"
#include "core/kinematics/forward_kinematics.hpp"

namespace trajopt {

struct DynamicsBatch {
  int frames = 0, n = 0, contacts = 0;
  Eigen::MatrixXd FD;                       // n x F; columns 0 and 1 are not defined (zero)
  std::vector<double> D;                    // [(i * 3 + s) * n * n], column-major n x n
  std::vector<Eigen::Vector3d> force;       // [i * C + c] contact force on the robot [N]
  std::vector<double> penetration;          // [i * C + c] [m]
  std::vector<Eigen::Vector3d> position;    // [i * C + c] sphere centre [m]

  void resize(int num_frames, int num_coords, int num_contacts, bool derivatives);
  [[nodiscard]] Eigen::Map<Eigen::MatrixXd> jac(int i, int s) {
    return {D.data() + offset(i, s), n, n};
  }
  [[nodiscard]] Eigen::Map<const Eigen::MatrixXd> jac(int i, int s) const {
    return {D.data() + offset(i, s), n, n};
  }

 private:
  [[nodiscard]] size_t offset(int i, int s) const {
    return (static_cast<size_t>(i) * 3 + static_cast<size_t>(s)) * static_cast<size_t>(n) * static_cast<size_t>(n);
  }
};

// One frame i >= 2. Poses and twists of frames i, i-1, i-2 are read from kin.
void dynamics_frame(const DynamicsModel& model, const Eigen::Ref<const Eigen::MatrixXd>& X,
                    const KinematicsBatch& kin, int i, DynamicsBatch& out, bool derivatives);

// All frames 2..F-1, in parallel.
void evaluate_dynamics(const DynamicsModel& model, const Eigen::Ref<const Eigen::MatrixXd>& X,
                       const KinematicsBatch& kin, DynamicsBatch& out, bool derivatives, int threads = 0);

}  // namespace trajopt
