#include "cdpr/tda/qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cdpr/tda/null_space_bounds.hpp"

namespace cdpr {

namespace {
constexpr double kDualStepTol = 1e-12;  // r_k above this can bring multiplier k to zero
constexpr double kPrimalStepTol = 1e-10;  // |z| <= this * |n_p|: n_p in the span of the active normals
}  // namespace

QpSolver::QpSolver(int n, int m)
    : n_(n),
      m_(m),
      r_(std::max(m - n, 0)),
      ts_solver_(n, m),
      A_(2 * std::max(m, 0), r_),
      b_(2 * std::max(m, 0)),
      x_(r_),
      Q_(r_, r_),
      R_(r_, r_),
      active_(r_),
      is_active_(2 * std::max(m, 0)),
      u_(r_),
      np_(r_),
      v_(r_),
      w_(r_),
      z_(r_),
      rr_(r_),
      fallback_(n, m) {
  ts_.t0 = VecX::Zero(std::max(m, 0));
  ts_.N = MatX::Zero(std::max(m, 0), r_);
}

void QpSolver::rebuild_qr() {
  // Modified Gram-Schmidt, two passes ("twice is enough") for orthogonality to rounding level.
  for (int k = 0; k < q_; ++k) {
    v_ = -A_.row(active_(k)).transpose();
    R_.col(k).setZero();
    for (int pass = 0; pass < 2; ++pass) {
      for (int c = 0; c < k; ++c) {
        const double h = Q_.col(c).dot(v_);
        R_(c, k) += h;
        v_ -= h * Q_.col(c);
      }
    }
    R_(k, k) = v_.norm();
    Q_.col(k) = v_ / R_(k, k);
  }
}

void QpSolver::drop_active(int k) {
  is_active_(active_(k)) = 0;
  for (int j = k + 1; j < q_; ++j) {
    active_(j - 1) = active_(j);
    u_(j - 1) = u_(j);
  }
  --q_;
  rebuild_qr();
}

QpSolver::Outcome QpSolver::goldfarb_idnani(double feas_tol, int max_iterations, int& iterations) {
  const double inf = std::numeric_limits<double>::infinity();
  const int rows = 2 * m_;
  x_.setZero();  // the unconstrained minimum of |lam|^2
  q_ = 0;
  is_active_.setZero();
  iterations = 0;
  for (;;) {
    // Step 1: the most violated limit (violation a_j^T lam - b_j, in newtons).
    int p = -1;
    double worst = feas_tol;
    for (int j = 0; j < rows; ++j) {
      if (is_active_(j)) continue;
      const double viol = A_.row(j).dot(x_) - b_(j);
      if (viol > worst) {
        worst = viol;
        p = j;
      }
    }
    if (p < 0) return Outcome::Optimal;
    np_ = -A_.row(p).transpose();  // Goldfarb-Idnani form n_p^T lam >= -b_p
    const double np_norm = np_.norm();
    double up = 0.0;  // multiplier of p
    // Step 2: partial steps until p can be added with a full step.
    for (;;) {
      if (iterations >= max_iterations) return Outcome::IterationLimit;
      ++iterations;
      // w = Q^T n_p, z = n_p - Q w (reorthogonalised), rr = R^{-1} w.
      z_ = np_;
      for (int c = 0; c < q_; ++c) w_(c) = 0.0;
      for (int pass = 0; pass < 2; ++pass) {
        for (int c = 0; c < q_; ++c) {
          const double h = Q_.col(c).dot(z_);
          w_(c) += h;
          z_ -= h * Q_.col(c);
        }
      }
      for (int k = q_ - 1; k >= 0; --k) {
        double v = w_(k);
        for (int j = k + 1; j < q_; ++j) v -= R_(k, j) * rr_(j);
        rr_(k) = v / R_(k, k);
      }
      // Dual step length t1: the first active multiplier to reach zero.
      double t1 = inf;
      int l = -1;
      for (int k = 0; k < q_; ++k) {
        if (rr_(k) > kDualStepTol) {
          const double ratio = u_(k) / rr_(k);
          if (ratio < t1) {
            t1 = ratio;
            l = k;
          }
        }
      }
      // Primal step length t2: the step that makes limit p active.
      const double zz = z_.squaredNorm();
      double t2 = inf;
      if (q_ < r_ && std::sqrt(zz) > kPrimalStepTol * np_norm)
        t2 = std::fmax(A_.row(p).dot(x_) - b_(p), 0.0) / zz;
      if (t1 == inf && t2 == inf) return Outcome::Infeasible;
      if (t2 == inf) {  // step in dual space only
        for (int k = 0; k < q_; ++k) u_(k) -= t1 * rr_(k);
        up += t1;
        drop_active(l);
        continue;
      }
      const double t = std::min(t1, t2);
      x_ += t * z_;
      for (int k = 0; k < q_; ++k) u_(k) -= t * rr_(k);
      up += t;
      if (t2 <= t1) {  // full step: p joins the active set; n_p = Q w + z gives its QR column
        const double zn = std::sqrt(zz);
        for (int c = 0; c < q_; ++c) R_(c, q_) = w_(c);
        for (int c = q_ + 1; c < r_; ++c) R_(c, q_) = 0.0;
        R_(q_, q_) = zn;
        Q_.col(q_) = z_ / zn;
        active_(q_) = p;
        u_(q_) = up;
        is_active_(p) = 1;
        ++q_;
        break;
      }
      drop_active(l);  // partial step: limit l leaves, p is retried
    }
  }
}

Status QpSolver::solve(const TdaProblem& p, const QpSettings& s, TdaResult& out) {
  if (!tda_opt_check_input(n_, m_, p, s.max_iterations, s.tolerance, out)) return out.status;
  if (!tda_tension_space(ts_solver_, p, ts_, out)) return out.status;
  null_space_bound_rows(ts_, p.t_min, p.t_max, A_, b_);
  const double tol = s.tolerance * tension_scale(p);
  int iterations = 0;
  const Outcome o = goldfarb_idnani(tol, s.max_iterations, iterations);
  if (o == Outcome::Infeasible) {
    LpSettings ls;
    ls.max_iterations = s.max_iterations;
    ls.tolerance = s.tolerance;
    return tda_opt_least_violating(fallback_, p, ls, iterations, out);
  }
  out.iterations = iterations;
  tensions_from_lambda(ts_, x_, out.tensions);
  if (o == Outcome::IterationLimit) {
    tda_measure(p, out);
    return tda_fail(out, Status::NotConverged, "not converged: Goldfarb-Idnani iteration cap reached; last iterate returned");
  }
  // Optimal: every limit holds to tol <= the shared tolerance, so the verdict is Ok.
  return tda_verdict(p, out, "infeasible: no tensions within the limits balance the wrench");
}

}  // namespace cdpr
