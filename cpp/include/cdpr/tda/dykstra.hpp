// Dykstra's alternating projections TDA (Hassan & Khajepour 2011): the Euclidean projection of a
// reference point t_ref onto the feasible set F = A ∩ B, A = {t : W t = f}, B = [t_min, t_max],
// i.e. the feasible tensions nearest t_ref (default t_ref = 0: the minimum 2-norm tensions).
//
// Iteration (Boyle-Dykstra), x_0 = t_ref, q_0 = 0:
//     y_k = P_A(x_{k-1}),   x_k = P_B(y_k + q_{k-1}),   q_k = y_k + q_{k-1} - x_k
// with P_A(z) = t0 + N N^T (z - t0) (t0 = W^+ f, N orthonormal null-space basis) and P_B the clamp.
// The correction q (the part of y + q the clamp cut off) makes (x_k, y_k) converge to the
// projection itself, not just to some point of F. A's own correction is left out: A is affine,
// and that correction lies in range(W^T), which P_A ignores, so the iterates are the same.
//
// Why it can be slow, and what is done about it:
//  - Stalls. A bound clamped early with a large correction q_i must unwind it by |y_i - x_i| per
//    sweep before the iterate moves again; meanwhile x stays exactly the same (seen: tens of
//    thousands of identical sweeps). While x_k = x_{k-1}, y repeats and y + q moves by
//    d = y - x per sweep, so the number J of sweeps until the first clamp changes is known in
//    closed form (per cable: the distance of y_i + q_i to its bound over -d_i); q += J d then
//    performs those J sweeps at once. The sequence is Dykstra's own (in exact arithmetic).
//  - Linear convergence, and slow releases. Near-degenerate geometry (a small angle between A
//    and the active face of B) makes the rate close to 1, and a bound clamped early unwinds its
//    correction slowly (x moving a little all the while). But the clamp pattern P (the bounds
//    with q_i != 0, and their sides) settles long before the iterates do: every bound active at
//    the solution is in it once its correction nears its (non-zero) multiplier, and what takes
//    long is the release of the others. So when P has held for 5 sweeps (and again after 20, 80,
//    320, ... sweeps), the projection onto A with P's bounds as equalities is computed exactly
//    (null-space coordinates: min |lam - lam_ref| subject to N_S lam = bounds_S - t0_S, by
//    Gram-Schmidt of the rows of N_S), then with P less any one of its bounds, then less any two
//    (only sets of at most r bounds; each also with the bound its projection violates the most
//    added, for an active bound the iterates approach from inside and have not clamped yet),
//    and the first that satisfies the KKT conditions of the
//    projection onto F is the result: every bound within feasibility_tolerance * scale, every
//    multiplier of its bound's sign to that tolerance. A KKT point is the projection (strict
//    convexity); one whose multipliers are off by delta is the exact projection of a point
//    within ~delta of t_ref, so within ~delta of the answer (projection is non-expansive).
//
// Status (scale = tension_scale(p) = max(1 N, |t_min|_inf, |t_max|_inf)):
//  - Ok: the KKT test above passed, or |x_k - x_{k-1}|_inf <= tolerance * scale with y_k
//    violating no bound by more than feasibility_tolerance * scale (and no stall pending). The
//    result is then clamped into the limits (|W t - f| <= |W| feasibility_tolerance * scale).
//  - Infeasible / the verdict near the boundary: when the gap v = y_k - x_k certifies an empty
//    intersection (v' = v - N N^T v, v's component normal to A: every t in A has v'^T t = v'^T t0
//    while every t in B has v'^T t <= sum_i max(v'_i t_min,i, v'_i t_max,i); a strict separation by
//    more than rounding is a Farkas-type proof that A ∩ B is empty), when x and y stop for good
//    outside the box (a stall that never ends: the limit of the iteration on an empty set, with
//    a gap too small for the certificate to beat rounding, ~1e-8 relative), or at the iteration
//    cap, the max-min margin LP (OptimallySafeSolver, lp.hpp) decides, as for the QP: margin below
//    -feasibility_tolerance(p) gives Infeasible with the LP's tensions, which minimise the
//    largest bound violation with W t = f (the least-violating tensions); a margin within the
//    tolerance (the set is empty or a point to within it) gives Ok with those tensions clamped.
//  - NotConverged: the cap was reached on a non-empty set (or the iterates stopped outside it by
//    rounding); the last y_k (W t = f holds). A certificate the LP contradicts (rounding) is
//    ignored from then on.
// iterations counts the sweeps computed (a stall jump counts as one) plus the LP's pivots when
// it was consulted. r = 0: t = t0, Ok when within the tolerance, else Infeasible.
#pragma once
#include "cdpr/tda/lp.hpp"
#include "cdpr/tda/tda.hpp"
#include "cdpr/tension/tension_space.hpp"

namespace cdpr {

struct DykstraSettings {
  int max_iterations = 20000;           // cap on Dykstra sweeps (one sweep = both projections)
  double tolerance = 1e-13;             // step size |x_k - x_{k-1}|_inf below tolerance * scale
  double feasibility_tolerance = 1e-12; // accepted bound violation / multiplier sign error, relative
                                        // to scale; at most kFeasibilityTolerance (tda.hpp)
  VecX t_ref;                           // reference point (size m); empty means 0
};

class DykstraSolver {
 public:
  DykstraSolver(int n, int m);
  // InvalidInput: sizes differ from (n, m), non-finite data, t_min > t_max, bad settings
  // (max_iterations < 1, tolerance not finite and > 0, feasibility_tolerance not in
  // (0, kFeasibilityTolerance], t_ref neither empty nor m finite values); Singular: rank(W) < n.
  // Otherwise Ok / Infeasible / NotConverged as described above. Allocation-free.
  Status solve(const TdaProblem& p, const DykstraSettings& s, TdaResult& out);

 private:
  // One sweep from x_: y_ = P_A(x_), then x_, q_ as in the file comment; returns |x_new - x_old|_inf.
  double sweep(const TdaProblem& p);
  // After a sweep that left x_ unchanged: Skipped when the number J of further sweeps that keep it
  // so is finite (q_ then gets those J sweeps at once), Forever when x_ never moves again (x_, y_
  // are the limit: converged, or an empty set), Moves when the next sweep moves it.
  enum class Stall { Moves, Skipped, Forever };
  Stall skip_stall(const TdaProblem& p);
  // Updates the clamp pattern; true when it has just been unchanged for kPolishAfter sweeps, and
  // again after 4, 16, ... times as many.
  bool pattern_settled();
  // The exact projection from the current clamp pattern, into t_ (file comment): the pattern,
  // then the pattern less one or two bounds (at most r left), the first that passes the KKT
  // test with tolerance feas (N). False when none does.
  bool polish(const TdaProblem& p, double feas);
  // The projection of t_ref onto A with the bounds of work_ as equalities: lam_, t_, and the
  // multipliers mu_ of the cables rows_[0..n_rows_) (a row dependent on those before is left out).
  void equality_projection(const TdaProblem& p);
  // The KKT conditions of the projection onto F at t_ (multiplier signs, every bound) to feas.
  bool kkt_holds(const TdaProblem& p, double feas) const;
  // Adds to work_ the bound t_ violates the most (by more than feas); false when there is none.
  bool add_most_violated(const TdaProblem& p, double feas);
  // The cable of the k-th clamped bound of the pattern.
  int nth_clamped(int k) const;
  // The Farkas certificate of an empty intersection from the gap y_ - x_ (file comment).
  bool separated(const TdaProblem& p, double scale);
  // Runs the margin LP into out; true when its verdict stands (an empty set, Infeasible or Ok
  // within the tolerance, or an LP failure), false when the set is non-empty (margin >= 0).
  bool margin_decides(const TdaProblem& p, TdaResult& out);
  // Result t (clamped when Ok), its measures, status and message.
  Status finish(const TdaProblem& p, const VecX& t, Status status, const char* message, TdaResult& out);

  static constexpr int kPolishAfter = 5;     // sweeps a clamp pattern must hold before it is polished
  static constexpr int kMaxPolishDrops = 2;  // clamped bounds polish may release
  int n_, m_, r_;
  TensionSpaceSolver ts_;
  TensionSpace space_;
  VecX x_, y_, q_, z_, v_, t_;
  VecX lam_, lam_ref_;          // r: null-space coordinates; N^T (t_ref - t0)
  Eigen::VectorXi pattern_;     // m: sign of q_ (the clamped bound), the last settled pattern
  Eigen::VectorXi work_;        // m: polish's working active set
  int n_rows_ = 0;              // |S| of the last equality projection
  int stable_ = 0;              // sweeps the pattern has held
  int next_try_ = kPolishAfter; // polish when stable_ reaches it (then 4 times later, ...)
  Eigen::VectorXi rows_;        // r: the cables of the polished pattern
  MatX Q_, R_;                  // r x r: Gram-Schmidt of their rows of N (Q: r x |S|, R: |S| x |S|)
  VecX w_, mu_;                 // r
  OptimallySafeSolver margin_lp_;
};

}  // namespace cdpr
