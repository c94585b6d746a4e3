#pragma once
// Fixed-size 3-vectors and 3x3 matrices (column-major, as Eigen stores them) for device code, so that kernels
// need no Eigen. Products sum in index order, as Eigen's small fixed-size products do.
// Reads and writes only its arguments.

namespace trajopt::gpu {

#define TRAJOPT_HD __host__ __device__ __forceinline__

struct V3 {
  double v[3];
  TRAJOPT_HD double& operator[](int i) { return v[i]; }
  TRAJOPT_HD double operator[](int i) const { return v[i]; }
};

// Column-major: m[c * 3 + r] is row r, column c.
struct M3 {
  double m[9];
  TRAJOPT_HD double& operator()(int r, int c) { return m[c * 3 + r]; }
  TRAJOPT_HD double operator()(int r, int c) const { return m[c * 3 + r]; }
};

TRAJOPT_HD V3 v3(double x, double y, double z) { return {{x, y, z}}; }
TRAJOPT_HD V3 zero3() { return {{0.0, 0.0, 0.0}}; }
TRAJOPT_HD V3 unit3(int i) {
  V3 e = zero3();
  e[i] = 1.0;
  return e;
}
TRAJOPT_HD V3 load3(const double* p) { return {{p[0], p[1], p[2]}}; }
TRAJOPT_HD void store3(double* p, const V3& a) {
  p[0] = a[0];
  p[1] = a[1];
  p[2] = a[2];
}
TRAJOPT_HD V3 operator+(const V3& a, const V3& b) { return {{a[0] + b[0], a[1] + b[1], a[2] + b[2]}}; }
TRAJOPT_HD V3 operator-(const V3& a, const V3& b) { return {{a[0] - b[0], a[1] - b[1], a[2] - b[2]}}; }
TRAJOPT_HD V3 operator-(const V3& a) { return {{-a[0], -a[1], -a[2]}}; }
TRAJOPT_HD V3 operator*(double s, const V3& a) { return {{s * a[0], s * a[1], s * a[2]}}; }
TRAJOPT_HD V3 operator*(const V3& a, double s) { return {{a[0] * s, a[1] * s, a[2] * s}}; }
TRAJOPT_HD V3 operator/(const V3& a, double s) { return {{a[0] / s, a[1] / s, a[2] / s}}; }
TRAJOPT_HD double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
TRAJOPT_HD double squared_norm(const V3& a) { return dot(a, a); }
TRAJOPT_HD V3 cross(const V3& a, const V3& b) {
  return {{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}};
}

TRAJOPT_HD M3 zero33() {
  M3 A;
  for (int e = 0; e < 9; ++e) A.m[e] = 0.0;
  return A;
}
TRAJOPT_HD M3 identity33() {
  M3 A = zero33();
  A.m[0] = A.m[4] = A.m[8] = 1.0;
  return A;
}
TRAJOPT_HD M3 load33(const double* p) {
  M3 A;
  for (int e = 0; e < 9; ++e) A.m[e] = p[e];
  return A;
}
TRAJOPT_HD void store33(double* p, const M3& A) {
  for (int e = 0; e < 9; ++e) p[e] = A.m[e];
}
TRAJOPT_HD M3 operator+(const M3& A, const M3& B) {
  M3 C;
  for (int e = 0; e < 9; ++e) C.m[e] = A.m[e] + B.m[e];
  return C;
}
TRAJOPT_HD M3 operator-(const M3& A, const M3& B) {
  M3 C;
  for (int e = 0; e < 9; ++e) C.m[e] = A.m[e] - B.m[e];
  return C;
}
TRAJOPT_HD M3 operator*(double s, const M3& A) {
  M3 C;
  for (int e = 0; e < 9; ++e) C.m[e] = s * A.m[e];
  return C;
}
TRAJOPT_HD M3 operator/(const M3& A, double s) {
  M3 C;
  for (int e = 0; e < 9; ++e) C.m[e] = A.m[e] / s;
  return C;
}
TRAJOPT_HD M3 operator*(const M3& A, const M3& B) {
  M3 C;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) C(r, c) = A(r, 0) * B(0, c) + A(r, 1) * B(1, c) + A(r, 2) * B(2, c);
  return C;
}
TRAJOPT_HD V3 operator*(const M3& A, const V3& x) {
  V3 y;
  for (int r = 0; r < 3; ++r) y[r] = A(r, 0) * x[0] + A(r, 1) * x[1] + A(r, 2) * x[2];
  return y;
}
TRAJOPT_HD M3 transpose(const M3& A) {
  M3 T;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) T(r, c) = A(c, r);
  return T;
}
// A^T x.
TRAJOPT_HD V3 transpose_times(const M3& A, const V3& x) {
  V3 y;
  for (int c = 0; c < 3; ++c) y[c] = A(0, c) * x[0] + A(1, c) * x[1] + A(2, c) * x[2];
  return y;
}
// a b^T.
TRAJOPT_HD M3 outer(const V3& a, const V3& b) {
  M3 C;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) C(r, c) = a[r] * b[c];
  return C;
}
TRAJOPT_HD V3 col(const M3& A, int c) { return {{A(0, c), A(1, c), A(2, c)}}; }
TRAJOPT_HD void set_col(M3& A, int c, const V3& a) {
  A(0, c) = a[0];
  A(1, c) = a[1];
  A(2, c) = a[2];
}

// [v]x, and its inverse on skew-symmetric matrices (S32, S13, S21) (core/kinematics/so3.cpp).
TRAJOPT_HD M3 skew(const V3& v) {
  M3 S;
  S(0, 0) = 0.0;
  S(0, 1) = -v[2];
  S(0, 2) = v[1];
  S(1, 0) = v[2];
  S(1, 1) = 0.0;
  S(1, 2) = -v[0];
  S(2, 0) = -v[1];
  S(2, 1) = v[0];
  S(2, 2) = 0.0;
  return S;
}
TRAJOPT_HD V3 vee(const M3& S) { return {{S(2, 1), S(0, 2), S(1, 0)}}; }

}  // namespace trajopt::gpu
