// The workspace evaluator: at one pose, whether a set of external wrenches can all be balanced
// within the tension limits (the wrench-feasible workspace), how far inside the limits, and the
// per-pose quantities a designer maps over a workspace. Model/data split: the robot is shared and
// immutable, every buffer is allocated by the constructor, evaluate() never allocates or throws.
//
//   cdpr::WorkspaceEvaluator ws(robot);
//   cdpr::WorkspaceSettings settings;          // quantities off by default: feasibility and margin only
//   cdpr::WorkspacePoint point;
//   ws.evaluate(pose, wrenches, load, settings, point);   // wrenches: n x k, one column per wrench
//
// Definitions (conventions.md "Static equilibrium", "Tension space", "Stiffness"):
//  - margin(w) = max over W t = -(w + w_g) of min_i min(t_i - t_min,i, t_max,i - t_i): the
//    optimally-safe LP (tda/lp.hpp), in N; < 0 when no tensions balance w (minus the smallest
//    achievable largest limit violation).
//  - The pose is wrench-feasible for the set {w_1..w_k} when min_j margin(w_j) >= -feasibility
//    tolerance (tda.hpp): the set of balanced wrenches is convex, so a box or polytope of
//    wrenches is feasible exactly when its vertices are. The static workspace is the set {0}.
//  - closure: the wrench-closure index max { min_i t_i : W t = 0, sum_i t_i <= m }, in [0, 1]
//    (t scaled to mean tension at most 1). Positive exactly when some strictly positive tensions
//    are in W's null space, i.e. when the cables can resist every wrench (wrench closure, with no
//    tension limits); 0 otherwise, and independent of the null-space basis.
//  - The load quantities, at the single wrench `load`: the feasible set's size (its r-volume:
//    length for r = 1, area for r = 2, volume for r = 3, 4; N^r), the stiffness K = K_p + K_a
//    (+ K_g) at the barycenter tensions (the smallest eigenvalue of its symmetric part
//    (K + K^T) / 2, i.e. min x^T K x / x^T x, and that part's condition number), SOTDA's
//    d^T dp at the barycenter, SO and IS points, the SO gain 100 (|dp_bary| - |dp_SO|) /
//    |dp_bary| in %, and the real-time rule's gap |dp_SO(vertices)| - |dp_SO(optimal)| in m.
//    Each is NaN where the feasible set under the load is empty (or K is singular there).
#pragma once
#include <limits>

#include "cdpr/tda/barycenter.hpp"
#include "cdpr/tda/lp.hpp"
#include "cdpr/tda/sotda.hpp"

namespace cdpr {

struct WorkspaceSettings {
  bool closure = false;        // the wrench-closure index
  bool set_size = false;       // the feasible set's r-volume under the load
  bool stiffness = false;      // K's smallest eigenvalue and condition number at the barycenter
  bool sotda = false;          // d^T dp at barycenter, SO and IS and the SO gain
  bool rule_gap = false;       // the real-time rule's gap to the optimum (r <= 2; an optimal-mode solve)
  SotdaSettings sotda_settings;  // nu, direction, dw_e (empty: the load) for the SOTDA quantities
  LpSettings lp;               // the margin and closure LPs
};

struct WorkspacePoint {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  // Ok: everything asked was evaluated (feasible or not); Singular: a zero-length cable or a
  // rank-deficient W (not feasible, margin NaN); InvalidInput: sizes, non-finite numbers or
  // settings; NotConverged: a margin LP hit its pivot cap (margin NaN).
  Status status = Status::InvalidInput;
  const char* message = "no evaluation yet";
  bool feasible = false;       // every wrench of the set balanced within the limits
  double margin = kNaN;        // min_j margin(w_j), N
  int limiting_wrench = -1;    // the j of that minimum
  double closure = kNaN;
  double set_size = kNaN;
  double k_min = kNaN, k_condition = kNaN;
  double directional_displacement_bary = kNaN, directional_displacement_so = kNaN,
         directional_displacement_is = kNaN, so_gain = kNaN, rule_gap = kNaN;
};

class WorkspaceEvaluator {
 public:
  explicit WorkspaceEvaluator(const Robot& robot);
  // wrenches: n x k (k >= 1, at most kMaxWrenches), one external wrench per column, in the
  // pattern's coordinates; load: n. Allocation-free.
  Status evaluate(const VecN& pose, const Eigen::Ref<const MatX>& wrenches, const VecN& load,
                  const WorkspaceSettings& settings, WorkspacePoint& out);
  static constexpr int kMaxWrenches = 4096;

  const Robot& robot() const { return robot_; }

 private:
  bool closure_index(double& index);
  void load_quantities(const VecN& load, const WorkspaceSettings& settings, WorkspacePoint& out);

  const Robot& robot_;
  int n_, m_, r_;
  Geometry geometry_;
  VecN f_;
  TdaResult tda_;
  OptimallySafeSolver margin_solver_;
  TensionSpaceSolver closure_space_solver_;
  TensionSpace closure_space_;
  InequalityLp closure_lp_;  // variables (lam, s): m rows s - N_i lam <= 0 and one row 1^T N lam <= m
  BarycenterSolver barycenter_;
  SotdaSolver sotda_;
  SotdaResult sotda_result_;
  SotdaSettings sotda_settings_;  // the caller's, with the mode switched for the rule gap
  Eigen::SelfAdjointEigenSolver<MatN> eigen_;
  MatN K_;
};

}  // namespace cdpr
