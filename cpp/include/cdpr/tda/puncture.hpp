// Puncture method (K. Mueller, C. Reichert, T. Bruckmann, "Analysis of a real-time capable cable
// force computation method", Cable-Driven Parallel Robots (CableCon 2014), Springer 2015,
// pp. 227-238). Description followed: the paper's method as implemented in the open CASPR toolbox
// (id_cf_pm, J. Eden 2016), read for the algorithm only.
//
// Both points lie on the equilibrium set A = {t : W t = f}:
//   t0 = W^+ f                     the minimum 2-norm equilibrium (least overall tension),
//   t_c = t0 + N N^T t_m           the closed form solution (Pott et al. 2009), t_m = (t_min + t_max)/2
//                                  (or, with use_improved_closed_form, the improved closed form).
// If t0 is within the bounds it is returned (Ok). Otherwise, if t_c is within them, the segment
// t(s) = t0 + s (t_c - t0), s in [0, 1], stays on A and enters the box at
//     s* = max(0, max_i s_i),  s_i = (t_min,i - t0_i) / d_i for d_i > 0, (t_max,i - t0_i) / d_i for d_i < 0,
// with d = t_c - t0: the point where the segment "punctures" the boundary of the feasible set, the
// feasible point of the segment nearest to t0 (and, as |t(s)| grows with s, the one of least
// 2-norm on it). Result t(s*) (Ok). If t_c is outside the bounds: Infeasible, result t_c.
// (CASPR tests only the lower bounds when computing s*; both bounds are handled here.)
// Within the box means within feasibility_tolerance(p) = 1e-9 * max(1 N, |t_min|_inf, |t_max|_inf)
// of it (the shared rule, tda.hpp); an Ok result is clamped into it.
#pragma once
#include "cdpr/tda/closed_form.hpp"
#include "cdpr/tda/tda.hpp"
#include "cdpr/tension/tension_space.hpp"

namespace cdpr {

struct PunctureSettings {
  bool use_improved_closed_form = false;  // target t_c: Pott's closed form (false) or the improved one
};

class PunctureSolver {
 public:
  PunctureSolver(int n, int m);
  // InvalidInput for sizes other than (n, m), non-finite data or t_min > t_max; Singular when
  // rank(W) < n; else Ok or Infeasible. iterations = 0 (direct method).
  Status solve(const TdaProblem& p, const PunctureSettings& s, TdaResult& out);
  Status solve(const TdaProblem& p, TdaResult& out) { return solve(p, PunctureSettings{}, out); }

 private:
  int n_, m_;
  MinNormProjector projector_;  // t0 and the closed form by the normal equations (min_norm.hpp)
  TensionSpaceSolver ts_;       // the QR path, for an ill-conditioned W
  TensionSpace space_;
  ImprovedClosedFormSolver icf_;
  TdaResult target_;
  VecX tm_, lam_, d_, zero_;
};

}  // namespace cdpr
