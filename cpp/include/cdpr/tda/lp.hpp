// Linear-programming tension distributions, both solved in null-space coordinates t = t0 + N lam
// (conventions.md, "Tension space"; limits as half-spaces A lam <= b, null_space_bounds.hpp) by the
// dense dual simplex engine of simplex.hpp (Bland's rule: finite, deterministic).
//
//  - OptimallySafeSolver, the max-min margin LP:
//        maximise s  subject to  W t = f,  t_min + s <= t <= t_max - s,
//    i.e. over (lam, s): N_i lam + s <= t_max,i - t0_i and -N_i lam + s <= t0_i - t_min,i.
//    s* is the distance of the nearest tension to its nearest limit. The LP is always feasible
//    and bounded (2 s <= t_max,i - t_min,i; N has full column rank), and when s* < 0 its t
//    minimises the largest bound violation max_i max(t_min,i - t_i, t_i - t_max,i): the
//    least-violating tensions in the sense of TdaResult::bound_violation.
//  - LpSolver, minimum 1-norm: minimise sum_i t_i (= |t|_1 since limits are >= 0 in practice;
//    the LP minimises the sum whatever the signs) subject to W t = f, t_min <= t <= t_max, i.e.
//    minimise (N^T 1)^T lam over {A lam <= b}. Non-unique optima: the vertex the pivoting rule
//    reaches (deterministic).
//
// Status (both): InvalidInput when tda_problem_is_valid fails, the sizes differ from (n, m),
// m <= n, or the settings are out of range (max_iterations < 1, tolerance not in
// (0, kFeasibilityTolerance]); Singular when TensionSpaceSolver finds rank(W) < n or a simplex
// basis is singular; NotConverged after max_iterations pivots (last iterate returned);
// Infeasible (the shared verdict, tda.hpp) when the margin s* < -feasibility_tolerance(p), with
// the least-violating tensions of the margin LP (W t = f holds, the bounds do not); Ok otherwise,
// including an empty set within the tolerance (the margin LP's tensions, clamped). An Ok result
// is feasible to that tolerance and then clamped into the limits, so the bounds hold exactly.
// out.message says why a result is not Ok. Residual and bound_violation always come from
// tda_measure (left 0 for InvalidInput, when nothing is measured).
#pragma once
#include "cdpr/tda/simplex.hpp"
#include "cdpr/tda/tda.hpp"
#include "cdpr/tension/tension_space.hpp"

namespace cdpr {

struct LpSettings {
  int max_iterations = 500;  // simplex pivots, both phases
  double tolerance = 1e-10;  // feasibility / optimality tolerance on slacks, relative to scale; at most
                             // kFeasibilityTolerance (tda.hpp)
};

// Max-min margin ("optimally safe") tensions. The margin s* of the last solve is margin().
class OptimallySafeSolver {
 public:
  OptimallySafeSolver(int n, int m);
  Status solve(const TdaProblem& p, const LpSettings& s, TdaResult& out);
  // s* of the last solve (N): >= 0 when the feasible set is non-empty, < 0 (minus the least
  // achievable largest bound violation) when it is empty; the verdict is Ok down to
  // s* = -feasibility_tolerance(p). 0 when the last solve found no LP solution (InvalidInput, ...).
  double margin() const { return margin_; }

 private:
  int n_, m_, r_;
  TensionSpaceSolver ts_solver_;
  TensionSpace ts_;
  InequalityLp lp_;  // variables (lam, s), 2m rows
  double margin_ = 0.0;
};

// Minimum 1-norm (minimum sum) tensions.
class LpSolver {
 public:
  LpSolver(int n, int m);
  Status solve(const TdaProblem& p, const LpSettings& s, TdaResult& out);

 private:
  int n_, m_, r_;
  TensionSpaceSolver ts_solver_;
  TensionSpace ts_;
  InequalityLp lp_;               // variables lam, 2m rows
  OptimallySafeSolver fallback_;  // least-violating tensions when the set is empty
};

// Shared by the TDAs in null-space coordinates: true when (n, m, settings) are acceptable and the
// problem is valid for them; on false, out is reset to InvalidInput (tensions zeroed if sized m).
bool tda_opt_check_input(int n, int m, const TdaProblem& p, int max_iterations, double tolerance, TdaResult& out);

// Map of a least-violating fallback solve (OptimallySafeSolver) after the main method found the
// set empty: an Ok fallback means the set is empty only to within the feasibility tolerance, so
// its clamped tensions are returned as Ok; otherwise the fallback's status (Infeasible, ...) and
// message stand. Adds the main method's iterations to out.iterations.
Status tda_opt_least_violating(OptimallySafeSolver& fallback, const TdaProblem& p, const LpSettings& s,
                                    int main_iterations, TdaResult& out);

}  // namespace cdpr
