#pragma once
// The CPU backend's one parallel primitive: a static-schedule loop over independent items
// (frames, blocks), run on OpenMP threads. threads <= 0 means all available cores.
#include <omp.h>

namespace trajopt {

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
