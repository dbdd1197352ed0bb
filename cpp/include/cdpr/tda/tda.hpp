// Common types of the tension distribution algorithms (TDAs). Every method takes the problem
// W t = f, t_min <= t <= t_max (W: n x m, f = -(w_e + w_g)), its own settings and a workspace
// sized at construction, and fills a TdaResult; solve calls never allocate and never throw.
//
// The verdict every method shares (Ok or Infeasible): Ok exactly when the tensions returned
// violate no limit by more than feasibility_tolerance(p) = kFeasibilityTolerance (1e-9) times
// tension_scale(p) = max(1 N, |t_min|_inf, |t_max|_inf), i.e. 1e-9 relative to the largest
// limit; they are then clamped into the limits. For the exact methods (barycenter, SOTDA, qp, lp,
// optimally_safe, dykstra) the tensions returned when the feasible set is empty are the
// least-violating ones, so their verdict is the problem's: Ok iff the max-min margin
// s* = max_t min_i min(t_i - t_min,i, t_max,i - t_i) over W t = f is >= -feasibility_tolerance(p).
// A heuristic method (closed forms, puncture, gradient) is Infeasible when its own point is
// outside the limits by more than that, whether or not the feasible set is empty.
#pragma once
#include <algorithm>
#include <cmath>

#include "cdpr/core/status.hpp"
#include "cdpr/tension/tension_limits.hpp"
#include "cdpr/tension/tension_space.hpp"
#include "cdpr/core/types.hpp"

namespace cdpr {

// The tension distribution problem: W t = f with t_min <= t <= t_max.
struct TdaProblem {
  const MatX& W;
  const VecN& f;
  const VecX& t_min;
  const VecX& t_max;
};

struct TdaResult {
  Status status = Status::InvalidInput;
  const char* message = kNoMessage;  // why the status is not Ok ("" when Ok; status.hpp)
  VecX tensions;                // m
  int iterations = 0;           // iterations of an iterative method (0 for direct methods)
  double residual = 0.0;        // |W t - f| (2-norm)
  double bound_violation = 0.0; // max_i max(t_min,i - t_i, t_i - t_max,i, 0)

  explicit TdaResult(int m = 0) : tensions(VecX::Zero(m)) {}
};

// What is wrong with a problem (sizes that disagree, a non-finite number, t_min > t_max), or
// nullptr when it is valid.
inline const char* tda_problem_error(const TdaProblem& p, const TdaResult& result) {
  const auto m = p.W.cols();
  if (p.W.rows() != p.f.size()) return "invalid input: f and W have different numbers of rows";
  if (p.t_min.size() != m || p.t_max.size() != m) return "invalid input: t_min and t_max need one value per cable";
  if (result.tensions.size() != m) return "invalid input: the result's tension vector is not one per cable";
  if (!all_finite(p.W)) return "invalid input: the wrench matrix W has a non-finite entry";
  if (!all_finite(p.f)) return "invalid input: the wrench f has a non-finite entry";
  if (!all_finite(p.t_min) || !all_finite(p.t_max)) return "invalid input: a tension limit is not finite";
  if (!(p.t_min.array() <= p.t_max.array()).all()) return "invalid input: t_min > t_max for a cable";
  return nullptr;
}

// True when the problem's sizes agree and every number is finite (t_min <= t_max is also required).
inline bool tda_problem_is_valid(const TdaProblem& p, const TdaResult& result) {
  return tda_problem_error(p, result) == nullptr;
}

// The message of a wrench matrix W whose rank is below n, as every method that factorises W states it.
inline constexpr const char* kRankDeficientWMessage = "singular: the wrench matrix W is rank deficient at this pose";

// What a status means when the method said nothing more specific.
inline const char* default_message(Status s) {
  switch (s) {
    case Status::Ok: return kNoMessage;
    case Status::Infeasible:
      return "infeasible: no tensions within [t_min, t_max] balance the wrench (heuristic methods: the method's "
             "point lies outside them)";
    case Status::Singular:
      return "singular: the wrench matrix W is rank deficient at this pose (or another matrix the method needs is "
             "singular)";
    case Status::NotConverged: return "not converged: the method reached its iteration cap";
    case Status::InvalidInput: return "invalid input";
  }
  return "invalid input";
}

// Sets a result's status and message together and returns the status.
inline Status tda_fail(TdaResult& out, Status status, const char* message) {
  out.message = message;
  return out.status = status;
}

// max_i max(t_min,i - t_i, t_i - t_max,i, 0): how far t lies outside the limits (N).
inline double bound_violation(const TdaProblem& p, const VecX& t) {
  double v = 0.0;
  for (Eigen::Index i = 0; i < t.size(); ++i) v = std::max({v, p.t_min(i) - t(i), t(i) - p.t_max(i)});
  return v;
}

// What keeps a solver built for (n, m) (1 <= n <= 6, m >= n) from taking the problem, or nullptr.
inline const char* tda_sizes_error(int n, int m, const TdaProblem& p, const TdaResult& out) {
  if (n < 1 || n > kMaxDof || m < n) return "invalid input: the solver needs 1 <= n <= 6 and at least n cables";
  if (p.W.rows() != n || p.W.cols() != m) return "invalid input: W is not the n x m matrix this solver was built for";
  return tda_problem_error(p, out);
}

// The sizes a solver built for (n, m) accepts (1 <= n <= 6, m >= n) and a valid problem.
inline bool tda_sizes_ok(int n, int m, const TdaProblem& p, const TdaResult& out) {
  return tda_sizes_error(n, m, p, out) == nullptr;
}

// The start of every solve: clears the counters, marks the result InvalidInput (with the reason)
// until proven otherwise, and returns whether the problem suits a solver built for (n, m). A
// solve that returns Ok sets message to kNoMessage.
inline bool tda_begin(int n, int m, const TdaProblem& p, TdaResult& out) {
  out.iterations = 0;
  out.residual = out.bound_violation = 0.0;
  out.status = Status::InvalidInput;
  const char* error = tda_sizes_error(n, m, p, out);
  out.message = error ? error : kNoMessage;
  return error == nullptr;
}

// Fills residual and bound_violation from result.tensions (allocation-free).
inline void tda_measure(const TdaProblem& p, TdaResult& result) {
  double r2 = 0.0;
  for (Eigen::Index k = 0; k < p.W.rows(); ++k) {
    const double e = p.W.row(k).dot(result.tensions) - p.f(k);
    r2 += e * e;
  }
  result.residual = std::sqrt(r2);
  result.bound_violation = bound_violation(p, result.tensions);
}

// The force scale that makes tolerances relative: max(1 N, |t_min|_inf, |t_max|_inf).
inline double tension_scale(const TdaProblem& p) { return tension_scale(p.t_min, p.t_max); }

// The feasibility tolerance every method shares (file comment; kFeasibilityTolerance is defined in
// tension_limits.hpp): tensions that exceed no limit by more than kFeasibilityTolerance *
// tension_scale(p) are feasible (Ok), anything beyond is Infeasible. The feasible-set solvers
// (polygon.hpp, polytope.hpp) apply the same rule with their default tolerance, and a method's own
// tolerance settings never loosen it.
inline double feasibility_tolerance(const TdaProblem& p) { return kFeasibilityTolerance * tension_scale(p); }

// Clamps t into [t_min, t_max]. Used on results already feasible to within the solver tolerance,
// so that an Ok result never lies outside the limits by rounding; |W t - f| grows by at most
// |W| times that tolerance.
inline void clamp_to_limits(const TdaProblem& p, VecX& t) {
  for (Eigen::Index i = 0; i < t.size(); ++i) t(i) = std::min(std::max(t(i), p.t_min(i)), p.t_max(i));
}

// The shared verdict (file comment) on out.tensions: Ok (message "") with the tensions clamped
// into the limits when they violate none by more than feasibility_tolerance(p), else Infeasible
// with infeasible_message. Measures the result; returns the status.
inline Status tda_verdict(const TdaProblem& p, TdaResult& out, const char* infeasible_message) {
  if (bound_violation(p, out.tensions) <= feasibility_tolerance(p)) {
    clamp_to_limits(p, out.tensions);
    tda_fail(out, Status::Ok, kNoMessage);
  } else {
    tda_fail(out, Status::Infeasible, infeasible_message);
  }
  tda_measure(p, out);
  return out.status;
}

// The tension space t0, N of the problem; on failure (Singular: W rank-deficient) the result
// gets zero tensions, its measures and that status, and false is returned.
inline bool tda_tension_space(TensionSpaceSolver& solver, const TdaProblem& p, TensionSpace& space, TdaResult& out) {
  const Status st = solver.compute(p.W, p.f, space);
  if (st == Status::Ok) return true;
  out.tensions.setZero();
  tda_measure(p, out);
  tda_fail(out, st,
           st == Status::Singular ? kRankDeficientWMessage : "invalid input: the tension space cannot be computed");
  return false;
}

}  // namespace cdpr
