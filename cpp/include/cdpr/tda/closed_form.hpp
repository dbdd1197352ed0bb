// Closed-form TDAs.
//
// ClosedFormSolver (Pott, Bruckmann, Mikelsons 2009): the equilibrium tensions nearest (2-norm) to
// the middle tensions t_m = (t_min + t_max) / 2,
//     t = t_m + W^+ (f - W t_m)  =  t0 + N N^T t_m      (t0 = W^+ f, N orthonormal null(W) basis).
// Ok when t_min <= t <= t_max, else Infeasible with that t (W t = f still holds).
//
// ImprovedClosedFormSolver (Pott 2013/2014): repeat the closed form on the cables still free; while
// a free cable violates a bound, fix the one with the largest violation (in N) at the bound it
// violates, move its wrench w_j t_j to the right-hand side (f' = f - sum_fixed w_j t_j) and solve again
// with the remaining columns W_R:  t_R = t_m,R + W_R^+ (f' - W_R t_m,R). Ends Ok when every free
// cable is within bounds; Infeasible when a violation remains with only n free cables, or when the
// remaining columns lose rank (result: the last full-rank iterate, W t = f holds, fixed cables at
// their bounds). It is a heuristic: it can report Infeasible for a feasible problem.
// Allocation-free: the removed cables are masked (zero columns of W), so every factorisation keeps
// the constructed size.
//
// Both: Ok by the shared rule (tda.hpp): a computed t within feasibility_tolerance(p) =
// 1e-9 * max(1 N, |t_min|_inf, |t_max|_inf) of the box is clamped into it, so an Ok result always
// satisfies the bounds exactly; a t beyond is Infeasible (this method's point is outside).
#pragma once
#include "cdpr/tda/tda.hpp"
#include "cdpr/tension/min_norm.hpp"
#include "cdpr/tension/tension_space.hpp"

namespace cdpr {

class ClosedFormSolver {
 public:
  ClosedFormSolver(int n, int m);
  // InvalidInput for sizes other than (n, m), non-finite data or t_min > t_max; Singular when
  // rank(W) < n; else Ok or Infeasible.
  Status solve(const TdaProblem& p, TdaResult& out);

 private:
  int n_, m_;
  MinNormProjector projector_;  // the normal equations (the usual path)
  TensionSpaceSolver ts_;       // the QR path, for an ill-conditioned W
  TensionSpace space_;
  VecX tm_, lam_;
};


class ImprovedClosedFormSolver {
 public:
  ImprovedClosedFormSolver(int n, int m);
  // Statuses as ClosedFormSolver; iterations = number of cables fixed at a bound.
  Status solve(const TdaProblem& p, TdaResult& out);

 private:
  int n_, m_;
  MinNormProjector projector_;
  TensionSpaceSolver ts_;
  TensionSpace space_;
  MatX Wr_;                                 // W with the fixed cables' columns zeroed
  VecN fr_;                                 // f minus the fixed cables' wrench
  VecX tm_, t_, lam_;
  Eigen::Matrix<bool, Eigen::Dynamic, 1> free_;  // active-cable mask
};

}  // namespace cdpr
