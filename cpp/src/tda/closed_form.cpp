#include "cdpr/tda/closed_form.hpp"

#include <algorithm>

namespace cdpr {

namespace {

constexpr const char* kClosedFormOutside =
    "infeasible: the closed-form tensions violate a limit (the feasible set may still be non-empty)";

}  // namespace

ClosedFormSolver::ClosedFormSolver(int n, int m) : n_(n), m_(m), ts_(n, m), tm_(m), lam_(std::max(m - n, 0)) {
  space_.t0.resize(m);
  space_.N.resize(m, std::max(m - n, 0));
}

Status ClosedFormSolver::solve(const TdaProblem& p, TdaResult& out) {
  if (!tda_begin(n_, m_, p, out)) return out.status;
  // t = t_m + W^+ (f - W t_m) = t0 + (I - W^+ W) t_m = t0 + N N^T t_m: by the normal equations
  // (min_norm.hpp) when W is well conditioned, else through the QR tension space.
  tm_ = 0.5 * (p.t_min + p.t_max);
  const Status st = projector_.factor(p.W);
  if (st == Status::Ok && projector_.well_conditioned()) {
    projector_.project(p.W, p.f, tm_, out.tensions);
    return tda_verdict(p, out, kClosedFormOutside);
  }
  if (!tda_tension_space(ts_, p, space_, out)) return out.status;
  lam_.noalias() = space_.N.transpose() * tm_;
  out.tensions = space_.t0;
  out.tensions.noalias() += space_.N * lam_;
  return tda_verdict(p, out, kClosedFormOutside);
}

ImprovedClosedFormSolver::ImprovedClosedFormSolver(int n, int m)
    : n_(n), m_(m), ts_(n, m), Wr_(n, m), fr_(n), tm_(m), t_(m), lam_(std::max(m - n, 0)), free_(m) {
  space_.t0.resize(m);
  space_.N.resize(m, std::max(m - n, 0));
}

Status ImprovedClosedFormSolver::solve(const TdaProblem& p, TdaResult& out) {
  if (!tda_begin(n_, m_, p, out)) return out.status;
  Wr_ = p.W;
  fr_ = p.f;
  free_.setConstant(true);
  tm_ = 0.5 * (p.t_min + p.t_max);
  const double tolerance = feasibility_tolerance(p);
  int n_free = m_;
  int last_fixed = -1;      // the cable fixed last, and its closed-form value before fixing,
  double last_value = 0.0;  // to restore an equilibrium iterate if the next solve loses rank
  for (;;) {
    // Closed form on the free cables. With the fixed columns zeroed, (W D)^+ has zero rows for them,
    // so t0' + N' N'^T (D t_m) is t_m,R + W_R^+ (f' - W_R t_m,R) on the free cables and 0 elsewhere.
    for (int j = 0; j < m_; ++j) t_(j) = free_(j) ? tm_(j) : 0.0;
    // the normal equations when W_R is well conditioned (min_norm.hpp), else the QR tension space.
    // Factorised from W_R each time: W_R W_R^T downdated from W W^T keeps an error of eps |W W^T|,
    // which can pass a W_R that lost rank for well conditioned.
    Status ts = projector_.factor(Wr_);
    const bool normal = ts == Status::Ok && projector_.well_conditioned();
    if (!normal) ts = ts_.compute(Wr_, fr_, space_);
    if (ts != Status::Ok) {
      if (out.iterations == 0) {  // W itself is rank deficient
        out.tensions.setZero();
        tda_fail(out, Status::Singular, kRankDeficientWMessage);
      } else {  // the remaining cables cannot span the wrench space: keep the previous iterate
        out.tensions(last_fixed) = last_value;
        tda_fail(out, Status::Infeasible,
                 "infeasible: the cables left free after fixing the violating ones no longer span the wrench "
                 "space; last full-rank iterate returned (the feasible set may still be non-empty)");
      }
      tda_measure(p, out);
      return out.status;
    }
    if (normal) {
      projector_.project(Wr_, fr_, t_, t_);  // the fixed cables' zero columns leave their entries 0
      for (int j = 0; j < m_; ++j)
        if (free_(j)) out.tensions(j) = t_(j);
    } else {
      lam_.noalias() = space_.N.transpose() * t_;
      for (int j = 0; j < m_; ++j)
        if (free_(j)) out.tensions(j) = space_.t0(j) + space_.N.row(j).dot(lam_);
    }
    // The free cable with the largest violation (0 when all are within bounds).
    int worst = -1;
    double worst_v = 0.0;
    bool at_max = false;
    for (int j = 0; j < m_; ++j) {
      if (!free_(j)) continue;
      const double lo = p.t_min(j) - out.tensions(j), hi = out.tensions(j) - p.t_max(j);
      if (lo > worst_v) { worst_v = lo; worst = j; at_max = false; }
      if (hi > worst_v) { worst_v = hi; worst = j; at_max = true; }
    }
    // The fixed cables sit on their bounds, so worst_v is the shared verdict's bound violation.
    if (worst_v <= tolerance) {
      clamp_to_limits(p, out.tensions);
      tda_fail(out, Status::Ok, kNoMessage);
      break;
    }
    if (n_free <= n_) {  // the solution is unique (square W_R) and still violates a bound
      tda_fail(out, Status::Infeasible,
               "infeasible: with n cables left free the improved closed form still violates a limit "
               "(the feasible set may still be non-empty)");
      break;
    }
    // Fix the worst cable at its bound and move its wrench to the right-hand side.
    const double tb = at_max ? p.t_max(worst) : p.t_min(worst);
    last_fixed = worst;
    last_value = out.tensions(worst);
    out.tensions(worst) = tb;
    fr_.noalias() -= p.W.col(worst) * tb;
    Wr_.col(worst).setZero();
    free_(worst) = false;
    --n_free;
    ++out.iterations;
  }
  tda_measure(p, out);
  return out.status;
}

}  // namespace cdpr
