#pragma once
// The objective terms of core/optim/residual_terms.cpp, ported one to one for a thread block
// that owns one frame i: each term gives one residual row (term_value) or one Jacobian entry
// (term_jacobian, column col of [d r / d x_i, d x_{i-1}, d x_{i-2}]) at a time, so that the
// block's threads spread the frame's m rows and m x 3n entries, after a short per-frame
// preparation (term_prework: the subtree first moments of com_velocity, the frame origin of
// frame_target, R_i R_{i-1}^T of root_velocity, each contact sphere's rows and 3x3 derivative
// blocks of contact_slip) into the block's scratch. Value and Jacobian of
// each term sit side by side, in the order of residual_terms.cpp, with the same formulas and
// operation order (results agree with the CPU to rounding).
//
// Compiles as CUDA (host and device) and as plain C++ (host only): the host build runs the same
// code in tests, one thread doing the whole block's work (frame_prework / frame_values /
// frame_jacobian with tid 0 of 1).
#include <cmath>
#include <cstddef>

#if !defined(__CUDACC__)
#include <cuda_runtime_api.h>  // __host__, __device__, __forceinline__ for terrain.cuh in a host compiler
#endif

#include "core/optim/term_spec.hpp"
#include "gpu/dynamics/terrain.cuh"  // contact_slip: the dynamics' terrain distance, shared
#include "gpu/model/device_model.hpp"

#if defined(__CUDACC__)
#define TRAJOPT_TERM_HD __host__ __device__
#else
#define TRAJOPT_TERM_HD
#endif

namespace trajopt::gpu {

// One term as the device reads it (built from TermSpec by device_term_table.hpp).
struct DeviceTerm {
  int type = 0;           // static_cast<int>(TermType)
  int rows = 0;           // rows of r_i
  int row0 = 0;           // its first row in r_i
  int scratch = 0;        // offset of its per-frame scratch in the block's scratch (doubles)
  double sw = 0.0;        // sqrt(weight)
  // root_velocity: velocity (0..2) [m/s], yaw rate (3) [rad/s], initial yaw (4) [rad];
  // com_velocity: velocity (0..2); root_height: height (0) [m]; heading: yaw (0), rate (1).
  double p[5] = {0.0, 0.0, 0.0, 0.0, 0.0};
  int has_rate = 0;       // root_velocity: the yaw-rate row exists
  double ramp = 0.0;      // root_velocity, com_velocity, heading: the target's start-up ramp [s]
  int link = 0;           // frame_target: the link the frame is attached to
  double frame_t[3] = {0.0, 0.0, 0.0};  // frame_target: the frame origin in that link [m]
  int count = 0;          // frame_target: waypoints; contact_slip: spheres (rows / 3), its p[0]: 1 / load scale [1/N];
                          // slip_limit: spheres (rows), p[0] as contact_slip, p[1]: the allowed speed [m/s]
  int aux_i = 0;          // frame_target: waypoint frames (count), then per coordinate 1 if it moves the link (n)
  int aux_d = 0;          // frame_target: targets (3 count) [m]; nominal_pose: q (rows); torque_limit: efforts (rows);
                          // joint_limit: lower (rows), upper (rows), limited 1/0 (rows); its p[0]: smoothing eps;
                          // speed_limit: velocity limits (rows / 2)
};

// What a term reads at frame i: the robot constants and the frame-major batches, in the layouts
// of KinematicsBatch / DynamicsBatch (all column-major doubles).
struct FrameData {
  int i = 2, n = 0, K = 0, nr = 0;
  double dt = 0.0;                         // [s]
  const double* X = nullptr;               // n x F
  const double* R = nullptr;               // [(f K + k) 9 + col 3 + row]
  const double* t = nullptr;               // [(f K + k) 3 + r] [m]
  const double* a = nullptr;               // [(f n + j) 3 + r]
  const double* v = nullptr;               // [(f n + j) 3 + r]
  const double* FD = nullptr;              // n x F
  const double* D = nullptr;               // [((i 3 + s) n n) + col n + row]
  const int* coord_link = nullptr;         // [n]
  const int* parent = nullptr;             // [K], -1 for the root
  const double* mass = nullptr;            // [K] [kg]
  const double* first_moment = nullptr;    // [3 K] s = m c in the link frame [kg m]
  const int* aux_i = nullptr;
  const double* aux_d = nullptr;
  // contact_slip: the dynamics model (gpu/model/device_model.hpp: its contact spheres, ancestor
  // table and terrain; device memory on the device, host memory in the host tests; null when no
  // term reads it), and the contact model's current smoothing eps [m], which the continuation
  // changes between solves, and its stiffness k [N/m] (the model's own contact parameters are
  // not read).
  const DeviceModelView* model = nullptr;
  double contact_smoothing = 0.0;
  double contact_stiffness = 0.0;
};

namespace terms {

// ---- accessors ----
TRAJOPT_TERM_HD inline double X(const FrameData& c, int row, int f) { return c.X[static_cast<size_t>(f) * c.n + row]; }
TRAJOPT_TERM_HD inline const double* rot(const FrameData& c, int f, int k) { return c.R + (static_cast<size_t>(f) * c.K + k) * 9; }
TRAJOPT_TERM_HD inline const double* pos(const FrameData& c, int f, int k) { return c.t + (static_cast<size_t>(f) * c.K + k) * 3; }
TRAJOPT_TERM_HD inline const double* ang(const FrameData& c, int f, int j) { return c.a + (static_cast<size_t>(f) * c.n + j) * 3; }
TRAJOPT_TERM_HD inline const double* lin(const FrameData& c, int f, int j) { return c.v + (static_cast<size_t>(f) * c.n + j) * 3; }
TRAJOPT_TERM_HD inline double FD(const FrameData& c, int row) { return c.FD[static_cast<size_t>(c.i) * c.n + row]; }
// D_{i,s}(row, col).
TRAJOPT_TERM_HD inline double D(const FrameData& c, int s, int row, int col) {
  return c.D[(static_cast<size_t>(c.i) * 3 + s) * c.n * c.n + static_cast<size_t>(col) * c.n + row];
}
// Component r of a x b (Eigen's cross).
TRAJOPT_TERM_HD inline double cross(const double* a, const double* b, int r) {
  return r == 0 ? a[1] * b[2] - a[2] * b[1] : r == 1 ? a[2] * b[0] - a[0] * b[2] : a[0] * b[1] - a[1] * b[0];
}
// so3::skew(a)(r, c).
TRAJOPT_TERM_HD inline double skew(const double* a, int r, int c) {
  if (r == c) return 0.0;
  if (r == 0) return c == 1 ? -a[2] : a[1];
  if (r == 1) return c == 0 ? a[2] : -a[0];
  return c == 0 ? -a[1] : a[0];
}
// Stable softplus and logistic (core/dynamics/contact_force.cpp).
TRAJOPT_TERM_HD inline double softplus(double z) { return z > 0.0 ? z + ::log1p(::exp(-z)) : ::log1p(::exp(z)); }
TRAJOPT_TERM_HD inline double logistic(double z) {
  return z >= 0.0 ? 1.0 / (1.0 + ::exp(-z)) : ::exp(z) / (1.0 + ::exp(z));
}
// The start-up ramp of velocity targets, s(t) and its integral D(t) (core/optim/velocity_ramp.hpp).
TRAJOPT_TERM_HD inline double ramp_factor(double t, double T) {
  if (!(T > 0.0) || t >= T) return 1.0;
  const double u = t / T > 0.0 ? t / T : 0.0;
  return u * u * (3.0 - 2.0 * u);
}
TRAJOPT_TERM_HD inline double ramp_distance(double t, double T) {
  if (!(T > 0.0)) return t;
  if (t >= T) return t - 0.5 * T;
  const double u = t / T > 0.0 ? t / T : 0.0;
  return T * u * u * u * (1.0 - 0.5 * u);
}
// The column col of the 3n Jacobian columns: block s (x_{i-s}) and coordinate l.
struct Column {
  int s, l;
};
TRAJOPT_TERM_HD inline Column column(const FrameData& c, int col) { return {col / c.n, col % c.n}; }

// ---- torque: u_i = FD_i[actuated rows] [N m]; J = the same rows of D_{i,s} ----
TRAJOPT_TERM_HD inline double torque_value(const FrameData& c, const DeviceTerm& t, int row) {
  return t.sw * FD(c, c.n - t.rows + row);
}
TRAJOPT_TERM_HD inline double torque_jacobian(const FrameData& c, const DeviceTerm& t, int row, int col) {
  const Column k = column(c, col);
  return t.sw * D(c, k.s, c.n - t.rows + row, k.l);
}

// ---- torque_limit: r_j = sw eps (sp((u - e)/eps) - sp((-u - e)/eps)), eps = 0.05 e [N m] ----
// The value pass keeps du = d r_j / d u_j in the term's scratch (one per row) for the Jacobian.
TRAJOPT_TERM_HD inline double torque_limit_value(const FrameData& c, const DeviceTerm& t, double* s, int row) {
  const double e = c.aux_d[t.aux_d + row];
  if (!(e > 0.0)) {
    s[row] = 0.0;
    return 0.0;
  }
  const double eps = 0.05 * e, u = FD(c, c.nr + row);
  s[row] = t.sw * (logistic((u - e) / eps) + logistic((-u - e) / eps));
  return t.sw * eps * (softplus((u - e) / eps) - softplus((-u - e) / eps));
}
TRAJOPT_TERM_HD inline double torque_limit_jacobian(const FrameData& c, const DeviceTerm& t, const double* s, int row, int col) {
  const double e = c.aux_d[t.aux_d + row];
  if (!(e > 0.0)) return 0.0;
  const Column k = column(c, col);
  return s[row] * D(c, k.s, c.nr + row, k.l);
}

// ---- root_wrench: FD_i[root rows] [N, N m] ----
TRAJOPT_TERM_HD inline double root_wrench_value(const FrameData& c, const DeviceTerm& t, int row) { return t.sw * FD(c, row); }
TRAJOPT_TERM_HD inline double root_wrench_jacobian(const FrameData& c, const DeviceTerm& t, int row, int col) {
  const Column k = column(c, col);
  return t.sw * D(c, k.s, row, k.l);
}

// ---- root_velocity: (p_i - p_{i-1})/dt - target [m/s]; with a yaw rate the fourth row
// omega_z(Q) - rate, Q = R_i R_{i-1}^T, omega_z(M) = (M(1,0) - M(0,1))/2/dt [rad/s].
// Scratch: the target (3), then Q (9, column-major).
TRAJOPT_TERM_HD inline void root_velocity_prework(const FrameData& c, const DeviceTerm& t, double* s) {
  const double sr = ramp_factor(c.i * c.dt, t.ramp);
  const double v[3] = {sr * t.p[0], sr * t.p[1], sr * t.p[2]};
  if (t.has_rate) {
    // Eigen's AngleAxis(psi, e_z) as a matrix, times v.
    const double psi = t.p[4] + t.p[3] * ramp_distance(c.i * c.dt, t.ramp);
    const double cs = ::cos(psi), sn = ::sin(psi), c1 = 1.0 - cs;
    const double A[9] = {cs, sn, 0.0, -sn, cs, 0.0, 0.0, 0.0, c1 + cs};  // column-major, as Eigen forms it
    for (int r = 0; r < 3; ++r) s[r] = A[r] * v[0] + A[3 + r] * v[1] + A[6 + r] * v[2];
    const double* Ri = rot(c, c.i, 0);
    const double* Rp = rot(c, c.i - 1, 0);
    for (int col = 0; col < 3; ++col)
      for (int r = 0; r < 3; ++r) s[3 + col * 3 + r] = Ri[r] * Rp[col] + Ri[3 + r] * Rp[3 + col] + Ri[6 + r] * Rp[6 + col];
  } else {
    for (int r = 0; r < 3; ++r) s[r] = v[r];
  }
}
TRAJOPT_TERM_HD inline double omega_z(const FrameData& c, double m10, double m01) { return 0.5 * (m10 - m01) / c.dt; }
TRAJOPT_TERM_HD inline double root_velocity_value(const FrameData& c, const DeviceTerm& t, const double* s, int row) {
  if (row < 3) return t.sw * ((X(c, row, c.i) - X(c, row, c.i - 1)) / c.dt - s[row]);
  const double* Q = s + 3;
  return t.sw * (omega_z(c, Q[1], Q[3]) - ramp_factor(c.i * c.dt, t.ramp) * t.p[3]);
}
TRAJOPT_TERM_HD inline double root_velocity_jacobian(const FrameData& c, const DeviceTerm& t, const double* s, int row, int col) {
  const int n = c.n;
  if (row < 3) {
    if (col < 3) return t.sw / c.dt * (col == row ? 1.0 : 0.0);
    if (col >= n && col < n + 3) return -t.sw / c.dt * (col - n == row ? 1.0 : 0.0);
    return 0.0;
  }
  const double* Q = s + 3;  // Q(r, k) = Q[k * 3 + r]
  // (M)(1,0) and (M)(0,1) of M = [a_m] Q (frame i) or M = -Q [a'_m] (frame i-1).
  if (col >= 3 && col < 6) {
    const double* am = ang(c, c.i, col);
    const double m10 = skew(am, 1, 0) * Q[0] + skew(am, 1, 1) * Q[1] + skew(am, 1, 2) * Q[2];
    const double m01 = skew(am, 0, 0) * Q[3] + skew(am, 0, 1) * Q[4] + skew(am, 0, 2) * Q[5];
    return t.sw * omega_z(c, m10, m01);
  }
  if (col >= n + 3 && col < n + 6) {
    const double* am = ang(c, c.i - 1, col - n);
    const double m10 = -Q[1] * skew(am, 0, 0) + -Q[4] * skew(am, 1, 0) + -Q[7] * skew(am, 2, 0);
    const double m01 = -Q[0] * skew(am, 0, 1) + -Q[3] * skew(am, 1, 1) + -Q[6] * skew(am, 2, 1);
    return t.sw * omega_z(c, m10, m01);
  }
  return 0.0;
}

// ---- com_velocity: (com_i - com_{i-1})/dt - target [m/s], com = S1_root / M; with S1 the
// subtree first moments, d com / d x_j = (a_j x S1_j + m_j v_j) / M.
// Scratch, per frame f = i - part (part 0, 1): S1 (3 K) then the subtree masses m (K).
TRAJOPT_TERM_HD inline int com_scratch(const FrameData& c) { return 8 * c.K; }
TRAJOPT_TERM_HD inline void com_velocity_prework(const FrameData& c, double* s, int part) {
  const int K = c.K, f = c.i - part;
  double* S1 = s + part * 4 * K;
  double* m = S1 + 3 * K;
  for (int k = 0; k < K; ++k) {
    S1[3 * k] = S1[3 * k + 1] = S1[3 * k + 2] = 0.0;
    m[k] = 0.0;
  }
  for (int k = K - 1; k >= 0; --k) {
    const double* Rk = rot(c, f, k);
    const double* tk = pos(c, f, k);
    const double* sk = c.first_moment + 3 * k;
    for (int r = 0; r < 3; ++r) S1[3 * k + r] += (Rk[r] * sk[0] + Rk[3 + r] * sk[1] + Rk[6 + r] * sk[2]) + c.mass[k] * tk[r];
    m[k] += c.mass[k];
    if (k > 0) {
      const int p = c.parent[k];
      for (int r = 0; r < 3; ++r) S1[3 * p + r] += S1[3 * k + r];
      m[p] += m[k];
    }
  }
}
TRAJOPT_TERM_HD inline double com_velocity_value(const FrameData& c, const DeviceTerm& t, const double* s, int row) {
  const double* S1i = s;
  const double* S1p = s + 4 * c.K;
  const double M = S1i[3 * c.K];  // m_i[0]
  return t.sw * ((S1i[row] - S1p[row]) / (M * c.dt) - ramp_factor(c.i * c.dt, t.ramp) * t.p[row]);
}
TRAJOPT_TERM_HD inline double com_velocity_jacobian(const FrameData& c, const DeviceTerm& t, const double* s, int row, int col) {
  const int n = c.n;
  if (col >= 2 * n) return 0.0;
  const int part = col / n, j = col % n;
  const double* S1 = s + part * 4 * c.K;
  const double* m = S1 + 3 * c.K;
  const double M = s[3 * c.K];
  const int lj = c.coord_link[j];
  const int f = c.i - part;
  const double e = cross(ang(c, f, j), S1 + 3 * lj, row) + m[lj] * lin(c, f, j)[row];
  return (part == 0 ? t.sw / (M * c.dt) : -t.sw / (M * c.dt)) * e;
}

// ---- root_height: p_z - h [m] ----
TRAJOPT_TERM_HD inline double root_height_value(const FrameData& c, const DeviceTerm& t) { return t.sw * (X(c, 2, c.i) - t.p[0]); }
TRAJOPT_TERM_HD inline double root_height_jacobian(const DeviceTerm& t, int col) { return col == 2 ? t.sw : 0.0; }

// ---- upright: (R e_z)_xy of the root [-]; d(R e)/dw_m = a_m x (R e) ----
TRAJOPT_TERM_HD inline double upright_value(const FrameData& c, const DeviceTerm& t, int row) { return t.sw * rot(c, c.i, 0)[6 + row]; }
TRAJOPT_TERM_HD inline double upright_jacobian(const FrameData& c, const DeviceTerm& t, int row, int col) {
  if (col < 3 || col >= 6) return 0.0;
  return t.sw * cross(ang(c, c.i, col), rot(c, c.i, 0) + 6, row);
}

// ---- heading: (R e_x)_xy - (cos psi, sin psi) [-], psi = yaw + rate t ----
TRAJOPT_TERM_HD inline double heading_value(const FrameData& c, const DeviceTerm& t, int row) {
  const double psi = t.p[0] + t.p[1] * ramp_distance(c.i * c.dt, t.ramp);
  return t.sw * (rot(c, c.i, 0)[row] - (row == 0 ? ::cos(psi) : ::sin(psi)));
}
TRAJOPT_TERM_HD inline double heading_jacobian(const FrameData& c, const DeviceTerm& t, int row, int col) {
  if (col < 3 || col >= 6) return 0.0;
  return t.sw * cross(ang(c, c.i, col), rot(c, c.i, 0), row);
}

// ---- frame_target: P - target at the waypoint frames [m]; d P / d x_j = a_j x P + v_j for the
// coordinates that move the frame's link. Scratch: P (3), the waypoint index (-1: inactive).
TRAJOPT_TERM_HD inline void frame_target_prework(const FrameData& c, const DeviceTerm& t, double* s) {
  int w = -1;
  for (int k = 0; k < t.count; ++k)
    if (c.aux_i[t.aux_i + k] == c.i) {
      w = k;
      break;
    }
  s[3] = w;
  if (w < 0) return;
  const double* R = rot(c, c.i, t.link);
  const double* p = pos(c, c.i, t.link);
  for (int r = 0; r < 3; ++r) s[r] = (R[r] * t.frame_t[0] + R[3 + r] * t.frame_t[1] + R[6 + r] * t.frame_t[2]) + p[r];
}
TRAJOPT_TERM_HD inline double frame_target_value(const FrameData& c, const DeviceTerm& t, const double* s, int row) {
  const int w = static_cast<int>(s[3]);
  if (w < 0) return 0.0;
  return t.sw * (s[row] - c.aux_d[t.aux_d + 3 * w + row]);
}
TRAJOPT_TERM_HD inline double frame_target_jacobian(const FrameData& c, const DeviceTerm& t, const double* s, int row, int col) {
  if (static_cast<int>(s[3]) < 0 || col >= c.n || !c.aux_i[t.aux_i + t.count + col]) return 0.0;
  return t.sw * (cross(ang(c, c.i, col), s, row) + lin(c, c.i, col)[row]);
}

// ---- nominal_pose: joint coordinates - q_nominal [rad or m] ----
TRAJOPT_TERM_HD inline double nominal_pose_value(const FrameData& c, const DeviceTerm& t, int row) {
  return t.sw * (X(c, c.n - t.rows + row, c.i) - c.aux_d[t.aux_d + row]);
}
TRAJOPT_TERM_HD inline double nominal_pose_jacobian(const FrameData& c, const DeviceTerm& t, int row, int col) {
  return col == c.nr + row ? t.sw : 0.0;
}

// ---- joint_limit: sp(q - upper) - sp(lower - q), sp(z) = eps softplus(z / eps) [rad or m] ----
TRAJOPT_TERM_HD inline double joint_limit_value(const FrameData& c, const DeviceTerm& t, int row) {
  const double* a = c.aux_d + t.aux_d;
  if (a[2 * t.rows + row] == 0.0) return 0.0;
  const double eps = t.p[0], q = X(c, c.nr + row, c.i);
  return t.sw * eps * (softplus((q - a[t.rows + row]) / eps) - softplus((a[row] - q) / eps));
}
TRAJOPT_TERM_HD inline double joint_limit_jacobian(const FrameData& c, const DeviceTerm& t, int row, int col) {
  const double* a = c.aux_d + t.aux_d;
  if (col != c.nr + row || a[2 * t.rows + row] == 0.0) return 0.0;
  const double eps = t.p[0], q = X(c, c.nr + row, c.i);
  return t.sw * (logistic((q - a[t.rows + row]) / eps) + logistic((a[row] - q) / eps));
}

// ---- speed_limit: r = sw eps (sp((v - s)/eps) - sp((-v - s)/eps)), v = (q - q_prev) / dt, eps = 0.05 s [rad/s] ----
// Rows [0, na): frame i's speeds; rows [na, 2 na): frame i-1's, at i = 2 only (core/optim/speed_limit_term.cpp).
TRAJOPT_TERM_HD inline double speed_limit_value(const FrameData& c, const DeviceTerm& t, int row) {
  const int na = t.rows / 2, part = row / na, j = row % na;
  const double s = c.aux_d[t.aux_d + j];
  if ((part == 1 && c.i != 2) || !(s > 0.0)) return 0.0;
  const int a = c.nr + j, newer = c.i - part;
  const double eps = 0.05 * s, v = (X(c, a, newer) - X(c, a, newer - 1)) / c.dt;
  return t.sw * eps * (softplus((v - s) / eps) - softplus((-v - s) / eps));
}
TRAJOPT_TERM_HD inline double speed_limit_jacobian(const FrameData& c, const DeviceTerm& t, int row, int col) {
  const int na = t.rows / 2, part = row / na, j = row % na;
  const double s = c.aux_d[t.aux_d + j];
  const Column k = column(c, col);
  if ((part == 1 && c.i != 2) || !(s > 0.0) || k.l != c.nr + j || (k.s != part && k.s != part + 1)) return 0.0;
  const int a = c.nr + j, newer = c.i - part;
  const double eps = 0.05 * s, v = (X(c, a, newer) - X(c, a, newer - 1)) / c.dt;
  const double dv = t.sw * (logistic((v - s) / eps) + logistic((-v - s) / eps)) / c.dt;
  return k.s == part ? dv : -dv;
}

// ---- contact_slip: sqrt(w) g v_t per contact sphere k < count [m/s] ----
// P = R p + t of the sphere's centre at frames i and i-1, v = (P - P_{i-1}) / dt, v_t = (I - n n^T) v,
// g = 1 - exp(-lambda / L), lambda = k eps softplus(d / eps), d = radius - phi(P), phi and n the
// terrain's distance and normal at P (gpu/dynamics/terrain.cuh, as the dynamics evaluates them),
// L the load scale (core/optim/contact_slip_term.cpp says why). d P / d x_j = a_j x P + v_j for
// the coordinates that move the sphere's link (at frame i-1 with its twists and P_{i-1}).
// Scratch per sphere, one preparation task each: P (3), P_{i-1} (3), r (3), then d r / d P and
// d r / d P_{i-1} (9 each, column-major).
constexpr int kSlipScratch = 27;
TRAJOPT_TERM_HD inline void slip_centre(const FrameData& c, int f, int link, const double* p, double* P) {
  const double* R = rot(c, f, link);
  const double* t = pos(c, f, link);
  for (int r = 0; r < 3; ++r) P[r] = (R[r] * p[0] + R[3 + r] * p[1] + R[6 + r] * p[2]) + t[r];
}
// A sphere's slip state at frame i, shared by contact_slip and slip_limit: writes P and P_{i-1}
// to o[0..5]; returns g, d g / d P, v_t, T and d v_t / d P (d v_t / d P_{i-1} = -T / dt).
struct SphereSlip {
  double gate;
  V3 dgate, vt;
  M3 T, dvt_dP;
};
TRAJOPT_TERM_HD inline SphereSlip sphere_slip(const FrameData& c, double inv_load, int k, double* o) {
  const DeviceModelView& m = *c.model;
  const int link = m.contact_link[k];
  slip_centre(c, c.i, link, m.contact_p + 3 * k, o);
  slip_centre(c, c.i - 1, link, m.contact_p + 3 * k, o + 3);
  const V3 P = load3(o), Pp = load3(o + 3);
  const DistanceSample g = terrain_distance(m, P);
  const double eps = c.contact_smoothing, kL = c.contact_stiffness * inv_load;
  const double d = m.contact_radius[k] - g.phi;
  const double e = ::exp(-kL * eps * softplus(d / eps));  // exp(-lambda / L)
  SphereSlip q;
  q.gate = 1.0 - e;
  // d g / d P = -g'(d) dphi^T, g' = e k logistic(d / eps) / L; d v_t / d P (n depends on P too).
  q.dgate = (-e * kL * logistic(d / eps)) * g.dphi;
  const V3 v = (P - Pp) / c.dt;
  q.T = identity33() - outer(g.n, g.n);
  q.vt = q.T * v;
  q.dvt_dP = (q.T / c.dt - dot(g.n, v) * g.dn) - outer(g.n, transpose_times(g.dn, v));
  return q;
}
// d P / d x_l for Jacobian column k of sphere `sphere` (P at o + 3 k.s, frame i - k.s), or false
// where the coordinate does not move the sphere's link (or the column is frame i-2's).
TRAJOPT_TERM_HD inline bool sphere_point_derivative(const FrameData& c, const Column& k, int sphere, const double* o,
                                                    double* dP) {
  const DeviceModelView& m = *c.model;
  if (k.s == 2 || !m.ancestor[static_cast<size_t>(m.coord_link[k.l]) * m.K + m.contact_link[sphere]]) return false;
  const double* P = o + 3 * k.s;
  const double* a = ang(c, c.i - k.s, k.l);
  const double* v = lin(c, c.i - k.s, k.l);
  for (int r = 0; r < 3; ++r) dP[r] = cross(a, P, r) + v[r];
  return true;
}
TRAJOPT_TERM_HD inline void contact_slip_prework(const FrameData& c, const DeviceTerm& t, double* s, int k) {
  double* o = s + kSlipScratch * k;
  const SphereSlip q = sphere_slip(c, t.p[0], k, o);
  store3(o + 6, (t.sw * q.gate) * q.vt);
  store33(o + 9, t.sw * (outer(q.vt, q.dgate) + q.gate * q.dvt_dP));
  store33(o + 18, ((-t.sw * q.gate) * q.T) / c.dt);
}
TRAJOPT_TERM_HD inline double contact_slip_value(const double* s, int row) { return s[kSlipScratch * (row / 3) + 6 + row % 3]; }
TRAJOPT_TERM_HD inline double contact_slip_jacobian(const FrameData& c, const double* s, int row, int col) {
  const Column k = column(c, col);
  const int sphere = row / 3, r = row % 3;
  const double* o = s + kSlipScratch * sphere;
  double dP[3];
  if (!sphere_point_derivative(c, k, sphere, o, dP)) return 0.0;
  const double* A = o + 9 + 9 * k.s;        // d r / d P or d r / d P_{i-1}
  return A[r] * dP[0] + A[3 + r] * dP[1] + A[6 + r] * dP[2];
}

// ---- slip_limit: sqrt(w) g eps softplus((u - s) / eps) per contact sphere k < count [m/s] ----
// u = sqrt(|v_t|^2 + eta^2), eps = 0.05 s, eta = 0.1 s, with P, v_t, g as contact_slip has them
// (core/optim/slip_limit_term.cpp says why). p[0]: 1 / load scale [1/N], p[1]: s [m/s].
// Scratch per sphere, one preparation task each: P (3), P_{i-1} (3), r (1), d r / d P (3),
// d r / d P_{i-1} (3).
constexpr int kSlipLimitScratch = 13;
TRAJOPT_TERM_HD inline void slip_limit_prework(const FrameData& c, const DeviceTerm& t, double* s, int k) {
  double* o = s + kSlipLimitScratch * k;
  const SphereSlip q = sphere_slip(c, t.p[0], k, o);
  const double speed = t.p[1], es = kSlipLimitSmoothing * speed, eta = kSlipLimitSpeedFloor * speed;
  const double u = ::sqrt(dot(q.vt, q.vt) + eta * eta);
  const double e = es * softplus((u - speed) / es);
  o[6] = t.sw * q.gate * e;
  // d r / d P = sqrt(w) (e d g / d P + g (d e / d v_t) d v_t / d P), d e / d v_t = logistic((u - s) / eps) v_t / u
  // (as rows); d r / d P_{i-1} = -sqrt(w) g (d e / d v_t) T / dt.
  const V3 de = (logistic((u - speed) / es) / u) * q.vt;
  store3(o + 7, t.sw * (q.gate * transpose_times(q.dvt_dP, de) + e * q.dgate));
  store3(o + 10, (-t.sw * q.gate / c.dt) * transpose_times(q.T, de));
}
TRAJOPT_TERM_HD inline double slip_limit_value(const double* s, int row) { return s[kSlipLimitScratch * row + 6]; }
TRAJOPT_TERM_HD inline double slip_limit_jacobian(const FrameData& c, const double* s, int row, int col) {
  const Column k = column(c, col);
  const double* o = s + kSlipLimitScratch * row;
  double dP[3];
  if (!sphere_point_derivative(c, k, row, o, dP)) return 0.0;
  const double* A = o + 7 + 3 * k.s;        // d r / d P or d r / d P_{i-1}
  return A[0] * dP[0] + A[1] * dP[1] + A[2] * dP[2];
}

// ---- smoothness: (x_i - 2 x_{i-1} + x_{i-2}) / dt^2 [per s^2] ----
TRAJOPT_TERM_HD inline double smoothness_value(const FrameData& c, const DeviceTerm& t, int row) {
  const double k = t.sw / (c.dt * c.dt);
  return k * (X(c, row, c.i) - 2.0 * X(c, row, c.i - 1) + X(c, row, c.i - 2));
}
TRAJOPT_TERM_HD inline double smoothness_jacobian(const FrameData& c, const DeviceTerm& t, int row, int col) {
  const Column k = column(c, col);
  if (k.l != row) return 0.0;
  return t.sw / (c.dt * c.dt) * (k.s == 1 ? -2.0 : 1.0);
}

}  // namespace terms

// ---- dispatch by type ----

// Scratch doubles a term needs per frame, and how many independent preparation tasks it has.
TRAJOPT_TERM_HD inline int term_scratch(const FrameData& c, const DeviceTerm& t) {
  switch (static_cast<TermType>(t.type)) {
    case TermType::TorqueLimit: return t.rows;
    case TermType::RootVelocity: return 12;
    case TermType::ComVelocity: return terms::com_scratch(c);
    case TermType::FrameTarget: return 4;
    case TermType::ContactSlip: return terms::kSlipScratch * t.count;
    case TermType::SlipLimit: return terms::kSlipLimitScratch * t.count;
    default: return 0;
  }
}
TRAJOPT_TERM_HD inline int term_prework_tasks(const DeviceTerm& t) {
  switch (static_cast<TermType>(t.type)) {
    case TermType::RootVelocity:
    case TermType::FrameTarget: return 1;
    case TermType::ComVelocity: return 2;  // frames i and i-1
    case TermType::ContactSlip:
    case TermType::SlipLimit: return t.count;  // one per sphere
    default: return 0;
  }
}
TRAJOPT_TERM_HD inline void term_prework(const FrameData& c, const DeviceTerm& t, double* s, int part) {
  switch (static_cast<TermType>(t.type)) {
    case TermType::RootVelocity: terms::root_velocity_prework(c, t, s); break;
    case TermType::ComVelocity: terms::com_velocity_prework(c, s, part); break;
    case TermType::FrameTarget: terms::frame_target_prework(c, t, s); break;
    case TermType::ContactSlip: terms::contact_slip_prework(c, t, s, part); break;
    case TermType::SlipLimit: terms::slip_limit_prework(c, t, s, part); break;
    default: break;
  }
}
// Row `row` of the term's residual (s: the term's scratch).
TRAJOPT_TERM_HD inline double term_value(const FrameData& c, const DeviceTerm& t, double* s, int row) {
  switch (static_cast<TermType>(t.type)) {
    case TermType::Torque: return terms::torque_value(c, t, row);
    case TermType::TorqueLimit: return terms::torque_limit_value(c, t, s, row);
    case TermType::RootWrench: return terms::root_wrench_value(c, t, row);
    case TermType::RootVelocity: return terms::root_velocity_value(c, t, s, row);
    case TermType::ComVelocity: return terms::com_velocity_value(c, t, s, row);
    case TermType::RootHeight: return terms::root_height_value(c, t);
    case TermType::Upright: return terms::upright_value(c, t, row);
    case TermType::Heading: return terms::heading_value(c, t, row);
    case TermType::FrameTarget: return terms::frame_target_value(c, t, s, row);
    case TermType::NominalPose: return terms::nominal_pose_value(c, t, row);
    case TermType::Smoothness: return terms::smoothness_value(c, t, row);
    case TermType::JointLimit: return terms::joint_limit_value(c, t, row);
    case TermType::ContactSlip: return terms::contact_slip_value(s, row);
    case TermType::SpeedLimit: return terms::speed_limit_value(c, t, row);
    case TermType::SlipLimit: return terms::slip_limit_value(s, row);
  }
  return 0.0;
}
// Entry (row, col) of the term's rows x 3n Jacobian (after term_value ran for every row).
TRAJOPT_TERM_HD inline double term_jacobian(const FrameData& c, const DeviceTerm& t, const double* s, int row, int col) {
  switch (static_cast<TermType>(t.type)) {
    case TermType::Torque: return terms::torque_jacobian(c, t, row, col);
    case TermType::TorqueLimit: return terms::torque_limit_jacobian(c, t, s, row, col);
    case TermType::RootWrench: return terms::root_wrench_jacobian(c, t, row, col);
    case TermType::RootVelocity: return terms::root_velocity_jacobian(c, t, s, row, col);
    case TermType::ComVelocity: return terms::com_velocity_jacobian(c, t, s, row, col);
    case TermType::RootHeight: return terms::root_height_jacobian(t, col);
    case TermType::Upright: return terms::upright_jacobian(c, t, row, col);
    case TermType::Heading: return terms::heading_jacobian(c, t, row, col);
    case TermType::FrameTarget: return terms::frame_target_jacobian(c, t, s, row, col);
    case TermType::NominalPose: return terms::nominal_pose_jacobian(c, t, row, col);
    case TermType::Smoothness: return terms::smoothness_jacobian(c, t, row, col);
    case TermType::JointLimit: return terms::joint_limit_jacobian(c, t, row, col);
    case TermType::ContactSlip: return terms::contact_slip_jacobian(c, s, row, col);
    case TermType::SpeedLimit: return terms::speed_limit_jacobian(c, t, row, col);
    case TermType::SlipLimit: return terms::slip_limit_jacobian(c, s, row, col);
  }
  return 0.0;
}

// ---- one frame, as the block's threads share it (tid of nthreads; the caller synchronizes
// between the phases) ----

// Phase 1: the preparation tasks, tasks = (term, part) pairs.
TRAJOPT_TERM_HD inline void frame_prework(const FrameData& c, const DeviceTerm* ts, const int* tasks, int num_tasks,
                                     double* scratch, int tid, int nthreads) {
  for (int k = tid; k < num_tasks; k += nthreads) {
    const DeviceTerm& t = ts[tasks[2 * k]];
    term_prework(c, t, scratch + t.scratch, tasks[2 * k + 1]);
  }
}
// Phase 2: the residual rows r (m), row_term[row] the term of each row.
TRAJOPT_TERM_HD inline void frame_values(const FrameData& c, const DeviceTerm* ts, const int* row_term, int m, double* scratch,
                                    double* r, int tid, int nthreads) {
  for (int row = tid; row < m; row += nthreads) {
    const DeviceTerm& t = ts[row_term[row]];
    r[row] = term_value(c, t, scratch + t.scratch, row - t.row0);
  }
}
// Phase 3: the m x 3n Jacobian J (column-major), every entry written.
TRAJOPT_TERM_HD inline void frame_jacobian(const FrameData& c, const DeviceTerm* ts, const int* row_term, int m,
                                      const double* scratch, double* J, int tid, int nthreads) {
  const int total = m * 3 * c.n;
  for (int e = tid; e < total; e += nthreads) {
    const int row = e % m, col = e / m;
    const DeviceTerm& t = ts[row_term[row]];
    J[e] = term_jacobian(c, t, scratch + t.scratch, row - t.row0, col);
  }
}


// ---- the kernel over all frames (device_terms.cu) ----

// Device pointers; one thread block per frame i (blocks 0 and 1 write the zero columns).
struct FrameKernelArgs {
  FrameData frame;                    // robot constants and batches; frame.i is set per block
  const DeviceTerm* terms = nullptr;
  int num_terms = 0;
  const int* row_term = nullptr;      // [m]
  const int* tasks = nullptr;         // [2 num_tasks]
  int num_tasks = 0;
  int m = 0, scratch = 0, frames = 0;
  double* r = nullptr;                // m x F
  const double* offset = nullptr;     // m x F added to r (TrajectoryProblem::residual_offset); nullptr: none
  double* Jr = nullptr;               // [i m 3n + col m + row], written when derivatives
  double* term_values = nullptr;      // [i T + t] 1/2 |r_t,i|^2
  bool derivatives = false;
};

// Launches the kernel on `stream` (a cudaStream_t); raises the block's shared-memory limit
// when the terms need more than the default 48 KiB, and throws when the device has less.
void launch_frame_residuals(const FrameKernelArgs& args, void* stream);

}  // namespace trajopt::gpu
