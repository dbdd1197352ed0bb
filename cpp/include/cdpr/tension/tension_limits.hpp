// What the feasible-set solvers (polygon.hpp, polytope.hpp) and the TDAs (tda/tda.hpp) share about
// tension limits: the force scale that makes their tolerances relative, and the least-violating
// relaxation of an empty feasible set.
#pragma once
#include <algorithm>
#include <cmath>

#include "cdpr/core/line_search.hpp"
#include "cdpr/core/types.hpp"

namespace cdpr {

// The force scale of a set of limits: max(1 N, |t_min|_inf, |t_max|_inf). Every "relative"
// tolerance on tensions multiplies this number (tda.hpp: feasibility_tolerance).
inline double tension_scale(const VecX& t_min, const VecX& t_max) {
  double s = 1.0;
  for (Eigen::Index i = 0; i < t_min.size(); ++i) s = std::max({s, std::fabs(t_min(i)), std::fabs(t_max(i))});
  return s;
}

// The least uniform relaxation v in [0, v_hi] for which the set
//     { lam : t_min - v <= t0 + N lam <= t_max + v }
// is non-empty, by bisection: non_empty(v) says whether it is; v_hi must be a relaxation known to
// be non-empty (the violation of some lam, e.g. lam = 0). That set is non-empty exactly when
// v >= v* = min over lam of the largest bound violation, so the result is v* to `resolution`
// (at most 200 halvings), from above: non_empty(result) holds when non_empty(v_hi) does.
template <typename NonEmpty>
double least_violation(double v_hi, double resolution, NonEmpty&& non_empty) {
  return bisect_threshold(0.0, v_hi, resolution, non_empty);
}

// The largest bound violation at lam = 0, from lo = t_min - t0 and hi = t_max - t0: an upper end
// for least_violation (n: the number of cables; lo, hi indexable by 0..n-1).
template <typename Lo, typename Hi>
double violation_at_zero(const Lo& lo, const Hi& hi, int n) {
  double v = 0.0;
  for (int i = 0; i < n; ++i) v = std::max(v, std::max(lo[i], -hi[i]));
  return v;
}

}  // namespace cdpr
