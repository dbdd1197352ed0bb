// Tests of the LP tension distributions (min 1-norm LpSolver, max-min margin OptimallySafeSolver)
// against brute-force vertex enumeration in tension space (tda_opt_oracles.hpp) and KKT
// certificates, on random problems with fixed seeds, plus degenerate and invalid cases; and the
// verdict every exact method shares near the feasibility boundary, against the margin oracle.
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "alloc_counter.hpp"
#include "cdpr/tda/barycenter.hpp"
#include "cdpr/tda/dykstra.hpp"
#include "cdpr/tda/lp.hpp"
#include "cdpr/tda/qp.hpp"
#include "harness.hpp"
#include "tda_opt_oracles.hpp"

namespace {

using cdpr::LpSettings;
using cdpr::LpSolver;
using cdpr::OptimallySafeSolver;
using cdpr::Status;
using cdpr::TdaProblem;
using cdpr::TdaResult;
using namespace tdaopt_test;

Status lpt_min_sum(const Problem& pr, TdaResult& res) {
  LpSolver solver(static_cast<int>(pr.W.rows()), static_cast<int>(pr.W.cols()));
  res = TdaResult(static_cast<int>(pr.W.cols()));
  return solver.solve(TdaProblem{pr.W, pr.f, pr.t_min, pr.t_max}, LpSettings{}, res);
}

Status lpt_margin(const Problem& pr, TdaResult& res, double& margin) {
  OptimallySafeSolver solver(static_cast<int>(pr.W.rows()), static_cast<int>(pr.W.cols()));
  res = TdaResult(static_cast<int>(pr.W.cols()));
  const Status st = solver.solve(TdaProblem{pr.W, pr.f, pr.t_min, pr.t_max}, LpSettings{}, res);
  margin = solver.margin();
  return st;
}

// Compares a min-sum result with the oracle (objective always, t when the optimum is unique).
// Returns true when t was compared.
bool lpt_compare_min_sum(const Problem& pr, const LpOracle& o, const TdaResult& res) {
  check_ok_feasible(pr, res);
  CHECK_NEAR(res.tensions.sum(), o.best.obj, 1e-7 * std::max(1.0, std::fabs(o.best.obj)));
  if (!o.unique) return false;
  CHECK((res.tensions - o.best.t).cwiseAbs().maxCoeff() <= 1e-7 * pr.scale());
  return true;
}

// Compares a margin result with the oracle: margin, the margin constraints, t when unique.
bool lpt_compare_margin(const Problem& pr, const LpOracle& o, const TdaResult& res, double margin) {
  const double s = o.best.s, tol = 1e-7 * pr.scale();
  CHECK_NEAR(margin, s, tol);
  CHECK((res.tensions - pr.t_min).minCoeff() >= s - tol);
  CHECK((pr.t_max - res.tensions).minCoeff() >= s - tol);
  if (s >= 0.0) {
    check_ok_feasible(pr, res);
  } else {
    CHECK(res.status == Status::Infeasible);
    check_measures(pr, res);
    CHECK_NEAR(res.bound_violation, -s, tol);  // least-violating: the smallest largest violation
  }
  if (!o.unique) return false;
  CHECK((res.tensions - o.best.t).cwiseAbs().maxCoeff() <= tol);
  return true;
}

}  // namespace

TEST_CASE("tda lp: min 1-norm and max margin match vertex enumeration on random problems") {
  std::mt19937 rng(1234567);
  int feasible = 0, infeasible = 0, sum_t_compared = 0, margin_t_compared = 0, margin_cases = 0;
  for (int n : {2, 3, 6}) {
    for (int r : {1, 2, 3}) {
      for (int trial = 0; trial < 30; ++trial) {
        const double shift = trial % 3 == 0 ? 0.0 : (trial % 3 == 1 ? 1.0 : 4.0);
        const Problem pr = random_problem(rng, n, n + r, shift);
        const LpOracle om = max_margin_oracle(pr);
        CHECK(om.feasible);  // the margin LP always has a solution
        TdaResult res;
        double margin = 0.0;
        lpt_margin(pr, res, margin);
        ++margin_cases;
        if (lpt_compare_margin(pr, om, res, margin)) ++margin_t_compared;

        const double band = 1e-6 * pr.scale();
        if (std::fabs(om.best.s) < band) continue;  // borderline feasibility: not classified
        const LpOracle os = min_sum_oracle(pr);
        CHECK(os.feasible == (om.best.s > 0.0));
        const Status st = lpt_min_sum(pr, res);
        if (om.best.s > 0.0) {
          ++feasible;
          if (lpt_compare_min_sum(pr, os, res)) ++sum_t_compared;
        } else {
          ++infeasible;
          CHECK(st == Status::Infeasible);
          check_measures(pr, res);
          CHECK_NEAR(res.bound_violation, -om.best.s, 1e-7 * pr.scale());
        }
      }
    }
  }
  std::printf("  lp random: %d feasible (%d t compared), %d infeasible; margin %d (%d t compared)\n", feasible,
              sum_t_compared, infeasible, margin_cases, margin_t_compared);
  CHECK(feasible >= 80 && infeasible >= 50);
  CHECK(sum_t_compared >= feasible * 9 / 10);
  CHECK(margin_t_compared >= margin_cases / 3);
}

TEST_CASE("tda lp: unique feasible point (r cables with t_min = t_max)") {
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int n : {2, 3, 6}) {
    for (int r : {1, 2, 3}) {
      for (int trial = 0; trial < 5; ++trial) {
        Problem pr = random_problem(rng, n, n + r, 0.0);
        const int m = n + r;
        VecX t(m);
        for (int i = 0; i < m; ++i) t(i) = pr.t_min(i) + (0.2 + 0.6 * u(rng)) * (pr.t_max(i) - pr.t_min(i));
        for (int i = 0; i < r; ++i) pr.t_min(i) = pr.t_max(i) = t(i);
        pr.f = pr.W * t;
        TdaResult res;
        lpt_min_sum(pr, res);
        check_ok_feasible(pr, res);
        CHECK((res.tensions - t).cwiseAbs().maxCoeff() <= 1e-7 * pr.scale());
        double margin = 1.0;
        lpt_margin(pr, res, margin);
        check_ok_feasible(pr, res);
        CHECK_NEAR(margin, 0.0, 1e-9 * pr.scale());
        CHECK((res.tensions - t).cwiseAbs().maxCoeff() <= 1e-7 * pr.scale());
      }
    }
  }
}

TEST_CASE("tda lp: feasible set that is a segment (r - 1 cables pinned)") {
  std::mt19937 rng(78);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int compared = 0, total = 0;
  for (int n : {2, 3, 6}) {
    for (int r : {2, 3}) {
      for (int trial = 0; trial < 8; ++trial) {
        Problem pr = random_problem(rng, n, n + r, 0.0);
        const int m = n + r;
        VecX t(m);
        for (int i = 0; i < m; ++i) t(i) = pr.t_min(i) + (0.2 + 0.6 * u(rng)) * (pr.t_max(i) - pr.t_min(i));
        for (int i = 0; i < r - 1; ++i) pr.t_min(i) = pr.t_max(i) = t(i);
        pr.f = pr.W * t;
        const LpOracle os = min_sum_oracle(pr);
        CHECK(os.feasible);
        TdaResult res;
        lpt_min_sum(pr, res);
        ++total;
        if (lpt_compare_min_sum(pr, os, res)) ++compared;
        // Margin: the pinned cables force s* = 0, so every feasible point is optimal.
        double margin = 1.0;
        lpt_margin(pr, res, margin);
        check_ok_feasible(pr, res);
        CHECK_NEAR(margin, 0.0, 1e-9 * pr.scale());
      }
    }
  }
  CHECK(compared >= total * 9 / 10);
}

TEST_CASE("tda lp: degenerate optimal vertices (extra limits tightened through the optimum)") {
  std::mt19937 rng(79);
  int done_sum = 0, done_margin = 0;
  for (int n : {2, 3, 6}) {
    for (int r : {2, 3}) {
      for (int trial = 0; trial < 8; ++trial) {
        Problem pr = random_problem(rng, n, n + r, 0.0);
        const int m = n + r;
        const double tol = 1e-6 * pr.scale();
        // Min sum: raise t_min of one or two interior cables to their optimal value. The old
        // optimum stays feasible in the smaller set, hence optimal, now with > r active limits.
        LpOracle os = min_sum_oracle(pr);
        if (!os.unique) continue;
        Problem pd = pr;
        int tightened = 0;
        for (int i = 0; i < m && tightened < 1 + trial % 2; ++i) {
          if (os.best.t(i) - pr.t_min(i) > tol && pr.t_max(i) - os.best.t(i) > tol) {
            pd.t_min(i) = os.best.t(i);
            ++tightened;
          }
        }
        const LpOracle od = min_sum_oracle(pd);
        CHECK(od.feasible);
        CHECK_NEAR(od.best.obj, os.best.obj, 1e-9 * std::fabs(os.best.obj));
        TdaResult res;
        lpt_min_sum(pd, res);
        lpt_compare_min_sum(pd, od, res);
        ++done_sum;
        // Margin: tighten an interior cable's lower limit so that it binds at s*.
        const LpOracle om = max_margin_oracle(pr);
        if (om.best.s <= 0.0) continue;
        Problem pm = pr;
        for (int i = 0; i < m; ++i) {
          if (om.best.t(i) - om.best.s - pr.t_min(i) > tol && pr.t_max(i) - om.best.s - om.best.t(i) > tol) {
            pm.t_min(i) = om.best.t(i) - om.best.s;
            break;
          }
        }
        const LpOracle omd = max_margin_oracle(pm);
        CHECK_NEAR(omd.best.s, om.best.s, 1e-9 * pr.scale());
        double margin = 0.0;
        lpt_margin(pm, res, margin);
        lpt_compare_margin(pm, omd, res, margin);
        ++done_margin;
      }
    }
  }
  CHECK(done_sum >= 30 && done_margin >= 30);
}

// Large redundancy (no enumeration): check the KKT conditions of each LP at the result with
// multipliers solved from the active limits (a certificate of optimality for an LP).
TEST_CASE("tda lp: KKT certificates for redundancy up to 10") {
  std::mt19937 rng(4242);
  int certified_sum = 0, certified_margin = 0, cases = 0;
  for (int n : {3, 6}) {
    for (int m = n + 4; m <= 16; m += 2) {
      for (int trial = 0; trial < 6; ++trial) {
        const Problem pr = random_problem(rng, n, m, 0.0);
        const double tol = 1e-7 * pr.scale();
        ++cases;
        TdaResult res;
        lpt_min_sum(pr, res);
        check_ok_feasible(pr, res);
        {
          // 1 = W^T mu + nu_lower - nu_upper, nu >= 0 on the active limits.
          std::vector<int> act;
          for (int i = 0; i < m; ++i) {
            if (res.tensions(i) - pr.t_min(i) <= tol) act.push_back(2 * i + 1);
            else if (pr.t_max(i) - res.tensions(i) <= tol) act.push_back(2 * i);
          }
          if (static_cast<int>(act.size()) == m - n) {
            MatX M(m, m);
            M.leftCols(n) = pr.W.transpose();
            M.rightCols(m - n).setZero();
            for (int a = 0; a < m - n; ++a) M(act[a] / 2, n + a) = act[a] % 2 == 1 ? 1.0 : -1.0;
            const VecX z = M.fullPivLu().solve(VecX::Ones(m));
            CHECK((M * z - VecX::Ones(m)).norm() <= 1e-8);
            CHECK(z.tail(m - n).minCoeff() >= -1e-9);
            ++certified_sum;
          }
        }
        double margin = 0.0;
        lpt_margin(pr, res, margin);
        check_ok_feasible(pr, res);
        {
          // W^T mu - nu_lower + nu_upper = 0, sum nu = 1, nu >= 0 on the limits binding at s*.
          std::vector<int> act;
          for (int i = 0; i < m; ++i) {
            if (res.tensions(i) - pr.t_min(i) - margin <= tol) act.push_back(2 * i + 1);
            if (pr.t_max(i) - res.tensions(i) - margin <= tol) act.push_back(2 * i);
          }
          const int k = static_cast<int>(act.size());
          CHECK(k >= 1);
          if (k == m - n + 1) {
            MatX M = MatX::Zero(m + 1, n + k);
            M.topLeftCorner(m, n) = pr.W.transpose();
            VecX rhs = VecX::Zero(m + 1);
            rhs(m) = 1.0;
            for (int a = 0; a < k; ++a) {
              M(act[a] / 2, n + a) = act[a] % 2 == 1 ? -1.0 : 1.0;
              M(m, n + a) = 1.0;
            }
            const VecX z = M.fullPivLu().solve(rhs);
            CHECK((M * z - rhs).norm() <= 1e-8);
            CHECK(z.tail(k).minCoeff() >= -1e-9);
            ++certified_margin;
          }
        }
      }
    }
  }
  std::printf("  lp KKT: %d cases, %d min-sum and %d margin certified\n", cases, certified_sum, certified_margin);
  CHECK(certified_sum >= cases * 9 / 10 && certified_margin >= cases * 9 / 10);
}

TEST_CASE("tda lp: invalid input and singular W") {
  std::mt19937 rng(5);
  const Problem good = random_problem(rng, 3, 6, 0.0);
  LpSolver lp(3, 6);
  OptimallySafeSolver os(3, 6);
  TdaResult res(6);
  auto both = [&](const Problem& pr, const LpSettings& s, Status expected) {
    const TdaProblem p{pr.W, pr.f, pr.t_min, pr.t_max};
    CHECK(lp.solve(p, s, res) == expected);
    CHECK(res.status == expected);
    CHECK(std::isfinite(res.residual) && std::isfinite(res.bound_violation));
    CHECK(os.solve(p, s, res) == expected);
    CHECK(std::isfinite(res.residual) && std::isfinite(res.bound_violation));
  };
  Problem bad = good;
  bad.f(1) = std::numeric_limits<double>::quiet_NaN();
  both(bad, LpSettings{}, Status::InvalidInput);
  bad = good;
  bad.t_min(2) = bad.t_max(2) + 1.0;
  both(bad, LpSettings{}, Status::InvalidInput);
  bad = good;
  bad.W = MatX::Ones(3, 7);
  both(bad, LpSettings{}, Status::InvalidInput);
  LpSettings s;
  s.tolerance = 0.0;
  both(good, s, Status::InvalidInput);
  s = LpSettings{};
  s.max_iterations = 0;
  both(good, s, Status::InvalidInput);
  bad = good;
  bad.W.row(2) = bad.W.row(0);  // rank 2 < n
  both(bad, LpSettings{}, Status::Singular);
  s = LpSettings{};
  s.max_iterations = 1;  // too few pivots for a 6-cable problem
  const TdaProblem p{good.W, good.f, good.t_min, good.t_max};
  CHECK(lp.solve(p, s, res) == Status::NotConverged);
  CHECK(os.solve(p, s, res) == Status::NotConverged);
}

TEST_CASE("tda lp: solve allocates nothing after construction") {
  std::mt19937 rng(6);
  const Problem feas = random_problem(rng, 6, 14, 0.0);
  Problem infeas = feas;
  infeas.f = feas.f + VecN::Constant(6, 1e4);
  LpSolver lp(6, 14);
  OptimallySafeSolver os(6, 14);
  TdaResult res(14);
  const TdaProblem pf{feas.W, feas.f, feas.t_min, feas.t_max};
  const TdaProblem pi{infeas.W, infeas.f, infeas.t_min, infeas.t_max};
  const LpSettings s;
  lp.solve(pf, s, res);  // warm-up
  os.solve(pf, s, res);
  cdpr_test::AllocationScope scope;
  const Status a = lp.solve(pf, s, res);
  const Status b = lp.solve(pi, s, res);
  const Status c = os.solve(pf, s, res);
  const Status d = os.solve(pi, s, res);
  CHECK(scope.count() == 0);
  CHECK(a == Status::Ok && b == Status::Infeasible && c == Status::Ok && d == Status::Infeasible);
}

namespace {

// Eight cables, n = 6, r = 2, limits [10, 300 + delta] on cables 0..2 and [10, 300] elsewhere.
// The null-space basis N = [U; B] / sqrt(3) has rows 0..2 along three unit directions 120 degrees
// apart (U^T U = 1.5 I, their sum zero) and B^T B = 1.5 I, so N^T N = I. The equilibrium
// tau (cables 0..2 at 300 N, the others at 150 N) puts the three max lines through one point
// lam* = N^T tau; since N_0 + N_1 + N_2 = 0 no step from lam* loosens all three, so the max-min
// margin is s* = delta exactly (the other cables keep a 140 N margin). delta < 0: the three lines
// bound an empty "inverted" triangle whose least violation is -delta.
Problem three_lines_case(double delta) {
  const double a = 2.0 * M_PI / 3.0;
  MatX U(3, 2);
  for (int k = 0; k < 3; ++k) U.row(k) << std::cos(k * a), std::sin(k * a);
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  MatX G(5, 2);
  for (int i = 0; i < 5; ++i) G.row(i) << g(rng), g(rng);
  const MatX B = Eigen::HouseholderQR<MatX>(G).householderQ() * MatX::Identity(5, 2) * std::sqrt(1.5);
  MatX N(8, 2);
  N << U, B;
  N /= std::sqrt(3.0);
  const MatX Q = Eigen::HouseholderQR<MatX>(N).householderQ();  // its last 6 columns span N's complement
  Problem pr;
  pr.W = Q.rightCols(6).transpose();
  VecX tau = VecX::Constant(8, 150.0);
  tau.head(3).setConstant(300.0);
  pr.f = pr.W * tau;
  pr.t_min = VecX::Constant(8, 10.0);
  pr.t_max = VecX::Constant(8, 300.0);
  pr.t_max.head(3).array() += delta;
  return pr;
}

}  // namespace

TEST_CASE("tda verdict: every exact method agrees near the boundary (three bound lines almost meeting)") {
  // feasibility_tolerance = 1e-9 * 300 N = 3e-7 N. Margins of +1e-7, -1e-7 (empty, within the
  // tolerance), -1e-6 (empty beyond it) and 0.9 / 1.1 times the tolerance: barycenter, qp, lp,
  // optimally_safe and dykstra must all say Ok exactly when s* >= -3e-7 N; the s* they are judged
  // against is the closed form delta and the brute-force margin oracle (vertex enumeration).
  const double tol = cdpr::kFeasibilityTolerance * 300.0;
  const char* names[5] = {"barycenter", "qp", "lp", "optimally_safe", "dykstra"};
  for (double delta : {1e-7, -1e-7, -1e-6, -0.9 * tol, -1.1 * tol}) {
    const Problem pr = three_lines_case(delta);
    const double s_star = max_margin_oracle(pr).best.s;
    CHECK_NEAR(s_star, delta, 1e-11);  // the case is the one intended
    const bool ok_expected = s_star >= -tol;
    const TdaProblem p{pr.W, pr.f, pr.t_min, pr.t_max};
    Status st[5];
    TdaResult res[5] = {TdaResult(8), TdaResult(8), TdaResult(8), TdaResult(8), TdaResult(8)};
    cdpr::BarycenterSolver bary(6, 8);
    cdpr::QpSolver qp(6, 8);
    LpSolver lp(6, 8);
    OptimallySafeSolver os(6, 8);
    cdpr::DykstraSolver dy(6, 8);
    st[0] = bary.solve(p, res[0]);
    st[1] = qp.solve(p, cdpr::QpSettings{}, res[1]);
    st[2] = lp.solve(p, LpSettings{}, res[2]);
    st[3] = os.solve(p, LpSettings{}, res[3]);
    st[4] = dy.solve(p, cdpr::DykstraSettings{}, res[4]);
    std::printf("  margin %+.2e N (tolerance %.1e N):", s_star, tol);
    for (int k = 0; k < 5; ++k) {
      std::printf(" %s %s%s", names[k], cdpr::to_string(st[k]), k < 4 ? "," : "");
      CHECK(st[k] == (ok_expected ? Status::Ok : Status::Infeasible));
      // A message exactly when not Ok, starting with the status ("infeasible: ...").
      CHECK(*res[k].message == '\0' ? st[k] == Status::Ok : st[k] != Status::Ok);
      if (st[k] == Status::Infeasible) CHECK(std::string(res[k].message).rfind("infeasible: ", 0) == 0);
      check_measures(pr, res[k]);
      if (ok_expected) {
        CHECK(res[k].bound_violation == 0.0);  // clamped into the limits
      } else {
        CHECK_NEAR(res[k].bound_violation, -s_star, 1e-3 * std::fabs(s_star));  // the least-violating tensions
      }
    }
    std::printf(" (dykstra: %d iterations)\n", res[4].iterations);
  }
}
