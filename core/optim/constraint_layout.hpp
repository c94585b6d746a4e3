#pragma once
// Where each frame's root-wrench constraint lives in the KKT system (method.md section 5).
//
// Galerkin (the paper's form): C_j = sum_{i>=2} S_ij FD_i[root rows], n_r rows per control point.
// It holds the dynamics only on average over each basis function's support: a residual that
// alternates in sign from frame to frame cancels in S^T and is invisible to the constraint
// (measured on the spider walk: +-0.2 N m pitch from one frame to the next, 18% of m g h).
//
// Per frame (collocation): C_i = FD_i[root rows] for every frame i >= 2, each frame's rows held
// by one control point, its "owner", in one of `slots` groups of n_r rows. Frame i is owned by
// point first(i) + 1, the middle of the four its row of S touches (the last frame, which the
// clamped spline puts in the last span too, by first(i) + 2): its residual depends on control
// points first(i-2) .. first(i)+3, all within 4 of the owner, so the interleaved KKT matrix
// stays block-tridiagonal with blocks of 4 points. slots = the most frames one point owns
// (frames per knot span, rounded up); slots a point does not fill are padding (multiplier
// pinned to 0).
#include <vector>

#include "core/optim/constraint_form.hpp"
#include "core/optim/spline.hpp"

namespace trajopt {

struct ConstraintLayout {
  ConstraintForm form = ConstraintForm::PerFrame;
  int slots = 1;                 // groups of n_r rows per control point (Galerkin: 1)
  std::vector<int> owner, slot;  // per frame (per-frame form only; -1 for frames 0 and 1)
  // Per control point (per-frame form only): the frames it owns are first_owned .. first_owned +
  // owned - 1, consecutive and in slot order (the owner does not decrease with the frame).
  std::vector<int> first_owned, owned;
};

// The layout for a spline; throws std::logic_error if a frame's support would leave the
// owner's reach of 4 control points (cannot happen with >= 2 frames per knot span).
ConstraintLayout make_constraint_layout(const CubicBSpline& spline, ConstraintForm form);

}  // namespace trajopt
