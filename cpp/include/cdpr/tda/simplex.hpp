// Dense two-phase simplex for a small LP in inequality form (the engine of the LP tension
// distributions, lp.hpp):
//     (P)  minimise c^T x  subject to  A x <= b,      x in R^d free, A: rows x d,
// solved through its Lagrange dual in standard form,
//     (D)  minimise b^T y  subject to  A^T y = -c,  y >= 0.
// (D) is solved by the revised primal simplex method on d equality rows: phase 1 with d artificial
// variables (basis = identity after flipping rows so that the right-hand side is >= 0), artificials
// then driven out of the basis, phase 2 on b^T y. The d x d basis matrix is refactorised by LU with
// partial pivoting at every pivot (d is small), and pivots follow Bland's rule: entering variable =
// lowest index with a negative reduced cost, leaving variable = lowest index among the minimum
// ratios. Bland's rule excludes cycling, so the method terminates finitely; ties are broken by
// index, so the result is deterministic.
//
// Why the dual: at an optimal basis B of (D) the simplex multipliers pi (B^T pi = b_B) solve (P).
// The reduced costs b_j - A_j pi >= 0 are exactly the primal slacks, so pi is feasible for (P), and
// complementary slackness with y makes it optimal; the d basic rows are active at pi, a vertex of
// {A x <= b}. (D) unbounded <=> (P) infeasible; (D) infeasible <=> (P) infeasible or unbounded.
// The primal vertex needs no phase-1 point of its own: (D)'s phase 1 starts from the identity.
#pragma once
#include "cdpr/core/types.hpp"

namespace cdpr {

enum class LpOutcome {
  Optimal,         // x() is an optimal vertex of (P)
  Infeasible,      // (P) has no feasible point (or is unbounded, which the TDA problems never are)
  IterationLimit,  // max_iterations pivots done; x() is the last basis' multiplier vector
  Singular,        // a basis matrix was numerically singular (x() as for IterationLimit)
};

class InequalityLp {
 public:
  InequalityLp(int d, int rows);

  // Problem data, preallocated (rows x d, rows, d): the caller writes them before solve().
  MatX A;
  VecX b;
  VecX c;

  // Solves (P). A primal slack b_j - A_j x >= -slack_tol counts as satisfied (units of b); this is
  // the optimality tolerance of (D)'s phase 2. Allocation-free.
  LpOutcome solve(int max_iterations, double slack_tol);

  const VecX& x() const { return x_; }
  int iterations() const { return iterations_; }  // pivots of both phases
  // Rows of A that define the final vertex (the structural basic variables of (D)); entries are
  // -1 for basis positions still held by an artificial (redundant rows, not met for full-rank A).
  const Eigen::VectorXi& basis_rows() const { return basis_rows_; }

 private:
  enum class Phase { One, Two };
  LpOutcome run(Phase phase, int max_iterations, double reduced_cost_tol);
  bool factor();                            // LU of the basis matrix into lu_, perm_
  void solve_basis(VecX& v) const;          // v <- B^{-1} v
  void solve_basis_transpose(VecX& v) const;  // v <- B^{-T} v
  void load_column(int j, VecX& out) const;  // column j of [E  I]
  void compute_multipliers();               // pi_ from the current basis and cost_
  int ratio_test() const;                   // the leaving basis position for alpha_, or -1

  int d_, rows_;
  int iterations_ = 0;
  MatX E_;                 // d x rows: A^T with rows multiplied by sign_
  VecX g_;                 // d: -c with rows multiplied by sign_ (so g_ >= 0)
  VecX sign_;              // d: +-1
  VecX cost_;              // rows + d: the current phase's costs
  Eigen::VectorXi basis_;  // d: variable index at each basis position
  Eigen::VectorXi is_basic_;  // rows + d: 1 if basic
  Eigen::VectorXi rejected_;  // rows: 1 for a column whose pivot left the current basis singular
  Eigen::VectorXi basis_rows_;
  Eigen::VectorXi perm_;   // d: row permutation of the LU
  MatX lu_;                // d x d
  VecX yB_, pi_, alpha_, x_;
  mutable VecX work_;      // scratch of the triangular solves
};

}  // namespace cdpr
