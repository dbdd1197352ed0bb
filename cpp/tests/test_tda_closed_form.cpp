// Closed form and improved closed form TDAs against independent SVD-based formulas and a
// brute-force feasibility oracle.
#include <algorithm>
#include <cstdio>
#include <limits>
#include <random>

#include "alloc_counter.hpp"
#include "cdpr/tda/closed_form.hpp"
#include "harness.hpp"
#include "tda_test_problems.hpp"

using namespace cdpr;

namespace {

using CfCase = cdpr_test::TdaCase;

CfCase cf_random_case(std::mt19937& rng, int n, int m, bool far_out, bool extreme = false) {
  return cdpr_test::random_tda_case(rng, n, m, far_out, extreme);
}

MatX cf_pinv(const MatX& W) {
  Eigen::JacobiSVD<MatX> svd(W, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const VecX s = svd.singularValues();
  MatX Sinv = MatX::Zero(W.cols(), W.rows());
  for (int i = 0; i < s.size(); ++i) Sinv(i, i) = 1.0 / s(i);
  return svd.matrixV() * Sinv * svd.matrixU().transpose();
}

// Feasibility oracle for r = 2: the feasible set in lam space is a bounded polygon, nonempty iff
// one of its vertices (intersection of two constraint lines) satisfies every constraint. The box is
// widened by slack on each side (negative slack narrows it, asking for a margin).
bool cf_feasible_r2(const CfCase& c, double slack) {
  const int m = static_cast<int>(c.W.cols());
  Eigen::JacobiSVD<MatX> svd(c.W, Eigen::ComputeFullV);
  const MatX N = svd.matrixV().rightCols(2);
  const VecX t0 = cf_pinv(c.W) * VecX(c.f);
  const VecX lo = c.t_min.array() - slack, hi = c.t_max.array() + slack;
  for (int a = 0; a < 2 * m; ++a)
    for (int b = a + 1; b < 2 * m; ++b) {
      const int i = a / 2, j = b / 2;
      if (i == j) continue;
      Eigen::Matrix2d A;
      A << N(i, 0), N(i, 1), N(j, 0), N(j, 1);
      if (std::fabs(A.determinant()) < 1e-12) continue;
      const Eigen::Vector2d rhs((a % 2 ? hi(i) : lo(i)) - t0(i), (b % 2 ? hi(j) : lo(j)) - t0(j));
      const VecX t = t0 + N * A.partialPivLu().solve(rhs);
      if (((t - lo).array() >= -1e-9).all() && ((hi - t).array() >= -1e-9).all()) return true;
    }
  return false;
}

bool cf_within(const CfCase& c, const VecX& t, double tol) {
  return ((t - c.t_min).array() >= -tol).all() && ((c.t_max - t).array() >= -tol).all();
}

}  // namespace

TEST_CASE("closed form: equals t_m + pinv(W)(f - W t_m) computed by SVD") {
  std::mt19937 rng(1001);
  int ok = 0, infeasible = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 1 + trial % 6, m = n + 1 + trial % 5;
    CfCase c = cf_random_case(rng, n, m, trial % 4 == 3);
    const VecX tm = 0.5 * (c.t_min + c.t_max);
    const VecX expect = tm + cf_pinv(c.W) * (VecX(c.f) - c.W * tm);
    ClosedFormSolver solver(n, m);
    TdaResult res(m);
    const Status st = solver.solve({c.W, c.f, c.t_min, c.t_max}, res);
    CHECK((res.tensions - expect).norm() <= 1e-9 * std::max(1.0, expect.norm()));
    CHECK(res.residual <= 1e-9 * std::max(1.0, c.f.norm()));
    const bool inside = cf_within(c, expect, 0.0);
    if (st == Status::Ok) {
      ++ok;
      CHECK(cf_within(c, res.tensions, 1e-9));
      CHECK(res.bound_violation <= 1e-9);
    } else {
      ++infeasible;
      CHECK(st == Status::Infeasible);
      CHECK(!cf_within(c, expect, 1e-9));
    }
    if (inside) CHECK(st == Status::Ok);
  }
  std::printf("  closed form: %d Ok, %d Infeasible\n", ok, infeasible);
  CHECK(ok > 20 && infeasible > 20);
}

TEST_CASE("improved closed form: hand-computed case (n = 1, m = 3)") {
  // W = [1 1 1], f = 30, limits [0, 100], [0, 100], [0, 5]: the closed form gives
  // t = [50, 50, 2.5] + (30 - 102.5) / 3 = [25.83, 25.83, -21.67]; cable 3 is fixed at 0 and the rest
  // is [50, 50] + (30 - 100) / 2 = [15, 15].
  MatX W(1, 3);
  W << 1, 1, 1;
  VecN f(1);
  f << 30;
  VecX lo = VecX::Zero(3), hi(3);
  hi << 100, 100, 5;
  ImprovedClosedFormSolver icf(1, 3);
  TdaResult res(3);
  CHECK(icf.solve({W, f, lo, hi}, res) == Status::Ok);
  CHECK_NEAR(res.tensions(0), 15.0, 1e-12);
  CHECK_NEAR(res.tensions(1), 15.0, 1e-12);
  CHECK_NEAR(res.tensions(2), 0.0, 0.0);
  CHECK(res.iterations == 1);
  ClosedFormSolver cf(1, 3);
  CHECK(cf.solve({W, f, lo, hi}, res) == Status::Infeasible);
  CHECK_NEAR(res.tensions(2), 2.5 - 72.5 / 3.0, 1e-12);
  // Infeasible: f beyond the sum of the maxima.
  f << 300;
  CHECK(icf.solve({W, f, lo, hi}, res) == Status::Infeasible);
  CHECK(res.residual <= 1e-9 * 300);
}

TEST_CASE("improved closed form: Ok is feasible, infeasible never Ok, success rate on feasible") {
  std::mt19937 rng(2002);
  int feasible = 0, found = 0, infeasible = 0, cf_ok = 0, hard = 0, hard_found = 0;
  for (int trial = 0; trial < 900; ++trial) {
    const int n = 2 + trial % 5, m = n + 2;
    CfCase c = cf_random_case(rng, n, m, trial % 3 == 1, trial % 3 == 2);
    ImprovedClosedFormSolver icf(n, m);
    ClosedFormSolver cf(n, m);
    TdaResult res(m), res_cf(m);
    const TdaProblem p{c.W, c.f, c.t_min, c.t_max};
    const Status st = icf.solve(p, res);
    const Status st_cf = cf.solve(p, res_cf);
    CHECK(st == Status::Ok || st == Status::Infeasible);
    CHECK(res.residual <= 1e-9 * std::max(1.0, c.f.norm()));  // W t = f in both outcomes
    if (st == Status::Ok) {
      CHECK(cf_within(c, res.tensions, 1e-9));
      CHECK(res.bound_violation <= 1e-9);
    }
    if (st_cf == Status::Ok) {  // nothing to fix: the improved method is the closed form
      ++cf_ok;
      CHECK(st == Status::Ok);
      CHECK(res.iterations == 0);
      CHECK((res.tensions - res_cf.tensions).norm() <= 1e-12 * res_cf.tensions.norm());
    }
    if (!cf_feasible_r2(c, 1.0)) {
      ++infeasible;
      CHECK(st != Status::Ok);
      CHECK(st_cf != Status::Ok);
    } else if (cf_feasible_r2(c, -1.0)) {
      ++feasible;
      if (st == Status::Ok) ++found;
      if (trial % 3 == 2) {
        ++hard;
        if (st == Status::Ok) ++hard_found;
      }
    }
  }
  std::printf("  improved closed form: solved %d of %d feasible problems (%.1f%%); closed form alone %d; "
              "%d infeasible problems, none Ok\n",
              found, feasible, 100.0 * found / std::max(1, feasible), cf_ok, infeasible);
  std::printf("  improved closed form: of those, near-boundary t*: solved %d of %d (%.1f%%)\n", hard_found, hard,
              100.0 * hard_found / std::max(1, hard));
  CHECK(feasible > 100 && infeasible > 100);
  CHECK(found > cf_ok);                  // the fixing step helps
  CHECK(found >= 0.7 * feasible);        // "most cases" (heuristic, not 100%)
}

TEST_CASE("closed forms: invalid input, singular W, square W (r = 0)") {
  std::mt19937 rng(3003);
  CfCase c = cf_random_case(rng, 3, 6, false);
  ClosedFormSolver cf(3, 6);
  ImprovedClosedFormSolver icf(3, 6);
  TdaResult res(6);
  VecX bad = c.t_min;
  bad(0) = std::numeric_limits<double>::infinity();
  CHECK(cf.solve({c.W, c.f, bad, c.t_max}, res) == Status::InvalidInput);
  CHECK(icf.solve({c.W, c.f, bad, c.t_max}, res) == Status::InvalidInput);
  VecX swapped = c.t_max;
  CHECK(cf.solve({c.W, c.f, swapped, c.t_min}, res) == Status::InvalidInput);
  CHECK(icf.solve({c.W, c.f, swapped, c.t_min}, res) == Status::InvalidInput);
  VecN f4 = VecN::Zero(4);
  CHECK(cf.solve({c.W, f4, c.t_min, c.t_max}, res) == Status::InvalidInput);
  MatX Ws = c.W;
  Ws.row(1) = 2.0 * Ws.row(0);
  CHECK(cf.solve({Ws, c.f, c.t_min, c.t_max}, res) == Status::Singular);
  CHECK(icf.solve({Ws, c.f, c.t_min, c.t_max}, res) == Status::Singular);
  CHECK(res.tensions.allFinite());
  // r = 0: the unique solution W^-1 f.
  CfCase sq = cf_random_case(rng, 4, 4, false);
  ClosedFormSolver cf4(4, 4);
  ImprovedClosedFormSolver icf4(4, 4);
  TdaResult r4(4);
  const Status s1 = cf4.solve({sq.W, sq.f, sq.t_min, sq.t_max}, r4);
  const VecX exact = sq.W.fullPivLu().solve(VecX(sq.f));
  CHECK(s1 == Status::Ok);
  CHECK((r4.tensions - exact).norm() <= 1e-9 * exact.norm());
  CHECK(icf4.solve({sq.W, sq.f, sq.t_min, sq.t_max}, r4) == Status::Ok);
  CHECK((r4.tensions - exact).norm() <= 1e-9 * exact.norm());
}

TEST_CASE("closed forms: solve allocates nothing after construction") {
  std::mt19937 rng(4004);
  CfCase c = cf_random_case(rng, 6, 12, false);
  CfCase b = cf_random_case(rng, 6, 12, true);
  ClosedFormSolver cf(6, 12);
  ImprovedClosedFormSolver icf(6, 12);
  TdaResult res(12);
  const TdaProblem p{c.W, c.f, c.t_min, c.t_max}, pb{b.W, b.f, b.t_min, b.t_max};
  cf.solve(p, res);
  icf.solve(p, res);
  icf.solve(pb, res);
  cdpr_test::AllocationScope scope;
  cf.solve(p, res);
  cf.solve(pb, res);
  icf.solve(p, res);
  const int it = res.iterations;
  icf.solve(pb, res);
  CHECK(scope.count() == 0);
  std::printf("  improved closed form (6 x 12): %d cables fixed on the feasible case, %d on the other\n", it,
              res.iterations);
}

TEST_CASE("improved closed form: every fixing step against a pseudo-inverse solved from scratch") {
  // The solver factorises W_R W_R^T afresh at each fixing step (closed_form.cpp, min_norm.hpp);
  // the oracle forms W_R^+ by SVD at each step: the same cables fixed in the same order, and the
  // same tensions to the normal equations' accuracy (cond(W_R)^2 eps, with cond(W_R) below 1e3).
  std::mt19937 rng(5005);
  int steps = 0, cases = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 3 + trial % 4, m = n + 3 + trial % 8;
    CfCase c = cf_random_case(rng, n, m, trial % 2 == 0, trial % 2 == 1);
    ImprovedClosedFormSolver icf(n, m);
    TdaResult res(m);
    const Status st = icf.solve({c.W, c.f, c.t_min, c.t_max}, res);
    // The oracle: fix the worst violation among the free cables until none exceeds 1e-9 scale.
    const double tol = 1e-9 * std::max({1.0, c.t_min.cwiseAbs().maxCoeff(), c.t_max.cwiseAbs().maxCoeff()});
    std::vector<bool> free(m, true);
    VecX t = VecX::Zero(m), tm = 0.5 * (c.t_min + c.t_max);
    int fixed = 0;
    Status expected = Status::Ok;
    bool conditioned = true;  // every W_R's cond below 1e3 (else the case is skipped)
    for (;;) {
      MatX WR = c.W;
      VecX fr = c.f, tmR = tm;
      for (int j = 0; j < m; ++j)
        if (!free[j]) {
          fr -= c.W.col(j) * t(j);
          WR.col(j).setZero();
          tmR(j) = 0.0;
        }
      Eigen::JacobiSVD<MatX> svd(WR);
      conditioned = svd.singularValues()(n - 1) >= 1e-3 * svd.singularValues()(0);
      if (!conditioned) break;
      const VecX tR = tmR + cf_pinv(WR) * (fr - WR * tmR);
      int worst = -1;
      double worst_v = 0.0, bound = 0.0;
      for (int j = 0; j < m; ++j) {
        if (!free[j]) continue;
        t(j) = tR(j);
        if (c.t_min(j) - tR(j) > worst_v) { worst_v = c.t_min(j) - tR(j); worst = j; bound = c.t_min(j); }
        if (tR(j) - c.t_max(j) > worst_v) { worst_v = tR(j) - c.t_max(j); worst = j; bound = c.t_max(j); }
      }
      if (worst_v <= tol) break;
      if (m - fixed <= n) {
        expected = Status::Infeasible;
        break;
      }
      t(worst) = bound;
      free[worst] = false;
      ++fixed;
    }
    if (!conditioned) continue;
    ++cases;
    steps += fixed;
    CHECK(st == expected);
    CHECK(res.iterations == fixed);
    VecX oracle = t;
    if (expected == Status::Ok) oracle = oracle.cwiseMax(c.t_min).cwiseMin(c.t_max);
    CHECK((res.tensions - oracle).norm() <= 1e-8 * std::max(1.0, oracle.norm()));
  }
  std::printf("  improved closed form vs SVD at every step: %d cases, %d cables fixed in all\n", cases, steps);
  CHECK(cases > 150);
  CHECK(steps > 3 * cases);
}

TEST_CASE("improved closed form: fixing a cable that leaves W_R rank deficient ends Infeasible") {
  // Cables 1..5 span only a plane; cable 0, with limits 1e-3 apart, is fixed first, and W_R has
  // rank 2: the solver must see it (Infeasible, the last full-rank iterate, which balances the
  // wrench), never Ok with a residual of newtons, as a W_R W_R^T downdated from W W^T gives (23 N;
  // docs/benchmarks.md, "Counterexamples").
  MatX W(3, 6);
  W << 117.36272408629269, 1.1672702599349942, 2.2112283949996554, 0.013233730705683733, -0.97294629357559792,
      0.099044676239747886, -103.65920663827579, -2.227696014792945, -3.5180908906999688, 0.21336510509946077,
      1.4278902655441374, 0.47922021765902945, 78.336045088697787, 0.73976618081311807, -1.7349629576330527,
      -1.0577624218389219, 1.2998958444752178, -2.9229135384879603;
  VecN f(3);
  f << 6763.0768546909258, -9069.2527156860324, -8801.6624766503483;
  VecX lo(6), hi(6);
  lo << 7.1955579958118125, 2.3146103072895077, 6.4307497896706831, 7.9376227172019709, 4.0791699843829683,
      4.3900270084042416;
  hi << 7.1965579958118129, 3333.0776474590502, 4353.5826870524543, 3150.7242367562312, 2321.056783751179,
      4567.081958680119;
  Eigen::JacobiSVD<MatX> svd(MatX(W.rightCols(5)));
  CHECK(svd.singularValues()(2) <= 1e-12 * svd.singularValues()(0));  // the premise: rank 2
  ImprovedClosedFormSolver icf(3, 6);
  TdaResult res(6);
  CHECK(icf.solve({W, f, lo, hi}, res) == Status::Infeasible);
  CHECK(res.residual <= 1e-9 * f.norm());
}
