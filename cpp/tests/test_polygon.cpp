// Feasible polygon (r = 2): compared with a brute-force oracle (every pair of bound lines) on
// random cases, plus hand-computed degenerate cases.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "alloc_counter.hpp"
#include "cdpr/tension/feasible/polygon.hpp"
#include "harness.hpp"

namespace {

using cdpr::FeasiblePolygon;
using cdpr::MatX;
using cdpr::PolygonShape;
using cdpr::PolygonSolver;
using cdpr::Status;
using cdpr::VecX;
using Vec2 = Eigen::Vector2d;

struct Case {
  VecX t0, t_min, t_max;
  MatX N;
  Eigen::Matrix2d R = Eigen::Matrix2d::Identity();  // lam = R mu for cases built in mu space
};

double tension_scale(const Case& c) {
  double s = std::max(c.t0.cwiseAbs().maxCoeff(), std::max(c.t_min.cwiseAbs().maxCoeff(), c.t_max.cwiseAbs().maxCoeff()));
  return s > 0 ? s : 1.0;
}

// Builds N = A R^-1 (thin QR of A), so that t0 + A mu = t0 + N (R mu): a case written with
// arbitrary rows A in mu coordinates becomes one with orthonormal N in lam = R mu.
Case from_rows(const MatX& A, const VecX& t0, const VecX& t_min, const VecX& t_max) {
  Case c;
  c.t0 = t0;
  c.t_min = t_min;
  c.t_max = t_max;
  Eigen::HouseholderQR<MatX> qr(A);
  c.R = qr.matrixQR().topRows(2).triangularView<Eigen::Upper>();
  c.N = A * c.R.inverse();
  return c;
}

double max_violation(const Case& c, const VecX& t) {
  double v = 0.0;
  for (int i = 0; i < t.size(); ++i) v = std::max(v, std::max(c.t_min(i) - t(i), t(i) - c.t_max(i)));
  return v;
}

// ---- brute-force oracle: every pair of bound lines ------------------------------------------
struct Oracle {
  std::vector<Vec2> v;  // sorted by angle around their mean
  double area = 0.0;
  Vec2 centroid = Vec2::Zero();
};

Oracle oracle_polygon(const Case& c, double tol_rel = 1e-9) {
  const int m = static_cast<int>(c.t0.size());
  const double tol = tol_rel * tension_scale(c);
  std::vector<Vec2> pts;
  for (int p = 0; p < 2 * m; ++p) {
    for (int q = p + 1; q < 2 * m; ++q) {
      const int i = p / 2, j = q / 2;
      const double ri = (p % 2 ? c.t_max(i) : c.t_min(i)) - c.t0(i);
      const double rj = (q % 2 ? c.t_max(j) : c.t_min(j)) - c.t0(j);
      const double det = c.N(i, 0) * c.N(j, 1) - c.N(i, 1) * c.N(j, 0);
      if (std::fabs(det) < 1e-12) continue;
      const Vec2 lam((ri * c.N(j, 1) - rj * c.N(i, 1)) / det, (c.N(i, 0) * rj - c.N(j, 0) * ri) / det);
      const VecX t = c.t0 + c.N * lam;
      if (max_violation(c, t) > tol) continue;
      bool dup = false;
      for (const Vec2& o : pts) dup = dup || (o - lam).norm() < 1e-7 * tension_scale(c);
      if (!dup) pts.push_back(lam);
    }
  }
  Oracle o;
  if (pts.empty()) return o;
  Vec2 mean = Vec2::Zero();
  for (const Vec2& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  std::sort(pts.begin(), pts.end(), [&](const Vec2& a, const Vec2& b) {
    return std::atan2(a.y() - mean.y(), a.x() - mean.x()) < std::atan2(b.y() - mean.y(), b.x() - mean.x());
  });
  o.v = pts;
  if (pts.size() == 1) {
    o.centroid = pts[0];
  } else if (pts.size() == 2) {
    o.centroid = 0.5 * (pts[0] + pts[1]);
  } else {
    // Triangle fan around the mean: area and area-weighted triangle centroids.
    Vec2 s = Vec2::Zero();
    for (size_t k = 0; k < pts.size(); ++k) {
      const Vec2 p0 = pts[k], p1 = pts[(k + 1) % pts.size()];
      const Vec2 a = p0 - mean, b = p1 - mean;
      const double tri = 0.5 * (a.x() * b.y() - a.y() * b.x());
      o.area += tri;
      s += tri * (mean + p0 + p1) / 3.0;
    }
    o.centroid = s / o.area;
  }
  return o;
}

// Minimax violation by brute force: the LP min v s.t. a_c lam - v <= b_c has an optimal vertex
// where three constraints are active; try every triple.
double oracle_minimax(const Case& c) {
  const int m = static_cast<int>(c.t0.size());
  // Row k of the LP: max: N_i lam - v <= t_max - t0; min: -N_i lam - v <= t0 - t_min. (Built by
  // value: GCC 12 at -O3 miscompiles filling a Vector3d through a reference in a lambda.)
  Eigen::MatrixXd A(2 * m, 3);
  VecX b(2 * m);
  for (int k = 0; k < 2 * m; ++k) {
    const int i = k / 2;
    const double sign = k % 2 ? 1.0 : -1.0;
    A(k, 0) = sign * c.N(i, 0);
    A(k, 1) = sign * c.N(i, 1);
    A(k, 2) = -1.0;
    b(k) = k % 2 ? c.t_max(i) - c.t0(i) : c.t0(i) - c.t_min(i);
  }
  double best = 1e300;
  for (int p = 0; p < 2 * m; ++p)
    for (int q = p + 1; q < 2 * m; ++q)
      for (int s = q + 1; s < 2 * m; ++s) {
        Eigen::Matrix3d M;
        M << A(p, 0), A(p, 1), A(p, 2), A(q, 0), A(q, 1), A(q, 2), A(s, 0), A(s, 1), A(s, 2);
        const Eigen::Vector3d rhs(b(p), b(q), b(s));
        if (std::fabs(M.determinant()) < 1e-10) continue;
        const Eigen::Vector3d x = M.partialPivLu().solve(rhs);
        const VecX t = c.t0 + c.N * Vec2(x(0), x(1));
        best = std::min(best, max_violation(c, t));
      }
  return best;
}

// ---- checks shared by the random and hand-made cases -----------------------------------------
// Structural checks of an Ok result: tensions inside the limits, tagged cables at their tagged
// bounds, counter-clockwise order, the documented start vertex.
// tol_rel: 2e-13 is 1e-9 N for tensions of 5000 N; near-degenerate inputs whose vertices are
// merged within the solver's tolerance (1e-9 * scale) are checked against that tolerance instead.
void check_structure(const Case& c, const FeasiblePolygon& P, double tol_rel = 2e-13) {
  const double scale = tension_scale(c);
  const double tol_t = tol_rel * scale;
  for (int k = 0; k < P.count; ++k) {
    const VecX t = c.t0 + c.N * P.vertices.col(k);
    CHECK(max_violation(c, t) <= tol_t);
    CHECK(max_violation(c, P.tensions.col(k)) == 0.0);
    CHECK((P.tensions.col(k) - t).cwiseAbs().maxCoeff() <= 1e-9 * scale);
    for (int e = 0; e < 2; ++e) {
      const int i = P.cables(e, k);
      CHECK(i >= 0 && i < c.t0.size());
      if (i < 0 || i >= c.t0.size()) continue;
      const double bound = P.bounds(e, k) == 1 ? c.t_max(i) : c.t_min(i);
      CHECK_NEAR(t(i), bound, tol_t);
    }
  }
  if (P.count >= 3) {
    for (int k = 0; k < P.count; ++k) {
      const Vec2 a = P.vertices.col((k + 1) % P.count) - P.vertices.col(k);
      const Vec2 b = P.vertices.col((k + 2) % P.count) - P.vertices.col((k + 1) % P.count);
      CHECK(a.x() * b.y() - a.y() * b.x() > 0.0);  // strictly convex, counter-clockwise
    }
    // Polygon tags are its edges: vertex k's outgoing constraint is vertex k+1's incoming one.
    for (int k = 0; k < P.count; ++k) {
      const int n = (k + 1) % P.count;
      CHECK(P.cables(1, k) == P.cables(0, n) && P.bounds(1, k) == P.bounds(0, n));
    }
  }
  for (int k = 1; k < P.count; ++k) {
    const double dy = P.vertices(1, k) - P.vertices(1, 0);
    CHECK(dy > -1e-9 * scale);
    if (std::fabs(dy) <= 1e-9 * scale) CHECK(P.vertices(0, k) >= P.vertices(0, 0));
  }
  CHECK(max_violation(c, P.barycenter_tensions) == 0.0);
}

// Compares with the oracle: same vertex set, area and barycenter to 1e-9 relative.
void check_against_oracle(const Case& c, Status st, const FeasiblePolygon& P) {
  const Oracle o = oracle_polygon(c);
  const double scale = tension_scale(c);
  if (o.v.empty()) {
    CHECK(st == Status::Infeasible);
    CHECK(P.shape == PolygonShape::Empty && P.count == 0 && P.is_empty());
    return;
  }
  CHECK(st == Status::Ok);
  if (st != Status::Ok) return;
  CHECK(P.count == static_cast<int>(o.v.size()));
  double diam = 0.0;
  for (const Vec2& a : o.v)
    for (const Vec2& b : o.v) diam = std::max(diam, (a - b).norm());
  for (int k = 0; k < P.count; ++k) {
    double best = 1e300;
    for (const Vec2& v : o.v) best = std::min(best, (v - P.vertices.col(k)).norm());
    CHECK(best <= 1e-9 * scale);
  }
  CHECK_NEAR(P.area, o.area, 1e-9 * std::max(o.area, diam * diam) + 1e-300);
  CHECK_NEAR(P.barycenter.x(), o.centroid.x(), 1e-9 * scale);
  CHECK_NEAR(P.barycenter.y(), o.centroid.y(), 1e-9 * scale);
  CHECK(P.shape == (P.count == 1 ? PolygonShape::Point : P.count == 2 ? PolygonShape::Segment : PolygonShape::Polygon));
  check_structure(c, P);
}

// Random case: N from the QR of a random matrix; a plane through a random point of the tension
// box, pushed away from it by `offset` (0: feasible); optional non-minimum-norm t0; scale factor;
// fix_cable >= 0 gets t_min = t_max (the set is then a segment, a point or empty).
Case random_case(std::mt19937& rng, int m, double offset, double scale, int fix_cable = -1) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Case c;
  MatX A(m, 2);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < 2; ++j) A(i, j) = g(rng);
  Eigen::HouseholderQR<MatX> qr(A);
  c.N = qr.householderQ() * MatX::Identity(m, 2);
  c.t_min.resize(m);
  c.t_max.resize(m);
  VecX tc(m), perp(m);
  for (int i = 0; i < m; ++i) {
    c.t_min(i) = 10.0 + 190.0 * u(rng);
    c.t_max(i) = c.t_min(i) + 50.0 + 4750.0 * u(rng) * u(rng);
    tc(i) = c.t_min(i) + (c.t_max(i) - c.t_min(i)) * u(rng);
    perp(i) = g(rng);
  }
  if (fix_cable >= 0) c.t_min(fix_cable) = c.t_max(fix_cable) = tc(fix_cable);
  perp -= c.N * (c.N.transpose() * perp);
  perp.normalize();
  c.t0 = tc - c.N * (c.N.transpose() * tc) + offset * perp;
  if (u(rng) < 0.5) c.t0 += c.N * Vec2(300.0 * g(rng), 300.0 * g(rng));
  c.t0 *= scale;
  c.t_min *= scale;
  c.t_max *= scale;
  return c;
}

}  // namespace

TEST_CASE("polygon: random cases match the pair-enumeration oracle") {
  std::mt19937 rng(20240611);
  std::uniform_int_distribution<int> mdist(3, 12);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double scales[] = {1.0, 1.0, 1e-3, 1e3};
  int feasible = 0, infeasible = 0, segments = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const int m = mdist(rng);
    const double offset = u(rng) < 0.4 ? 0.0 : 1500.0 * u(rng) * u(rng);
    const int fix = trial % 8 == 5 ? trial % m : -1;
    Case c = random_case(rng, m, offset, scales[trial % 4], fix);
    PolygonSolver solver(m);
    FeasiblePolygon P(m);
    const Status st = solver.compute(c.t0, c.N, c.t_min, c.t_max, P);
    check_against_oracle(c, st, P);
    (st == Status::Ok ? feasible : infeasible)++;
    if (fix >= 0 && st == Status::Ok) {
      CHECK(P.count <= 2);
      ++segments;
    }
  }
  CHECK(segments > 20);
  CHECK(feasible > 150);
  CHECK(infeasible > 100);
}

TEST_CASE("polygon: a drifting case reuses the last structure, bit-identical to a fresh solver") {
  // A control loop's sequence: t0 drifts, N turns slowly, now and then a jump to a new case. The
  // solver that keeps its last structure must give exactly what a fresh solver gives.
  std::mt19937 rng(77);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int reused = 0, steps = 0;
  for (int m : {4, 8, 12, -8}) {  // -8: eight cables with a zero tolerance
    const double tolerance = m < 0 ? 0.0 : 1e-9;
    m = std::abs(m);
    PolygonSolver kept(m);
    kept.tolerance = tolerance;
    FeasiblePolygon P(m), Q(m);
    Case c = random_case(rng, m, 0.0, 1.0);
    for (int step = 0; step < 300; ++step, ++steps) {
      if (step % 60 == 59) {
        c = random_case(rng, m, u(rng) < 0.5 ? 0.0 : 500.0 * u(rng), 1.0);
      } else {
        for (int i = 0; i < m; ++i) c.t0(i) += 0.5 * g(rng);
        const double a = 0.002 * g(rng);  // N -> N [[cos, -sin], [sin, cos]]: still orthonormal
        const Eigen::Matrix2d turn = (Eigen::Matrix2d() << std::cos(a), -std::sin(a), std::sin(a), std::cos(a)).finished();
        c.N = c.N * turn;
      }
      const Status st = kept.compute(c.t0, c.N, c.t_min, c.t_max, P);
      reused += kept.reused_structure();
      PolygonSolver fresh(m);
      fresh.tolerance = tolerance;
      CHECK(fresh.compute(c.t0, c.N, c.t_min, c.t_max, Q) == st);
      CHECK(!fresh.reused_structure());
      CHECK(P.count == Q.count);
      if (P.count != Q.count) continue;
      const int k = P.count;
      CHECK((P.vertices.leftCols(k).array() == Q.vertices.leftCols(k).array()).all());
      CHECK((P.cables.leftCols(k).array() == Q.cables.leftCols(k).array()).all());
      CHECK((P.bounds.leftCols(k).array() == Q.bounds.leftCols(k).array()).all());
      CHECK((P.tensions.leftCols(k).array() == Q.tensions.leftCols(k).array()).all());
      CHECK(P.barycenter == Q.barycenter);
      CHECK(P.area == Q.area);
      if (step % 10 == 0) check_against_oracle(c, st, P);
    }
  }
  std::printf("    last structure reused in %d of %d steps\n", reused, steps);
  CHECK(reused > steps / 2);
  CHECK(reused < steps);
}

TEST_CASE("polygon: many bound lines through a few common points (degenerate vertices)") {
  // Every bound line passes through one of three points p_0, p_1, p_2 (exactly, or moved by
  // ~1e-12 relative): vertices where 3+ lines meet, lines coincident at their ends.
  std::mt19937 rng(2718);
  std::uniform_int_distribution<int> mdist(4, 12), pick(0, 2);
  std::normal_distribution<double> g(0.0, 1.0);
  int polygons = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int m = mdist(rng);
    Case c = random_case(rng, m, 0.0, 1.0);
    Vec2 p[3];
    for (Vec2& q : p) q = Vec2(200.0 * g(rng), 200.0 * g(rng));
    const bool perturb = trial % 2 == 1;
    for (int i = 0; i < m; ++i) {
      const int a = pick(rng), b = (a + 1 + pick(rng) % 2) % 3;
      double x = c.t0(i) + c.N.row(i).dot(p[a]), y = c.t0(i) + c.N.row(i).dot(p[b]);
      if (perturb) {
        x *= 1.0 + 1e-12 * g(rng);
        y *= 1.0 + 1e-12 * g(rng);
      }
      c.t_min(i) = std::min(x, y);
      c.t_max(i) = std::max(x, y);
    }
    PolygonSolver solver(m);
    FeasiblePolygon P(m);
    const Status st = solver.compute(c.t0, c.N, c.t_min, c.t_max, P);
    CHECK(st == Status::Ok || st == Status::Infeasible);
    if (!perturb) {
      check_against_oracle(c, st, P);
    } else if (st == Status::Ok) {
      // Within-tolerance degeneracy: the oracle's vertex count may differ by merged near-duplicates,
      // the set may not: compare area and barycenter, and the structure.
      const Oracle o = oracle_polygon(c, 1e-8);
      CHECK(!o.v.empty());
      double diam = 0.0;
      for (const Vec2& u : o.v)
        for (const Vec2& w : o.v) diam = std::max(diam, (u - w).norm());
      CHECK_NEAR(P.area, o.area, 1e-8 * std::max(diam * diam, 1.0));
      CHECK((P.barycenter - o.centroid).norm() <= 1e-7 * tension_scale(c));
      check_structure(c, P, 3e-9);
    }
    if (st == Status::Ok && P.count >= 3) ++polygons;
  }
  CHECK(polygons > 50);
}

TEST_CASE("polygon: infeasible cases return the minimax-violation tensions") {
  std::mt19937 rng(77);
  std::uniform_int_distribution<int> mdist(3, 10);
  int checked = 0;
  for (int trial = 0; trial < 300 && checked < 80; ++trial) {
    const int m = mdist(rng);
    Case c = random_case(rng, m, 3000.0, 1.0);
    PolygonSolver solver(m);
    FeasiblePolygon P(m);
    if (solver.compute(c.t0, c.N, c.t_min, c.t_max, P) != Status::Infeasible) continue;
    ++checked;
    const double best = oracle_minimax(c);
    CHECK(best > 0.0);
    const VecX t = c.t0 + c.N * P.barycenter;
    CHECK((t - P.barycenter_tensions).cwiseAbs().maxCoeff() <= 1e-9 * tension_scale(c));
    CHECK_NEAR(max_violation(c, P.barycenter_tensions), best, 1e-9 * tension_scale(c));
    CHECK(P.count == 0 && P.shape == PolygonShape::Empty);
  }
  CHECK(checked >= 50);
}

TEST_CASE("polygon: rectangle with zero rows, area and centroid by hand") {
  // Cables 0 and 1 see lam directly (after a rotation by 30 degrees), cables 2 and 3 have N_i = 0.
  const double a = M_PI / 6.0;
  MatX A = MatX::Zero(4, 2);
  A << std::cos(a), -std::sin(a), std::sin(a), std::cos(a), 0, 0, 0, 0;
  VecX t0(4), tmin(4), tmax(4);
  t0 << 100, 100, 50, 50;
  tmin << 10, 20, 10, 10;
  tmax << 110, 150, 100, 100;
  Case c;
  c.t0 = t0;
  c.t_min = tmin;
  c.t_max = tmax;
  c.N = A;  // already orthonormal: mu = R_30 lam lies in [-90, 10] x [-80, 50]
  PolygonSolver solver(4);
  FeasiblePolygon P(4);
  CHECK(solver.compute(c.t0, c.N, c.t_min, c.t_max, P) == Status::Ok);
  CHECK(P.shape == PolygonShape::Polygon && P.count == 4);
  CHECK_NEAR(P.area, 100.0 * 130.0, 1e-9);
  const Eigen::Matrix2d Rot = A.topRows(2);
  const Vec2 c_expected = Rot.transpose() * Vec2(-40.0, -15.0);
  CHECK_NEAR(P.barycenter.x(), c_expected.x(), 1e-10);
  CHECK_NEAR(P.barycenter.y(), c_expected.y(), 1e-10);
  const Vec2 corners[4] = {Vec2(-90, -80), Vec2(10, -80), Vec2(10, 50), Vec2(-90, 50)};
  for (const Vec2& mu : corners) {
    const Vec2 lam = Rot.transpose() * mu;
    double best = 1e300;
    for (int k = 0; k < P.count; ++k) best = std::min(best, (P.vertices.col(k) - lam).norm());
    CHECK(best < 1e-10);
  }
  check_structure(c, P);
  // Start vertex: lowest lam_2 is the rotated corner mu = (10, -80).
  const Vec2 first = Rot.transpose() * Vec2(10, -80);
  CHECK((P.vertices.col(0) - first).norm() < 1e-10);
  // Unrotated: vertex 0 = (-90, -80) is where cable 0's min edge (left, incoming) meets cable
  // 1's min edge (bottom, outgoing).
  c.N << 1, 0, 0, 1, 0, 0, 0, 0;
  CHECK(solver.compute(c.t0, c.N, c.t_min, c.t_max, P) == Status::Ok);
  CHECK((P.vertices.col(0) - Vec2(-90, -80)).norm() < 1e-12);
  CHECK(P.cables(0, 0) == 0 && P.bounds(0, 0) == 0 && P.cables(1, 0) == 1 && P.bounds(1, 0) == 0);
  CHECK((P.vertices.col(1) - Vec2(10, -80)).norm() < 1e-12);
  CHECK(P.cables(0, 1) == 1 && P.bounds(0, 1) == 0 && P.cables(1, 1) == 0 && P.bounds(1, 1) == 1);
  // Zero row, still feasible at its bound exactly (t0 = t_min): unchanged.
  c.t_min(2) = 50.0;
  CHECK(solver.compute(c.t0, c.N, c.t_min, c.t_max, P) == Status::Ok);
  CHECK_NEAR(P.area, 13000.0, 1e-9);
  // Zero row out of its limits: empty; every lam violates by 5 N, the least-violating set is the
  // rectangle grown by 5, centroid unchanged.
  c.t_min(2) = 55.0;
  CHECK(solver.compute(c.t0, c.N, c.t_min, c.t_max, P) == Status::Infeasible);
  CHECK(P.shape == PolygonShape::Empty && P.count == 0);
  CHECK_NEAR(max_violation(c, P.barycenter_tensions), 5.0, 1e-9 * 150.0);
  CHECK_NEAR(P.barycenter.x(), -40.0, 1e-6);
  CHECK_NEAR(P.barycenter.y(), -15.0, 1e-6);
}

TEST_CASE("polygon: equal limits on one cable give a segment, on two a point") {
  MatX A(3, 2);
  A << 1, 0, 0, 1, 0, 0;
  VecX t0(3), tmin(3), tmax(3);
  t0 << 100, 100, 50;
  tmin << 60, 20, 10;
  tmax << 60, 150, 100;
  Case c{t0, tmin, tmax, A};
  PolygonSolver solver(3);
  FeasiblePolygon P(3);
  CHECK(solver.compute(c.t0, c.N, c.t_min, c.t_max, P) == Status::Ok);
  CHECK(P.shape == PolygonShape::Segment && P.count == 2);
  CHECK((P.vertices.col(0) - Vec2(-40, -80)).norm() < 1e-12);
  CHECK((P.vertices.col(1) - Vec2(-40, 50)).norm() < 1e-12);
  CHECK(P.area == 0.0);
  CHECK((P.barycenter - Vec2(-40, -15)).norm() < 1e-12);
  check_structure(c, P);
  // Each end is tagged with cable 0 (the segment's line) and cable 1 at the end's bound.
  CHECK((P.cables(0, 0) == 1 && P.bounds(0, 0) == 0 && P.cables(1, 0) == 0) ||
        (P.cables(1, 0) == 1 && P.bounds(1, 0) == 0 && P.cables(0, 0) == 0));
  CHECK((P.cables(0, 1) == 1 && P.bounds(0, 1) == 1 && P.cables(1, 1) == 0) ||
        (P.cables(1, 1) == 1 && P.bounds(1, 1) == 1 && P.cables(0, 1) == 0));
  // Both cables fixed: a single point.
  c.t_min(1) = c.t_max(1) = 130.0;
  CHECK(solver.compute(c.t0, c.N, c.t_min, c.t_max, P) == Status::Ok);
  CHECK(P.shape == PolygonShape::Point && P.count == 1);
  CHECK((P.vertices.col(0) - Vec2(-40, 30)).norm() < 1e-12);
  CHECK((P.barycenter - Vec2(-40, 30)).norm() < 1e-12);
  check_structure(c, P);
  CHECK(P.cables(0, 0) != P.cables(1, 0));
}

TEST_CASE("polygon: parallel bound lines (strip, touching, disjoint)") {
  // Cables 0 and 2 have parallel rows (1, 0) and (1, 0) (in mu); cable 1 bounds mu_2.
  MatX A(4, 2);
  A << 1, 0, 0, 1, 1, 0, 1, 1;
  VecX t0 = VecX::Constant(4, 100.0), tmin(4), tmax(4);
  tmin << 50, 80, 70, 0;       // mu1 >= -50, mu2 >= -20, mu1 >= -30
  tmax << 130, 140, 150, 400;  // mu1 <= 30, mu2 <= 40, mu1 <= 50; cable 3 inactive
  Case c = from_rows(A, t0, tmin, tmax);
  PolygonSolver solver(4);
  FeasiblePolygon P(4);
  CHECK(solver.compute(c.t0, c.N, c.t_min, c.t_max, P) == Status::Ok);
  // mu in [-30, 30] x [-20, 40]: area 3600, centroid (0, 10) in mu.
  CHECK(P.count == 4);
  CHECK_NEAR(P.area, 3600.0 * std::fabs(c.R.determinant()), 1e-8);
  const Vec2 cen = c.R * Vec2(0, 10);
  CHECK((P.barycenter - cen).norm() < 1e-9);
  check_against_oracle(c, Status::Ok, P);
  // Opposite parallel bounds of different cables touching: cable 0 max mu1 <= 30 and cable 2
  // min mu1 >= 30: the segment mu1 = 30, mu2 in [-20, 40].
  c.t_min(2) = 130.0;
  CHECK(solver.compute(c.t0, c.N, c.t_min, c.t_max, P) == Status::Ok);
  CHECK(P.shape == PolygonShape::Segment && P.count == 2);
  const Vec2 e0 = c.R * Vec2(30, -20), e1 = c.R * Vec2(30, 40);
  CHECK(std::min((P.vertices.col(0) - e0).norm(), (P.vertices.col(0) - e1).norm()) < 1e-9);
  CHECK(std::min((P.vertices.col(1) - e0).norm(), (P.vertices.col(1) - e1).norm()) < 1e-9);
  CHECK((P.barycenter - c.R * Vec2(30, 10)).norm() < 1e-9);
  check_structure(c, P);
  // Disjoint parallel strips: empty, least violation 0.5 N by symmetry.
  c.t_min(2) = 131.0;
  CHECK(solver.compute(c.t0, c.N, c.t_min, c.t_max, P) == Status::Infeasible);
  CHECK_NEAR(max_violation(c, P.barycenter_tensions), 0.5, 1e-9 * 150.0);
}

TEST_CASE("polygon: several lines through one vertex, any clipping order") {
  // Square [0, 100]^2 in mu; cable 2's max line mu1 + mu2 = 200 passes through (100, 100), cable
  // 3's min line mu1 - mu2 = -100 through (0, 100); cable 4 has a zero row and is satisfied.
  MatX A0(5, 2);
  A0 << 1, 0, 0, 1, 1, 1, 1, -1, 0, 0;
  VecX t00 = VecX::Constant(5, 100.0), tmin0(5), tmax0(5);
  tmin0 << 100, 100, 0, 0, 50;
  tmax0 << 200, 200, 300, 300, 150;
  std::vector<int> perm = {0, 1, 2, 3, 4};
  int runs = 0;
  std::vector<Vec2> first_run;
  do {
    MatX A(5, 2);
    VecX t0(5), tmin(5), tmax(5);
    for (int i = 0; i < 5; ++i) {
      A.row(i) = A0.row(perm[i]);
      t0(i) = t00(perm[i]);
      tmin(i) = tmin0(perm[i]);
      tmax(i) = tmax0(perm[i]);
    }
    Case c = from_rows(A, t0, tmin, tmax);
    PolygonSolver solver(5);
    FeasiblePolygon P(5);
    CHECK(solver.compute(c.t0, c.N, c.t_min, c.t_max, P) == Status::Ok);
    CHECK(P.shape == PolygonShape::Polygon && P.count == 4);
    CHECK_NEAR(P.area, 1e4 * std::fabs(c.R.determinant()), 1e-7);
    CHECK((P.barycenter - c.R * Vec2(50, 50)).norm() < 1e-9);
    check_structure(c, P);
    check_against_oracle(c, Status::Ok, P);
    // The tags at the corner (100, 100) are the two edges: the max bounds of the mu1 and mu2 cables.
    const Vec2 corner = c.R * Vec2(100, 100);
    for (int k = 0; k < P.count; ++k) {
      if ((P.vertices.col(k) - corner).norm() > 1e-9) continue;
      for (int e = 0; e < 2; ++e) {
        const int orig = perm[P.cables(e, k)];
        CHECK(orig == 0 || orig == 1);
        CHECK(P.bounds(e, k) == 1);
      }
    }
    ++runs;
  } while (std::next_permutation(perm.begin(), perm.end()));
  CHECK(runs == 120);
}

TEST_CASE("polygon: three lines through one point, a single point and a tiny triangle") {
  // Rows of N are three directions 120 degrees apart summing to zero: N_i lam <= 0 for all i
  // forces lam = 0.
  MatX N(3, 2);
  N << 1 / std::sqrt(2.0), 1 / std::sqrt(6.0), -1 / std::sqrt(2.0), 1 / std::sqrt(6.0), 0, -2 / std::sqrt(6.0);
  VecX t0 = VecX::Constant(3, 100.0), tmin = VecX::Constant(3, 10.0), tmax = VecX::Constant(3, 100.0);
  Case c{t0, tmin, tmax, N};
  PolygonSolver solver(3);
  FeasiblePolygon P(3);
  CHECK(solver.compute(c.t0, c.N, c.t_min, c.t_max, P) == Status::Ok);
  CHECK(P.shape == PolygonShape::Point && P.count == 1);
  CHECK(P.vertices.col(0).norm() < 1e-12);
  check_structure(c, P);
  // Raise every t_max by d: an equilateral triangle with inradius d (distance from 0 to each
  // line, |N_i| = sqrt(2/3)), area 3 sqrt(3) rho^2 with rho = d / |N_i|, centroid 0.
  for (double d : {1e-3, 1.0, 40.0}) {  // d < 45 keeps t_min = 10 inactive (corners at -2d)
    c.t_max = VecX::Constant(3, 100.0 + d);
    CHECK(solver.compute(c.t0, c.N, c.t_min, c.t_max, P) == Status::Ok);
    CHECK(P.shape == PolygonShape::Polygon && P.count == 3);
    const double rho = d / std::sqrt(2.0 / 3.0);
    CHECK_NEAR(P.area, 3.0 * std::sqrt(3.0) * rho * rho, 1e-9 * rho * rho);
    CHECK(P.barycenter.norm() < 1e-9 * 100.0);
    check_structure(c, P);
  }
  // Lower them: empty, least violation d' by symmetry at lam = 0 (sum of N_i lam is 0).
  c.t_max = VecX::Constant(3, 99.0);
  CHECK(solver.compute(c.t0, c.N, c.t_min, c.t_max, P) == Status::Infeasible);
  CHECK_NEAR(max_violation(c, P.barycenter_tensions), 1.0, 1e-9 * 100.0);
}

TEST_CASE("polygon: known triangle through a general orthonormal basis") {
  MatX A(4, 2);
  A << 1, 0, 0, 1, 1, 1, 0.3, -0.2;
  VecX t0(4), tmin(4), tmax(4);
  t0 << 500, 400, 1000, 800;
  tmin << 500, 400, 0, 0;        // mu1 >= 0, mu2 >= 0
  tmax << 4000, 4000, 1030, 5000;  // mu1 + mu2 <= 30
  Case c = from_rows(A, t0, tmin, tmax);
  PolygonSolver solver(4);
  FeasiblePolygon P(4);
  CHECK(solver.compute(c.t0, c.N, c.t_min, c.t_max, P) == Status::Ok);
  CHECK(P.count == 3);
  CHECK_NEAR(P.area, 450.0 * std::fabs(c.R.determinant()), 1e-9 * 450.0);
  CHECK((P.barycenter - c.R * Vec2(10, 10)).norm() < 1e-9 * 1000);
  check_structure(c, P);
}

TEST_CASE("polygon: a sharp corner cut just beyond the tolerance, merged or kept, at several scales") {
  // Wedge of half-angle atan(0.05) with apex A = (X + L, Y), base x >= X, cut x <= X + L - h.
  // The cut is beyond the "on the line" tolerance (violation h / sqrt(c) > tol at A) but
  // creates two vertices w = 0.1 h apart: the cleanup must merge them when w < tol (a triangle)
  // and keep both when w > tol (a quadrilateral). Large offsets exercise the cleanup's quick
  // rejection test, whose rounding margin grows with the coordinates. Lines u_i . lam <= o_i
  // (unit u_i) become orthonormal N by two balancing rows B (B^T B = c I - sum u_i u_i^T) and
  // the factor 1 / sqrt(c): N_i lam <= o_i / sqrt(c).
  for (double L : {1.0, 1e3, 1e6}) {
    for (double X : {0.0, 10.0 * L, 1e4 * L}) {
      for (double rel : {3.0, 30.0}) {
        const double Y = -0.5 * X;
        const Vec2 A(X + L, Y);
        Eigen::Matrix<double, 4, 2> U;
        const Vec2 up = Vec2(0.05, 1.0).normalized(), dn = Vec2(0.05, -1.0).normalized();
        U << -1.0, 0.0, up.x(), up.y(), dn.x(), dn.y(), 1.0, 0.0;
        const Eigen::Matrix2d G = U.transpose() * U;
        const double cc = G.selfadjointView<Eigen::Upper>().eigenvalues().maxCoeff() + 1.0;
        const Eigen::Matrix2d B = Eigen::LLT<Eigen::Matrix2d>(cc * Eigen::Matrix2d::Identity() - G).matrixU();
        const double sc = std::sqrt(cc);
        MatX N(6, 2);
        N.topRows(4) = U / sc;
        N.bottomRows(2) = B / sc;
        const double loose = 4.0 * (std::fabs(X) + std::fabs(Y) + L) / sc;
        VecX t0 = VecX::Zero(6), tmin = VecX::Constant(6, -loose), tmax = VecX::Constant(6, loose);
        PolygonSolver solver(6);
        FeasiblePolygon P(6);
        const double tol = solver.tolerance * loose;  // loose is the largest |limit|, t0 = 0
        const double h = rel * sc * tol;
        tmax(0) = -X / sc;
        tmax(1) = up.dot(A) / sc;
        tmax(2) = dn.dot(A) / sc;
        tmax(3) = (X + L - h) / sc;
        Case c{t0, tmin, tmax, N};
        CHECK(solver.compute(t0, N, tmin, tmax, P) == Status::Ok);
        CHECK(P.shape == PolygonShape::Polygon);
        const double w = 0.1 * h;
        CHECK((w < tol) == (rel < 10.0));  // the case is the one intended
        CHECK(P.count == (w < tol ? 3 : 4));
        // Triangle of base 0.1 L and height L, minus the cut tip 0.1 h x h / 2 (to the merge).
        CHECK_NEAR(P.area, 0.05 * L * L - 0.05 * h * h, 1e-12 * L * L + 2.0 * w * L);
        CHECK_NEAR(P.barycenter.x(), X + L / 3.0, 1e-12 * (std::fabs(X) + L) + 2.0 * h);
        CHECK_NEAR(P.barycenter.y(), Y, 1e-12 * (std::fabs(X) + L) + 2.0 * h);
        check_structure(c, P, 4.0 * solver.tolerance);
        if (w > tol) {  // the quadrilateral has an edge on the cut (cable 3, max)
          bool cut_tagged = false;
          for (int k = 0; k < P.count; ++k)
            for (int e = 0; e < 2; ++e) cut_tagged = cut_tagged || (P.cables(e, k) == 3 && P.bounds(e, k) == 1);
          CHECK(cut_tagged);
        }
      }
    }
  }
}

TEST_CASE("polygon: invalid input") {
  MatX N(3, 2);
  N << 1 / std::sqrt(2.0), 1 / std::sqrt(6.0), -1 / std::sqrt(2.0), 1 / std::sqrt(6.0), 0, -2 / std::sqrt(6.0);
  VecX t0 = VecX::Constant(3, 100.0), tmin = VecX::Constant(3, 10.0), tmax = VecX::Constant(3, 200.0);
  PolygonSolver solver(3);
  FeasiblePolygon P(3);
  CHECK(solver.compute(t0, N, tmin, tmax, P) == Status::Ok);
  FeasiblePolygon wrong(4);
  CHECK(solver.compute(t0, N, tmin, tmax, wrong) == Status::InvalidInput);
  CHECK(solver.compute(VecX::Constant(4, 1.0), N, tmin, tmax, P) == Status::InvalidInput);
  VecX bad = tmin;
  bad(1) = std::nan("");
  CHECK(solver.compute(t0, N, bad, tmax, P) == Status::InvalidInput);
  bad(1) = 300.0;  // t_min > t_max
  CHECK(solver.compute(t0, N, bad, tmax, P) == Status::InvalidInput);
  MatX N2 = 2.0 * N;  // not orthonormal
  CHECK(solver.compute(t0, N2, tmin, tmax, P) == Status::InvalidInput);
  MatX N3(3, 3);
  N3.setZero();
  CHECK(solver.compute(t0, N3, tmin, tmax, P) == Status::InvalidInput);
  solver.tolerance = -1.0;
  CHECK(solver.compute(t0, N, tmin, tmax, P) == Status::InvalidInput);
  CHECK(P.count == 0 && P.shape == PolygonShape::Empty);
}

TEST_CASE("polygon: compute allocates nothing after construction") {
  std::mt19937 rng(5);
  const int m = 8;
  PolygonSolver solver(m);
  FeasiblePolygon P(m);
  Case feas = random_case(rng, m, 0.0, 1.0);
  Case infeas = random_case(rng, m, 1e5, 1.0);
  Case seg = feas;
  seg.t_max(2) = seg.t_min(2) = 0.5 * (seg.t_min(2) + seg.t_max(2));
  CHECK(solver.compute(feas.t0, feas.N, feas.t_min, feas.t_max, P) == Status::Ok);
  Status s1, s2, s3;
  {
    cdpr_test::AllocationScope scope;
    s1 = solver.compute(feas.t0, feas.N, feas.t_min, feas.t_max, P);
    s2 = solver.compute(infeas.t0, infeas.N, infeas.t_min, infeas.t_max, P);
    s3 = solver.compute(seg.t0, seg.N, seg.t_min, seg.t_max, P);
    CHECK(scope.count() == 0);
  }
  CHECK(s1 == Status::Ok);
  CHECK(s2 == Status::Infeasible);
  CHECK(s3 == Status::Ok || s3 == Status::Infeasible);
}
