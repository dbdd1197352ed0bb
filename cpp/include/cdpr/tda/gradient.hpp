// p-norm TDA (Bruckmann et al.; Verhoeven 2004): the equilibrium tensions that minimise
//     F(t) = sum_i |(t_i - t_m,i) / h_i|^p,   t_m = (t_min + t_max) / 2,  h_i = (t_max,i - t_min,i) / 2,
// over t = t0 + N lam (t0 = W^+ f, N orthonormal null(W) basis). F is convex and twice continuously
// differentiable in lam for p >= 2, so a damped Newton method on lam (Hessian
// N^T diag(p (p - 1) |u_i|^(p-2) / h_i^2) N, Levenberg shift when it is not positive definite,
// Armijo backtracking) converges to the global minimiser. Start: lam = N^T t_m, the p = 2 optimum
// with equal weights (the closed form solution).
//
// Default p = 4: p = 2 would reproduce a weighted closed form; a larger p pushes harder towards
// min max_i |u_i| (the most centred tensions), but the Hessian degrades as p grows; 4 is the usual
// compromise in the cited work. Any real p in [2, 100] is accepted (|u|^p is C^2 for p >= 2).
//
// The p-norm does not enforce the bounds: Ok when the minimiser satisfies them to the shared
// feasibility_tolerance(p) = 1e-9 * max(1 N, |t_min|_inf, |t_max|_inf) (tda.hpp; it is then
// clamped into them), Infeasible otherwise
// with the minimiser (W t = f holds; it is the equilibrium least outside in the p-norm sense).
// Converged when a Newton step moves t by at most tolerance * max_i h_i (inf-norm), or when
// backtracking can no longer decrease F (rounding level). NotConverged at max_iterations.
// A cable with t_min = t_max gets h_i = 1e-9 * max(1, |t_min|_inf, |t_max|_inf) instead of 0.
#pragma once
#include "cdpr/tda/tda.hpp"
#include "cdpr/tension/tension_space.hpp"

namespace cdpr {

struct GradientSettings {
  double p = 4.0;            // exponent, in [2, 100]
  int max_iterations = 100;  // Newton iterations
  double tolerance = 1e-10;  // step in t, relative to the largest half range
};

class GradientSolver {
 public:
  GradientSolver(int n, int m);
  // InvalidInput for sizes other than (n, m), non-finite data, t_min > t_max or bad settings;
  // Singular when rank(W) < n; else Ok, Infeasible or NotConverged (see above).
  Status solve(const TdaProblem& p, const GradientSettings& s, TdaResult& out);

 private:
  // F at lam, with u_ = (t0 + N lam - t_m) / h.
  double objective(const VecX& lam, double pw);

  int n_, m_;
  TensionSpaceSolver ts_;
  TensionSpace space_;
  VecX tm_, h_, t_, u_, wg_, wh_;
  VecX lam_, trial_, g_, d_;
  MatX H_, NW_;
  Eigen::LLT<MatX> llt_;
};

}  // namespace cdpr
