// Minimum 2-norm tension distribution as an exact quadratic program:
//     minimise |t|_2  subject to  W t = f,  t_min <= t <= t_max.
// In null-space coordinates t = t0 + N lam (conventions.md, "Tension space") t0 is orthogonal to
// N's columns, so |t|^2 = |t0|^2 + |lam|^2 and the QP is the Euclidean projection of lam = 0 onto
// the polytope {A lam <= b} of null_space_bounds.hpp (2m half-spaces, one per tension limit).
//
// Method: the dual active-set method of Goldfarb & Idnani (1983) with Hessian G = I. It starts at
// the unconstrained minimum lam = 0 and repeatedly adds the most violated limit (largest violation
// in newtons, lowest row index on ties); each addition is a sequence of partial steps (dropping an
// active limit whose multiplier reaches zero) and ends with a full step onto the limit. Along the
// way the multipliers stay >= 0 and the objective increases strictly, so an active set never
// repeats: finite termination for any redundancy r. With G = I the step directions need only an
// orthonormal basis Q (and triangular R) of the active normals, N_A = Q R, kept by Gram-Schmidt
// with reorthogonalisation in preallocated r x r buffers (at most r limits are active at once):
//     primal step  z = (I - Q Q^T) n_p,    dual step  r = R^{-1} Q^T n_p.
// A violated limit whose normal lies in the span of the active ones (z = 0) with no multiplier
// that can drop (r <= 0) proves the feasible set empty (Goldfarb-Idnani infeasibility test).
//
// Status: InvalidInput (tda_problem_is_valid fails, sizes differ from (n, m), m <= n, settings out
// of range: max_iterations < 1, tolerance not in (0, kFeasibilityTolerance]); Singular (rank(W) < n,
// from TensionSpaceSolver); NotConverged (max_iterations steps, last iterate returned). When the
// Goldfarb-Idnani test finds the set empty, the max-min margin LP (OptimallySafeSolver, lp.hpp)
// gives the verdict (tda.hpp): Infeasible with its least-violating tensions (they minimise the
// largest bound violation with W t = f) when that violation exceeds feasibility_tolerance(p),
// Ok with them clamped when it does not (the set is empty only within the tolerance). Ok
// otherwise: every limit holds to tolerance * scale (scale = max(1 N, |t_min|_inf, |t_max|_inf)),
// and the result is then clamped into the limits. out.message says why a result is not Ok.
// iterations counts the Goldfarb-Idnani steps (plus the fallback's pivots when infeasible).
#pragma once
#include "cdpr/tda/lp.hpp"
#include "cdpr/tda/tda.hpp"
#include "cdpr/tension/tension_space.hpp"

namespace cdpr {

struct QpSettings {
  int max_iterations = 500;  // Goldfarb-Idnani steps (full and partial)
  double tolerance = 1e-10;  // accepted bound violation, relative to scale; at most kFeasibilityTolerance
};

class QpSolver {
 public:
  QpSolver(int n, int m);
  Status solve(const TdaProblem& p, const QpSettings& s, TdaResult& out);

 private:
  enum class Outcome { Optimal, Infeasible, IterationLimit };
  Outcome goldfarb_idnani(double feas_tol, int max_iterations, int& iterations);
  void rebuild_qr();     // Q, R of the active normals from scratch (after a drop)
  void drop_active(int k);  // removes active position k, then rebuild_qr()

  int n_, m_, r_;
  TensionSpaceSolver ts_solver_;
  TensionSpace ts_;
  MatX A_;               // 2m x r limits A lam <= b
  VecX b_;
  VecX x_;               // lam
  MatX Q_, R_;           // r x r: first q columns / q x q block in use
  Eigen::VectorXi active_;  // first q entries: rows of A in the active set
  Eigen::VectorXi is_active_;  // 2m flags
  VecX u_;               // multipliers of the active limits
  int q_ = 0;
  VecX np_, v_, w_, z_, rr_;
  OptimallySafeSolver fallback_;
};

}  // namespace cdpr
