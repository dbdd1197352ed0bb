// Stiffness Oriented Tension Distribution (SOTDA) and the intermediate solution
// (conventions.md, "Stiffness Oriented Tension Distribution").
//
// Objective: minimise |d^T dp(t)| over the feasible tension set, dX(t) = K(t)^-1 dw_e, where dp is
// the translation part of dX and d a unit direction in F_b: by default the direction of dw_e's
// force (dw_e defaults to w_e; the seed's d is the water jet's direction), and where dw_e has no
// force the pattern's default_direction (robot.hpp: y_b for 3R3T and 3T, x_b for 1R2T and 2T).
// A zero dw_e (no external wrench, and none given) would make every candidate's d^T dp zero and
// the choice arbitrary: dw_e is then 1 N along d (SotdaResult::small_wrench_assumed), the one rule
// every caller (the controller, the workspace, the explorer, the command line) inherits.
// Since K_a is linear in t and t = t0 + N lam, K(lam) = K0 + sum_j lam_j K_j (affine_stiffness.hpp),
// so a candidate costs one n x n LU. Modes (SotdaMode), one candidate generator each:
//   Vertices     the seed's real-time rule: vertices where at least one cable is at t_max (the
//                second at t_min or t_max); every vertex if none qualifies (fallback_used)
//   AllVertices  every vertex
//   Grid         a grid x grid meshgrid over the feasible set's bounding box, points outside the
//                set dropped (r = 1: grid points along the segment)
//   Optimal      the minimiser of |d^T dp| over the whole set, edges and interior included
//                (r <= 2; see SotdaSolver::solve)
// Intermediate solution: lam_IS = point_bary + nu (lam_SO - point_bary), feasible for nu in [0, 1] by
// convexity. Works for any redundancy r >= 1 (Grid and Optimal: r <= 2).
#pragma once
#include "cdpr/kinematics/geometry.hpp"
#include "cdpr/tda/affine_stiffness.hpp"
#include "cdpr/tda/barycenter.hpp"

namespace cdpr {

enum class SotdaMode { Vertices, AllVertices, Grid, Optimal };
const char* to_string(SotdaMode mode);  // "vertices", "all_vertices", "grid", "optimal"
bool sotda_mode_from_string(const char* name, SotdaMode& out);

struct SotdaSettings {
  double nu = 0.0;                  // in [0, 1]: 0 barycenter, 1 stiffness-oriented solution
  Vec3 direction = Vec3::Zero();    // d in F_b (normalised); zero: dw_e's force direction (file comment)
  VecN small_wrench;                // small wrench dw_e in the pattern's coordinates; empty: w_e
  SotdaMode mode = SotdaMode::Vertices;
  int grid = 50;                    // points per axis in Grid mode (grid^2 <= the solver's capacity)
  // Optimal mode: the minimiser is located to this tolerance in lam (N; relative to the tension
  // scale), and |d^T dp| there is below that of every vertex, edge and grid sample checked.
  double optimal_tolerance = 1e-10;
  // Also K^-1 dw_e and d^T dp of the barycenter and intermediate solutions (two n x n LUs). The
  // controller turns it off: its loop needs the tensions only (those fields then stay zero).
  bool displacements = true;
};

struct SotdaResult {
  SotdaResult(int n, int m, int r, int capacity);
  Status status = Status::InvalidInput;
  const char* message = "no solve yet";  // why the status is not Ok ("" when Ok; status.hpp)
  Vec3 direction = Vec3::Zero();         // the unit d used (F_b)
  // Solutions: stiffness-oriented (SO), intermediate (IS, for nu) and barycenter.
  VecX point_so, point_is, point_bary;                                // lam of each, r
  VecX tensions_so, tensions_is, tensions_bary;                       // m
  VecN displacement_so, displacement_is, displacement_bary;           // dX = K^-1 dw_e (pattern coordinates)
  double directional_displacement_so = 0.0, directional_displacement_is = 0.0,
         directional_displacement_bary = 0.0;                         // d^T dp (signed, m)
  VecN small_wrench;                                                  // the dw_e used (pattern coordinates)
  // The candidate table: lam, tensions and d^T dp of every candidate evaluated.
  int count = 0;
  MatX candidate_points;                     // r x capacity
  MatX candidate_tensions;                   // m x capacity
  VecX candidate_directional_displacements;  // capacity (NaN where K was singular)
  int chosen = -1;                           // index of the SO candidate
  bool fallback_used = false;                // Vertices mode: no vertex had a cable at t_max
  double residual = 0.0;                     // |W t_IS - f|
  bool small_wrench_assumed = false;  // dw_e was zero: 1 N along d (file comment)
};

// Everything SOTDA needs at a pose, allocated once for a robot.
class SotdaSolver {
 public:
  explicit SotdaSolver(const Robot& robot, int capacity = 2601);
  // Status: Ok; Infeasible (empty feasible set: every tension vector is the least-violating one
  // of the feasible-set solver); Singular (W rank-deficient, a cable of zero length, or K
  // singular at every candidate); InvalidInput (sizes, non-finite numbers, nu outside [0, 1],
  // a direction with no component along the pattern's translations, grid < 2 or
  // grid^2 > capacity in Grid and Optimal modes, Grid/Optimal with r > 2). On Singular and
  // InvalidInput every tension, lam and displacement of the result is zero. out.message says why
  // whenever the status is not Ok. Allocation-free.
  //
  // Optimal mode: (1) every vertex, grid x grid interior samples (grid from settings, at least
  // 16) and 32 samples per edge are evaluated; (2) if d^T dp changes sign between two samples,
  // a zero is located by bisection on the segment joining them (|d^T dp| = 0 is optimal); (3)
  // otherwise the best point of each edge is refined by golden-section search, and Newton's
  // method on the analytic gradient and Hessian of d^T dp (dg/dlam_j = -y^T K_j dX with
  // K^T y = d) is run from the best interior sample; (4) the best of all is the SO solution.
  Status solve(const VecN& pose, const VecN& w_e, const SotdaSettings& settings, SotdaResult& out);
  // The same with the geometry at the pose already computed (update_geometry for this robot),
  // e.g. by forward geometry in a controller. InvalidInput if its sizes are not this robot's.
  Status solve(const Geometry& geometry, const VecN& w_e, const SotdaSettings& settings, SotdaResult& out);

  // What is wrong with settings for redundancy r and a candidate capacity (nullptr: nothing);
  // small_wrench's size is checked by solve against the pattern.
  static const char* check_settings(const SotdaSettings& settings, int r, int capacity);

  const BarycenterSolver& feasible_set() const { return feasible_; }  // t0, N, polygon, vertices
  int capacity() const { return capacity_; }

 private:
  friend class TensionDistribution;  // has checked the geometry already: solve_prepared(Ok, ...)
  Status solve_prepared(Status geometry_status, const VecN& w_e, const SotdaSettings& settings, SotdaResult& out);
  // The geometry call without check_geometry, for a caller that has just checked it.
  Status solve_checked(const Geometry& geometry, const VecN& w_e, const SotdaSettings& settings, SotdaResult& out) {
    g_ = &geometry;
    return solve_prepared(Status::Ok, w_e, settings, out);
  }
  // The steps of a solve (sotda.cpp): what is wrong with the inputs (nullptr: nothing); the
  // direction d and dw_e as 6-D screws (false: d has no translation of the pattern); the result
  // once the candidates are in.
  const char* input_error(const VecN& w_e, const SotdaSettings& settings, const SotdaResult& out) const;
  bool set_load(const VecN& w_e, const SotdaSettings& settings, Vec3& d, SotdaResult& out);
  Status finish(const VecN& f, const SotdaSettings& settings, SotdaResult& out);
  // One candidate generator per mode: the feasible set's vertices (all, or the real-time rule's:
  // a cable at t_max), the grid, the optimum (sotda_optimal.cpp: r = 2 and r = 1).
  void vertex_candidates(bool at_max_only, SotdaResult& out);
  void grid_candidates(int grid, SotdaResult& out);
  void optimal_r2(SotdaResult& out, int grid, double tol);
  void optimal_r1(SotdaResult& out, double tol);
  // d^T dp and dX (the pattern's coordinates, zero where K is singular) at lam.
  bool displacement(const VecX& lam, double& dpd, VecN& dX);
  void add_candidate(const VecX& lam, SotdaResult& out);
  void add_candidate(const Eigen::Vector2d& lam, SotdaResult& out);
  bool inside(const Eigen::Vector2d& lam, double slack) const;
  // The feasible polygon's bounding box (r = 2).
  void polygon_box(Eigen::Vector2d& lo, Eigen::Vector2d& hi) const;
  double residual(const VecN& f, const VecX& t);

  const Robot& robot_;
  int n_, m_, r_, capacity_;
  Geometry geometry_;          // the pose overload's geometry
  const Geometry* g_ = &geometry_;  // the geometry of the current solve
  BarycenterSolver feasible_;        // tension space, feasible set and barycenter
  const TensionSpace& space_;        // = feasible_.tension_space()
  const FeasiblePolygon& polygon_;   // = feasible_.polygon() (r = 2)
  const FeasibleSegment& segment_;   // = feasible_.segment() (r = 1)
  Vec6 free_;                 // 1 for the pattern's screw coordinates
  AffineStiffness stiffness_;  // K(lam) at the current solve's geometry
  Vec6 dX_best_;               // dX at the best candidate so far
  double best_abs_dpd_ = 0.0;
  VecX lam_;
  double tension_scale_;       // of the robot's limits (tension_limits.hpp)
};

}  // namespace cdpr
