#pragma once
// How the root-wrench rows of FD_i become constraints (constraint_layout.hpp says where they go).

namespace trajopt {

enum class ConstraintForm {
  PerFrame,  // every frame's root wrench is zero (collocation; the default)
  Galerkin,  // projected on the spline basis, S^T FD (the paper's form; weak, per basis function)
};

}  // namespace trajopt
