#include "cdpr/tda/gradient.hpp"

#include <algorithm>
#include <cmath>

namespace cdpr {

GradientSolver::GradientSolver(int n, int m)
    : n_(n),
      m_(m),
      ts_(n, m),
      tm_(m),
      h_(m),
      t_(m),
      u_(m),
      wg_(m),
      wh_(m),
      lam_(std::max(m - n, 0)),
      trial_(std::max(m - n, 0)),
      g_(std::max(m - n, 0)),
      d_(std::max(m - n, 0)),
      H_(std::max(m - n, 0), std::max(m - n, 0)),
      NW_(m, std::max(m - n, 0)),
      llt_(std::max(m - n, 0)) {
  space_.t0.resize(m);
  space_.N.resize(m, std::max(m - n, 0));
}

double GradientSolver::objective(const VecX& lam, double pw) {
  t_ = space_.t0;
  t_.noalias() += space_.N * lam;
  double F = 0.0;
  for (int i = 0; i < m_; ++i) {
    u_(i) = (t_(i) - tm_(i)) / h_(i);
    F += std::pow(std::fabs(u_(i)), pw);
  }
  return F;
}

Status GradientSolver::solve(const TdaProblem& p, const GradientSettings& s, TdaResult& out) {
  if (!tda_begin(n_, m_, p, out)) return out.status;
  if (!(s.p >= 2.0 && s.p <= 100.0))
    return tda_fail(out, Status::InvalidInput, "invalid input: the exponent p must be in [2, 100]");
  if (s.max_iterations < 1) return tda_fail(out, Status::InvalidInput, "invalid input: max_iterations must be >= 1");
  if (!(s.tolerance > 0.0) || !std::isfinite(s.tolerance))
    return tda_fail(out, Status::InvalidInput, "invalid input: tolerance must be finite and > 0");
  if (!tda_tension_space(ts_, p, space_, out)) return out.status;
  const double scale = tension_scale(p);
  const double pw = s.p;
  tm_ = 0.5 * (p.t_min + p.t_max);
  h_ = (0.5 * (p.t_max - p.t_min)).cwiseMax(1e-9 * scale);
  const double step_tol = s.tolerance * h_.maxCoeff();
  const MatX& N = space_.N;
  const int r = m_ - n_;

  lam_.noalias() = N.transpose() * tm_;
  double F = objective(lam_, pw);
  out.status = r == 0 ? Status::Ok : Status::NotConverged;  // r = 0: t = t0 is the only equilibrium
  for (int k = 1; k <= s.max_iterations && r > 0; ++k) {
    out.iterations = k;
    // Gradient and Hessian in lam (u_ holds the current point's values).
    for (int i = 0; i < m_; ++i) {
      const double a = std::fabs(u_(i));
      wg_(i) = pw * std::pow(a, pw - 1.0) * (u_(i) < 0.0 ? -1.0 : 1.0) / h_(i);
      wh_(i) = pw * (pw - 1.0) * std::pow(a, pw - 2.0) / (h_(i) * h_(i));
    }
    g_.noalias() = N.transpose() * wg_;
    NW_ = wh_.asDiagonal() * N;
    H_.noalias() = N.transpose() * NW_;
    if (g_.cwiseAbs().maxCoeff() == 0.0) {
      out.status = Status::Ok;
      break;
    }
    // Newton direction; Levenberg shift when H is not (numerically) positive definite.
    double added = 0.0;
    const double base = std::max(H_.diagonal().maxCoeff(), 1e-300);
    for (int attempt = 0; attempt < 30; ++attempt) {
      llt_.compute(H_);
      if (llt_.info() == Eigen::Success) break;
      const double shift = added == 0.0 ? 1e-12 * base : 10.0 * added;
      H_.diagonal().array() += shift - added;
      added = shift;
    }
    d_ = -g_;
    llt_.solveInPlace(d_);
    const double slope = g_.dot(d_);
    if (!(slope < 0.0)) {  // no descent direction left: at the minimiser to rounding
      out.status = Status::Ok;
      break;
    }
    // Armijo backtracking.
    double alpha = 1.0, F_new = F;
    bool decreased = false;
    for (int ls = 0; ls < 60; ++ls) {
      trial_ = lam_ + alpha * d_;
      F_new = objective(trial_, pw);
      if (F_new <= F + 1e-4 * alpha * slope) {
        decreased = true;
        break;
      }
      alpha *= 0.5;
    }
    if (!decreased) {  // rounding level: keep lam (recompute t_ at it)
      F = objective(lam_, pw);
      out.status = Status::Ok;
      break;
    }
    lam_ = trial_;
    F = F_new;
    double step = 0.0;
    for (int i = 0; i < m_; ++i) step = std::max(step, std::fabs(alpha * N.row(i).dot(d_)));
    if (step <= step_tol) {
      out.status = Status::Ok;
      break;
    }
  }
  out.tensions = t_;  // t_ is t0 + N lam at the final lam
  if (out.status == Status::Ok)  // the shared verdict on the minimiser (tda.hpp)
    return tda_verdict(p, out, "infeasible: the p-norm minimiser violates a limit (the feasible set may still be non-empty)");
  tda_measure(p, out);
  return tda_fail(out, Status::NotConverged, "not converged: Newton iteration cap reached; last iterate returned");
}

}  // namespace cdpr
