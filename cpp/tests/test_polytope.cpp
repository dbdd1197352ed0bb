// Feasible segment (r = 1) and polytope (r >= 3): brute-force oracles where one is independent
// (r = 1 endpoints, minimax violations), the polygon solver for r = 2, and for r = 3, 4 checks
// of the vertices themselves plus containment of rejection-sampled feasible points; the volume
// centroid against closed forms, Monte Carlo sampling of the feasible set and continuity along
// a path of a 9- and a 10-cable robot.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "cdpr/kinematics/geometry.hpp"
#include "cdpr/tension/feasible/polygon.hpp"
#include "cdpr/tension/feasible/polytope.hpp"
#include "cdpr/tension/tension_space.hpp"
#include "cdpr/tda/barycenter.hpp"
#include "harness.hpp"
#include "tda_redundant_robots.hpp"

namespace {

using cdpr::FeasiblePolygon;
using cdpr::FeasiblePolytope;
using cdpr::FeasibleSegment;
using cdpr::MatX;
using cdpr::PolygonShape;
using cdpr::PolygonSolver;
using cdpr::PolytopeSolver;
using cdpr::SegmentSolver;
using cdpr::Status;
using cdpr::VecX;

struct PCase {
  VecX t0, t_min, t_max;
  MatX N;
  MatX R;  // lam = R mu for cases written in mu coordinates
};

double pt_scale(const PCase& c) {
  double s = std::max(c.t0.cwiseAbs().maxCoeff(), std::max(c.t_min.cwiseAbs().maxCoeff(), c.t_max.cwiseAbs().maxCoeff()));
  return s > 0 ? s : 1.0;
}

double pt_violation(const PCase& c, const VecX& t) {
  double v = 0.0;
  for (int i = 0; i < t.size(); ++i) v = std::max(v, std::max(c.t_min(i) - t(i), t(i) - c.t_max(i)));
  return v;
}

// Random orthonormal N (QR of a Gaussian matrix), a plane through a random point of the box
// pushed off by `offset` along a direction orthogonal to range(N).
PCase pt_random(std::mt19937& rng, int m, int r, double offset) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PCase c;
  MatX A(m, r);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < r; ++j) A(i, j) = g(rng);
  Eigen::HouseholderQR<MatX> qr(A);
  c.N = qr.householderQ() * MatX::Identity(m, r);
  c.R = MatX::Identity(r, r);
  c.t_min.resize(m);
  c.t_max.resize(m);
  VecX tc(m), perp(m);
  for (int i = 0; i < m; ++i) {
    c.t_min(i) = 10.0 + 190.0 * u(rng);
    c.t_max(i) = c.t_min(i) + 500.0 + 4300.0 * u(rng);
    tc(i) = c.t_min(i) + (c.t_max(i) - c.t_min(i)) * (0.2 + 0.6 * u(rng));
    perp(i) = g(rng);
  }
  perp -= c.N * (c.N.transpose() * perp);
  c.t0 = tc - c.N * (c.N.transpose() * tc);
  if (offset > 0 && perp.norm() > 1e-9) c.t0 += offset * perp.normalized();
  return c;
}

// N = A R^-1 from the thin QR of A (see test_polygon.cpp): rows chosen freely in mu = R^-1 lam.
PCase pt_from_rows(const MatX& A, const VecX& t0, const VecX& t_min, const VecX& t_max) {
  PCase c{t0, t_min, t_max, MatX(), MatX()};
  const int r = static_cast<int>(A.cols());
  Eigen::HouseholderQR<MatX> qr(A);
  c.R = qr.matrixQR().topRows(r).triangularView<Eigen::Upper>();
  c.N = A * c.R.inverse();
  return c;
}

// Brute-force minimax violation for any r: the LP min v s.t. +-N_i lam - v <= b has an optimal
// vertex with r + 1 active constraints; try every (r + 1)-subset of the 2m constraints.
double pt_oracle_minimax(const PCase& c) {
  const int m = static_cast<int>(c.t0.size()), r = static_cast<int>(c.N.cols());
  std::vector<int> sel(r + 1);
  for (int k = 0; k <= r; ++k) sel[k] = k;
  double best = 1e300;
  for (;;) {
    MatX M(r + 1, r + 1);
    VecX rhs(r + 1);
    for (int k = 0; k <= r; ++k) {
      const int cc = sel[k], i = cc / 2;
      const double sign = cc % 2 ? 1.0 : -1.0;
      M.row(k).head(r) = sign * c.N.row(i);
      M(k, r) = -1.0;
      rhs(k) = cc % 2 ? c.t_max(i) - c.t0(i) : c.t0(i) - c.t_min(i);
    }
    Eigen::FullPivLU<MatX> lu(M);
    if (lu.rank() == r + 1) {
      const VecX x = lu.solve(rhs);
      best = std::min(best, pt_violation(c, c.t0 + c.N * x.head(r)));
    }
    int k = r;
    while (k >= 0 && sel[k] == 2 * m - (r + 1) + k) --k;
    if (k < 0) break;
    ++sel[k];
    for (int j = k + 1; j <= r; ++j) sel[j] = sel[j - 1] + 1;
  }
  return best;
}

// Vertex checks: feasible, the r tagged cables distinct, at their tagged bounds and with
// independent rows; no two vertices equal; tensions clamped and consistent; the centroid feasible
// (it is a convex combination of the vertices) and its tensions clamped.
void pt_check_vertices(const PCase& c, const FeasiblePolytope& P) {
  const int r = static_cast<int>(c.N.cols());
  const double scale = pt_scale(c);
  const double tol_t = 2e-13 * scale;  // 1e-9 N for tensions of 5000 N, proportional otherwise
  for (int k = 0; k < P.count; ++k) {
    const VecX lam = P.vertices.col(k);
    const VecX t = c.t0 + c.N * lam;
    CHECK(pt_violation(c, t) <= tol_t);
    CHECK(pt_violation(c, P.tensions.col(k)) == 0.0);
    CHECK((P.tensions.col(k) - t).cwiseAbs().maxCoeff() <= 1e-9 * scale);
    MatX rows(r, r);
    for (int e = 0; e < r; ++e) {
      const int i = P.cables(e, k);
      CHECK(i >= 0 && i < c.t0.size());
      if (i < 0 || i >= c.t0.size()) return;
      rows.row(e) = c.N.row(i);
      CHECK_NEAR(t(i), P.bounds(e, k) ? c.t_max(i) : c.t_min(i), tol_t);
      for (int f = 0; f < e; ++f) CHECK(P.cables(f, k) != i);
    }
    CHECK(Eigen::FullPivLU<MatX>(rows).rank() == r);
    for (int j = 0; j < k; ++j) CHECK((P.vertices.col(j) - lam).norm() > 1e-9 * scale);
  }
  if (P.count > 0) {
    CHECK(pt_violation(c, c.t0 + c.N * P.centroid) <= tol_t);
    CHECK(pt_violation(c, P.centroid_tensions) == 0.0);
    CHECK((P.centroid_tensions - (c.t0 + c.N * P.centroid)).cwiseAbs().maxCoeff() <= tol_t);
  }
}

}  // namespace

// ---- r = 1 -------------------------------------------------------------------------------------

TEST_CASE("segment: random cases match the end-point oracle") {
  std::mt19937 rng(31);
  std::uniform_int_distribution<int> mdist(2, 12);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int feasible = 0, infeasible = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int m = mdist(rng);
    PCase c = pt_random(rng, m, 1, u(rng) < 0.5 ? 0.0 : 2000.0 * u(rng));
    const double scale = pt_scale(c);
    // Oracle: every bound's crossing lam, the feasible ones, min and max.
    double lo = 1e300, hi = -1e300;
    for (int i = 0; i < m; ++i) {
      if (c.N(i, 0) == 0.0) continue;
      for (double b : {c.t_min(i), c.t_max(i)}) {
        const double lam = (b - c.t0(i)) / c.N(i, 0);
        if (pt_violation(c, c.t0 + lam * c.N.col(0)) <= 1e-9 * scale) {
          lo = std::min(lo, lam);
          hi = std::max(hi, lam);
        }
      }
    }
    SegmentSolver solver(m);
    FeasibleSegment S(m);
    const Status st = solver.compute(c.t0, c.N, c.t_min, c.t_max, S);
    if (lo > hi) {
      CHECK(st == Status::Infeasible && S.is_empty());
      CHECK_NEAR(pt_violation(c, S.midpoint_tensions), pt_oracle_minimax(c), 1e-9 * scale);
      ++infeasible;
      continue;
    }
    ++feasible;
    CHECK(st == Status::Ok);
    CHECK(S.shape == PolygonShape::Segment);
    CHECK_NEAR(S.lam_lo, lo, 1e-9 * scale);
    CHECK_NEAR(S.lam_hi, hi, 1e-9 * scale);
    CHECK_NEAR(S.midpoint, 0.5 * (lo + hi), 1e-9 * scale);
    const VecX tl = c.t0 + S.lam_lo * c.N.col(0), th = c.t0 + S.lam_hi * c.N.col(0);
    CHECK_NEAR(tl(S.cable_lo), S.bound_lo ? c.t_max(S.cable_lo) : c.t_min(S.cable_lo), 1e-9 * scale);
    CHECK_NEAR(th(S.cable_hi), S.bound_hi ? c.t_max(S.cable_hi) : c.t_min(S.cable_hi), 1e-9 * scale);
    CHECK(pt_violation(c, S.tensions_lo) == 0.0 && pt_violation(c, S.tensions_hi) == 0.0);
    CHECK((S.tensions_lo - tl).cwiseAbs().maxCoeff() <= 1e-9 * scale);
    CHECK(pt_violation(c, S.midpoint_tensions) == 0.0);
  }
  CHECK(feasible > 100 && infeasible > 50);
}

TEST_CASE("segment: zero row, equal limits, a point, invalid input") {
  MatX N(3, 1);
  N << 0.6, 0.8, 0.0;
  VecX t0(3), tmin(3), tmax(3);
  t0 << 100, 100, 50;
  tmin << 40, 20, 10;
  tmax << 160, 180, 100;
  // 0.6 lam in [-60, 60] -> lam in [-100, 100]; 0.8 lam in [-80, 80] -> [-100, 100]: both cables
  // end the segment at the same lam.
  SegmentSolver solver(3);
  FeasibleSegment S(3);
  CHECK(solver.compute(t0, N, tmin, tmax, S) == Status::Ok);
  CHECK(S.shape == PolygonShape::Segment);
  CHECK_NEAR(S.lam_lo, -100.0, 1e-12);
  CHECK_NEAR(S.lam_hi, 100.0, 1e-12);
  CHECK(S.bound_lo == 0 && S.bound_hi == 1 && S.cable_lo <= 1 && S.cable_hi <= 1);
  // Zero row out of limits: empty, violation 5 everywhere.
  tmin(2) = 55.0;
  CHECK(solver.compute(t0, N, tmin, tmax, S) == Status::Infeasible);
  CHECK_NEAR(std::max(tmin(2) - S.midpoint_tensions(2), 0.0), 5.0, 1e-9);
  tmin(2) = 10.0;
  // Equal limits on cable 1: a single point lam = 25 / 0.8.
  tmin(1) = tmax(1) = 125.0;
  CHECK(solver.compute(t0, N, tmin, tmax, S) == Status::Ok);
  CHECK(S.shape == PolygonShape::Point);
  CHECK_NEAR(S.lam_lo, 31.25, 1e-12);
  CHECK_NEAR(S.lam_hi, 31.25, 1e-12);
  CHECK(S.cable_lo == 1 && S.cable_hi == 1);
  // Negative row: the ends swap bounds.
  N(1, 0) = -0.8;
  tmin(1) = 20.0;
  tmax(1) = 180.0;
  CHECK(solver.compute(t0, N, tmin, tmax, S) == Status::Ok);
  // Invalid.
  VecX bad = tmin;
  bad(0) = 1000.0;
  CHECK(solver.compute(t0, N, bad, tmax, S) == Status::InvalidInput);
  CHECK(solver.compute(t0, 2.0 * N, tmin, tmax, S) == Status::InvalidInput);
  FeasibleSegment wrong(4);
  CHECK(solver.compute(t0, N, tmin, tmax, wrong) == Status::InvalidInput);
  // Allocation-free, feasible and infeasible.
  VecX tmin2 = tmin;
  tmin2(2) = 60.0;
  CHECK(solver.compute(t0, N, tmin, tmax, S) == Status::Ok);
  Status a, b;
  {
    cdpr_test::AllocationScope scope;
    a = solver.compute(t0, N, tmin, tmax, S);
    b = solver.compute(t0, N, tmin2, tmax, S);
    CHECK(scope.count() == 0);
  }
  CHECK(a == Status::Ok && b == Status::Infeasible);
}

// ---- polytope ----------------------------------------------------------------------------------

TEST_CASE("polytope: r = 1 and r = 2 agree with the segment and polygon solvers") {
  std::mt19937 rng(8);
  std::uniform_int_distribution<int> mdist(3, 9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const int m = mdist(rng);
    const int r = 1 + trial % 2;
    PCase c = pt_random(rng, m, r, u(rng) < 0.6 ? 0.0 : 2000.0 * u(rng));
    const double scale = pt_scale(c);
    PolytopeSolver ps(m, r);
    FeasiblePolytope P(m, r);
    const Status st = ps.compute(c.t0, c.N, c.t_min, c.t_max, P);
    pt_check_vertices(c, P);
    if (r == 1) {
      SegmentSolver ss(m);
      FeasibleSegment S(m);
      const Status st1 = ss.compute(c.t0, c.N, c.t_min, c.t_max, S);
      CHECK(st == st1);
      if (st1 == Status::Ok) {
        CHECK(P.count == (S.shape == PolygonShape::Point ? 1 : 2));
        double lo = 1e300, hi = -1e300;
        for (int k = 0; k < P.count; ++k) {
          lo = std::min(lo, P.vertices(0, k));
          hi = std::max(hi, P.vertices(0, k));
        }
        CHECK_NEAR(lo, S.lam_lo, 1e-9 * scale);
        CHECK_NEAR(hi, S.lam_hi, 1e-9 * scale);
      }
    } else {
      PolygonSolver gs(m);
      FeasiblePolygon G(m);
      const Status st2 = gs.compute(c.t0, c.N, c.t_min, c.t_max, G);
      CHECK(st == st2);
      CHECK(P.count == G.count);
      for (int k = 0; k < G.count; ++k) {
        double best = 1e300;
        for (int j = 0; j < P.count; ++j) best = std::min(best, (P.vertices.col(j) - G.vertices.col(k)).norm());
        CHECK(best <= 1e-9 * scale);
      }
    }
    if (st == Status::Infeasible) {
      CHECK_NEAR(pt_violation(c, P.centroid_tensions), pt_oracle_minimax(c), 1e-9 * scale);
    }
  }
}

TEST_CASE("polytope: r = 3, 4 vertices valid and hull holds rejection-sampled feasible points") {
  std::mt19937 rng(99);
  std::uniform_int_distribution<int> mdist(5, 9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  int cases_ok = 0, samples_total = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int r = 3 + trial % 2;
    const int m = std::max(mdist(rng), r + 1);
    PCase c = pt_random(rng, m, r, 0.0);
    const double scale = pt_scale(c);
    PolytopeSolver ps(m, r);
    FeasiblePolytope P(m, r);
    const Status st = ps.compute(c.t0, c.N, c.t_min, c.t_max, P);
    CHECK(st == Status::Ok);
    if (st != Status::Ok) continue;
    ++cases_ok;
    CHECK(P.count >= r + 1);
    pt_check_vertices(c, P);
    // Rejection sampling in the box |lam_j| <= |t - t0| bound (interval arithmetic on N^T (t - t0)).
    VecX blo(r), bhi(r);
    for (int j = 0; j < r; ++j) {
      blo(j) = bhi(j) = 0.0;
      for (int i = 0; i < m; ++i) {
        const double x = c.N(i, j) * (c.t_min(i) - c.t0(i)), y = c.N(i, j) * (c.t_max(i) - c.t0(i));
        blo(j) += std::min(x, y);
        bhi(j) += std::max(x, y);
      }
    }
    std::vector<VecX> samples;
    for (int s = 0; s < 20000 && samples.size() < 200; ++s) {
      VecX lam(r);
      for (int j = 0; j < r; ++j) lam(j) = blo(j) + (bhi(j) - blo(j)) * u(rng);
      if (pt_violation(c, c.t0 + c.N * lam) == 0.0) samples.push_back(lam);
    }
    samples_total += static_cast<int>(samples.size());
    // Support-function test: in every direction, some vertex reaches at least as far as every
    // feasible sample (a missing vertex leaves samples beyond the hull in some direction).
    for (int dir = 0; dir < 300; ++dir) {
      VecX d(r);
      for (int j = 0; j < r; ++j) d(j) = g(rng);
      double hmax = -1e300;
      for (int k = 0; k < P.count; ++k) hmax = std::max(hmax, d.dot(P.vertices.col(k)));
      double smax = -1e300;
      for (const VecX& s : samples) smax = std::max(smax, d.dot(s));
      CHECK(smax <= hmax + 1e-9 * scale * d.norm());
    }
  }
  CHECK(cases_ok >= 55);
  CHECK(samples_total > 2000);
}

// The same polytope from both vertex searches: the edge walk against every combination of
// cables and bounds (an exhaustive search that shares no code with the walk but the first vertex).
void pt_same_as_every_combination(const PCase& c, int& walked, int& degenerate) {
  const int m = static_cast<int>(c.t0.size()), r = static_cast<int>(c.N.cols());
  const double scale = pt_scale(c);
  PolytopeSolver walk(m, r), all(m, r);
  all.walk_edges = false;
  FeasiblePolytope P(m, r), Q(m, r);
  const Status a = walk.compute(c.t0, c.N, c.t_min, c.t_max, P);
  const Status b = all.compute(c.t0, c.N, c.t_min, c.t_max, Q);
  CHECK(a == b);
  CHECK(P.count == Q.count);
  CHECK(P.dimension == Q.dimension);
  if (a != b || P.count != Q.count) return;
  bool same_bounds = true;
  double dv = 0.0;
  for (int k = 0; k < P.count; ++k) {
    dv = std::max(dv, (P.vertices.col(k) - Q.vertices.col(k)).cwiseAbs().maxCoeff());
    same_bounds = same_bounds && P.cables.col(k) == Q.cables.col(k) && P.bounds.col(k) == Q.bounds.col(k);
  }
  CHECK(same_bounds);
  CHECK(dv <= 1e-9 * scale);  // vertices by steps along edges against r x r solves: round-off only
  CHECK(std::fabs(P.volume - Q.volume) <= 1e-9 * std::max(1.0, Q.volume));
  CHECK((P.centroid - Q.centroid).cwiseAbs().maxCoeff() <= 1e-9 * scale);
  CHECK((P.centroid_tensions - Q.centroid_tensions).cwiseAbs().maxCoeff() <= 1e-9 * scale);
  walked += P.walked;
  CHECK(!Q.walked);
  int active_max = 0;
  for (int k = 0; k < P.count; ++k) {
    int active = 0;
    const VecX t = c.t0 + c.N * P.vertices.col(k);
    for (int i = 0; i < m; ++i)
      active += (std::fabs(t(i) - c.t_min(i)) <= 1e-9 * scale) + (std::fabs(t(i) - c.t_max(i)) <= 1e-9 * scale);
    active_max = std::max(active_max, active);
  }
  degenerate += active_max > r;
}

TEST_CASE("polytope: walking the edges finds what every combination finds (random; degenerate ROWC9, ROWC10)") {
  std::mt19937 rng(2026);
  int walked = 0, degenerate = 0;
  for (int trial = 0; trial < 120; ++trial) {
    const int r = 3 + trial % 2;
    const int m = r + 3 + trial % 9;
    pt_same_as_every_combination(pt_random(rng, m, r, 0.0), walked, degenerate);
  }
  CHECK(walked >= 110);  // the walk itself, not its fallback to the combinations
  // Symmetric robots at symmetric poses: vertices with up to r + 4 active bounds (ROWC with one and
  // two extra cables, r = 3 and 4, under gravity and under a lateral force).
  int symmetric = 0;
  for (int extra : {1, 2}) {
    const cdpr::Robot robot(cdpr_test::rowc_extra_cables_description(extra));
    const int n = robot.dof(), m = robot.n_cables();
    cdpr::Geometry g(robot);
    cdpr::TensionSpaceSolver space_solver(n, m);
    cdpr::TensionSpace space{VecX(m), MatX(m, m - n), 0};
    for (double fy : {0.0, 12.5, 50.0}) {
      for (double dx : {0.0, 0.3, -0.2}) {
        cdpr::VecN pose = robot.home_pose();
        pose(0) += dx;
        cdpr::update_geometry(robot, pose, g);
        cdpr::VecN f = -g.wg;
        f(1) -= fy;
        if (space_solver.compute(g.W, f, space) != Status::Ok) continue;
        PCase c{space.t0, robot.t_min(), robot.t_max(), space.N, MatX::Identity(m - n, m - n)};
        pt_same_as_every_combination(c, symmetric, degenerate);
      }
    }
  }
  CHECK(symmetric >= 15);
  CHECK(degenerate >= 4);  // degenerate vertices met (and walked through)
  // Two sets the walk must leave to the combinations: a cable whose row of N
  // is round-off (1e-14: its tension sits at its bound whatever lam, the enumeration's pivot rule
  // drops it), and two bounds within 1e-6 of parallel to an edge, cutting it 1e-2 apart (both ends
  // share their active bounds within the tolerance).
  auto qr_case = [](const MatX& A, const VecX& lo, const VecX& hi) {
    const int m = static_cast<int>(A.rows()), r = static_cast<int>(A.cols());
    Eigen::HouseholderQR<MatX> qr(A);
    return PCase{VecX::Zero(m), lo, hi, MatX(qr.householderQ() * MatX::Identity(m, r)), MatX::Identity(r, r)};
  };
  int unused = 0, unused_degenerate = 0;
  MatX tiny(4, 3);
  tiny << 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 1e-14, -2e-14;
  pt_same_as_every_combination(qr_case(tiny, VecX::Zero(4), VecX::Ones(4)), unused, unused_degenerate);
  const double eps = 1e-6, gap = 1e-2;
  MatX parallel(5, 3);
  parallel << 1, 0, 0, 0, 1, 0, 0, 0, 1, -eps, 1, 1, eps, 1, 1;
  VecX lo(5), hi = VecX::Constant(5, 10.0);
  lo << 0, 0, 0, -eps * (5 + gap / 2), eps * (5 - gap / 2);
  pt_same_as_every_combination(qr_case(parallel, lo, hi), unused, unused_degenerate);
  // A third: r = 4, m = 11 with limits within 1e-10 of 0, where vertices 1e-8 apart (the
  // tolerance is 5e-9) share their active bounds. Only walking an edge that leads to an already
  // found vertex reveals it, so the walk must not skip such edges (skipping them finds 32 of the
  // 34 vertices).
  MatX cluster(11, 4);
  cluster << -1.2003680738523546, 0.65643596750950173, -2.1587817263184164, -0.39461075766366721,
      2.3351817111683757, -0.37035391173317783, 1.0889332999040153, 0.37275491049837567, 1.0101361396420476,
      1.2346804918909891, -0.42751306110001275, -1.5340410736180787, -0.15912548071019872, -1.8902020095164855,
      0.067092658153514478, 0.95589360798261869, 0.83335772696306964, -0.70281956367331622, -0.00051621422979180253,
      0.15219943535109204, 0.016106393472418087, -0.11515508242271467, 1.1659662078174529, -0.079043547676688738,
      0.37873313239585571, 0.34061261319391467, 0.61382419818568634, -1.106133834842697, 0.77941495499064883,
      0.53138138773020649, 0.76063208836110618, 2.2572639824491407, -1.4969873954995656, -0.81423339960406216,
      -0.16633120161260789, 0.82061392163482749, -1.1314054816092098, 0.67731815846021626, 1.7763072490389116,
      0.23919166165483705, -0.040850342625988002, 0.95895690764442465, -1.1996978626378847, -0.17867499968168229;
  VecX clo(11), chi(11);
  clo << -5.0000000001, -1, -3, -3.0000000002, -0.0, -2e-10, -5, -5.0000000002, -0.0, -1.0000000002, -2.0000000001;
  chi << 5.0000000001, 1.0000000002, 4.0000000001, 4.0000000002, 1, 5.0000000002, 2e-10, 5.0000000001, 4, 1e-10, 0;
  Eigen::HouseholderQR<MatX> cqr(cluster);
  const MatX R = cqr.matrixQR().topRows(4).triangularView<Eigen::Upper>();
  pt_same_as_every_combination(PCase{VecX::Zero(11), clo, chi, MatX(cluster * R.inverse()), MatX::Identity(4, 4)},
                               unused, unused_degenerate);
}

TEST_CASE("polytope centroid: an infeasible set whose least-violating tensions form a segment gives its midpoint") {
  // Rows in mu coordinates, N = A R^-1 (thin QR), lam = R mu. Uniformly relaxed
  // by its least violation v* = 5/3, the set is the segment from mu = (-5/3, 5/3, 35/3) to
  // (20/3, 10, 35/3), whose midpoint the solver reports (polytope.hpp: the centroid of the smallest
  // non-empty relaxed set). Only the segment's two end caps are bounds active on both of its
  // vertices' relaxed neighbourhoods, so the recursion must not depend on finding side facets.
  MatX A(8, 3);
  A << 1, 0, 0, 0, 1, 0, 0, 0, 1, -1, 1, -1, 1, -1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 1;
  VecX lo(8), hi(8);
  lo << 0, 0, 0, -1000, -1000, -1000, -1000, -1000;
  hi << 10, 10, 10, -10, -5, 20.0000000001, 10, 10;
  Eigen::HouseholderQR<MatX> qr(A);
  const MatX R = qr.matrixQR().topRows(3).triangularView<Eigen::Upper>();
  const MatX N = A * R.inverse();
  for (bool walk : {true, false}) {
    PolytopeSolver solver(8, 3);
    solver.walk_edges = walk;
    FeasiblePolytope P(8, 3);
    CHECK(solver.compute(VecX::Zero(8), N, lo, hi, P) == Status::Infeasible);
    const Eigen::Vector3d mu = R.inverse() * P.centroid;
    const Eigen::Vector3d midpoint(0.5 * (-5.0 / 3.0 + 20.0 / 3.0), 0.5 * (5.0 / 3.0 + 10.0), 35.0 / 3.0);
    // The relaxed set is a sliver (v* bisected to 1e-13 of the tension scale) whose faces are
    // resolved to the tolerance only: 1e-5 off here. Pyramids with their apex at a vertex (a
    // pulling triangulation) miss a facet near it and land 2.9 away, at the segment's 3/4 point.
    CHECK((mu - midpoint).norm() <= 1e-3 * (20.0 / 3.0 + 5.0 / 3.0));
  }
}

TEST_CASE("polytope: cube with a zero row, a plane through a corner, equal limits, infeasible") {
  // mu in [0, 10]^3 (rows e1, e2, e3), cable 3: mu1 + mu2 + mu3 <= 30 through corner (10, 10, 10),
  // cable 4: zero row within its limits.
  MatX A(5, 3);
  A << 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1, 0, 0, 0;
  VecX t0 = VecX::Constant(5, 100.0), tmin(5), tmax(5);
  tmin << 100, 100, 100, 0, 50;
  tmax << 110, 110, 110, 130, 150;
  PCase c = pt_from_rows(A, t0, tmin, tmax);
  PolytopeSolver ps(5, 3);
  FeasiblePolytope P(5, 3);
  CHECK(ps.compute(c.t0, c.N, c.t_min, c.t_max, P) == Status::Ok);
  CHECK(P.count == 8);
  pt_check_vertices(c, P);
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d mu((k & 1) * 10.0, (k >> 1 & 1) * 10.0, (k >> 2 & 1) * 10.0);
    const VecX lam = c.R * mu;
    double best = 1e300;
    for (int j = 0; j < P.count; ++j) best = std::min(best, (P.vertices.col(j) - lam).norm());
    CHECK(best < 1e-9);
  }
  CHECK((P.centroid - c.R * Eigen::Vector3d(5, 5, 5)).norm() < 1e-9);
  // Cable 3 cuts the corner off: mu1 + mu2 + mu3 <= 25 gives 7 + 3 = 10 vertices.
  c.t_max(3) = 125.0;
  CHECK(ps.compute(c.t0, c.N, c.t_min, c.t_max, P) == Status::Ok);
  CHECK(P.count == 10);
  pt_check_vertices(c, P);
  // Volume centroid: the cube (1000, centroid 5) minus the corner tetrahedron (legs 5: volume
  // 125 / 6, centroid 10 - 5 / 4 on every axis); the 10 vertices' mean would be 5.5.
  const double v_cut = 1000.0 - 125.0 / 6.0, c_cut = (1000.0 * 5.0 - 125.0 / 6.0 * 8.75) / v_cut;
  CHECK((P.centroid - c.R * Eigen::Vector3d(c_cut, c_cut, c_cut)).norm() < 1e-9 * 100.0);
  // Equal limits on cable 2 (mu3 = 4): a square, 4 vertices, vertex centroid (5, 5, 4).
  c.t_max(3) = 130.0;
  c.t_min(2) = c.t_max(2) = 104.0;
  CHECK(ps.compute(c.t0, c.N, c.t_min, c.t_max, P) == Status::Ok);
  CHECK(P.count == 4);
  pt_check_vertices(c, P);
  CHECK((P.centroid - c.R * Eigen::Vector3d(5, 5, 4)).norm() < 1e-9);
  // Zero row out of its limits: empty; every lam violates by 10 N.
  c.t_min(2) = 100.0;
  c.t_max(2) = 110.0;
  c.t_min(4) = 110.0;
  CHECK(ps.compute(c.t0, c.N, c.t_min, c.t_max, P) == Status::Infeasible);
  CHECK(P.count == 0 && P.is_empty());
  CHECK_NEAR(pt_violation(c, P.centroid_tensions), 10.0, 1e-9 * 150.0);
  // Random infeasible r = 3 cases: least violation equals the brute-force minimax.
  std::mt19937 rng(4);
  int checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    PCase d = pt_random(rng, 6, 3, 4000.0);
    PolytopeSolver s(6, 3);
    FeasiblePolytope Q(6, 3);
    if (s.compute(d.t0, d.N, d.t_min, d.t_max, Q) != Status::Infeasible) continue;
    ++checked;
    CHECK_NEAR(pt_violation(d, Q.centroid_tensions), pt_oracle_minimax(d), 1e-9 * pt_scale(d));
  }
  CHECK(checked >= 10);
}

TEST_CASE("polytope: sizes refused, invalid input, no allocation") {
  CHECK(cdpr::polytope_capacity(8, 3) == 56 * 8);
  CHECK(cdpr::polytope_capacity(12, 4) == 495 * 16);
  CHECK(cdpr::polytope_capacity(8, 5) == 0);
  CHECK(cdpr::polytope_capacity(3, 4) == 0);
  CHECK(cdpr::polytope_capacity(40, 4) == 0);  // 91390 * 16 above the limit
  PolytopeSolver too_big(10, 5);
  CHECK(!too_big.valid());
  FeasiblePolytope P5(10, 5);
  MatX N5 = MatX::Identity(10, 5);
  VecX t0 = VecX::Constant(10, 100.0), tmin = VecX::Constant(10, 10.0), tmax = VecX::Constant(10, 200.0);
  CHECK(too_big.compute(t0, N5, tmin, tmax, P5) == Status::InvalidInput);
  CHECK(std::string(P5.message).rfind("invalid input: ", 0) == 0);
  // The barycenter above r = 4: refused, and says so (6 x 11 random W: r = 5).
  {
    std::mt19937 g5(5);
    std::normal_distribution<double> n01(0.0, 1.0);
    MatX W(6, 11);
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 11; ++j) W(i, j) = n01(g5);
    const cdpr::VecN f = W * VecX::Constant(11, 100.0);
    const VecX lo = VecX::Constant(11, 10.0), hi = VecX::Constant(11, 200.0);
    cdpr::BarycenterSolver b5(6, 11);
    cdpr::TdaResult res(11);
    CHECK(b5.solve(cdpr::TdaProblem{W, f, lo, hi}, res) == Status::InvalidInput);
    CHECK(std::string(res.message) == "invalid input: the barycenter supports redundancy r <= 4 (polytope_capacity)");
  }

  std::mt19937 rng(12);
  PCase c = pt_random(rng, 8, 3, 0.0);
  PCase bad = pt_random(rng, 8, 3, 1e5);
  PolytopeSolver ps(8, 3);
  FeasiblePolytope P(8, 3);
  FeasiblePolytope wrong(8, 4);
  CHECK(ps.compute(c.t0, c.N, c.t_min, c.t_max, wrong) == Status::InvalidInput);
  MatX N2 = c.N * 1.5;
  CHECK(ps.compute(c.t0, N2, c.t_min, c.t_max, P) == Status::InvalidInput);
  VecX tn = c.t_min;
  tn(0) = std::nan("");
  CHECK(ps.compute(c.t0, c.N, tn, c.t_max, P) == Status::InvalidInput);
  CHECK(ps.compute(c.t0, c.N, c.t_max, c.t_min, P) == Status::InvalidInput);  // t_min > t_max
  CHECK(ps.compute(c.t0, c.N, c.t_min, c.t_max, P) == Status::Ok);
  Status a, b;
  {
    cdpr_test::AllocationScope scope;
    a = ps.compute(c.t0, c.N, c.t_min, c.t_max, P);
    b = ps.compute(bad.t0, bad.N, bad.t_min, bad.t_max, P);
    CHECK(scope.count() == 0);
  }
  CHECK(a == Status::Ok && b == Status::Infeasible);
}

// ---- volume centroid ---------------------------------------------------------------------------

TEST_CASE("polytope centroid: closed forms (4-cube with a corner cut; a flat pentagon, an edge, a point)") {
  // r = 4: mu in [0, 10]^4 (rows e_1..e_4), cable 4: mu1 + ... + mu4 <= 35 cuts the corner
  // (10, 10, 10, 10) off as a simplex with legs 5: volume 5^4 / 24, centroid 10 - 5 / 5 = 9.
  {
    MatX A = MatX::Zero(5, 4);
    A.topRows(4).setIdentity();
    A.row(4).setOnes();
    VecX t0 = VecX::Constant(5, 100.0), tmin(5), tmax(5);
    tmin << 100, 100, 100, 100, 0;
    tmax << 110, 110, 110, 110, 135;
    PCase c = pt_from_rows(A, t0, tmin, tmax);
    PolytopeSolver ps(5, 4);
    FeasiblePolytope P(5, 4);
    CHECK(ps.compute(c.t0, c.N, c.t_min, c.t_max, P) == Status::Ok);
    CHECK(P.count == 15 + 4);  // 16 corners - 1 + the 4 cut points on the edges
    pt_check_vertices(c, P);
    const double v = 1e4 - 625.0 / 24.0, cc = (1e4 * 5.0 - 625.0 / 24.0 * 9.0) / v;
    CHECK((P.centroid - c.R * Eigen::Vector4d(cc, cc, cc, cc)).norm() < 1e-9 * 100.0);
    CHECK(P.dimension == 4);
    CHECK_NEAR(P.volume, v * std::fabs(c.R.determinant()), 1e-9 * v * std::fabs(c.R.determinant()));
    cdpr_test::AllocationScope scope;  // the r = 4 centroid recursion allocates nothing either
    CHECK(ps.compute(c.t0, c.N, c.t_min, c.t_max, P) == Status::Ok);
    CHECK(scope.count() == 0);
  }
  // r = 3, flat: mu in [0, 10]^3, mu3 = 8 (t_min = t_max on cable 2), mu1 + mu2 + mu3 <= 25: the
  // square [0, 10]^2 less the corner triangle (legs 3, area 4.5, centroid 9): area 95.5,
  // centroid (459.5 / 95.5, same, 8). Its five vertices' mean would be (5.4, 5.4, 8).
  MatX A(4, 3);
  A << 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1;
  VecX t0 = VecX::Constant(4, 100.0), tmin(4), tmax(4);
  tmin << 100, 100, 108, 0;
  tmax << 110, 110, 108, 125;
  PCase c = pt_from_rows(A, t0, tmin, tmax);
  PolytopeSolver ps(4, 3);
  FeasiblePolytope P(4, 3);
  CHECK(ps.compute(c.t0, c.N, c.t_min, c.t_max, P) == Status::Ok);
  CHECK(P.count == 5);
  pt_check_vertices(c, P);
  CHECK(P.dimension == 2);
  const double cp = 459.5 / 95.5;
  CHECK((P.centroid - c.R * Eigen::Vector3d(cp, cp, 8.0)).norm() < 1e-9 * 100.0);
  const double area_scale = Eigen::Vector3d(c.R.col(0)).cross(Eigen::Vector3d(c.R.col(1))).norm();  // |R e1 x R e2|
  CHECK_NEAR(P.volume, 95.5 * area_scale, 1e-9 * 95.5 * area_scale);
  // An edge: mu2 = 9 too, so mu1 in [0, 8] (the cut): midpoint (4, 9, 8), length 8 |R e1|.
  c.t_min(1) = c.t_max(1) = 109.0;
  CHECK(ps.compute(c.t0, c.N, c.t_min, c.t_max, P) == Status::Ok);
  CHECK(P.count == 2 && P.dimension == 1);
  CHECK((P.centroid - c.R * Eigen::Vector3d(4.0, 9.0, 8.0)).norm() < 1e-9 * 100.0);
  CHECK_NEAR(P.volume, 8.0 * c.R.col(0).norm(), 1e-9 * 8.0);
  // A point: mu1 = 2 as well.
  c.t_min(0) = c.t_max(0) = 102.0;
  CHECK(ps.compute(c.t0, c.N, c.t_min, c.t_max, P) == Status::Ok);
  CHECK(P.count == 1 && P.dimension == 0 && P.volume == 1.0);
  CHECK((P.centroid - c.R * Eigen::Vector3d(2.0, 9.0, 8.0)).norm() < 1e-9 * 100.0);
}

namespace {

// Monte Carlo oracle of the volume centroid: uniform samples of the box that interval arithmetic
// on lam = N^T (t - t0) gives (t in the tension box), the feasible ones kept. Returns the sample
// mean and, per coordinate, its standard error (sample standard deviation / sqrt(accepted)).
int pt_monte_carlo_centroid(const PCase& c, std::mt19937& rng, int want, long max_draws, VecX& mean, VecX& sem) {
  const int m = static_cast<int>(c.t0.size()), r = static_cast<int>(c.N.cols());
  VecX blo = VecX::Zero(r), bhi = VecX::Zero(r);
  for (int j = 0; j < r; ++j)
    for (int i = 0; i < m; ++i) {
      const double x = c.N(i, j) * (c.t_min(i) - c.t0(i)), y = c.N(i, j) * (c.t_max(i) - c.t0(i));
      blo(j) += std::min(x, y);
      bhi(j) += std::max(x, y);
    }
  std::uniform_real_distribution<double> u(0.0, 1.0);
  VecX s1 = VecX::Zero(r), s2 = VecX::Zero(r), lam(r);
  int n = 0;
  for (long d = 0; d < max_draws && n < want; ++d) {
    for (int j = 0; j < r; ++j) lam(j) = blo(j) + (bhi(j) - blo(j)) * u(rng);
    if (pt_violation(c, c.t0 + c.N * lam) > 0.0) continue;
    s1 += lam;
    s2 += lam.cwiseProduct(lam);
    ++n;
  }
  mean = s1 / std::max(n, 1);
  sem = ((s2 / std::max(n, 1) - mean.cwiseProduct(mean)).cwiseMax(0.0) / std::max(n - 1, 1)).cwiseSqrt();
  return n;
}

}  // namespace

TEST_CASE("polytope centroid: the volume centroid agrees with Monte Carlo sampling (r = 3, 4)") {
  // Tolerance from the sample count: 5 standard errors per coordinate (about 1 in 1.7e6 per
  // check for a normal estimate; deterministic seed). The vertex mean is reported against the
  // same estimate, in standard errors, to show the check tells the two apart.
  std::mt19937 rng(2026);
  std::uniform_int_distribution<int> mdist(6, 9);
  int checked = 0;
  double worst_sigma = 0.0, mean_far_sigma = 0.0, worst_vm = 0.0;
  for (int trial = 0; trial < 16; ++trial) {
    const int r = 3 + trial % 2, m = mdist(rng);
    PCase c = pt_random(rng, m, r, 0.0);
    PolytopeSolver ps(m, r);
    FeasiblePolytope P(m, r);
    if (ps.compute(c.t0, c.N, c.t_min, c.t_max, P) != Status::Ok) continue;
    pt_check_vertices(c, P);
    VecX mc, sem;
    const int n = pt_monte_carlo_centroid(c, rng, 40000, 40000000L, mc, sem);
    CHECK(n >= 20000);
    if (n < 20000) continue;
    ++checked;
    VecX vmean = VecX::Zero(r);
    for (int k = 0; k < P.count; ++k) vmean += P.vertices.col(k);
    vmean /= P.count;
    double sigma = 0.0, vm_sigma = 0.0;
    for (int j = 0; j < r; ++j) {
      CHECK(std::fabs(P.centroid(j) - mc(j)) <= 5.0 * sem(j));
      sigma = std::max(sigma, std::fabs(P.centroid(j) - mc(j)) / sem(j));
      vm_sigma = std::max(vm_sigma, std::fabs(vmean(j) - mc(j)) / sem(j));
    }
    worst_sigma = std::max(worst_sigma, sigma);
    mean_far_sigma += vm_sigma;
    worst_vm = std::max(worst_vm, (c.N * (vmean - P.centroid)).cwiseAbs().maxCoeff());
  }
  std::printf("  volume centroid vs Monte Carlo: %d cases, worst %.2f standard errors; vertex mean: %.0f on "
              "average, up to %.1f N from the volume centroid (largest tension difference)\n",
              checked, worst_sigma, mean_far_sigma / std::max(checked, 1), worst_vm);
  CHECK(checked >= 12);
}

TEST_CASE("polytope centroid: r = 2 equals the polygon's area centroid (shoelace)") {
  std::mt19937 rng(41);
  std::uniform_int_distribution<int> mdist(3, 10);
  int polygons = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int m = mdist(rng);
    PCase c = pt_random(rng, m, 2, 0.0);
    PolytopeSolver ps(m, 2);
    FeasiblePolytope P(m, 2);
    PolygonSolver gs(m);
    FeasiblePolygon G(m);
    const Status st = ps.compute(c.t0, c.N, c.t_min, c.t_max, P);
    CHECK(st == gs.compute(c.t0, c.N, c.t_min, c.t_max, G));
    if (st != Status::Ok) continue;
    CHECK((P.centroid - G.barycenter).norm() <= 1e-9 * pt_scale(c));
    if (G.count >= 3) {
      ++polygons;
      CHECK(P.dimension == 2);
      CHECK_NEAR(P.volume, G.area, 1e-9 * G.area);
    }
  }
  CHECK(polygons > 150);
}

namespace {

// Barycenter tensions of ROWC + `extra` cables (r = 2 + extra) at x along the path
// (x, 0.35 m, 0.59 m, 0, 0, 0), w_e = 20 N along y; also the vertices' mean, which jumps.
struct PathPoint {
  Status status;
  VecX bary, vertex_mean;
};

PathPoint pt_path_point(const cdpr::Robot& robot, cdpr::Geometry& g, cdpr::BarycenterSolver& solver, double x) {
  cdpr::VecN pose = robot.home_pose();
  pose << x, 0.35, 0.59, 0.0, 0.0, 0.0;
  cdpr::update_geometry(robot, pose, g);
  cdpr::VecN we = cdpr::VecN::Zero(6);
  we(1) = 20.0;
  const cdpr::VecN f = -(we + g.wg);
  cdpr::TdaResult res(robot.n_cables());
  PathPoint p{solver.solve(cdpr::TdaProblem{g.W, f, robot.t_min(), robot.t_max()}, res), res.tensions, VecX()};
  const FeasiblePolytope& P = solver.polytope();
  VecX mean = VecX::Zero(P.r);
  for (int k = 0; k < P.count; ++k) mean += P.vertices.col(k);
  p.vertex_mean = solver.tension_space().t0 + solver.tension_space().N * (mean / std::max(P.count, 1));
  return p;
}

}  // namespace

TEST_CASE("polytope centroid: the barycenter is continuous along a path (9 and 10 cables, r = 3, 4)") {
  // A continuous barycenter's change over a sub-step shrinks with the sub-step; a jump (the
  // vertex mean's, when the vertex count changes) does not. On a 0.25 mm grid over 0.4 m, the
  // largest step change J is found; its step is cut into 64 sub-steps, whose largest change must
  // be below J / 8 (a smooth path gives about J / 64; 8 leaves room for curvature).
  for (int extra : {1, 2}) {
    const cdpr::Robot robot(cdpr_test::rowc_extra_cables_description(extra));
    cdpr::BarycenterSolver solver(robot.dof(), robot.n_cables());
    cdpr::Geometry g(robot);
    const double x0 = 1.2, h = 0.25e-3;
    const int steps = 1600;
    double J = 0.0, J_vm = 0.0, dist_vm = 0.0, x_worst = x0;
    PathPoint prev = pt_path_point(robot, g, solver, x0);
    int ok = prev.status == Status::Ok;
    for (int k = 1; k <= steps; ++k) {
      const double x = x0 + k * h;
      PathPoint p = pt_path_point(robot, g, solver, x);
      ok += p.status == Status::Ok;
      if (p.status == Status::Ok && prev.status == Status::Ok) {
        const double j = (p.bary - prev.bary).cwiseAbs().maxCoeff();
        if (j > J) {
          J = j;
          x_worst = x - h;
        }
        J_vm = std::max(J_vm, (p.vertex_mean - prev.vertex_mean).cwiseAbs().maxCoeff());
        dist_vm = std::max(dist_vm, (p.vertex_mean - p.bary).cwiseAbs().maxCoeff());
      }
      prev = p;
    }
    CHECK(ok == steps + 1);
    double J_sub = 0.0;
    PathPoint a = pt_path_point(robot, g, solver, x_worst);
    for (int k = 1; k <= 64; ++k) {
      PathPoint b = pt_path_point(robot, g, solver, x_worst + k * h / 64.0);
      J_sub = std::max(J_sub, (b.bary - a.bary).cwiseAbs().maxCoeff());
      a = b;
    }
    std::printf("  r = %d path: largest barycenter change %.3f N per 0.25 mm step (%.4f N over 1/64 of it); "
                "vertex mean: %.2f N per step, up to %.1f N from the volume centroid\n",
                robot.redundancy(), J, J_sub, J_vm, dist_vm);
    CHECK(J_sub <= J / 8.0);
  }
}

TEST_CASE("polytope centroid: continuous through a symmetric pose, 1e-10 at a time (9 and 10 cables)") {
  // At home under gravity alone the extra cables' robots are mirror symmetric: bounds of mirrored
  // cables coincide and vertices are degenerate; a step of 1e-10 m or rad splits them into
  // clusters 1e-6 N wide. The barycenter must move by no more than 1e-6 N per step (its slope is
  // ~100 N per m: ~1e-8 N per step); a decomposition that takes the clusters for faces jumps
  // by newtons.
  for (int extra : {1, 2}) {
    const cdpr::Robot robot(cdpr_test::rowc_extra_cables_description(extra));
    cdpr::BarycenterSolver solver(robot.dof(), robot.n_cables());
    cdpr::Geometry g(robot);
    cdpr::TdaResult res(robot.n_cables());
    double worst = 0.0;
    for (int axis = 0; axis < 6; ++axis) {
      VecX previous;
      for (int k = -20; k <= 20; ++k) {
        cdpr::VecN pose = robot.home_pose();
        pose(axis) += k * 1e-10;
        cdpr::update_geometry(robot, pose, g);
        const cdpr::VecN f = -g.wg;
        CHECK(solver.solve(cdpr::TdaProblem{g.W, f, robot.t_min(), robot.t_max()}, res) == Status::Ok);
        if (previous.size() > 0) worst = std::max(worst, (res.tensions - previous).cwiseAbs().maxCoeff());
        previous = res.tensions;
      }
    }
    std::printf("  r = %d through home: largest barycenter change %.2g N per 1e-10 step\n", robot.redundancy(), worst);
    CHECK(worst <= 1e-6);
  }
}
