#include "core/optim/constraint_layout.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace trajopt {

ConstraintLayout make_constraint_layout(const CubicBSpline& sp, ConstraintForm form) {
  ConstraintLayout L;
  L.form = form;
  if (form == ConstraintForm::Galerkin) return L;
  const int F = sp.num_frames(), Z = sp.num_control_points();
  L.owner.assign(static_cast<size_t>(F), -1);
  L.slot.assign(static_cast<size_t>(F), -1);
  L.first_owned.assign(static_cast<size_t>(Z), 0);
  L.owned.assign(static_cast<size_t>(Z), 0);
  for (int i = 2; i < F; ++i) {
    const int j = std::min(sp.first(i) + (i == F - 1 ? 2 : 1), Z - 1);
    const int lo = sp.first(i - 2), hi = sp.first(i) + 3;
    if (j - lo > 4 || hi - j > 4)
      throw std::logic_error("constraint layout: frame " + std::to_string(i) + " reaches beyond its owner's blocks");
    const auto js = static_cast<size_t>(j);
    if (L.owned[js] == 0) L.first_owned[js] = i;
    L.owner[static_cast<size_t>(i)] = j;
    L.slot[static_cast<size_t>(i)] = L.owned[js]++;
  }
  L.slots = std::max(1, *std::max_element(L.owned.begin(), L.owned.end()));
  return L;
}

}  // namespace trajopt
