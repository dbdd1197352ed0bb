// SOTDA's Optimal mode: the minimiser of |d^T dp| over the whole feasible set (sotda.hpp,
// SotdaSolver::solve), for r = 2 (the polygon: vertices, edges, interior) and r = 1 (the segment).
#include <cmath>
#include <limits>

#include "cdpr/core/grid.hpp"
#include "cdpr/core/line_search.hpp"
#include "cdpr/tda/sotda.hpp"

namespace cdpr {

namespace {
constexpr int kEdgeSamples = 32;     // per polygon edge, its ends included
constexpr int kSegmentSamples = 64;  // along the r = 1 segment, its ends included
constexpr double kInf = std::numeric_limits<double>::infinity();

double distance(double a, double b) { return std::fabs(a - b); }
double distance(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return (a - b).norm(); }
}  // namespace

void SotdaSolver::optimal_r2(SotdaResult& out, int grid, double tol) {
  const int nv = polygon_.count;
  auto evaluate = [&](const Eigen::Vector2d& p, double& g) { return stiffness_.evaluate(p, g); };
  // (1) samples: vertices (already candidates), edges, interior grid. Track a sample of each sign.
  bool have_pos = false, have_neg = false;
  Eigen::Vector2d pos = Eigen::Vector2d::Zero(), neg = pos, best_interior = pos;
  double best_interior_value = kInf;
  auto note = [&](const Eigen::Vector2d& p, double g) {
    if (!std::isfinite(g)) return;
    if (g > 0.0 && !have_pos) {
      have_pos = true;
      pos = p;
    }
    if (g < 0.0 && !have_neg) {
      have_neg = true;
      neg = p;
    }
  };
  double g;
  for (int k = 0; k < nv; ++k) note(polygon_.vertices.col(k), out.candidate_directional_displacements(k));
  const int n_edges = nv >= 3 ? nv : (nv == 2 ? 1 : 0);
  auto edge_point = [&](int e, double s) -> Eigen::Vector2d {  // a + s (b - a) on edge e
    const Eigen::Vector2d a = polygon_.vertices.col(e), b = polygon_.vertices.col((e + 1) % nv);
    return a + (b - a) * s;
  };
  auto edge_sample = [](int j) { return double(j) / (kEdgeSamples - 1); };
  for (int e = 0; e < n_edges; ++e)
    for (int j = 1; j < kEdgeSamples - 1; ++j) {
      const Eigen::Vector2d p = edge_point(e, edge_sample(j));
      if (evaluate(p, g)) note(p, g);
    }
  Eigen::Vector2d lo = Eigen::Vector2d::Zero(), hi = lo;
  if (nv >= 3) polygon_box(lo, hi);
  if (nv >= 3)
    for_each_grid_point(lo, hi, grid, false, [&](const Eigen::Vector2d& p) {
      if (!inside(p, 0.0) || !evaluate(p, g)) return;
      note(p, g);
      if (std::fabs(g) < best_interior_value) {
        best_interior_value = std::fabs(g);
        best_interior = p;
      }
    });
  // (2) a sign change: bisection on the segment between the two samples (inside by convexity).
  if (have_pos && have_neg) {
    auto dist = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return distance(a, b); };
    add_candidate(bisect_sign_change(pos, neg, tol, evaluate, dist), out);
    return;
  }
  const double sign = have_neg ? -1.0 : 1.0;  // minimise sign * g (> 0 on every sample)
  auto value = [&](const Eigen::Vector2d& p) {
    double v;
    return evaluate(p, v) ? sign * v : kInf;
  };
  // (3a) edges: the best sample, then golden-section search in its bracket.
  for (int e = 0; e < n_edges; ++e) {
    const double len = (polygon_.vertices.col((e + 1) % nv) - polygon_.vertices.col(e)).norm();
    if (len <= tol) continue;
    int jbest = 0;
    double vbest = kInf;
    for (int j = 0; j < kEdgeSamples; ++j) {
      const double v = value(edge_point(e, edge_sample(j)));
      if (v < vbest) {
        vbest = v;
        jbest = j;
      }
    }
    if (jbest == 0 || jbest == kEdgeSamples - 1) continue;  // the vertex is the edge's best
    const double s = golden_section_minimum(edge_sample(jbest - 1), edge_sample(jbest + 1), len, tol,
                                            [&](double x) { return value(edge_point(e, x)); });
    add_candidate(edge_point(e, s), out);
  }
  // (3b) interior: Newton on sign * g from the best interior sample (gradient steps where the
  // Hessian is not positive definite), kept only if it converges inside the polygon.
  if (nv >= 3 && std::isfinite(best_interior_value)) {
    const double size = (hi - lo).norm();
    Eigen::Vector2d p = best_interior, grad;
    Eigen::Matrix2d hess;
    for (int it = 0; it < 50; ++it) {
      if (!stiffness_.derivatives(p, g, grad, hess)) break;
      grad *= sign;
      hess *= sign;
      Eigen::Vector2d step;
      const double det = hess.determinant();
      if (hess(0, 0) > 0.0 && det > 0.0) {
        step = -hess.inverse() * grad;
      } else {
        step = -grad * (0.1 * size / std::fmax(grad.norm(), 1e-300));  // a descent step, backtracked below
      }
      // backtrack until the value decreases and the point stays inside
      const double v0 = sign * g;
      double alpha = 1.0;
      bool moved = false;
      for (int bt = 0; bt < 30; ++bt, alpha *= 0.5) {
        const Eigen::Vector2d q = p + alpha * step;
        if (inside(q, 0.0) && value(q) < v0) {
          p = q;
          moved = true;
          break;
        }
      }
      if (!moved || alpha * step.norm() < tol) break;
    }
    add_candidate(p, out);
  }
}

void SotdaSolver::optimal_r1(SotdaResult& out, double tol) {
  const double a = segment_.lam_lo, b = segment_.lam_hi;
  if (b - a <= tol) return;
  const int n = kSegmentSamples;
  VecX& p = lam_;
  auto evaluate = [&](double x, double& g) {
    p(0) = x;
    return stiffness_.evaluate(p, g);
  };
  auto g_at = [&](double x) {
    double v;
    return evaluate(x, v) ? v : std::numeric_limits<double>::quiet_NaN();
  };
  double prev_x = a, prev_g = g_at(a);
  int best_j = 0;
  double best_v = std::fabs(prev_g);
  for (int j = 1; j < n; ++j) {
    const double x = a + (b - a) * j / (n - 1), gx = g_at(x);
    if (std::isfinite(gx) && std::isfinite(prev_g) && (gx > 0.0) != (prev_g > 0.0)) {  // a zero: bisection
      const double pos = gx > 0.0 ? x : prev_x, neg = gx > 0.0 ? prev_x : x;
      auto dist = [](double u, double v) { return distance(u, v); };
      p(0) = bisect_sign_change(pos, neg, tol, evaluate, dist);
      add_candidate(p, out);
      return;
    }
    if (std::fabs(gx) < best_v) {
      best_v = std::fabs(gx);
      best_j = j;
    }
    prev_x = x;
    prev_g = gx;
  }
  if (best_j == 0 || best_j == n - 1) return;  // an end point (already a candidate) is the best
  const double lo = a + (b - a) * (best_j - 1) / (n - 1), hi = a + (b - a) * (best_j + 1) / (n - 1);
  p(0) = golden_section_minimum(lo, hi, 1.0, tol, [&](double x) { return std::fabs(g_at(x)); });
  add_candidate(p, out);
}

}  // namespace cdpr
