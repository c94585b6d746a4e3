#pragma once
// The CPU backend's one parallel primitive: a static-schedule loop over independent items
// (frames, blocks), run on OpenMP threads. threads <= 0 means all available cores.
#include <omp.h>

namespace trajopt {

// Bounds OpenMP's thread count on the calling thread to `threads` while the guard lives
// (threads <= 0: left as it is), and so Eigen's too, which asks omp_get_max_threads() before
// every product it parallelizes. Our loops pass their budget explicitly (parallel_for,
// BlockCyclicReduction), but a loop run serially (threads = 1) or code between loops still ran
// Eigen's products on every core: two 1-thread humanoid solves side by side on the 2-core
// development machine took 0.8-3.6 s an iteration against 0.42-0.54 s with OMP_NUM_THREADS=1
// (2026-12-18), and the suite's humanoid rows took 951 s instead of about 100. The ICV is per
// thread, so tasks of a batch on their own threads each keep their share.
class ThreadBudget {
 public:
  explicit ThreadBudget(int threads) : previous_(omp_get_max_threads()), set_(threads > 0) {
    if (set_) omp_set_num_threads(threads);
  }
  ~ThreadBudget() {
    if (set_) omp_set_num_threads(previous_);
  }
  ThreadBudget(const ThreadBudget&) = delete;
  ThreadBudget& operator=(const ThreadBudget&) = delete;

 private:
  int previous_;
  bool set_;
};

template <class Body>
void parallel_for(int count, int threads, Body&& body) {
  const int nt = threads > 0 ? threads : omp_get_max_threads();
  if (nt <= 1 || count <= 1) {
    for (int i = 0; i < count; ++i) body(i);
    return;
  }
#pragma omp parallel for schedule(static) num_threads(nt)
  for (int i = 0; i < count; ++i) body(i);
}

}  // namespace trajopt
