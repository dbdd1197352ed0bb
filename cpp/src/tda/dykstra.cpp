#include "cdpr/tda/dykstra.hpp"

#include <algorithm>
#include <cmath>

namespace cdpr {

DykstraSolver::DykstraSolver(int n, int m)
    : n_(n),
      m_(m),
      ts_(n, m),
      x_(m),
      x_prev_(m),
      y_(m),
      pa_(m),
      qb_(m),
      z_(m),
      v_(m),
      lam_(std::max(m - n, 0)) {
  space_.t0.resize(m);
  space_.N.resize(m, std::max(m - n, 0));
}

Status DykstraSolver::solve(const TdaProblem& p, const DykstraSettings& s, TdaResult& out) {
  if (!tda_begin(n_, m_, p, out)) return out.status;
  const bool has_ref = s.t_ref.size() != 0;
  if (s.max_iterations < 1 || !(s.tolerance > 0.0) || !(s.feasibility_tolerance > 0.0) ||
      !std::isfinite(s.tolerance) || !std::isfinite(s.feasibility_tolerance) ||
      (has_ref && (s.t_ref.size() != m_ || !s.t_ref.allFinite())))
    return out.status;

  if (!tda_tension_space(ts_, p, space_, out)) return out.status;
  const VecX& t0 = space_.t0;
  const MatX& N = space_.N;
  const double scale = tension_scale(p);
  const double step_tol = s.tolerance * scale;
  const double feas_tol = s.feasibility_tolerance * scale;

  if (has_ref) x_ = s.t_ref; else x_.setZero();
  pa_.setZero();
  qb_.setZero();
  out.status = Status::NotConverged;
  for (int k = 1; k <= s.max_iterations; ++k) {
    x_prev_ = x_;
    // y = P_A(x + p): affine projection through the orthonormal null-space basis.
    z_ = x_ + pa_ - t0;
    lam_.noalias() = N.transpose() * z_;
    y_ = t0;
    y_.noalias() += N * lam_;
    pa_ += x_ - y_;  // p <- (x + p) - y
    // x = P_B(y + q): clamp into the box.
    z_ = y_ + qb_;
    x_ = z_.cwiseMax(p.t_min).cwiseMin(p.t_max);
    qb_ = z_ - x_;   // q <- (y + q) - x
    out.iterations = k;

    const double violation = bound_violation(p, y_);  // of the equilibrium iterate y
    const double step = (x_ - x_prev_).cwiseAbs().maxCoeff();
    if (violation <= feas_tol) {
      if (step <= step_tol) {
        out.status = Status::Ok;
        break;
      }
      continue;
    }
    // Separation certificate from the gap (see the header).
    v_ = y_ - x_;
    lam_.noalias() = N.transpose() * v_;
    v_.noalias() -= N * lam_;
    double h = v_.dot(t0), l1 = 0.0;
    for (int i = 0; i < m_; ++i) {
      h -= std::max(v_(i) * p.t_min(i), v_(i) * p.t_max(i));
      l1 += std::fabs(v_(i));
    }
    if (l1 > 0.0 && h > 1e-10 * l1 * scale) {
      out.status = Status::Infeasible;
      break;
    }
  }
  out.tensions = y_;
  // Within feas_tol of the box: clamp so the bounds hold exactly (equilibrium error <= |W| feas_tol).
  if (out.status == Status::Ok) out.tensions = out.tensions.cwiseMax(p.t_min).cwiseMin(p.t_max);
  tda_measure(p, out);
  return out.status;
}

}  // namespace cdpr
