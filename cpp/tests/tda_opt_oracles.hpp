// Brute-force oracles for the QP / LP tension distributions (test_tda_qp.cpp, test_tda_lp.cpp).
// They work in tension space directly (no null-space basis), so they share nothing with the
// solvers: the optimum of an LP over the bounded polytope {W t = f, t_min <= t <= t_max} lies at a
// vertex, where W t = f and r = m - n independent limits hold with equality; the min-norm point is
// the solution of the equality-constrained projection for one active set of at most r limits.
// Limit k of cable k / 2 is its upper limit for even k, its lower limit for odd k.
#pragma once
#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "cdpr/core/status.hpp"
#include "cdpr/tda/tda.hpp"
#include "cdpr/core/types.hpp"
#include "harness.hpp"

namespace tdaopt_test {

using cdpr::MatX;
using cdpr::VecN;
using cdpr::VecX;

struct Problem {
  MatX W;
  VecN f;
  VecX t_min, t_max;
  double scale() const { return std::max({1.0, t_min.cwiseAbs().maxCoeff(), t_max.cwiseAbs().maxCoeff()}); }
};

// Random W (entries in [-1, 1]), t_min in [1, 20], t_max = t_min + [20, 200]; f = W t_feas with
// t_feas inside the box plus a random offset of norm shift * [0, 1] * 100 N (shift = 0: feasible).
inline Problem random_problem(std::mt19937& rng, int n, int m, double shift) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Problem p;
  p.W.resize(n, m);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) p.W(i, j) = 2.0 * u(rng) - 1.0;
  p.t_min.resize(m);
  p.t_max.resize(m);
  VecX t(m);
  for (int j = 0; j < m; ++j) {
    p.t_min(j) = 1.0 + 19.0 * u(rng);
    p.t_max(j) = p.t_min(j) + 20.0 + 180.0 * u(rng);
    t(j) = p.t_min(j) + u(rng) * (p.t_max(j) - p.t_min(j));
  }
  p.f = p.W * t;
  if (shift > 0.0) {
    VecN d(n);
    for (int i = 0; i < n; ++i) d(i) = 2.0 * u(rng) - 1.0;
    p.f += d.normalized() * (shift * 100.0 * u(rng));
  }
  return p;
}

// Calls fn(indices) for every k-subset of {0, ..., total - 1} in lexicographic order.
inline void for_each_subset(int total, int k, const std::function<void(const std::vector<int>&)>& fn) {
  std::vector<int> idx(k);
  for (int i = 0; i < k; ++i) idx[i] = i;
  if (k > total) return;
  for (;;) {
    fn(idx);
    int i = k - 1;
    while (i >= 0 && idx[i] == total - k + i) --i;
    if (i < 0) return;
    ++idx[i];
    for (int j = i + 1; j < k; ++j) idx[j] = idx[j - 1] + 1;
  }
}

inline double limit_value(const Problem& p, int k) { return k % 2 == 0 ? p.t_max(k / 2) : p.t_min(k / 2); }

struct Vertex {
  VecX t;
  double s = 0.0;    // margin (margin oracle only)
  double obj = 0.0;  // objective to minimise
};

struct LpOracle {
  bool feasible = false;
  Vertex best;
  bool unique = false;  // no other vertex, farther than 1e-6 * scale, within 1e-6 of the optimum
  int optimal_vertices = 0;
};

inline void lp_oracle_finish(const Problem& p, const std::vector<Vertex>& all, LpOracle& o) {
  o.feasible = !all.empty();
  if (!o.feasible) return;
  o.best = *std::min_element(all.begin(), all.end(), [](const Vertex& a, const Vertex& b) { return a.obj < b.obj; });
  o.unique = true;
  const double obj_tol = 1e-6 * std::max(1.0, std::fabs(o.best.obj));
  for (const auto& v : all) {
    if (v.obj > o.best.obj + obj_tol) continue;
    ++o.optimal_vertices;
    if ((v.t - o.best.t).cwiseAbs().maxCoeff() > 1e-6 * p.scale()) o.unique = false;
  }
}

// min sum_i t_i by vertex enumeration: choose r limits, solve [W; E_S] t = [f; limits].
inline LpOracle min_sum_oracle(const Problem& p) {
  const int n = static_cast<int>(p.W.rows()), m = static_cast<int>(p.W.cols()), r = m - n;
  const double tol = 1e-9 * p.scale();
  std::vector<Vertex> all;
  MatX M(m, m);
  VecX rhs(m);
  for_each_subset(2 * m, r, [&](const std::vector<int>& S) {
    M.setZero();
    M.topRows(n) = p.W;
    rhs.head(n) = p.f;
    for (int a = 0; a < r; ++a) {
      M(n + a, S[a] / 2) = 1.0;
      rhs(n + a) = limit_value(p, S[a]);
    }
    Eigen::FullPivLU<MatX> lu(M);
    if (lu.rank() < m) return;
    Vertex v;
    v.t = lu.solve(rhs);
    if ((v.t - p.t_max).maxCoeff() > tol || (p.t_min - v.t).maxCoeff() > tol) return;
    v.obj = v.t.sum();
    all.push_back(v);
  });
  LpOracle o;
  lp_oracle_finish(p, all, o);
  return o;
}

// max s s.t. W t = f, t_min + s <= t <= t_max - s, by vertex enumeration over (t, s): choose
// r + 1 limits (t_i + s = t_max,i or t_i - s = t_min,i). Always feasible (s can decrease).
inline LpOracle max_margin_oracle(const Problem& p) {
  const int n = static_cast<int>(p.W.rows()), m = static_cast<int>(p.W.cols()), r = m - n;
  const double tol = 1e-9 * p.scale();
  std::vector<Vertex> all;
  MatX M(m + 1, m + 1);
  VecX rhs(m + 1);
  for_each_subset(2 * m, r + 1, [&](const std::vector<int>& S) {
    M.setZero();
    M.topLeftCorner(n, m) = p.W;
    rhs.head(n) = p.f;
    for (int a = 0; a <= r; ++a) {
      M(n + a, S[a] / 2) = 1.0;
      M(n + a, m) = S[a] % 2 == 0 ? 1.0 : -1.0;
      rhs(n + a) = limit_value(p, S[a]);
    }
    Eigen::FullPivLU<MatX> lu(M);
    if (lu.rank() < m + 1) return;
    const VecX ts = lu.solve(rhs);
    Vertex v;
    v.t = ts.head(m);
    v.s = ts(m);
    for (int i = 0; i < m; ++i)
      if (v.t(i) + v.s > p.t_max(i) + tol || v.t(i) - v.s < p.t_min(i) - tol) return;
    v.obj = -v.s;
    all.push_back(v);
  });
  LpOracle o;
  lp_oracle_finish(p, all, o);
  return o;
}

struct QpOracle {
  bool feasible = false;
  VecX t;               // least-norm feasible point whose active set satisfies KKT
  bool kkt_found = false;
  double best_any = 0;  // least |t| over every feasible candidate (must equal |t|)
};

// Projection of 0 onto the feasible set: for every active set S of at most r limits (no cable
// twice), t_S = limits and t_F = W_F^T mu with W_F W_F^T mu = f - W_S t_S (min |t_F| subject to
// equilibrium); keep feasible points whose multipliers have the right sign (lower limit:
// t_i - W_i^T mu >= 0, upper limit: W_i^T mu - t_i >= 0).
inline QpOracle min_norm_oracle(const Problem& p) {
  const int n = static_cast<int>(p.W.rows()), m = static_cast<int>(p.W.cols()), r = m - n;
  const double tol = 1e-9 * p.scale();
  QpOracle o;
  double best_kkt = 1e300, best_any = 1e300;
  for (int k = 0; k <= r; ++k) {
    for_each_subset(2 * m, k, [&](const std::vector<int>& S) {
      std::vector<int> state(m, 0);  // 0 free, 1 upper, -1 lower
      for (int a : S) {
        if (state[a / 2] != 0) return;
        state[a / 2] = a % 2 == 0 ? 1 : -1;
      }
      VecX t = VecX::Zero(m);
      VecN rhs = p.f;
      MatX G = MatX::Zero(n, n);
      for (int i = 0; i < m; ++i) {
        if (state[i] != 0) {
          t(i) = state[i] > 0 ? p.t_max(i) : p.t_min(i);
          rhs -= p.W.col(i) * t(i);
        } else {
          G += p.W.col(i) * p.W.col(i).transpose();
        }
      }
      Eigen::FullPivLU<MatX> lu(G);
      if (lu.rank() < n) return;
      const VecX mu = lu.solve(VecX(rhs));
      for (int i = 0; i < m; ++i)
        if (state[i] == 0) t(i) = p.W.col(i).dot(mu);
      if ((t - p.t_max).maxCoeff() > tol || (p.t_min - t).maxCoeff() > tol) return;
      const double norm = t.norm();
      best_any = std::min(best_any, norm);
      for (int i = 0; i < m; ++i) {
        const double g = p.W.col(i).dot(mu);
        if (state[i] < 0 && t(i) - g < -1e-9 * std::max(1.0, std::fabs(g))) return;
        if (state[i] > 0 && g - t(i) < -1e-9 * std::max(1.0, std::fabs(g))) return;
      }
      if (norm < best_kkt) {
        best_kkt = norm;
        o.t = t;
        o.kkt_found = true;
      }
    });
  }
  o.feasible = best_any < 1e299;
  o.best_any = best_any;
  return o;
}

// Equilibrium to 1e-9 relative, and residual / bound_violation as tda_measure defines them.
inline void check_measures(const Problem& pr, const cdpr::TdaResult& res) {
  const double e = (pr.W * res.tensions - pr.f).norm();
  const double rel = 1.0 + pr.W.norm() * res.tensions.norm();
  CHECK(e <= 1e-9 * rel);
  CHECK_NEAR(res.residual, e, 1e-12 * rel);
  const double v = std::max({0.0, (pr.t_min - res.tensions).maxCoeff(), (res.tensions - pr.t_max).maxCoeff()});
  CHECK_NEAR(res.bound_violation, v, 1e-12 * pr.scale());
}

// An Ok result within the limits to 1e-9 N, with its measures.
inline void check_ok_feasible(const Problem& pr, const cdpr::TdaResult& res) {
  CHECK(res.status == cdpr::Status::Ok);
  CHECK(res.bound_violation <= 1e-9);
  CHECK((res.tensions - pr.t_max).maxCoeff() <= 1e-9);
  CHECK((pr.t_min - res.tensions).maxCoeff() <= 1e-9);
  check_measures(pr, res);
}

}  // namespace tdaopt_test
