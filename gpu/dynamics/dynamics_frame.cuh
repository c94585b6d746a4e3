#pragma once
// One frame of stages 2 and 3 (core/dynamics/dynamics_residual.cpp, dynamics_frame), cut into the work items of
// its phases, so that the kernel (dynamics_residual.cu) runs them over threads with a barrier between phases,
// and a host test can run the same items in the same order. Expression for expression as the CPU, so that both
// agree to rounding. The phases, on a frame scratch (shared memory on the device):
//   0  load      poses R, t of frames i, i-1, i-2 and twists a, v of those frames
//   1  item < K: G_R, G_t and the inertial wrench W_k; < K + C: contact c's force (also written to the outputs);
//              then (self-collision) sphere centres and link bounding-sphere centres
//   2  item < K: W_k minus its contact wrenches, in contact order; then (derivatives) 18 K items (k, s, column):
//              a column of Phi_{k,s}, inertial part then each contact's part in contact order
//   2b item < K (self-collision): link k's pair wrenches and Phi_{k,0} parts, its link pairs' cross maps Psi_ab
//              (scratch psi) and flags; then one item: the list of active link pairs
//   3  per level from the deepest parents up, item < (parents at level) x (6 or 6 + 108): subtree sums of W, Phi
//      (children in decreasing index order, the CPU's order)
//   4  item < n: FD_i[j]; item < 3 n^2 (derivatives): D_{i,s}[j, l] = S_j^T Phi_sub S_l, plus for s = 0 the
//      second-order kinematics term, the joint-limit Hessian and the self-collision cross terms.
//
// Reads: DeviceModelView, X column i, R, t, a, v (frames i-2 .. i). Writes: the frame scratch; FD column i,
// D_{i,s}, force, penetration, position of frame i; psi of frame i.
#include <cstddef>

#include "gpu/dynamics/contact_force.cuh"
#include "gpu/dynamics/joint_limit_penalty.cuh"
#include "gpu/dynamics/self_collision.cuh"
#include "gpu/kinematics/so3.cuh"

namespace trajopt::gpu {

constexpr int kContactDoubles = 27;  // per contact in the scratch: f (3), dP (9), dPp (9), P (3), Pp (3)

// Offsets (in doubles) of one frame's scratch arrays, then (in ints, after them) the self-collision flags.
struct FrameLayout {
  int R, t, a, v, GR, Gt, W, contact, centre, bound, Phi, doubles;
  int flags, active, num_active, ints;
  size_t bytes;
  TRAJOPT_HD FrameLayout(const DeviceModelView& m, bool derivatives) {
    const int K = m.K, n = m.n, C = m.C, S = m.self_enabled ? m.num_self_spheres : 0;
    const int E = m.self_enabled ? m.num_link_pairs : 0, Kb = m.self_enabled ? K : 0;
    R = 0;                   // [s][k][9], s = 0, 1, 2 for frames i, i-1, i-2
    t = R + 27 * K;          // [s][k][3]
    a = t + 9 * K;           // [s][j][3]
    v = a + 9 * n;           // [s][j][3]
    GR = v + 9 * n;          // [k][9]
    Gt = GR + 9 * K;         // [k][3]
    W = Gt + 3 * K;          // [k][6]
    contact = W + 6 * K;     // [c][27]
    centre = contact + kContactDoubles * C;  // [q][3] self-collision sphere centres at frame i
    bound = centre + 3 * S;  // [k][3] centre of link k's self-collision bounding sphere at frame i
    Phi = bound + 3 * Kb;    // [s][k][36], 6x6 column-major
    doubles = Phi + (derivatives ? 108 * K : 0);
    flags = 0;               // [e] link pair e has a nonzero self-collision term
    active = flags + E;      // the active link pairs, ascending
    num_active = active + E;
    ints = num_active + 1;
    bytes = static_cast<size_t>(doubles) * sizeof(double) + static_cast<size_t>(ints) * sizeof(int);
  }
};

// One frame's scratch (pointers into a block of FrameLayout::bytes, 8-byte aligned) and its frame index.
struct FrameScratch {
  int i;
  double *R, *t, *a, *v, *GR, *Gt, *W, *contact, *centre, *bound, *Phi;
  int *flags, *active, *num_active;
  double* psi;  // this frame's Psi_ab [e][36] (global scratch), or null
  TRAJOPT_HD FrameScratch(int frame, double* base, const FrameLayout& L, double* psi_frame)
      : i(frame), R(base + L.R), t(base + L.t), a(base + L.a), v(base + L.v), GR(base + L.GR), Gt(base + L.Gt),
        W(base + L.W), contact(base + L.contact), centre(base + L.centre), bound(base + L.bound), Phi(base + L.Phi),
        flags(reinterpret_cast<int*>(base + L.doubles) + L.flags),
        active(reinterpret_cast<int*>(base + L.doubles) + L.active),
        num_active(reinterpret_cast<int*>(base + L.doubles) + L.num_active), psi(psi_frame) {}
  TRAJOPT_HD M3 rot(const DeviceModelView& m, int s, int k) const { return load33(R + (s * m.K + k) * 9); }
  TRAJOPT_HD V3 pos(const DeviceModelView& m, int s, int k) const { return load3(t + (s * m.K + k) * 3); }
};

// A world twist (al, be) moves a point Q by al x Q + be; column c of that 3x6 map T_Q = (-[Q]x, I).
TRAJOPT_HD V3 point_map_col(const V3& Q, int c) {
  if (c >= 3) return unit3(c - 3);
  return -col(skew(Q), c);
}

// dst (a 6x6 column-major map) += sign * B in its block at (r0, c0).
TRAJOPT_HD void add_block(double* dst, int r0, int c0, const M3& B, double sign) {
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) {
      double& x = dst[(c0 + c) * 6 + r0 + r];
      x = sign > 0.0 ? x + B(r, c) : x - B(r, c);
    }
}

// S_j^T Phi S_l for a 6x6 column-major Phi and twists given as (a, v) halves.
TRAJOPT_HD double twist_map_twist(const double* Phi, const double* aj, const double* vj, const double* al,
                                  const double* vl) {
  const double Sl[6] = {al[0], al[1], al[2], vl[0], vl[1], vl[2]};
  const double Sj[6] = {aj[0], aj[1], aj[2], vj[0], vj[1], vj[2]};
  double PS[6];
  for (int r = 0; r < 6; ++r) {
    double acc = Phi[r] * Sl[0];
    for (int c = 1; c < 6; ++c) acc += Phi[c * 6 + r] * Sl[c];
    PS[r] = acc;
  }
  double val = Sj[0] * PS[0];
  for (int r = 1; r < 6; ++r) val += Sj[r] * PS[r];
  return val;
}

// Phase 0, element e of frame offset s (items: 9K + 3K + 3n per s).
TRAJOPT_HD int load_items(const DeviceModelView& m) { return 3 * (12 * m.K + 3 * m.n); }
TRAJOPT_HD void load_item(const DeviceModelView& m, const FrameScratch& f, int item, const double* __restrict__ Rg,
                          const double* __restrict__ tg, const double* __restrict__ ag,
                          const double* __restrict__ vg) {
  const int K = m.K, n = m.n, per = 12 * K + 3 * n;
  const int s = item / per;
  int e = item % per;
  const size_t fr = static_cast<size_t>(f.i - s);
  if (e < 9 * K) {
    f.R[s * 9 * K + e] = Rg[fr * 9 * K + e];
    return;
  }
  e -= 9 * K;
  if (e < 3 * K) {
    f.t[s * 3 * K + e] = tg[fr * 3 * K + e];
    return;
  }
  e -= 3 * K;
  f.a[s * 3 * n + e] = ag[fr * 3 * n + e];
  f.v[s * 3 * n + e] = vg[fr * 3 * n + e];
}

// Phase 1.
TRAJOPT_HD int phase1_items(const DeviceModelView& m) {
  return m.K + m.C + (m.self_enabled ? m.num_self_spheres + m.K : 0);
}
TRAJOPT_HD void phase1_item(const DeviceModelView& m, const FrameScratch& f, int item, bool derivatives,
                            double* __restrict__ force, double* __restrict__ penetration,
                            double* __restrict__ position) {
  const int K = m.K, C = m.C;
  if (item < K) {
    const int k = item;
    double* W = f.W + 6 * k;
    const double mk = m.mass[k];
    if (mk <= 0.0) {  // a massless link carries no inertia or weight
      for (int r = 0; r < 6; ++r) W[r] = 0.0;
      store33(f.GR + 9 * k, zero33());
      store3(f.Gt + 3 * k, zero3());
      return;
    }
    const double dt2 = m.dt * m.dt;
    const V3 g = load3(m.gravity);
    const M3 M = load33(m.second + 9 * k);
    const V3 sk = load3(m.first + 3 * k);
    const M3 R0 = f.rot(m, 0, k);
    const V3 t0 = f.pos(m, 0, k);
    const M3 DR = (R0 - 2.0 * f.rot(m, 1, k)) + f.rot(m, 2, k);
    const V3 Dt = (t0 - 2.0 * f.pos(m, 1, k)) + f.pos(m, 2, k);
    const M3 GR = (DR * M + outer(Dt, sk)) / dt2 - outer(g, sk);
    const V3 Gt = (DR * sk + mk * Dt) / dt2 - mk * g;
    store3(W, vee(GR * transpose(R0) - R0 * transpose(GR)) + cross(t0, Gt));
    store3(W + 3, Gt);
    store33(f.GR + 9 * k, GR);
    store3(f.Gt + 3 * k, Gt);
    return;
  }
  if (item < K + C) {
    const int c = item - K, k = m.contact_link[c];
    const V3 p = load3(m.contact_p + 3 * c);
    const V3 P = f.rot(m, 0, k) * p + f.pos(m, 0, k);
    const V3 Pp = f.rot(m, 1, k) * p + f.pos(m, 1, k);
    const ContactForce cf = contact_force(m, m.contact_radius[c], P, Pp, derivatives);
    const size_t slot = static_cast<size_t>(f.i) * C + c;
    store3(force + 3 * slot, cf.f);
    penetration[slot] = cf.penetration;
    store3(position + 3 * slot, P);
    double* cc = f.contact + kContactDoubles * c;
    store3(cc, cf.f);
    store33(cc + 3, cf.dP);
    store33(cc + 12, cf.dPp);
    store3(cc + 21, P);
    store3(cc + 24, Pp);
    return;
  }
  const int q = item - K - C, S = m.num_self_spheres;
  if (q < S) {
    const int k = m.self_link[q];
    store3(f.centre + 3 * q, f.rot(m, 0, k) * load3(m.self_p + 3 * q) + f.pos(m, 0, k));
  } else {
    const int k = q - S;
    if (m.bound_radius[k] > 0.0)
      store3(f.bound + 3 * k, f.rot(m, 0, k) * load3(m.bound_center + 3 * k) + f.pos(m, 0, k));
  }
}

// Phase 2.
TRAJOPT_HD int phase2_items(const DeviceModelView& m, bool derivatives) { return m.K + (derivatives ? 18 * m.K : 0); }
TRAJOPT_HD void phase2_item(const DeviceModelView& m, const FrameScratch& f, int item) {
  const int K = m.K;
  if (item < K) {  // contact wrenches (-(P x f), -f) on their link
    const int k = item;
    double* W = f.W + 6 * k;
    for (int q = m.link_contact_begin[k]; q < m.link_contact_begin[k + 1]; ++q) {
      const double* cc = f.contact + kContactDoubles * m.link_contacts[q];
      const V3 fc = load3(cc), P = load3(cc + 21);
      store3(W, load3(W) - cross(P, fc));
      store3(W + 3, load3(W + 3) - fc);
    }
    return;
  }
  const int e = item - K;
  const int k = e / 18, s = (e % 18) / 6, column = e % 6;
  const double csgn = s == 1 ? -2.0 : 1.0;
  V3 top = zero3(), bottom = zero3();
  const double mk = m.mass[k];
  if (mk > 0.0) {
    const double dt2 = m.dt * m.dt;
    const M3 M = load33(m.second + 9 * k);
    const V3 sk = load3(m.first + 3 * k);
    const M3 R0 = f.rot(m, 0, k);
    const V3 t0 = f.pos(m, 0, k);
    V3 al = zero3(), be = zero3();
    (column < 3 ? al : be)[column % 3] = 1.0;
    const M3 dDR = (csgn * skew(al)) * f.rot(m, s, k);
    const V3 dDt = csgn * (cross(al, f.pos(m, s, k)) + be);
    const M3 dGR = (dDR * M + outer(dDt, sk)) / dt2;
    const V3 dGt = (dDR * sk + mk * dDt) / dt2;
    top = vee(dGR * transpose(R0) - R0 * transpose(dGR)) + cross(t0, dGt);
    bottom = dGt;
    if (s == 0) {  // the explicit pose dependence of the wrench for fixed G
      const M3 GR = load33(f.GR + 9 * k);
      const V3 Gt = load3(f.Gt + 3 * k);
      const M3 dR = skew(al) * R0;
      const V3 dtt = cross(al, t0) + be;
      top = top + (vee(GR * transpose(dR) - dR * transpose(GR)) + cross(dtt, Gt));
    }
  }
  if (s < 2) {
    for (int q = m.link_contact_begin[k]; q < m.link_contact_begin[k + 1]; ++q) {
      const double* cc = f.contact + kContactDoubles * m.link_contacts[q];
      const V3 P = load3(cc + 21);
      if (s == 0) {
        const V3 TP = point_map_col(P, column);
        const V3 df0 = load33(cc + 3) * TP;
        top = top + (skew(load3(cc)) * TP - skew(P) * df0);
        bottom = bottom - df0;
      } else {
        const V3 df1 = load33(cc + 12) * point_map_col(load3(cc + 24), column);
        top = top - skew(P) * df1;
        bottom = bottom - df1;
      }
    }
  }
  double* Phi = f.Phi + (s * K + k) * 36 + 6 * column;
  store3(Phi, top);
  store3(Phi + 3, bottom);
}

// Self-collision of link k at frame i (core/dynamics/dynamics_residual.cpp, the P_self block), for k's link pairs in
// ascending order and their sphere pairs in order, with the same broad phase: k's wrench W_k and, with
// derivatives, Phi_{k,0}; the lower link a of a pair also writes the pair's cross map Psi_ab (to psi) and its flag.
TRAJOPT_HD void self_collision_link(const DeviceModelView& m, const FrameScratch& f, int k, bool derivatives) {
  const double margin = m.self_cutoff * m.self_smoothing;
  const double* centre = f.centre;
  const double* bound = f.bound;
  double* W = f.W + 6 * k;
  double* Phi0 = f.Phi + k * 36;  // frame offset s = 0; used only with derivatives
  double* psi = f.psi;
  int* flags = f.flags;
  for (int idx = m.link_pair_begin[k]; idx < m.link_pair_begin[k + 1]; ++idx) {
    const int e = m.link_pairs[idx], a = m.lp_a[e], b = m.lp_b[e];
    const bool side_a = k == a;
    const V3 Bb = load3(bound + 3 * b);
    const double Rb = m.bound_radius[b], reach_ab = m.bound_radius[a] + Rb + margin;
    if (squared_norm(load3(bound + 3 * a) - Bb) > reach_ab * reach_ab) {
      if (side_a) flags[e] = 0;
      continue;
    }
    double Psi[36];
    if (side_a)
      for (int q = 0; q < 36; ++q) Psi[q] = 0.0;
    bool any = false;
    const int begin = m.lp_begin[e], end = m.lp_end[e];
    for (int q = begin; q < end; ++q) {
      const int qa = m.pair_a[q], qb = m.pair_b[q];
      const double rA = m.self_r[qa], rB = m.self_r[qb];
      const V3 ca = load3(centre + 3 * qa), cb = load3(centre + 3 * qb);
      if ((q == begin || m.pair_a[q - 1] != qa) && squared_norm(ca - Bb) > (rA + Rb + margin) * (rA + Rb + margin)) {
        while (q + 1 < end && m.pair_a[q + 1] == qa) ++q;
        continue;
      }
      const V3 d = ca - cb;
      const double reach = rA + rB + margin;
      if (squared_norm(d) > reach * reach) continue;
      const SelfCollisionTerm st = self_collision_pair(m, d, rA + rB, derivatives);
      if (!st.active) continue;
      any = true;
      const V3& gq = st.gradient;
      if (side_a) {
        store3(W, load3(W) + cross(ca, gq));
        store3(W + 3, load3(W + 3) + gq);
      } else {
        store3(W, load3(W) - cross(cb, gq));
        store3(W + 3, load3(W + 3) - gq);
      }
      if (!derivatives) continue;
      const V3& nq = st.normal;
      const double be = st.across, ga = st.along - st.across;
      const M3 I3 = identity33();
      const M3 Sg = skew(gq);
      if (side_a) {
        const V3 ua = cross(ca, nq);
        const M3 Sa = skew(ca);
        add_block(Phi0, 0, 0,
                  ((be * (squared_norm(ca) * I3 - outer(ca, ca)) + outer(ga * ua, ua)) + outer(ca, gq)) -
                      dot(gq, ca) * I3,
                  1.0);
        add_block(Phi0, 0, 3, (be * Sa + outer(ga * ua, nq)) - Sg, 1.0);
        add_block(Phi0, 3, 0, outer(ga * nq, ua) - be * Sa, 1.0);
        add_block(Phi0, 3, 3, st.hessian, 1.0);
        const V3 ub = cross(cb, nq);
        const M3 Sb = skew(cb);
        add_block(Psi, 0, 0, be * (outer(cb, ca) - dot(ca, cb) * I3) - outer(ga * ua, ub), 1.0);
        add_block(Psi, 0, 3, be * Sa + outer(ga * ua, nq), -1.0);
        add_block(Psi, 3, 0, be * Sb - outer(ga * nq, ub), 1.0);
        add_block(Psi, 3, 3, st.hessian, -1.0);
      } else {
        const V3 ub = cross(cb, nq);
        const M3 Sb = skew(cb);
        add_block(Phi0, 0, 0,
                  ((be * (squared_norm(cb) * I3 - outer(cb, cb)) + outer(ga * ub, ub)) - outer(cb, gq)) +
                      dot(gq, cb) * I3,
                  1.0);
        add_block(Phi0, 0, 3, (be * Sb + outer(ga * ub, nq)) + Sg, 1.0);
        add_block(Phi0, 3, 0, outer(ga * nq, ub) - be * Sb, 1.0);
        add_block(Phi0, 3, 3, st.hessian, 1.0);
      }
    }
    if (side_a) {
      const bool on = any && derivatives;
      flags[e] = on ? 1 : 0;
      if (on)
        for (int q = 0; q < 36; ++q) psi[static_cast<size_t>(e) * 36 + q] = Psi[q];
    }
  }
}

// Phase 2b, after all links: the active link pairs in ascending order (one item).
TRAJOPT_HD void active_pairs(const DeviceModelView& m, const FrameScratch& f) {
  int count = 0;
  for (int e = 0; e < m.num_link_pairs; ++e)
    if (f.flags[e]) f.active[count++] = e;
  *f.num_active = count;
}

// Phase 3 at one level: items over (parent at that level, component).
TRAJOPT_HD int subtree_items(const DeviceModelView& m, int level, bool derivatives) {
  return (m.level_begin[level + 1] - m.level_begin[level]) * (derivatives ? 6 + 108 : 6);
}
TRAJOPT_HD void subtree_item(const DeviceModelView& m, const FrameScratch& f, int level, int item, bool derivatives) {
  const int comps = derivatives ? 6 + 108 : 6;
  const int p = m.level_links[m.level_begin[level] + item / comps], e = item % comps;
  double* dst;
  int stride, off;
  if (e < 6) {
    dst = f.W;
    stride = 6;
    off = e;
  } else {
    dst = f.Phi + ((e - 6) / 36) * m.K * 36;
    stride = 36;
    off = (e - 6) % 36;
  }
  double val = dst[p * stride + off];
  for (int q = m.child_begin[p]; q < m.child_begin[p + 1]; ++q) val += dst[m.children[q] * stride + off];
  dst[p * stride + off] = val;
}

// Phase 4: FD_i[j] (x: column i of X).
TRAJOPT_HD double fd_entry(const DeviceModelView& m, const FrameScratch& f, const double* x, int j) {
  const double* W = f.W + 6 * m.coord_link[j];
  const double* aj = f.a + 3 * j;
  const double* vj = f.v + 3 * j;
  double fd = aj[0] * W[0] + aj[1] * W[1] + aj[2] * W[2] + vj[0] * W[3] + vj[1] * W[4] + vj[2] * W[5];
  if (j >= m.nr) fd += joint_limit_penalty(m, j, x[j]).gradient;
  return fd;
}

// Phase 4: entry item = (s * n + l) * n + j of D_i, i.e. D_{i,s}[j, l].
TRAJOPT_HD double d_entry(const DeviceModelView& m, const FrameScratch& f, const double* x, size_t item) {
  const int K = m.K, n = m.n, nr = m.nr;
  const size_t nn = static_cast<size_t>(n) * n;
  const int s = static_cast<int>(item / nn);
  const int l = static_cast<int>((item % nn) / n), j = static_cast<int>(item % n);
  const int ll = m.coord_link[l], lj = m.coord_link[j];
  const double* as = f.a;
  const double* vs = f.v;
  double val = 0.0;
  int deeper = -1;
  if (m.ancestor[lj * K + ll]) {
    deeper = ll;
  } else if (m.ancestor[ll * K + lj]) {
    deeper = lj;
  }
  if (deeper >= 0)
    val = twist_map_twist(f.Phi + (s * K + deeper) * 36, as + 3 * j, vs + 3 * j, as + 3 * (s * n + l),
                          vs + 3 * (s * n + l));
  if (s != 0) return val;
  // Second-order kinematics: the change of coordinate j's own twist when x_l moves (frame i).
  if (!(nr && j < 3)) {
    const bool root_pair = nr && j < 6 && l >= 3 && l < 6;
    bool add = true;
    V3 da = zero3(), dv = zero3();
    if (root_pair) {
      da = col(so3::left_jacobian_derivative(load3(x + 3), l - 3), j - 3);
      dv = cross(load3(x), da);
    } else {
      const bool moves = (nr && l < 6 && j >= 3) || (ll != lj && m.ancestor[ll * K + lj]);
      if (!moves || (nr && j < 6 && l >= 6)) {
        add = false;
      } else {
        const V3 aj = load3(as + 3 * j), vj = load3(vs + 3 * j);
        const V3 al = load3(as + 3 * l), vl = load3(vs + 3 * l);
        da = cross(al, aj);
        dv = cross(al, vj) + cross(vl, aj);
      }
    }
    if (add) {
      const double* W = f.W + 6 * lj;
      val += dot(da, load3(W)) + dot(dv, load3(W + 3));
    }
  }
  if (j == l && j >= nr) val += joint_limit_penalty(m, j, x[j]).hessian;
  // Self-collision cross terms: coordinate l above link b moving W_a for j above a, and (j <-> l).
  if (m.self_enabled) {
    for (int q = 0; q < *f.num_active; ++q) {
      const int e = f.active[q], a = m.lp_a[e], b = m.lp_b[e];
      const double* Psi = f.psi + static_cast<size_t>(e) * 36;
      const bool j_a = j < nr || m.ancestor[lj * K + a], l_b = l < nr || m.ancestor[ll * K + b];
      const bool l_a = l < nr || m.ancestor[ll * K + a], j_b = j < nr || m.ancestor[lj * K + b];
      if (j_a && l_b) val += twist_map_twist(Psi, as + 3 * j, vs + 3 * j, as + 3 * l, vs + 3 * l);
      if (l_a && j_b) val += twist_map_twist(Psi, as + 3 * l, vs + 3 * l, as + 3 * j, vs + 3 * j);
    }
  }
  return val;
}

}  // namespace trajopt::gpu
