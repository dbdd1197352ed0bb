#include "cdpr/tda/lp.hpp"

#include <algorithm>
#include <cmath>

#include "cdpr/tda/null_space_bounds.hpp"

namespace cdpr {

namespace {

// The status and message of a simplex outcome other than Optimal (and Infeasible for the
// minimum-sum LP, which then falls back to the margin LP).
Status lp_failure(LpOutcome o, TdaResult& out) {
  if (o == LpOutcome::IterationLimit)
    return tda_fail(out, Status::NotConverged, "not converged: simplex iteration cap reached; last iterate returned");
  if (o == LpOutcome::Singular) return tda_fail(out, Status::Singular, "singular: a simplex basis matrix is singular");
  // The margin LP is always feasible and bounded: "infeasible" is a numerical failure.
  return tda_fail(out, Status::NotConverged, "not converged: the margin LP failed numerically (reported infeasible)");
}

constexpr const char* kLeastViolating =
    "infeasible: no tensions within the limits balance the wrench; least-violating tensions returned";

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
  const char* error = tda_sizes_error(n, m, p, out);
  if (!error && m <= n) error = "invalid input: this method needs redundancy (more cables than degrees of freedom)";
  if (!error && max_iterations < 1) error = "invalid input: max_iterations must be >= 1";
  if (!error && !(tolerance > 0.0 && tolerance <= kFeasibilityTolerance))
    error = "invalid input: tolerance must be in (0, " CDPR_STRINGIFY(CDPR_FEASIBILITY_TOLERANCE) "] (the shared "
            "feasibility tolerance)";
  out.message = error ? error : "not solved";
  return error == nullptr;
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
  if (o != LpOutcome::Optimal) {
    tda_measure(p, out);
    return lp_failure(o, out);
  }
  // s* < 0: the tensions are the least-violating ones, their largest violation -s*; the shared
  // verdict (tda.hpp) then says whether that is within the tolerance.
  margin_ = lp_.x()(r_);
  return tda_verdict(p, out, kLeastViolating);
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
  if (o != LpOutcome::Optimal) {
    tda_measure(p, out);
    return lp_failure(o, out);
  }
  return tda_verdict(p, out, kLeastViolating);  // Ok: the optimum is within tol <= the tolerance
}

}  // namespace cdpr
