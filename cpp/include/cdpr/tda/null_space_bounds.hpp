// Tension limits in null-space coordinates, shared by the QP and LP tension distributions.
//
// With t = t0 + N lam (conventions.md, "Tension space"), t_min <= t <= t_max becomes the 2m
// half-spaces A lam <= b with, for cable i (N_i = row i of N):
//   row 2i:     N_i lam <= t_max,i - t0_i     (slack = t_max,i - t_i)
//   row 2i + 1: -N_i lam <= t0_i - t_min,i    (slack = t_i - t_min,i)
// so every slack is a distance to a tension limit in newtons, and the row order follows the cable
// order (the anti-cycling and tie-breaking rules of the solvers use this order).
#pragma once
#include <algorithm>
#include <cmath>

#include "cdpr/tda/tda.hpp"
#include "cdpr/tension/tension_space.hpp"

namespace cdpr {

// Writes rows 0..2m-1 and columns 0..r-1 of A (A must be at least 2m x r; further columns are
// left untouched) and b (size >= 2m). Allocation-free.
inline void null_space_bound_rows(const TensionSpace& ts, const VecX& t_min, const VecX& t_max, MatX& A,
                                  VecX& b) {
  const Eigen::Index m = ts.N.rows(), r = ts.N.cols();
  for (Eigen::Index i = 0; i < m; ++i) {
    for (Eigen::Index k = 0; k < r; ++k) {
      A(2 * i, k) = ts.N(i, k);
      A(2 * i + 1, k) = -ts.N(i, k);
    }
    b(2 * i) = t_max(i) - ts.t0(i);
    b(2 * i + 1) = ts.t0(i) - t_min(i);
  }
}

// t = t0 + N lam, lam = the first r entries of x (x may be longer, e.g. (lam, s)). Allocation-free.
inline void tensions_from_lambda(const TensionSpace& ts, const VecX& x, VecX& t) {
  const Eigen::Index m = ts.N.rows(), r = ts.N.cols();
  for (Eigen::Index i = 0; i < m; ++i) {
    double v = ts.t0(i);
    for (Eigen::Index k = 0; k < r; ++k) v += ts.N(i, k) * x(k);
    t(i) = v;
  }
}

}  // namespace cdpr
