#include "cdpr/tda/lp.hpp"

#include <algorithm>
#include <cmath>

#include "cdpr/tda/null_space_bounds.hpp"

namespace cdpr {

namespace {

Status lp_outcome_status(LpOutcome o) {
  switch (o) {
    case LpOutcome::Optimal: return Status::Ok;
    case LpOutcome::Infeasible: return Status::Infeasible;
    case LpOutcome::IterationLimit: return Status::NotConverged;
    case LpOutcome::Singular: return Status::Singular;
  }
  return Status::Singular;
}

TensionSpace lp_make_space(int n, int m) {
  TensionSpace ts;
  ts.t0 = VecX::Zero(std::max(m, 0));
  ts.N = MatX::Zero(std::max(m, 0), std::max(m - n, 0));
  return ts;
}

}  // namespace

bool tda_opt_check_input(int n, int m, const TdaProblem& p, int max_iterations, double tolerance, TdaResult& out) {
  out.status = Status::InvalidInput;
  out.iterations = 0;
  out.residual = 0.0;
  out.bound_violation = 0.0;
  if (out.tensions.size() == m) out.tensions.setZero();
  if (n < 1 || n > kMaxDof || m <= n || p.W.rows() != n || p.W.cols() != m || !tda_problem_is_valid(p, out))
    return false;
  return max_iterations >= 1 && std::isfinite(tolerance) && tolerance > 0.0;
}

Status tda_opt_least_violating(OptimallySafeSolver& fallback, const TdaProblem& p, const LpSettings& s,
                                    int main_iterations, TdaResult& out) {
  const Status st = fallback.solve(p, s, out);
  out.iterations += main_iterations;
  return st;
}

// ---------------------------------------------------------------------------------------------
OptimallySafeSolver::OptimallySafeSolver(int n, int m)
    : n_(n),
      m_(m),
      r_(std::max(m - n, 0)),
      ts_solver_(n, m),
      ts_(lp_make_space(n, m)),
      lp_(r_ + 1, 2 * std::max(m, 0)) {}

Status OptimallySafeSolver::solve(const TdaProblem& p, const LpSettings& s, TdaResult& out) {
  margin_ = 0.0;
  if (!tda_opt_check_input(n_, m_, p, s.max_iterations, s.tolerance, out)) return out.status;
  if (!tda_tension_space(ts_solver_, p, ts_, out)) return out.status;

  // Variables (lam, s): rows [N_i, 1] and [-N_i, 1]; minimise -s.
  null_space_bound_rows(ts_, p.t_min, p.t_max, lp_.A, lp_.b);
  lp_.A.col(r_).setOnes();
  lp_.c.setZero();
  lp_.c(r_) = -1.0;
  const double tol = s.tolerance * tension_scale(p);
  const LpOutcome o = lp_.solve(s.max_iterations, tol);
  out.iterations = lp_.iterations();
  tensions_from_lambda(ts_, lp_.x(), out.tensions);
  if (o == LpOutcome::Optimal) {
    margin_ = lp_.x()(r_);
    out.status = margin_ >= -tol ? Status::Ok : Status::Infeasible;
    if (out.status == Status::Ok) clamp_to_limits(p, out.tensions);
  } else {
    // This LP is always feasible and bounded: an "infeasible" outcome is a numerical failure.
    out.status = o == LpOutcome::Infeasible ? Status::NotConverged : lp_outcome_status(o);
  }
  tda_measure(p, out);
  return out.status;
}

// ---------------------------------------------------------------------------------------------
LpSolver::LpSolver(int n, int m)
    : n_(n),
      m_(m),
      r_(std::max(m - n, 0)),
      ts_solver_(n, m),
      ts_(lp_make_space(n, m)),
      lp_(r_, 2 * std::max(m, 0)),
      fallback_(n, m) {}

Status LpSolver::solve(const TdaProblem& p, const LpSettings& s, TdaResult& out) {
  if (!tda_opt_check_input(n_, m_, p, s.max_iterations, s.tolerance, out)) return out.status;
  if (!tda_tension_space(ts_solver_, p, ts_, out)) return out.status;

  // sum_i t_i = sum_i t0_i + (N^T 1)^T lam.
  null_space_bound_rows(ts_, p.t_min, p.t_max, lp_.A, lp_.b);
  for (int k = 0; k < r_; ++k) lp_.c(k) = ts_.N.col(k).sum();
  const double tol = s.tolerance * tension_scale(p);
  const LpOutcome o = lp_.solve(s.max_iterations, tol);
  if (o == LpOutcome::Infeasible)
    return tda_opt_least_violating(fallback_, p, s, lp_.iterations(), out);
  out.iterations = lp_.iterations();
  tensions_from_lambda(ts_, lp_.x(), out.tensions);
  out.status = lp_outcome_status(o);
  if (out.status == Status::Ok) clamp_to_limits(p, out.tensions);
  tda_measure(p, out);
  return out.status;
}

}  // namespace cdpr
