#include "core/dynamics/dynamics_model.hpp"

namespace trajopt {

void DynamicsModel::finalize() {
  const int K = robot->num_links();
  ancestor.assign(static_cast<size_t>(K) * static_cast<size_t>(K), 0);
  for (int a = 0; a < K; ++a)
    for (int b = 0; b < K; ++b)
      ancestor[static_cast<size_t>(a) * static_cast<size_t>(K) + static_cast<size_t>(b)] =
          robot->is_ancestor_or_self(a, b) ? 1 : 0;
}

}  // namespace trajopt
