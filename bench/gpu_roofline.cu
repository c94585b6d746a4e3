// gpu_roofline: the card's measured FP64 rate and memory bandwidth, the two numbers the floors
// of docs/performance.md divide by. A benchmark, not a test.
//   FP64: cublasDgemm on 8192^3 (the tensor-core peak) and cublasDgemmStridedBatched on the
//         block sizes of the KKT systems (B = 96 and 188, 256 matrices), the rate BCR can reach.
//   Bandwidth: a device-to-device copy of 1 GiB (bytes read + written per second).
// Usage: gpu_roofline [--json FILE]
#include <cublas_v2.h>
#include <cuda_runtime.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "gpu/util/cuda_check.hpp"
#include "gpu/util/device_buffer.hpp"

namespace {

using trajopt::gpu::DeviceBuffer;

template <class F>
double best_ms(int repeat, F&& f) {
  cudaEvent_t a, b;
  TRAJOPT_CUDA_CHECK(cudaEventCreate(&a));
  TRAJOPT_CUDA_CHECK(cudaEventCreate(&b));
  f();  // warm-up
  float best = 1e30f;
  for (int r = 0; r < repeat; ++r) {
    TRAJOPT_CUDA_CHECK(cudaEventRecord(a));
    f();
    TRAJOPT_CUDA_CHECK(cudaEventRecord(b));
    TRAJOPT_CUDA_CHECK(cudaEventSynchronize(b));
    float ms = 0.0f;
    TRAJOPT_CUDA_CHECK(cudaEventElapsedTime(&ms, a, b));
    best = std::min(best, ms);
  }
  cudaEventDestroy(a);
  cudaEventDestroy(b);
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  std::string json;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--json") == 0) json = argv[i + 1];
  cudaDeviceProp prop{};
  TRAJOPT_CUDA_CHECK(cudaGetDeviceProperties(&prop, 0));
  cublasHandle_t h;
  TRAJOPT_CUBLAS_CHECK(cublasCreate(&h));
  const double one = 1.0, zero = 0.0;

  const int N = 8192;
  DeviceBuffer<double> A(static_cast<size_t>(N) * N), B(static_cast<size_t>(N) * N), C(static_cast<size_t>(N) * N);
  A.set_zero();
  B.set_zero();
  const double gemm_ms = best_ms(3, [&] {
    TRAJOPT_CUBLAS_CHECK(cublasDgemm(h, CUBLAS_OP_N, CUBLAS_OP_N, N, N, N, &one, A.data(), N, B.data(), N, &zero, C.data(), N));
  });
  const double gemm_tflops = 2.0 * N * static_cast<double>(N) * N / (gemm_ms * 1e-3) / 1e12;

  std::vector<std::pair<int, double>> batched;
  for (int b : {96, 188}) {
    const int count = 256;
    const long long stride = static_cast<long long>(b) * b;
    const double ms = best_ms(10, [&] {
      TRAJOPT_CUBLAS_CHECK(cublasDgemmStridedBatched(h, CUBLAS_OP_N, CUBLAS_OP_N, b, b, b, &one, A.data(), b, stride, B.data(), b,
                                                     stride, &zero, C.data(), b, stride, count));
    });
    batched.emplace_back(b, 2.0 * b * static_cast<double>(b) * b * count / (ms * 1e-3) / 1e12);
  }

  const size_t bytes = size_t{1} << 30;
  DeviceBuffer<char> src(bytes), dst(bytes);
  src.set_zero();
  const double copy_ms = best_ms(5, [&] { TRAJOPT_CUDA_CHECK(cudaMemcpy(dst.data(), src.data(), bytes, cudaMemcpyDeviceToDevice)); });
  const double bandwidth = 2.0 * static_cast<double>(bytes) / (copy_ms * 1e-3) / 1e9;

  std::printf("device: %s (%d SMs)\n", prop.name, prop.multiProcessorCount);
  std::printf("FP64 DGEMM %d^3: %.1f TFLOP/s\n", N, gemm_tflops);
  for (const auto& [b, t] : batched) std::printf("FP64 batched DGEMM %dx%d (256): %.1f TFLOP/s\n", b, b, t);
  std::printf("memory bandwidth (device copy, read + write): %.0f GB/s\n", bandwidth);
  if (!json.empty()) {
    FILE* f = std::fopen(json.c_str(), "w");
    if (f) {
      std::fprintf(f, "{\"device\": \"%s\", \"dgemm_tflops\": %.3f, \"batched_dgemm_96_tflops\": %.3f, "
                      "\"batched_dgemm_188_tflops\": %.3f, \"bandwidth_gbs\": %.1f}\n",
                   prop.name, gemm_tflops, batched[0].second, batched[1].second, bandwidth);
      std::fclose(f);
    }
  }
  cublasDestroy(h);
  return 0;
}
