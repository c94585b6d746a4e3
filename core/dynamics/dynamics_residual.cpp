#include "core/dynamics/dynamics_residual.hpp"

#include "core/kinematics/so3.hpp"
#include "core/util/parallel.hpp"

namespace trajopt {

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using so3::skew;
using so3::vee;

// Per-thread scratch, sized once per (links, self-collision link pairs).
struct Scratch {
  std::vector<Vec6> W;       // [k]
  std::vector<Mat6> Phi;     // [s * K + k]
  std::vector<Mat6> Psi;     // [e] self-collision cross map of link pair e (twist of b -> W_a)
  std::vector<Eigen::Vector3d> centre;  // [q] self-collision sphere centres at frame i
  std::vector<Eigen::Vector3d> bound;   // [k] centre of link k's bounding sphere at frame i
  std::vector<size_t> active;          // link pairs e with a nonzero self-collision term
  std::vector<int> chain_a, chain_b;   // coordinates moving link a, link b
  std::vector<Vec6> twist_a;           // their twists at frame i
  void resize(int K, size_t link_pairs) {
    W.resize(static_cast<size_t>(K));
    Phi.resize(3 * static_cast<size_t>(K));
    Psi.resize(link_pairs);
  }
};

// A twist (al, be) moves a point Q by al x Q + be = T_Q (al; be).
Eigen::Matrix<double, 3, 6> point_map(const Eigen::Vector3d& Q) {
  Eigen::Matrix<double, 3, 6> T;
  T.leftCols<3>() = -skew(Q);
  T.rightCols<3>().setIdentity();
  return T;
}

// d tau / d(R, t at frame i) for fixed G: the explicit pose dependence of the wrench.
Vec6 explicit_variation(const Eigen::Matrix3d& R0, const Eigen::Vector3d& t0, const Eigen::Matrix3d& GR,
                        const Eigen::Vector3d& Gt, const Eigen::Vector3d& al, const Eigen::Vector3d& be) {
  const Eigen::Matrix3d dR = skew(al) * R0;
  const Eigen::Vector3d dt = al.cross(t0) + be;
  Vec6 out;
  out.head<3>() = vee(GR * dR.transpose() - dR * GR.transpose()) + dt.cross(Gt);
  out.tail<3>().setZero();
  return out;
}

}  // namespace

void DynamicsBatch::resize(int num_frames, int num_coords, int num_contacts, bool derivatives) {
  frames = num_frames;
  n = num_coords;
  contacts = num_contacts;
  FD.setZero(num_coords, num_frames);
  const auto nn = static_cast<size_t>(num_coords) * static_cast<size_t>(num_coords);
  // dynamics_frame overwrites every block it computes, so keep the storage (and skip zeroing
  // hundreds of MB per call) when its size is unchanged; frames 0 and 1 stay zero.
  if (derivatives && D.size() != static_cast<size_t>(num_frames) * 3 * nn)
    D.assign(static_cast<size_t>(num_frames) * 3 * nn, 0.0);
  const auto nc = static_cast<size_t>(num_frames) * static_cast<size_t>(num_contacts);
  force.assign(nc, Eigen::Vector3d::Zero());
  penetration.assign(nc, 0.0);
  position.assign(nc, Eigen::Vector3d::Zero());
}

void dynamics_frame(const DynamicsModel& model, const Eigen::Ref<const Eigen::MatrixXd>& X,
                    const KinematicsBatch& kin, int i, DynamicsBatch& out, bool derivatives) {
  thread_local Scratch sc;
  const RobotModel& robot = *model.robot;
  const int K = robot.num_links(), n = robot.num_coords();
  sc.resize(K, model.self_link_pairs.size());
  const double dt2 = model.dt * model.dt;
  const Eigen::Vector3d& g = robot.gravity;
  const double cs[3] = {1.0, -2.0, 1.0};

  // Stage 2: link wrenches and their variations.
  for (int k = 0; k < K; ++k) {
    const auto ks = static_cast<size_t>(k);
    Vec6& W = sc.W[ks];
    W.setZero();
    if (derivatives)
      for (int s = 0; s < 3; ++s) sc.Phi[static_cast<size_t>(s) * static_cast<size_t>(K) + ks].setZero();
    const MassMoments& mm = robot.links[ks].moments;
    if (mm.m <= 0.0) continue;  // a massless link carries no inertia or weight
    const Eigen::Matrix3d* R[3] = {&kin.rot(i, k), &kin.rot(i - 1, k), &kin.rot(i - 2, k)};
    const Eigen::Vector3d* t[3] = {&kin.pos(i, k), &kin.pos(i - 1, k), &kin.pos(i - 2, k)};
    const Eigen::Matrix3d DR = *R[0] - 2.0 * *R[1] + *R[2];
    const Eigen::Vector3d Dt = *t[0] - 2.0 * *t[1] + *t[2];
    const Eigen::Matrix3d GR = (DR * mm.M + Dt * mm.s.transpose()) / dt2 - g * mm.s.transpose();
    const Eigen::Vector3d Gt = (DR * mm.s + mm.m * Dt) / dt2 - mm.m * g;
    W.head<3>() = vee(GR * R[0]->transpose() - *R[0] * GR.transpose()) + t[0]->cross(Gt);
    W.tail<3>() = Gt;
    if (!derivatives) continue;
    for (int s = 0; s < 3; ++s) {
      Mat6& Phi = sc.Phi[static_cast<size_t>(s) * static_cast<size_t>(K) + ks];
      for (int col = 0; col < 6; ++col) {
        Eigen::Vector3d al = Eigen::Vector3d::Zero(), be = Eigen::Vector3d::Zero();
        (col < 3 ? al : be)(col % 3) = 1.0;
        const Eigen::Matrix3d dDR = cs[s] * skew(al) * *R[s];
        const Eigen::Vector3d dDt = cs[s] * (al.cross(*t[s]) + be);
        const Eigen::Matrix3d dGR = (dDR * mm.M + dDt * mm.s.transpose()) / dt2;
        const Eigen::Vector3d dGt = (dDR * mm.s + mm.m * dDt) / dt2;
        Vec6 d;
        d.head<3>() = vee(dGR * R[0]->transpose() - *R[0] * dGR.transpose()) + t[0]->cross(dGt);
        d.tail<3>() = dGt;
        if (s == 0) d += explicit_variation(*R[0], *t[0], GR, Gt, al, be);
        Phi.col(col) = d;
      }
    }
  }

  // Contact spheres: wrench (-(P x f), -f) on their link, from frames i and i-1.
  const int C = static_cast<int>(model.contacts.size());
  for (int c = 0; c < C; ++c) {
    const ContactSphere& sp = model.contacts[static_cast<size_t>(c)];
    const auto ks = static_cast<size_t>(sp.link);
    const Eigen::Vector3d P = kin.rot(i, sp.link) * sp.p + kin.pos(i, sp.link);
    const Eigen::Vector3d Pp = kin.rot(i - 1, sp.link) * sp.p + kin.pos(i - 1, sp.link);
    const ContactForce cf = contact_force(model.terrain, model.contact, sp.radius, P, Pp, model.dt, derivatives);
    const auto slot = static_cast<size_t>(i) * static_cast<size_t>(C) + static_cast<size_t>(c);
    out.force[slot] = cf.f;
    out.penetration[slot] = cf.penetration;
    out.position[slot] = P;
    sc.W[ks].head<3>() -= P.cross(cf.f);
    sc.W[ks].tail<3>() -= cf.f;
    if (!derivatives) continue;
    const Eigen::Matrix<double, 3, 6> TP = point_map(P), TPp = point_map(Pp);
    const Eigen::Matrix<double, 3, 6> df0 = cf.dP * TP, df1 = cf.dPp * TPp;
    Mat6& Phi0 = sc.Phi[ks];
    Mat6& Phi1 = sc.Phi[static_cast<size_t>(K) + ks];
    Phi0.topRows<3>() += skew(cf.f) * TP - skew(P) * df0;
    Phi0.bottomRows<3>() -= df0;
    Phi1.topRows<3>() -= skew(P) * df1;
    Phi1.bottomRows<3>() -= df1;
  }

  // Self-collision (P_self, frame i only): a sphere pair's energy V(c_a - c_b) with gradient
  // g = dV/dc_a = -dV/dc_b enters like gravity: FD[j] += g . (dc_a/dx_j - dc_b/dx_j) with
  // dc/dx_j = a_j x c + v_j, i.e. the wrench (c_a x g, g) on link a and (-c_b x g, -g) on link b.
  // A twist of link a alone changes W_a through c_a and g (into Phi_{a,0}, likewise for b) and
  // W_b through g: that cross part, Psi_ab = -T_a^T H T_b from a twist of b to W_a (and Psi_ab^T
  // from a twist of a to W_b), does not fit the per-link maps and is added after stage 3.
  sc.active.clear();
  if (model.self_collision.enabled) {
    const double margin = model.self_collision.cutoff * model.self_collision.smoothing;
    sc.centre.resize(model.self_spheres.size());
    for (size_t q = 0; q < model.self_spheres.size(); ++q) {
      const SelfCollisionSphere& sp = model.self_spheres[q];
      sc.centre[q] = kin.rot(i, sp.link) * sp.p + kin.pos(i, sp.link);
    }
    sc.bound.resize(static_cast<size_t>(K));
    for (int k = 0; k < K; ++k)
      if (model.self_bound_radius[static_cast<size_t>(k)] > 0.0)
        sc.bound[static_cast<size_t>(k)] = kin.rot(i, k) * model.self_bound_center[static_cast<size_t>(k)] + kin.pos(i, k);
    for (size_t e = 0; e < model.self_link_pairs.size(); ++e) {
      const SelfCollisionLinkPair& lp = model.self_link_pairs[e];
      // Broad phase: bounding spheres farther apart than the cutoff leave every pair at zero;
      // so does a sphere of a farther than that from b's bounding sphere (pairs are sorted by
      // their sphere on a: skip its run).
      const auto as = static_cast<size_t>(lp.a), bs = static_cast<size_t>(lp.b);
      const Eigen::Vector3d& Bb = sc.bound[bs];
      const double Rb = model.self_bound_radius[bs], reach_ab = model.self_bound_radius[as] + Rb + margin;
      if ((sc.bound[as] - Bb).squaredNorm() > reach_ab * reach_ab) continue;
      Mat6& Psi = sc.Psi[e];
      Psi.setZero();
      bool any = false;
      for (int q = lp.begin; q < lp.end; ++q) {
        const auto& [qa, qb] = model.self_pairs[static_cast<size_t>(q)];
        const SelfCollisionSphere &A = model.self_spheres[static_cast<size_t>(qa)],
                                  &B = model.self_spheres[static_cast<size_t>(qb)];
        const Eigen::Vector3d &ca = sc.centre[static_cast<size_t>(qa)], &cb = sc.centre[static_cast<size_t>(qb)];
        if ((q == lp.begin || model.self_pairs[static_cast<size_t>(q - 1)].first != qa) &&
            (ca - Bb).squaredNorm() > (A.r + Rb + margin) * (A.r + Rb + margin)) {
          while (q + 1 < lp.end && model.self_pairs[static_cast<size_t>(q + 1)].first == qa) ++q;
          continue;
        }
        const Eigen::Vector3d d = ca - cb;
        const double reach = A.r + B.r + margin;
        if (d.squaredNorm() > reach * reach) continue;
        const SelfCollisionTerm st = self_collision_pair(model.self_collision, d, A.r + B.r, derivatives);
        if (!st.active) continue;
        any = true;
        const Eigen::Vector3d& gq = st.gradient;
        sc.W[as].head<3>() += ca.cross(gq);
        sc.W[as].tail<3>() += gq;
        sc.W[bs].head<3>() -= cb.cross(gq);
        sc.W[bs].tail<3>() -= gq;
        if (!derivatives) continue;
        // Phi_{a,0} += T_a^T H T_a - ([g]x T_a; 0), Phi_{b,0} likewise with -g, Psi_ab -= T_a^T H T_b,
        // for T_c = point_map(c) (T_c^T = ([c]x; I)), written out with H = be I + ga n n^T and
        // u = c x n: [c]x H [c']x = be (c' c^T - (c . c') I) - ga u u'^T, [c]x H = be [c]x + ga u n^T,
        // H [c]x = be [c]x - ga n u^T, [g]x [c]x = c g^T - (g . c) I.
        const Eigen::Vector3d& nq = st.normal;
        const double be = st.across, ga = st.along - st.across;
        const Eigen::Vector3d ua = ca.cross(nq), ub = cb.cross(nq);
        const Eigen::Matrix3d I3 = Eigen::Matrix3d::Identity();
        const Eigen::Matrix3d Sa = skew(ca), Sb = skew(cb), Sg = skew(gq);
        Mat6& Phia = sc.Phi[as];
        Mat6& Phib = sc.Phi[bs];
        Phia.topLeftCorner<3, 3>() += be * (ca.squaredNorm() * I3 - ca * ca.transpose()) + ga * ua * ua.transpose() +
                                      ca * gq.transpose() - gq.dot(ca) * I3;
        Phia.topRightCorner<3, 3>() += be * Sa + ga * ua * nq.transpose() - Sg;
        Phia.bottomLeftCorner<3, 3>() += ga * nq * ua.transpose() - be * Sa;
        Phia.bottomRightCorner<3, 3>() += st.hessian;
        Phib.topLeftCorner<3, 3>() += be * (cb.squaredNorm() * I3 - cb * cb.transpose()) + ga * ub * ub.transpose() -
                                      cb * gq.transpose() + gq.dot(cb) * I3;
        Phib.topRightCorner<3, 3>() += be * Sb + ga * ub * nq.transpose() + Sg;
        Phib.bottomLeftCorner<3, 3>() += ga * nq * ub.transpose() - be * Sb;
        Phib.bottomRightCorner<3, 3>() += st.hessian;
        Psi.topLeftCorner<3, 3>() += be * (cb * ca.transpose() - ca.dot(cb) * I3) - ga * ua * ub.transpose();
        Psi.topRightCorner<3, 3>() -= be * Sa + ga * ua * nq.transpose();
        Psi.bottomLeftCorner<3, 3>() += be * Sb - ga * nq * ub.transpose();
        Psi.bottomRightCorner<3, 3>() -= st.hessian;
      }
      if (any && derivatives) sc.active.push_back(e);
    }
  }

  // Stage 3: subtree sums, leaves to root (parents precede children).
  for (int k = K - 1; k >= 1; --k) {
    const auto ks = static_cast<size_t>(k), ps = static_cast<size_t>(robot.links[ks].parent);
    sc.W[ps] += sc.W[ks];
    if (derivatives)
      for (int s = 0; s < 3; ++s) {
        const size_t o = static_cast<size_t>(s) * static_cast<size_t>(K);
        sc.Phi[o + ps] += sc.Phi[o + ks];
      }
  }

  const auto twist = [&](int f, int j) {
    Vec6 S;
    S.head<3>() = kin.ang(f, j);
    S.tail<3>() = kin.lin(f, j);
    return S;
  };
  const int nr = robot.num_root();
  for (int j = 0; j < n; ++j) {
    const int lj = robot.coord_link[static_cast<size_t>(j)];
    double fd = twist(i, j).dot(sc.W[static_cast<size_t>(lj)]);
    if (j >= nr) fd += joint_limit_penalty(robot.limits[static_cast<size_t>(j)], model.limits, X(j, i)).gradient;
    out.FD(j, i) = fd;
  }
  if (!derivatives) return;

  for (int s = 0; s < 3; ++s) {
    Eigen::Map<Eigen::MatrixXd> Ds = out.jac(i, s);
    Ds.setZero();
    const size_t o = static_cast<size_t>(s) * static_cast<size_t>(K);
    for (int l = 0; l < n; ++l) {
      const int ll = robot.coord_link[static_cast<size_t>(l)];
      const Vec6 Sl = twist(i - s, l);
      for (int j = 0; j < n; ++j) {
        const int lj = robot.coord_link[static_cast<size_t>(j)];
        int deeper = 0;
        if (!model.related_deeper(lj, ll, deeper)) continue;
        Ds(j, l) = twist(i, j).dot(sc.Phi[o + static_cast<size_t>(deeper)] * Sl);
      }
    }
  }

  // Second-order kinematics: the change of coordinate j's own twist when x_l moves (frame i).
  Eigen::Map<Eigen::MatrixXd> D0 = out.jac(i, 0);
  const Eigen::Vector3d p_root = nr ? Eigen::Vector3d(X.col(i).head<3>()) : Eigen::Vector3d::Zero();
  const Eigen::Vector3d w_root = nr ? Eigen::Vector3d(X.col(i).segment<3>(3)) : Eigen::Vector3d::Zero();
  for (int j = 0; j < n; ++j) {
    if (j < 3 && nr) continue;  // root translation twists are constant
    const int lj = robot.coord_link[static_cast<size_t>(j)];
    const Vec6& Wj = sc.W[static_cast<size_t>(lj)];
    const Eigen::Vector3d aj = kin.ang(i, j), vj = kin.lin(i, j);
    for (int l = 0; l < n; ++l) {
      const int ll = robot.coord_link[static_cast<size_t>(l)];
      const bool root_pair = nr && j < 6 && l >= 3 && l < 6;
      Eigen::Vector3d da, dv;
      if (root_pair) {
        // a_j = J_l(w) e_m, v_j = p x a_j: differentiate J_l itself.
        da = so3::left_jacobian_derivative(w_root, l - 3).col(j - 3);
        dv = p_root.cross(da);
      } else {
        const bool moves = (nr && l < 6 && j >= 3) || (ll != lj && robot.is_ancestor_or_self(ll, lj));
        if (!moves || (nr && j < 6 && l >= 6)) continue;
        const Eigen::Vector3d al = kin.ang(i, l), vl = kin.lin(i, l);
        da = al.cross(aj);
        dv = al.cross(vj) + vl.cross(aj);
      }
      D0(j, l) += da.dot(Wj.head<3>()) + dv.dot(Wj.tail<3>());
    }
    if (j >= nr) D0(j, j) += joint_limit_penalty(robot.limits[static_cast<size_t>(j)], model.limits, X(j, i)).hessian;
  }

  // Self-collision cross terms: coordinate l moving link b (l above b) changes W_a, which enters
  // FD[j] for every j above a: D0[j, l] += S_j^T Psi_ab S_l, and symmetrically
  // D0[l, j] += S_l^T Psi_ab^T S_j, the same number.
  const auto chain = [&](int k, std::vector<int>& coords) {
    coords.clear();
    for (; k > 0; k = robot.links[static_cast<size_t>(k)].parent) coords.push_back(robot.links[static_cast<size_t>(k)].coord);
    for (int j = 0; j < nr; ++j) coords.push_back(j);
  };
  for (const size_t e : sc.active) {
    const SelfCollisionLinkPair& lp = model.self_link_pairs[e];
    chain(lp.a, sc.chain_a);
    chain(lp.b, sc.chain_b);
    sc.twist_a.resize(sc.chain_a.size());
    for (size_t p = 0; p < sc.chain_a.size(); ++p) sc.twist_a[p] = twist(i, sc.chain_a[p]);
    const Mat6& Psi = sc.Psi[e];
    for (const int l : sc.chain_b) {
      const Vec6 PS = Psi * twist(i, l);
      for (size_t p = 0; p < sc.chain_a.size(); ++p) {
        const int j = sc.chain_a[p];
        const double d = sc.twist_a[p].dot(PS);
        D0(j, l) += d;
        D0(l, j) += d;
      }
    }
  }
}

void evaluate_dynamics(const DynamicsModel& model, const Eigen::Ref<const Eigen::MatrixXd>& X,
                       const KinematicsBatch& kin, DynamicsBatch& out, bool derivatives, int threads) {
  const int F = static_cast<int>(X.cols());
  out.resize(F, model.robot->num_coords(), static_cast<int>(model.contacts.size()), derivatives);
  if (F < 3) return;
  parallel_for(F - 2, threads, [&](int f) { dynamics_frame(model, X, kin, f + 2, out, derivatives); });
}

}  // namespace trajopt
