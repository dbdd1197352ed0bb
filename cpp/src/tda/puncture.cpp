#include "cdpr/tda/puncture.hpp"

#include <algorithm>

namespace cdpr {

namespace {
// (Not reached: both verdicts above are on points already within the tolerance.)
constexpr const char* kPunctureOutside = "infeasible: the puncture point violates a limit";
}  // namespace

PunctureSolver::PunctureSolver(int n, int m)
    : n_(n), m_(m), ts_(n, m), icf_(n, m), target_(m), tm_(m), lam_(std::max(m - n, 0)), d_(m),
      zero_(VecX::Zero(std::max(m, 0))) {
  space_.t0.resize(m);
  space_.N.resize(m, std::max(m - n, 0));
}

Status PunctureSolver::solve(const TdaProblem& p, const PunctureSettings& s, TdaResult& out) {
  if (!tda_begin(n_, m_, p, out)) return out.status;
  // t0 = W^+ f: by the normal equations when W is well conditioned, else the QR tension space
  const Status st = projector_.factor(p.W);
  const bool normal = st == Status::Ok && projector_.well_conditioned();
  if (normal) {
    projector_.project(p.W, p.f, zero_, space_.t0);
  } else if (!tda_tension_space(ts_, p, space_, out)) {
    return out.status;
  }
  const double snap = feasibility_tolerance(p);  // the shared verdict (tda.hpp)
  const VecX& t0 = space_.t0;
  if (bound_violation(p, t0) <= snap) {  // the minimum-norm solution is feasible
    out.tensions = t0;
    return tda_verdict(p, out, kPunctureOutside);
  }
  // Target of the segment: a feasible closed-form solution.
  if (s.use_improved_closed_form) {
    icf_.solve(p, target_);
    if (target_.status == Status::Singular) {  // cannot happen after a full-rank W; stay defensive
      out.tensions.setZero();
      tda_measure(p, out);
      return tda_fail(out, Status::Singular, "singular: the improved closed form met a rank-deficient W");
    }
  } else {
    tm_ = 0.5 * (p.t_min + p.t_max);
    if (normal) {
      projector_.project(p.W, p.f, tm_, target_.tensions);
    } else {
      lam_.noalias() = space_.N.transpose() * tm_;
      target_.tensions = t0;
      target_.tensions.noalias() += space_.N * lam_;
    }
  }
  if (bound_violation(p, target_.tensions) > snap) {
    out.tensions = target_.tensions;
    tda_measure(p, out);
    return tda_fail(out, Status::Infeasible,
                    "infeasible: the closed-form target violates a limit (the feasible set may still be non-empty)");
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
  // Rounding may push the entry point outside: the feasible target then.
  if (bound_violation(p, out.tensions) > snap) out.tensions = target_.tensions;
  return tda_verdict(p, out, kPunctureOutside);  // within snap either way: Ok
}

}  // namespace cdpr
