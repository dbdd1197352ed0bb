#include "cdpr/tda/dykstra.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cdpr {

DykstraSolver::DykstraSolver(int n, int m)
    : n_(n),
      m_(m),
      r_(std::max(m - n, 0)),
      ts_(n, m),
      x_(m),
      y_(m),
      q_(m),
      z_(m),
      v_(m),
      t_(m),
      lam_(r_),
      lam_ref_(r_),
      pattern_(Eigen::VectorXi::Zero(std::max(m, 0))),
      work_(Eigen::VectorXi::Zero(std::max(m, 0))),
      rows_(Eigen::VectorXi::Zero(r_)),
      Q_(MatX::Zero(r_, r_)),
      R_(MatX::Zero(r_, r_)),
      w_(r_),
      mu_(r_),
      margin_lp_(n, m) {
  space_.t0.resize(m);
  space_.N.resize(m, r_);
}

double DykstraSolver::sweep(const TdaProblem& p) {
  // y = P_A(x): affine projection through the orthonormal null-space basis.
  z_ = x_ - space_.t0;
  lam_.noalias() = space_.N.transpose() * z_;
  y_ = space_.t0;
  y_.noalias() += space_.N * lam_;
  // x = P_B(y + q), q <- (y + q) - x.
  double step = 0.0;
  for (int i = 0; i < m_; ++i) {
    const double z = y_(i) + q_(i);
    const double x = std::min(std::max(z, p.t_min(i)), p.t_max(i));
    step = std::max(step, std::fabs(x - x_(i)));
    x_(i) = x;
    q_(i) = z - x;
  }
  return step;
}

DykstraSolver::Stall DykstraSolver::skip_stall(const TdaProblem& p) {
  // x unchanged: the next sweep has the same y, and z = y + q moves by d = y - x per sweep. A
  // clamped cable stays clamped while z stays beyond its bound; a free one only if d_i = 0.
  double J = std::numeric_limits<double>::infinity();
  for (int i = 0; i < m_; ++i) {
    const double d = y_(i) - x_(i), z = y_(i) + q_(i);
    if (d == 0.0) continue;
    if (q_(i) > 0.0 && d < 0.0)
      J = std::min(J, std::floor((z - p.t_max(i)) / -d));
    else if (q_(i) < 0.0 && d > 0.0)
      J = std::min(J, std::floor((p.t_min(i) - z) / d));
    else if (q_(i) == 0.0)
      return Stall::Moves;  // a free coordinate moves at the next sweep
  }
  if (J == std::numeric_limits<double>::infinity()) return Stall::Forever;
  if (!(J >= 1.0)) return Stall::Moves;
  for (int i = 0; i < m_; ++i) q_(i) += J * (y_(i) - x_(i));
  return Stall::Skipped;
}

bool DykstraSolver::pattern_settled() {
  bool same = true;
  for (int i = 0; i < m_; ++i) {
    const int s = q_(i) > 0.0 ? 1 : q_(i) < 0.0 ? -1 : 0;
    same = same && s == pattern_(i);
    pattern_(i) = s;
  }
  if (!same) {
    stable_ = 0;
    next_try_ = kPolishAfter;
    return false;
  }
  if (++stable_ != next_try_) return false;
  next_try_ *= 4;  // the same pattern again later, when more of its bounds show their trend
  return true;
}

void DykstraSolver::equality_projection(const TdaProblem& p) {
  const VecX& t0 = space_.t0;
  const MatX& N = space_.N;
  // Modified Gram-Schmidt (twice) of the rows of N of the cables in work_: N_S^T = Q R. A row that
  // depends on the ones before is left out (its bound then holds as well, or the KKT test fails).
  int s = 0;
  for (int i = 0; i < m_ && s < r_; ++i) {
    if (work_(i) == 0) continue;
    w_ = N.row(i).transpose();
    const double norm = w_.norm();
    R_.col(s).setZero();
    for (int pass = 0; pass < 2; ++pass)
      for (int c = 0; c < s; ++c) {
        const double h = Q_.col(c).dot(w_);
        R_(c, s) += h;
        w_ -= h * Q_.col(c);
      }
    const double rss = w_.norm();
    if (!(rss > 1e-10 * norm)) continue;
    R_(s, s) = rss;
    Q_.col(s) = w_ / rss;
    rows_(s) = i;
    ++s;
  }
  n_rows_ = s;
  // N_S lam = c_S (c = bound - t0) with lam = lam_ref + Q g: R^T (Q^T lam_ref + g) = c.
  for (int k = 0; k < s; ++k) {
    const int i = rows_(k);
    double v = (work_(i) > 0 ? p.t_max(i) : p.t_min(i)) - t0(i);
    for (int j = 0; j < k; ++j) v -= R_(j, k) * w_(j);
    w_(k) = v / R_(k, k);  // w = Q^T lam
  }
  for (int k = 0; k < s; ++k) w_(k) -= Q_.col(k).dot(lam_ref_);  // g
  lam_ = lam_ref_;
  for (int k = 0; k < s; ++k) lam_ += w_(k) * Q_.col(k);
  // Multipliers: lam - lam_ref = N_S^T mu = Q R mu, so R mu = g.
  for (int k = s - 1; k >= 0; --k) {
    double v = w_(k);
    for (int j = k + 1; j < s; ++j) v -= R_(k, j) * mu_(j);
    mu_(k) = v / R_(k, k);
  }
  t_ = t0;
  t_.noalias() += N * lam_;
}

bool DykstraSolver::kkt_holds(const TdaProblem& p, double feas) const {
  // Upper bounds need mu <= 0, lower bounds mu >= 0 (lam - lam_ref = N_S^T mu); every bound
  // within feas.
  for (int k = 0; k < n_rows_; ++k)
    if (work_(rows_(k)) * mu_(k) > feas) return false;
  return bound_violation(p, t_) <= feas;
}

bool DykstraSolver::polish(const TdaProblem& p, double feas) {
  // The clamp pattern P holds the solution's active set once every active bound has been clamped
  // (its correction tends to the non-zero multiplier); what is slow is the release of the extra
  // ones. So P itself, then P less one bound, then less two, as long as at most r remain.
  int n_p = 0;
  for (int i = 0; i < m_; ++i)
    if (pattern_(i) != 0) ++n_p;
  for (int drops = 0; drops <= kMaxPolishDrops; ++drops) {
    if (n_p - drops > r_) continue;
    if (drops > n_p) break;
    // Every choice of `drops` clamped cables to release, in lexicographic order (indices into P).
    int pick[kMaxPolishDrops] = {0, 0};
    for (int d = 0; d < drops; ++d) pick[d] = d;
    for (;;) {
      work_ = pattern_;
      for (int d = 0; d < drops; ++d) work_(nth_clamped(pick[d])) = 0;
      equality_projection(p);
      if (kkt_holds(p, feas)) return true;
      // A bound the iterates have not clamped yet (approached from inside): add the most violated.
      if (n_p - drops < r_ && add_most_violated(p, feas)) {
        equality_projection(p);
        if (kkt_holds(p, feas)) return true;
      }
      int d = drops - 1;
      while (d >= 0 && pick[d] == n_p - drops + d) --d;
      if (d < 0) break;
      ++pick[d];
      for (int e = d + 1; e < drops; ++e) pick[e] = pick[e - 1] + 1;
    }
  }
  return false;
}

bool DykstraSolver::add_most_violated(const TdaProblem& p, double feas) {
  int worst = -1, side = 0;
  double worst_v = feas;
  for (int i = 0; i < m_; ++i) {
    if (work_(i) != 0) continue;
    if (p.t_min(i) - t_(i) > worst_v) {
      worst_v = p.t_min(i) - t_(i);
      worst = i;
      side = -1;
    }
    if (t_(i) - p.t_max(i) > worst_v) {
      worst_v = t_(i) - p.t_max(i);
      worst = i;
      side = 1;
    }
  }
  if (worst >= 0) work_(worst) = side;
  return worst >= 0;
}

int DykstraSolver::nth_clamped(int k) const {
  for (int i = 0; i < m_; ++i)
    if (pattern_(i) != 0 && k-- == 0) return i;
  return -1;
}

bool DykstraSolver::separated(const TdaProblem& p, double scale) {
  v_ = y_ - x_;
  lam_.noalias() = space_.N.transpose() * v_;
  v_.noalias() -= space_.N * lam_;
  double h = v_.dot(space_.t0), l1 = 0.0;
  for (int i = 0; i < m_; ++i) {
    h -= std::max(v_(i) * p.t_min(i), v_(i) * p.t_max(i));
    l1 += std::fabs(v_(i));
  }
  return l1 > 0.0 && h > 1e-10 * l1 * scale;
}

bool DykstraSolver::margin_decides(const TdaProblem& p, TdaResult& out) {
  // The margin LP's default tolerance is finer than the verdict's (lp.hpp).
  const Status st = margin_lp_.solve(p, LpSettings{}, out);
  return !(st == Status::Ok || st == Status::Infeasible) || margin_lp_.margin() < 0.0;
}

Status DykstraSolver::finish(const TdaProblem& p, const VecX& t, Status status, const char* message, TdaResult& out) {
  out.tensions = t;
  if (status == Status::Ok) clamp_to_limits(p, out.tensions);
  tda_measure(p, out);
  return tda_fail(out, status, message);
}

Status DykstraSolver::solve(const TdaProblem& p, const DykstraSettings& s, TdaResult& out) {
  if (!tda_begin(n_, m_, p, out)) return out.status;
  const bool has_ref = s.t_ref.size() != 0;
  if (s.max_iterations < 1) return tda_fail(out, Status::InvalidInput, "invalid input: max_iterations must be >= 1");
  if (!(s.tolerance > 0.0) || !std::isfinite(s.tolerance))
    return tda_fail(out, Status::InvalidInput, "invalid input: tolerance must be finite and > 0");
  if (!(s.feasibility_tolerance > 0.0) || !(s.feasibility_tolerance <= kFeasibilityTolerance))
    return tda_fail(out, Status::InvalidInput,
                    "invalid input: feasibility_tolerance must be in (0, "
                    CDPR_STRINGIFY(CDPR_FEASIBILITY_TOLERANCE) "]");
  if (has_ref && (s.t_ref.size() != m_ || !all_finite(s.t_ref)))
    return tda_fail(out, Status::InvalidInput, "invalid input: t_ref must be empty or one finite value per cable");

  if (!tda_tension_space(ts_, p, space_, out)) return out.status;
  if (r_ == 0) {  // one equilibrium: t0
    out.tensions = space_.t0;
    return tda_verdict(p, out, "infeasible: the only equilibrium tensions (W square) violate a limit");
  }
  const VecX& t0 = space_.t0;
  const double scale = tension_scale(p);
  const double step_tol = s.tolerance * scale;
  const double feas = s.feasibility_tolerance * scale;

  if (has_ref) x_ = s.t_ref; else x_.setZero();
  z_ = x_ - t0;
  lam_ref_.noalias() = space_.N.transpose() * z_;
  q_.setZero();
  pattern_.setZero();
  stable_ = 0;
  next_try_ = kPolishAfter;
  bool certify = true;  // look for a certificate of emptiness while the bounds are violated
  for (int k = 1; k <= s.max_iterations; ++k) {
    const double step = sweep(p);
    out.iterations = k;
    // Converged: x has stopped moving (for good, if it stopped exactly) with y on the box.
    const Stall stall = step == 0.0 ? skip_stall(p) : Stall::Moves;
    const bool still = step == 0.0 ? stall == Stall::Forever : step <= step_tol;
    const double violation = bound_violation(p, y_);
    if (still && violation <= feas) return finish(p, y_, Status::Ok, kNoMessage, out);
    if (stall == Stall::Forever) {
      // x and y will never move again, y outside the box: the iteration's limit, the pair of
      // points of A and B nearest each other. An empty set, which the margin LP confirms (a gap
      // too small for the certificate below to beat rounding), or a rounding fixed point.
      if (margin_decides(p, out)) {
        out.iterations += k;
        return out.status;
      }
      out.iterations = k;
      return finish(p, y_, Status::NotConverged,
                    "not converged: the iterates stopped outside the limits of a non-empty feasible set", out);
    }
    if (pattern_settled() && polish(p, feas)) return finish(p, t_, Status::Ok, kNoMessage, out);
    if (certify && violation > feas && separated(p, scale)) {
      if (margin_decides(p, out)) {
        out.iterations += k;
        return out.status;
      }
      certify = false;  // rounding made the test fire on a non-empty set: iterate on without it
    }
  }
  // The cap: the margin LP tells an empty set (its verdict) from a slow one.
  if (margin_decides(p, out)) {
    out.iterations += s.max_iterations;
    return out.status;
  }
  out.iterations = s.max_iterations;
  return finish(p, y_, Status::NotConverged,
                "not converged: iteration cap reached on a non-empty feasible set; last equilibrium iterate returned", out);
}

}  // namespace cdpr
