#include "cdpr/tda/puncture.hpp"

#include <algorithm>

namespace cdpr {

PunctureSolver::PunctureSolver(int n, int m)
    : n_(n), m_(m), ts_(n, m), icf_(n, m), target_(m), tm_(m), lam_(std::max(m - n, 0)), d_(m) {
  space_.t0.resize(m);
  space_.N.resize(m, std::max(m - n, 0));
}

Status PunctureSolver::solve(const TdaProblem& p, const PunctureSettings& s, TdaResult& out) {
  if (!tda_begin(n_, m_, p, out) || !tda_tension_space(ts_, p, space_, out)) return out.status;
  const double snap = 1e-12 * std::max({1.0, p.t_min.cwiseAbs().maxCoeff(), p.t_max.cwiseAbs().maxCoeff()});
  const VecX& t0 = space_.t0;
  if (bound_violation(p, t0) <= snap) {  // the minimum-norm solution is feasible
    out.tensions = t0.cwiseMax(p.t_min).cwiseMin(p.t_max);
    out.status = Status::Ok;
    tda_measure(p, out);
    return out.status;
  }
  // Target of the segment: a feasible closed-form solution.
  if (s.use_improved_closed_form) {
    icf_.solve(p, target_);
    if (target_.status == Status::Singular) {  // cannot happen after a full-rank W; stay defensive
      out.tensions.setZero();
      out.status = Status::Singular;
      tda_measure(p, out);
      return out.status;
    }
  } else {
    tm_ = 0.5 * (p.t_min + p.t_max);
    lam_.noalias() = space_.N.transpose() * tm_;
    target_.tensions = t0;
    target_.tensions.noalias() += space_.N * lam_;
  }
  if (bound_violation(p, target_.tensions) > snap) {
    out.tensions = target_.tensions;
    out.status = Status::Infeasible;
    tda_measure(p, out);
    return out.status;
  }
  // First s in [0, 1] at which t0 + s d satisfies every bound.
  d_ = target_.tensions - t0;
  double s_enter = 0.0;
  for (int i = 0; i < m_; ++i) {
    if (d_(i) > 0.0)
      s_enter = std::max(s_enter, (p.t_min(i) - t0(i)) / d_(i));
    else if (d_(i) < 0.0)
      s_enter = std::max(s_enter, (p.t_max(i) - t0(i)) / d_(i));
  }
  s_enter = std::min(s_enter, 1.0);
  out.tensions = t0 + s_enter * d_;
  if (bound_violation(p, out.tensions) <= snap) {
    out.tensions = out.tensions.cwiseMax(p.t_min).cwiseMin(p.t_max);
    out.status = Status::Ok;
  } else {  // rounding pushed the entry point outside: fall back to the feasible target
    out.tensions = target_.tensions.cwiseMax(p.t_min).cwiseMin(p.t_max);
    out.status = Status::Ok;
  }
  tda_measure(p, out);
  return out.status;
}

}  // namespace cdpr
