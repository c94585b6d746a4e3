#pragma once
// DeviceBuffer<T>: an RAII, move-only array in device memory (plain cudaMalloc, never managed memory).
// Plain C++ (cuda_runtime_api.h only), so host-only translation units may hold one.
#include <cuda_runtime_api.h>

#include <cstddef>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "gpu/util/cuda_check.hpp"

namespace trajopt::gpu {

template <class T>
class DeviceBuffer {
  static_assert(std::is_trivially_copyable_v<T>, "DeviceBuffer holds trivially copyable elements only");

 public:
  DeviceBuffer() = default;
  explicit DeviceBuffer(std::size_t n) { resize(n); }
  ~DeviceBuffer() { release(); }

  DeviceBuffer(const DeviceBuffer&) = delete;
  DeviceBuffer& operator=(const DeviceBuffer&) = delete;
  DeviceBuffer(DeviceBuffer&& o) noexcept
      : data_(std::exchange(o.data_, nullptr)), size_(std::exchange(o.size_, 0)),
        capacity_(std::exchange(o.capacity_, 0)) {}
  DeviceBuffer& operator=(DeviceBuffer&& o) noexcept {
    if (this != &o) {
      release();
      data_ = std::exchange(o.data_, nullptr);
      size_ = std::exchange(o.size_, 0);
      capacity_ = std::exchange(o.capacity_, 0);
    }
    return *this;
  }

  // Sets the size to n elements. Keeps the storage (and its contents) when n <= capacity; otherwise reallocates,
  // and the old contents are lost. Synchronizes only when it reallocates (cudaFree does).
  void resize(std::size_t n) {
    if (n > capacity_) {
      release();
      void* p = nullptr;
      TRAJOPT_CUDA_CHECK(cudaMalloc(&p, n * sizeof(T)));
      data_ = static_cast<T*>(p);
      capacity_ = n;
    }
    size_ = n;
  }

  T* data() noexcept { return data_; }
  const T* data() const noexcept { return data_; }
  std::size_t size() const noexcept { return size_; }
  std::size_t capacity() const noexcept { return capacity_; }
  std::size_t bytes() const noexcept { return capacity_ * sizeof(T); }
  bool empty() const noexcept { return size_ == 0; }

  // Host -> device copy of n elements into the front of the buffer (resizes when n > size()). Asynchronous on
  // `stream` when async (the host array must stay alive until the stream reaches it). Otherwise blocking: the
  // data is on the device when it returns, so work on any stream may read it. Plain cudaMemcpy does not promise
  // that: from pageable memory it returns once the data is staged, with the DMA still queued on the legacy
  // stream, which the backends' non-blocking streams do not wait for (CUDA runtime API, "API synchronization
  // behavior"). Sixteen tasks sharing the card read a freshly uploaded pointer array before it landed:
  // cudaErrorMisalignedAddress (docs/performance.md, 2026-12-21).
  void upload(const T* host, std::size_t n, cudaStream_t stream = nullptr, bool async = false) {
    if (n > size_) resize(n);
    if (n == 0) return;
    TRAJOPT_CUDA_CHECK(cudaMemcpyAsync(data_, host, n * sizeof(T), cudaMemcpyHostToDevice, stream));
    if (!async) TRAJOPT_CUDA_CHECK(cudaStreamSynchronize(stream));
  }
  // Convenience: asynchronous upload on `stream`.
  void upload_async(const T* host, std::size_t n, cudaStream_t stream) { upload(host, n, stream, true); }

  // Device -> host copy of the first n elements (n <= size()). Blocking unless async.
  void download(T* host, std::size_t n, cudaStream_t stream = nullptr, bool async = false) const {
    if (n > size_) throw std::out_of_range("DeviceBuffer::download: n exceeds the buffer's size");
    if (n == 0) return;
    if (async)
      TRAJOPT_CUDA_CHECK(cudaMemcpyAsync(host, data_, n * sizeof(T), cudaMemcpyDeviceToHost, stream));
    else
      TRAJOPT_CUDA_CHECK(cudaMemcpy(host, data_, n * sizeof(T), cudaMemcpyDeviceToHost));
  }
  void download_async(T* host, std::size_t n, cudaStream_t stream) const { download(host, n, stream, true); }

  // All bytes zero: asynchronous on a given stream; without one, done when it returns (as upload).
  void set_zero(cudaStream_t stream = nullptr) {
    if (size_ == 0) return;
    TRAJOPT_CUDA_CHECK(cudaMemsetAsync(data_, 0, size_ * sizeof(T), stream));
    if (stream == nullptr) TRAJOPT_CUDA_CHECK(cudaStreamSynchronize(nullptr));
  }

  // Frees the storage; size and capacity become 0.
  void release() noexcept {
    if (data_) cudaFree(data_);  // errors here are ignored: destructors must not throw
    data_ = nullptr;
    size_ = capacity_ = 0;
  }

 private:
  T* data_ = nullptr;
  std::size_t size_ = 0;
  std::size_t capacity_ = 0;
};

}  // namespace trajopt::gpu
