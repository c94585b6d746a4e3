#pragma once
// Device helpers of the latency-bound product kernels (gpu/linalg/bcr_coupling_products.cu,
// gpu/optim/device_sbt_product.cu): sums whose terms each load from global memory, written so
// that kUnroll loads a thread are in flight at once. Their first versions summed one load at a
// time, and small launches then took one memory latency per term (Nsight Compute, H100,
// 2026-12-22: 9 to 21 us a launch whatever the work).
namespace trajopt::gpu {

inline constexpr int kUnrollLoads = 8;

// The sum of v over the 32 lanes of a warp, in every lane.
__device__ inline double warp_sum(double v) {
#pragma unroll
  for (int o = 16; o > 0; o >>= 1) v += __shfl_xor_sync(0xffffffffu, v, o);
  return v;
}

// Lane's share of sum_i a[i] x[i] over i < n, lanes taking i = lane, lane + 32, ...
__device__ inline double lane_dot(const double* __restrict__ a, const double* __restrict__ x, int n, int lane) {
  double acc = 0.0;
  for (int base = 0; base < n; base += 32 * kUnrollLoads) {
#pragma unroll
    for (int u = 0; u < kUnrollLoads; ++u) {
      const int i = base + 32 * u + lane;
      if (i < n) acc += __ldg(a + i) * __ldg(x + i);
    }
  }
  return acc;
}

// Lane's shares of sum_i a[i] x[i] and of sum_i b[i] y[i] over i < n, into *sa and *sb: the two
// products' loads in flight together, each sum in lane_dot's order (the same bits as two lane_dots).
__device__ inline void lane_dot_pair(const double* __restrict__ a, const double* __restrict__ x,
                                     const double* __restrict__ b, const double* __restrict__ y, int n, int lane,
                                     double* sa, double* sb) {
  double acc_a = 0.0, acc_b = 0.0;
  for (int base = 0; base < n; base += 32 * kUnrollLoads) {
#pragma unroll
    for (int u = 0; u < kUnrollLoads; ++u) {
      const int i = base + 32 * u + lane;
      if (i < n) {
        acc_a += __ldg(a + i) * __ldg(x + i);
        acc_b += __ldg(b + i) * __ldg(y + i);
      }
    }
  }
  *sa = acc_a;
  *sb = acc_b;
}

// sum of term(c) over c = first, first + stride, ... below n, kUnroll terms' loads in flight.
template <int kUnroll = kUnrollLoads, class Term>
__device__ inline double strided_sum(int first, int stride, int n, Term term) {
  double acc = 0.0;
  for (int base = first; base < n; base += stride * kUnroll) {
#pragma unroll
    for (int u = 0; u < kUnroll; ++u) {
      const int c = base + stride * u;
      if (c < n) acc += term(c);
    }
  }
  return acc;
}

}  // namespace trajopt::gpu
