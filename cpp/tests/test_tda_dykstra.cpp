// Dykstra TDA against a brute-force oracle of the Euclidean projection onto the feasible set, and
// (infeasible cases) against the brute-force minimax violation.
#include <algorithm>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include "alloc_counter.hpp"
#include "cdpr/tda/dykstra.hpp"
#include "harness.hpp"
#include "tda_opt_oracles.hpp"
#include "tda_test_problems.hpp"

using namespace cdpr;

namespace {

using DyCase = cdpr_test::TdaCase;

DyCase dy_random_case(std::mt19937& rng, int n, int m, bool far_out) {
  return cdpr_test::random_tda_case(rng, n, m, far_out);
}

// Oracle: argmin |t - t_ref| over {W t = f, t_min - slack <= t <= t_max + slack}. Every projection
// onto the polyhedron is the projection onto {W t = f, t_S = b_S} for some active set S of at most
// r = m - n bound constraints (KKT + conic Caratheodory in the r-dimensional null space), so all
// such S are enumerated (cable j at its min or its max) and the feasible candidate nearest t_ref
// wins. Returns false when no candidate is feasible (empty feasible set).
bool dy_oracle(const DyCase& c, const VecX& t_ref, double slack, VecX& best) {
  const int n = static_cast<int>(c.W.rows()), m = static_cast<int>(c.W.cols()), r = m - n;
  double best_d = std::numeric_limits<double>::infinity();
  std::vector<int> idx;
  std::vector<int> side;
  bool found = false;
  // Enumerate subsets of size k <= r by recursion over cables.
  std::function<void(int)> rec = [&](int start) {
    const int k = static_cast<int>(idx.size());
    {
      MatX A(n + k, m);
      VecX b(n + k);
      A.topRows(n) = c.W;
      b.head(n) = c.f;
      for (int a = 0; a < k; ++a) {
        A.row(n + a).setZero();
        A(n + a, idx[a]) = 1.0;
        b(n + a) = side[a] ? c.t_max(idx[a]) : c.t_min(idx[a]);
      }
      Eigen::JacobiSVD<MatX> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
      const VecX sv = svd.singularValues();
      if (sv.size() == n + k && sv(sv.size() - 1) > 1e-9 * sv(0)) {
        const VecX t = t_ref + svd.solve(b - A * t_ref);  // minimum-norm correction = projection
        bool ok = true;
        for (int j = 0; j < m; ++j)
          if (t(j) < c.t_min(j) - slack || t(j) > c.t_max(j) + slack) ok = false;
        const double d = (t - t_ref).norm();
        if (ok && d < best_d) {
          best_d = d;
          best = t;
          found = true;
        }
      }
    }
    if (k == r) return;
    for (int j = start; j < m; ++j)
      for (int sd = 0; sd < 2; ++sd) {
        idx.push_back(j);
        side.push_back(sd);
        rec(j + 1);
        idx.pop_back();
        side.pop_back();
      }
  };
  rec(0);
  return found;
}

}  // namespace

TEST_CASE("dykstra: converges to the brute-force projection (t_ref = 0 and random t_ref)") {
  std::mt19937 rng(20240611);
  int cases = 0, max_it = 0;
  long total_it = 0;
  double worst_rel = 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 2 + trial % 5, r = 2 + (trial % 3 == 0), m = n + r;
    DyCase c = dy_random_case(rng, n, m, false);
    VecX t_ref = VecX::Zero(m);
    if (trial % 2 == 1) {
      std::uniform_real_distribution<double> u(-500.0, 1500.0);
      for (int j = 0; j < m; ++j) t_ref(j) = u(rng);
    }
    VecX expect;
    const bool feasible = dy_oracle(c, t_ref, 1e-9, expect);
    CHECK(feasible);  // f = W t* with t* inside the bounds
    if (!feasible) continue;
    DykstraSolver solver(n, m);
    DykstraSettings s;
    if (trial % 2 == 1) s.t_ref = t_ref;
    TdaResult res(m);
    const Status st = solver.solve({c.W, c.f, c.t_min, c.t_max}, s, res);
    CHECK(st == Status::Ok);
    if (st != Status::Ok) {
      std::printf("  trial %d: status %s after %d iterations\n", trial, to_string(st), res.iterations);
      continue;
    }
    ++cases;
    total_it += res.iterations;
    max_it = std::max(max_it, res.iterations);
    const double rel = (res.tensions - expect).norm() / std::max(1.0, expect.norm());
    worst_rel = std::max(worst_rel, rel);
    CHECK(rel <= 1e-6);
    CHECK(res.residual <= 1e-9 * std::max(1.0, c.f.norm()));
    CHECK(res.bound_violation <= 1e-9);
    CHECK(((res.tensions - c.t_min).array() >= -1e-9).all() && ((c.t_max - res.tensions).array() >= -1e-9).all());
  }
  std::printf("  dykstra: %d cases, worst relative error %.2e, iterations mean %.0f max %d\n", cases, worst_rel,
              cases ? double(total_it) / cases : 0.0, max_it);
  CHECK(cases >= 290);
}

TEST_CASE("dykstra: infeasible problems are reported Infeasible, never Ok") {
  std::mt19937 rng(777);
  int infeasible = 0, detected = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 2 + trial % 5, m = n + 2;
    DyCase c = dy_random_case(rng, n, m, true);
    VecX dummy;
    const VecX zero = VecX::Zero(m);
    // Classify with margin: clearly infeasible (no point even with bounds widened by 1 N) or
    // clearly feasible (a point with bounds narrowed by 1 N); skip borderline problems.
    const bool wide = dy_oracle(c, zero, 1.0, dummy);
    const bool narrow = dy_oracle(c, zero, -1.0, dummy);
    DykstraSolver solver(n, m);
    TdaResult res(m);
    const Status st = solver.solve({c.W, c.f, c.t_min, c.t_max}, DykstraSettings{}, res);
    if (!wide) {
      ++infeasible;
      CHECK(st != Status::Ok);
      if (st == Status::Infeasible) ++detected;
      CHECK(res.residual <= 1e-8 * std::max(1.0, c.f.norm()));  // equilibrium tensions are returned
      CHECK(res.bound_violation > 1.0);
      // ... and they are the least-violating ones: the brute-force max-min margin s* < 0 is minus
      // the least achievable largest violation (vertex enumeration, tda_opt_oracles.hpp). The LP's
      // pivots are exact to ~1e-12 relative; 1e-7 * scale leaves room for the oracle's LU solves.
      const tdaopt_test::Problem pr{c.W, c.f, c.t_min, c.t_max};
      const double s_star = tdaopt_test::max_margin_oracle(pr).best.s;
      CHECK_NEAR(res.bound_violation, -s_star, 1e-7 * pr.scale());
    } else if (narrow) {
      CHECK(st == Status::Ok);
      CHECK(res.bound_violation <= 1e-9);
    }
  }
  std::printf("  dykstra: %d infeasible problems, %d reported Infeasible\n", infeasible, detected);
  CHECK(infeasible >= 50);
  CHECK(detected == infeasible);
}

TEST_CASE("dykstra: iteration cap gives NotConverged with an equilibrium iterate") {
  std::mt19937 rng(4242);
  DyCase c = dy_random_case(rng, 3, 6, false);
  DykstraSolver solver(3, 6);
  DykstraSettings s;
  s.max_iterations = 2;
  TdaResult res(6);
  const Status st = solver.solve({c.W, c.f, c.t_min, c.t_max}, s, res);
  CHECK(st == Status::NotConverged);
  CHECK(res.iterations == 2);
  CHECK(res.residual <= 1e-9 * c.f.norm());
}

TEST_CASE("dykstra: projection already feasible -> t_ref's affine projection, exact case") {
  // t_ref feasible itself: the projection is t_ref (closed-form expectation).
  std::mt19937 rng(99);
  for (int trial = 0; trial < 50; ++trial) {
    DyCase c = dy_random_case(rng, 3, 6, false);
    // t_ref inside the box and on A: take the midpoint formula then pick a strictly feasible point.
    VecX mid = 0.5 * (c.t_min + c.t_max);
    c.f = c.W * mid;  // mid is feasible
    DykstraSolver solver(3, 6);
    DykstraSettings s;
    s.t_ref = mid;
    TdaResult res(6);
    CHECK(solver.solve({c.W, c.f, c.t_min, c.t_max}, s, res) == Status::Ok);
    CHECK((res.tensions - mid).norm() <= 1e-9 * mid.norm());
  }
}

TEST_CASE("dykstra: invalid input and singular W") {
  std::mt19937 rng(5);
  DyCase c = dy_random_case(rng, 3, 6, false);
  DykstraSolver solver(3, 6);
  TdaResult res(6);
  DykstraSettings s;
  VecX bad_min = c.t_min;
  bad_min(2) = c.t_max(2) + 1.0;
  CHECK(solver.solve({c.W, c.f, bad_min, c.t_max}, s, res) == Status::InvalidInput);
  MatX Wnan = c.W;
  Wnan(1, 1) = std::numeric_limits<double>::quiet_NaN();
  CHECK(solver.solve({Wnan, c.f, c.t_min, c.t_max}, s, res) == Status::InvalidInput);
  MatX Wsmall = c.W.leftCols(5);
  VecX mn5 = c.t_min.head(5), mx5 = c.t_max.head(5);
  TdaResult res5(5);
  CHECK(solver.solve({Wsmall, c.f, mn5, mx5}, s, res5) == Status::InvalidInput);
  TdaResult res_wrong(4);
  CHECK(solver.solve({c.W, c.f, c.t_min, c.t_max}, s, res_wrong) == Status::InvalidInput);
  s.t_ref = VecX::Zero(3);
  CHECK(solver.solve({c.W, c.f, c.t_min, c.t_max}, s, res) == Status::InvalidInput);
  s.t_ref.resize(0);
  s.max_iterations = 0;
  CHECK(solver.solve({c.W, c.f, c.t_min, c.t_max}, s, res) == Status::InvalidInput);
  s.max_iterations = 100;
  s.tolerance = -1.0;
  CHECK(solver.solve({c.W, c.f, c.t_min, c.t_max}, s, res) == Status::InvalidInput);
  MatX Wsing = c.W;
  Wsing.row(2) = Wsing.row(0);
  CHECK(solver.solve({Wsing, c.f, c.t_min, c.t_max}, DykstraSettings{}, res) == Status::Singular);
  CHECK(res.tensions.allFinite());
}

TEST_CASE("dykstra: solve allocates nothing after construction") {
  std::mt19937 rng(31);
  DyCase c = dy_random_case(rng, 6, 10, false);
  DyCase bad = dy_random_case(rng, 6, 10, true);
  DykstraSolver solver(6, 10);
  DykstraSettings s;
  s.t_ref = VecX::Constant(10, 50.0);
  TdaResult res(10);
  const TdaProblem p{c.W, c.f, c.t_min, c.t_max}, pb{bad.W, bad.f, bad.t_min, bad.t_max};
  solver.solve(p, s, res);
  cdpr_test::AllocationScope scope;
  const Status st = solver.solve(p, s, res);
  solver.solve(pb, s, res);
  CHECK(scope.count() == 0);
  CHECK(st == Status::Ok);
}

TEST_CASE("dykstra: KKT certificate of the projection for m up to 16 (r up to 10)") {
  // t = P_F(t_ref) iff t is feasible and t - t_ref = W^T a + sum_{low} mu_i e_i - sum_{up} nu_i e_i
  // with mu, nu >= 0 over the active bounds. The multipliers are recovered by least squares
  // (SVD) on the active set read off t, and the stationarity residual and signs are checked.
  std::mt19937 rng(161616);
  int cases = 0, max_it = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const int n = 3 + trial % 4, m = std::min(16, n + 3 + trial % 8);
    DyCase c = dy_random_case(rng, n, m, false);
    DykstraSolver solver(n, m);
    TdaResult res(m);
    const Status st = solver.solve({c.W, c.f, c.t_min, c.t_max}, DykstraSettings{}, res);
    CHECK(st == Status::Ok);
    if (st != Status::Ok) continue;
    ++cases;
    max_it = std::max(max_it, res.iterations);
    const VecX& t = res.tensions;
    std::vector<int> act;
    std::vector<double> sgn;
    for (int j = 0; j < m; ++j) {
      if (t(j) - c.t_min(j) <= 1e-7) { act.push_back(j); sgn.push_back(1.0); }
      else if (c.t_max(j) - t(j) <= 1e-7) { act.push_back(j); sgn.push_back(-1.0); }
    }
    const int k = static_cast<int>(act.size());
    MatX A(m, n + k);
    A.leftCols(n) = c.W.transpose();
    A.rightCols(k).setZero();
    for (int a = 0; a < k; ++a) A(act[a], n + a) = sgn[a];
    const VecX g = t;  // t_ref = 0
    const VecX x = A.jacobiSvd(Eigen::ComputeThinU | Eigen::ComputeThinV).solve(g);
    CHECK((A * x - g).norm() <= 1e-6 * std::max(1.0, g.norm()));
    for (int a = 0; a < k; ++a) CHECK(x(n + a) >= -1e-6 * std::max(1.0, g.norm()));
    CHECK(res.residual <= 1e-9 * c.f.norm());
    CHECK(res.bound_violation <= 1e-9);
  }
  std::printf("  dykstra (m <= 16): %d KKT-certified cases, max %d iterations\n", cases, max_it);
  CHECK(cases >= 95);
}

namespace {

// The textbook iteration with the plain stopping rule (step below tolerance * scale and y within
// feasibility_tolerance * scale of the box), to find the cases where it is slow. Returns the
// sweeps it needed, or cap + 1.
int dy_plain_sweeps(const DyCase& c, int cap) {
  const int m = static_cast<int>(c.W.cols());
  const double scale = std::max({1.0, c.t_min.cwiseAbs().maxCoeff(), c.t_max.cwiseAbs().maxCoeff()});
  Eigen::JacobiSVD<MatX> svd(c.W, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const VecX t0 = svd.solve(VecX(c.f));
  const MatX N = svd.matrixV().rightCols(m - c.W.rows());
  VecX x = VecX::Zero(m), q = VecX::Zero(m);
  for (int k = 1; k <= cap; ++k) {
    const VecX y = t0 + N * (N.transpose() * (x - t0));
    const VecX z = y + q, xn = z.cwiseMax(c.t_min).cwiseMin(c.t_max);
    q = z - xn;
    const double step = (xn - x).cwiseAbs().maxCoeff();
    x = xn;
    const double viol = std::max({0.0, (c.t_min - y).maxCoeff(), (y - c.t_max).maxCoeff()});
    if (step <= 1e-13 * scale && viol <= 1e-12 * scale) return k;
  }
  return cap + 1;
}

}  // namespace

TEST_CASE("dykstra: the cases that take plain Dykstra > 20000 sweeps are Ok within the cap, at the projection") {
  // Random feasible cases of every size the other tests use (r = 1..4, n = 2..6, some with every
  // cable near a bound or near-zero t_min). About 1 in 400 needs 20000 to 90000 plain sweeps
  // (near-degenerate angles between W t = f and the active face, and stalls). Every case must be
  // Ok within the default cap; the slow ones, and every 200th, are compared with the brute-force
  // projection. Tolerance: the KKT test accepts to 1e-12 * scale on the bounds and on the
  // multipliers, so |t - t*| <= (1 + sqrt(r)) 1e-12 * scale; the oracle's SVD solves add about
  // 1e-13 * scale * cond; 1e-10 * scale leaves a factor of ~30.
  std::mt19937 rng(1);
  int cases = 0, slow = 0, not_ok = 0, max_it = 0, compared = 0;
  long total_it = 0, total_plain = 0;
  double worst = 0.0;
  for (int trial = 0; trial < 4000; ++trial) {
    const int n = 2 + trial % 5, r = 1 + (trial / 5) % 4, m = n + r;
    DyCase c = cdpr_test::random_tda_case(rng, n, m, false, trial % 7 == 3, trial % 11 == 5);
    DykstraSolver solver(n, m);
    TdaResult res(m);
    const Status st = solver.solve({c.W, c.f, c.t_min, c.t_max}, DykstraSettings{}, res);
    ++cases;
    not_ok += st != Status::Ok;
    CHECK(st == Status::Ok);
    total_it += res.iterations;
    max_it = std::max(max_it, res.iterations);
    const int plain = dy_plain_sweeps(c, 20000);
    total_plain += plain;
    const bool is_slow = plain > 20000;
    slow += is_slow;
    if (!is_slow && trial % 200 != 0) continue;
    VecX expect;
    CHECK(dy_oracle(c, VecX::Zero(m), 1e-9, expect));
    ++compared;
    const double scale = std::max({1.0, c.t_min.cwiseAbs().maxCoeff(), c.t_max.cwiseAbs().maxCoeff()});
    const double err = (res.tensions - expect).cwiseAbs().maxCoeff() / scale;
    worst = std::max(worst, err);
    CHECK(err <= 1e-10);
    if (is_slow) std::printf("    slow case %d (n %d, r %d): %d sweeps (plain: > 20000), error %.1e * scale\n", trial, n, r,
                             res.iterations, err);
  }
  std::printf("  dykstra: %d random feasible cases, %d not Ok; %d slow for plain Dykstra (%.2f %%, not converged "
              "at 20000); sweeps mean %.1f max %d (plain: mean %.0f); %d compared, worst |t - t*| %.1e * scale\n",
              cases, not_ok, slow, 100.0 * slow / cases, double(total_it) / cases, max_it,
              double(total_plain) / cases, compared, worst);
  CHECK(slow >= 5);  // the test does exercise the slow cases
}
