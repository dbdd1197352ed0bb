#include "cdpr/tda/simplex.hpp"

#include <cmath>
#include <limits>

namespace cdpr {

namespace {
// alpha_i below kPivotTol max(1, |alpha|_inf) is not a pivot (the columns are O(1)). A degenerate
// pivot (basic value 0) on an entry of 1e-10, rounding of an exact zero, made the next basis
// singular to working precision: optimally_safe said "singular" for a W of condition 1.3 with a
// 5.75 N margin (a 3T robot 1 um off a symmetric pose, three bounds meeting at the optimum).
constexpr double kPivotTol = 1e-9;
constexpr double kRatioTieTol = 1e-12;    // ratios this close are ties (Bland: lowest index wins)
constexpr double kPhaseOneCostTol = 1e-11;  // phase-1 reduced costs are unitless and O(1)
constexpr double kSingularTol = 1e-13;    // LU pivot relative to the basis' largest entry
}  // namespace

InequalityLp::InequalityLp(int d, int rows)
    : A(MatX::Zero(rows, d)),
      b(VecX::Zero(rows)),
      c(VecX::Zero(d)),
      d_(d),
      rows_(rows),
      E_(d, rows),
      g_(d),
      sign_(d),
      cost_(rows + d),
      basis_(d),
      is_basic_(rows + d),
      rejected_(Eigen::VectorXi::Zero(rows)),
      basis_rows_(d),
      perm_(d),
      lu_(d, d),
      yB_(d),
      pi_(d),
      alpha_(d),
      x_(VecX::Zero(d)),
      work_(d) {}

void InequalityLp::load_column(int j, VecX& out) const {
  if (j < rows_) {
    out = E_.col(j);
  } else {
    out.setZero();
    out(j - rows_) = 1.0;
  }
}

bool InequalityLp::factor() {
  for (int k = 0; k < d_; ++k) {
    const int j = basis_(k);
    if (j < rows_) {
      lu_.col(k) = E_.col(j);
    } else {
      lu_.col(k).setZero();
      lu_(j - rows_, k) = 1.0;
    }
  }
  const double big = lu_.cwiseAbs().maxCoeff();
  for (int i = 0; i < d_; ++i) perm_(i) = i;
  for (int k = 0; k < d_; ++k) {
    int p = k;
    for (int i = k + 1; i < d_; ++i)
      if (std::fabs(lu_(i, k)) > std::fabs(lu_(p, k))) p = i;
    if (!(std::fabs(lu_(p, k)) > kSingularTol * big)) return false;
    if (p != k) {
      lu_.row(p).swap(lu_.row(k));
      std::swap(perm_(p), perm_(k));
    }
    for (int i = k + 1; i < d_; ++i) {
      const double l = lu_(i, k) / lu_(k, k);
      lu_(i, k) = l;
      for (int j = k + 1; j < d_; ++j) lu_(i, j) -= l * lu_(k, j);
    }
  }
  return true;
}

// P B = L U with row i of P B = row perm_(i) of B.
void InequalityLp::solve_basis(VecX& v) const {
  for (int i = 0; i < d_; ++i) work_(i) = v(perm_(i));
  for (int i = 0; i < d_; ++i)
    for (int j = 0; j < i; ++j) work_(i) -= lu_(i, j) * work_(j);
  for (int i = d_ - 1; i >= 0; --i) {
    for (int j = i + 1; j < d_; ++j) work_(i) -= lu_(i, j) * work_(j);
    work_(i) /= lu_(i, i);
  }
  v = work_;
}

// B^T = U^T L^T P: solve U^T w = v, L^T z = w, then v = P^T z.
void InequalityLp::solve_basis_transpose(VecX& v) const {
  work_ = v;
  for (int i = 0; i < d_; ++i) {
    for (int j = 0; j < i; ++j) work_(i) -= lu_(j, i) * work_(j);
    work_(i) /= lu_(i, i);
  }
  for (int i = d_ - 1; i >= 0; --i)
    for (int j = i + 1; j < d_; ++j) work_(i) -= lu_(j, i) * work_(j);
  for (int i = 0; i < d_; ++i) v(perm_(i)) = work_(i);
}

void InequalityLp::compute_multipliers() {
  for (int k = 0; k < d_; ++k) pi_(k) = cost_(basis_(k));
  solve_basis_transpose(pi_);
}

// Ratio test on alpha_ (the entering column in the basis) and yB_ (the basic values): the basis
// position that leaves, or -1 when no entry of alpha_ is a pivot. Among ties the basic variable
// of lowest index leaves (Bland).
int InequalityLp::ratio_test() const {
  int leave = -1;
  double best = std::numeric_limits<double>::infinity();
  const double pivot_tol = kPivotTol * std::fmax(1.0, alpha_.cwiseAbs().maxCoeff());
  for (int i = 0; i < d_; ++i) {
    if (!(alpha_(i) > pivot_tol)) continue;
    const double ratio = std::fmax(yB_(i), 0.0) / alpha_(i);
    if (leave < 0 || ratio < best - kRatioTieTol) {
      best = ratio;
      leave = i;
    } else if (ratio <= best + kRatioTieTol && basis_(i) < basis_(leave)) {
      best = std::fmin(best, ratio);
      leave = i;
    }
  }
  return leave;
}

LpOutcome InequalityLp::run(Phase phase, int max_iterations, double reduced_cost_tol) {
  // The last pivot, to take back when it leaves a basis singular to working precision: on a
  // degenerate vertex a pivot of 1e-8 (real, not rounding) can follow one of 1e-8, and their
  // product is below the LU's threshold. Its entering column is then passed over at that basis.
  int undo_position = -1, undo_variable = -1, undo_enter = -1;
  rejected_.setZero();
  for (;;) {
    if (!factor()) {
      if (undo_position < 0) return LpOutcome::Singular;
      is_basic_(basis_(undo_position)) = 0;
      basis_(undo_position) = undo_variable;
      is_basic_(undo_variable) = 1;
      rejected_(undo_enter) = 1;
      undo_position = -1;
      --iterations_;
      if (!factor()) return LpOutcome::Singular;
    } else if (undo_position >= 0) {
      rejected_.setZero();  // a new basis: every column may enter again
    }
    compute_multipliers();
    yB_ = g_;
    solve_basis(yB_);
    // Bland's rule, entering variable: the lowest-index structural column with d_j < 0 (and, in
    // phase 1, a pivot: see below). Artificial columns never (re-)enter.
    int enter = -1, leave = -1;
    for (int j = 0; j < rows_ && enter < 0; ++j) {
      if (is_basic_(j) || rejected_(j)) continue;
      const double dj = cost_(j) - E_.col(j).dot(pi_);
      if (!(dj < -reduced_cost_tol)) continue;
      if (iterations_ >= max_iterations) return LpOutcome::IterationLimit;
      load_column(j, alpha_);
      solve_basis(alpha_);
      leave = ratio_test();
      // No pivot above kPivotTol: in phase 2, (D) is unbounded along this column ((P) is
      // infeasible). Phase 1's objective is bounded below by 0, so there the column's descent
      // lies in entries too small to pivot on: rounding, on a degenerate vertex (several bounds
      // meeting at (P)'s optimum). It is passed over for the next candidate, instead of
      // reporting a singular basis for a well-conditioned problem.
      if (leave < 0 && phase == Phase::One) continue;
      enter = j;
    }
    if (enter < 0) return LpOutcome::Optimal;
    if (leave < 0) return LpOutcome::Infeasible;
    undo_position = leave;
    undo_variable = basis_(leave);
    undo_enter = enter;
    is_basic_(basis_(leave)) = 0;
    basis_(leave) = enter;
    is_basic_(enter) = 1;
    ++iterations_;
  }
}

LpOutcome InequalityLp::solve(int max_iterations, double slack_tol) {
  iterations_ = 0;
  // (D): E y = g with E = S A^T, g = -S c, S = diag(sign_) making g >= 0.
  double g_norm = 0.0;
  for (int i = 0; i < d_; ++i) {
    sign_(i) = c(i) > 0.0 ? -1.0 : 1.0;
    g_(i) = -sign_(i) * c(i);
    g_norm += g_(i);
    for (int j = 0; j < rows_; ++j) E_(i, j) = sign_(i) * A(j, i);
  }
  is_basic_.setZero();
  for (int i = 0; i < d_; ++i) {
    basis_(i) = rows_ + i;
    is_basic_(rows_ + i) = 1;
  }

  // Phase 1: minimise the sum of the artificials.
  cost_.head(rows_).setZero();
  cost_.tail(d_).setOnes();
  LpOutcome o = run(Phase::One, max_iterations, kPhaseOneCostTol);
  if (o == LpOutcome::Optimal) {
    yB_ = g_;
    solve_basis(yB_);
    double artificial_sum = 0.0;
    for (int k = 0; k < d_; ++k)
      if (basis_(k) >= rows_) artificial_sum += std::fmax(yB_(k), 0.0);
    if (artificial_sum > 1e-9 * (1.0 + g_norm)) o = LpOutcome::Infeasible;  // (D) infeasible
  }
  if (o == LpOutcome::Optimal) {
    // Drive the remaining (zero-valued) artificials out: pivot in the structural column with the
    // largest entry in that row of B^{-1} E, which keeps the basis well conditioned.
    for (int k = 0; k < d_; ++k) {
      if (basis_(k) < rows_) continue;
      if (!factor()) {
        o = LpOutcome::Singular;
        break;
      }
      alpha_.setZero();
      alpha_(k) = 1.0;
      solve_basis_transpose(alpha_);  // row k of B^{-1}
      int best_j = -1;
      double best_v = 1e-9;
      for (int j = 0; j < rows_; ++j) {
        if (is_basic_(j)) continue;
        const double v = std::fabs(E_.col(j).dot(alpha_));
        if (v > best_v) {
          best_v = v;
          best_j = j;
        }
      }
      if (best_j < 0) continue;  // redundant row: the artificial stays at zero
      is_basic_(basis_(k)) = 0;
      basis_(k) = best_j;
      is_basic_(best_j) = 1;
      ++iterations_;
    }
  }
  if (o == LpOutcome::Optimal) {
    // Phase 2: minimise b^T y; artificials cost nothing and never re-enter.
    cost_.head(rows_) = b;
    cost_.tail(d_).setZero();
    o = run(Phase::Two, max_iterations, slack_tol);
  }
  // x = S pi: the multipliers of the original rows of A^T.
  if (o != LpOutcome::Singular) {
    for (int i = 0; i < d_; ++i) x_(i) = sign_(i) * pi_(i);
  } else {
    x_.setZero();
  }
  for (int k = 0; k < d_; ++k) basis_rows_(k) = basis_(k) < rows_ ? basis_(k) : -1;
  return o;
}

}  // namespace cdpr
