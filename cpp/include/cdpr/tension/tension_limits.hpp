// What the feasible-set solvers (polygon.hpp, polytope.hpp) and the TDAs (tda/tda.hpp) share about
// tension limits: the force scale that makes their tolerances relative, the feasibility tolerance
// relative to it, the least-violating relaxation of an empty feasible set, and the messages about
// limits that both give.
#pragma once
#include <algorithm>
#include <cmath>

#include "cdpr/core/line_search.hpp"
#include "cdpr/core/types.hpp"

// A status message is a string literal (core/status.hpp: setting one never allocates), so a message
// that states a tolerance is put together by the preprocessor: the tolerance's literal is written
// once, as a macro; the constant is defined from it, and CDPR_STRINGIFY(the macro) is the same
// literal as a string ("1e-9"), which the adjacent string literals of the message join at compile
// time. The number a message states and the number the code compares with are then one token of
// source, and cannot drift apart.
#define CDPR_STRINGIFY(macro) CDPR_STRINGIFY_LITERAL(macro)
#define CDPR_STRINGIFY_LITERAL(literal) #literal

// The literal of kFeasibilityTolerance, for the messages that state it.
#define CDPR_FEASIBILITY_TOLERANCE 1e-9

namespace cdpr {

// The feasibility tolerance every TDA and feasible-set solver shares (tda/tda.hpp, file comment):
// tensions that exceed no limit by more than kFeasibilityTolerance * tension_scale are feasible
// (Ok), anything beyond is Infeasible; a method's own tolerance settings never loosen it. 1e-9
// relative: 3e-7 N for limits of 300 N, far below what a winch resolves, and some 10^6 rounding
// errors of tensions of that size, so that the round-off of an exact method never decides its
// verdict.
inline constexpr double kFeasibilityTolerance = CDPR_FEASIBILITY_TOLERANCE;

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

// The resolution of least_violation for the feasible-set solvers, relative to the larger of the
// tension scale and v_hi (the tensions' magnitude where the relaxed set lies): a set far out of
// reach (tensions of 1e6 N for limits of 500 N) is then tested at its own round-off. 1e-13: some
// 500 rounding errors of numbers of that size, four orders below the feasibility tolerance, so
// that the bisection's answer is as good as its emptiness test and never moves the verdict.
inline constexpr double kLeastViolationResolution = 1e-13;
inline double least_violation_resolution(double scale, double v_hi) {
  return kLeastViolationResolution * std::max(scale, v_hi);
}

// The largest bound violation at lam = 0, from lo = t_min - t0 and hi = t_max - t0: an upper end
// for least_violation (n: the number of cables; lo, hi indexable by 0..n-1).
template <typename Lo, typename Hi>
double violation_at_zero(const Lo& lo, const Hi& hi, int n) {
  double v = 0.0;
  for (int i = 0; i < n; ++i) v = std::max(v, std::max(lo[i], -hi[i]));
  return v;
}

// The limits' own faults, as every solver that checks them states them.
inline constexpr const char* kLimitNotFiniteMessage = "invalid input: a tension limit is not finite";
inline constexpr const char* kLimitsDisorderedMessage = "invalid input: t_min > t_max for a cable";

}  // namespace cdpr
