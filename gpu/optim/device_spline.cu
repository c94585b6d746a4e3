#include "gpu/optim/device_spline.hpp"

#include <cuda_runtime.h>

#include <algorithm>
#include <vector>

#include "gpu/util/cuda_check.hpp"

namespace trajopt::gpu {

namespace {

// One thread per entry X(a, i); consecutive threads take consecutive coordinates of a frame.
// __dmul_rn / __dadd_rn keep the CPU's rounding (no contraction into fma).
__global__ void spline_kernel(const double* __restrict__ C, double* __restrict__ X, const int* __restrict__ first,
                              const double* __restrict__ w, int n, int frames) {
  const long long total = static_cast<long long>(n) * frames;
  for (long long e = blockIdx.x * static_cast<long long>(blockDim.x) + threadIdx.x; e < total;
       e += static_cast<long long>(gridDim.x) * blockDim.x) {
    const int i = static_cast<int>(e / n), a = static_cast<int>(e % n);
    const double* c = C + static_cast<long long>(first[i]) * n + a;
    const double* wi = w + 4 * i;
    double x = __dmul_rn(wi[0], c[0]);
    x = __dadd_rn(x, __dmul_rn(wi[1], c[n]));
    x = __dadd_rn(x, __dmul_rn(wi[2], c[2 * n]));
    x = __dadd_rn(x, __dmul_rn(wi[3], c[3 * n]));
    X[e] = x;
  }
}

}  // namespace

DeviceSpline::DeviceSpline(const CubicBSpline& spline)
    : frames_(spline.num_frames()), points_(spline.num_control_points()) {
  std::vector<int> first(static_cast<size_t>(frames_));
  std::vector<double> w(4 * static_cast<size_t>(frames_));
  for (int i = 0; i < frames_; ++i) {
    first[static_cast<size_t>(i)] = spline.first(i);
    for (int q = 0; q < 4; ++q) w[4 * static_cast<size_t>(i) + static_cast<size_t>(q)] = spline.weights(i)[static_cast<size_t>(q)];
  }
  first_.upload(first.data(), first.size());
  weights_.upload(w.data(), w.size());
}

void DeviceSpline::evaluate(const double* C, double* X, int n, void* stream) const {
  const long long total = static_cast<long long>(n) * frames_;
  if (total == 0) return;
  const int threads = 256;
  const int blocks = static_cast<int>(std::min<long long>((total + threads - 1) / threads, 4096));
  spline_kernel<<<blocks, threads, 0, static_cast<cudaStream_t>(stream)>>>(C, X, first_.data(), weights_.data(), n,
                                                                          frames_);
  TRAJOPT_CUDA_CHECK_LAUNCH();
}

}  // namespace trajopt::gpu
