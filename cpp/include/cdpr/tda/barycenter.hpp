// Barycenter tension distribution (Lamaury & Gouttefarde; Mikelsons et al. for r >= 3): the
// tensions at the barycenter of the feasible set {lam : t_min <= t0 + N lam <= t_max}, the
// centroid of the set in its own affine hull:
//   r = 0  the unique solution t0 (Ok if within the limits),
//   r = 1  the feasible segment's midpoint,
//   r = 2  the feasible polygon's area centroid (conventions.md),
//   r = 3, 4  the polytope's volume centroid (polytope.hpp: exact facet-pyramid decomposition;
//          a flat polytope's centroid in its own hull: a facet's, an edge's midpoint, a point),
//   r > 4  not supported: InvalidInput, "invalid input: the barycenter supports redundancy r <= 4"
//          (the vertex enumeration grows as C(m, r) 2^r).
// Ok or Infeasible by the shared rule (tda.hpp: some tensions within feasibility_tolerance(p) of
// every limit); when the set is empty only within that tolerance, the barycenter is the one of
// the least relaxed set (a point, in practice).
// The solver keeps the tension space and the feasible set it computed, for SOTDA and plots.
#pragma once
#include "cdpr/tension/feasible/polygon.hpp"
#include "cdpr/tension/feasible/polytope.hpp"
#include "cdpr/tda/tda.hpp"
#include "cdpr/tension/tension_space.hpp"

namespace cdpr {

class BarycenterSolver {
 public:
  BarycenterSolver(int n, int m);
  // Ok; Infeasible (empty set: the least-violating tensions of the feasible-set solver);
  // Singular (rank(W) < n); InvalidInput (sizes, non-finite numbers, t_min > t_max, r > 4).
  // out.message says why it is not Ok. Allocation-free.
  Status solve(const TdaProblem& p, TdaResult& out);
  // solve() for a problem its caller knows is valid (sizes n x m, finite, t_min <= t_max): the
  // barycenter's tensions and the status, without those checks and without measuring the
  // residual (SOTDA's path, which has checked its problem). InvalidInput only for r > 4.
  Status solve_checked(const TdaProblem& p, VecX& tensions);
  // Why the last solve or solve_checked was not Ok ("" when it was; a static string).
  const char* message() const { return message_; }

  int redundancy() const { return m_ - n_; }
  const TensionSpace& tension_space() const { return space_; }
  const FeasiblePolygon& polygon() const { return polygon_; }     // r = 2
  const FeasibleSegment& segment() const { return segment_; }     // r = 1
  const FeasiblePolytope& polytope() const { return polytope_; }  // r >= 3
  const VecX& barycenter() const { return lam_; }                 // lam (r)

  // Vertices of the last feasible set: count, lam of vertex k (into lam, size r), tensions.
  int vertex_count() const;
  void vertex(int k, VecX& lam) const;
  double vertex_tension(int k, int cable) const {  // inline: SOTDA reads every entry per solve
    const int r = m_ - n_;
    if (r == 1) return k == 0 ? segment_.tensions_lo(cable) : segment_.tensions_hi(cable);
    if (r == 2) return polygon_.tensions(cable, k);
    return polytope_.tensions(cable, k);
  }

 private:
  int n_, m_;
  TensionSpaceSolver space_solver_;
  TensionSpace space_;
  PolygonSolver polygon_solver_;
  FeasiblePolygon polygon_;
  SegmentSolver segment_solver_;
  FeasibleSegment segment_;
  PolytopeSolver polytope_solver_;
  FeasiblePolytope polytope_;
  VecX lam_;
  const char* message_ = "not solved";
};

}  // namespace cdpr
