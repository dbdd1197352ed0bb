"""Property-based tests (hypothesis) of the tension distribution over random robots of every
motion pattern, poses, wrenches and limits (issue 11 section 5): equilibrium residual, bounds,
statuses and messages, agreement of the exact methods with independent LP / QP oracles,
the barycenter inside the feasible set, continuity of the barycenter and of SOTDA's intermediate
solution along small pose steps, and the wrench rule. docs/testing.md says how to run the
nightly profile.

Strategies are in tests/property_robots.py. The oracles here use numpy / scipy only: W and w_g
are recomputed from the robot's arrays (and compared with cdpr's), the null space comes from an
SVD, LPs are solved by scipy's HiGHS, the minimum-norm QP by Lawson and Hanson's least-distance
programming through scipy's NNLS, the polygon's centroid by the shoelace formula.

Tolerances. Every one is built from these quantities, computed per case:
  scale  = max(1 N, |t_min|_inf, |t_max|_inf): cdpr's tension scale (tda.hpp);
  FEAS   = cdpr's FEASIBILITY_TOLERANCE (1e-9): a limit exceeded by at most FEAS * scale counts
           as met, and Ok results are clamped into the limits (moving a tension by up to that);
  ORACLE = 1e-9: HiGHS runs with absolute primal / dual feasibility tolerances of 1e-10 on a
           problem whose rows have norm <= sqrt(m) and bounds up to `scale`; we allow 10x for its
           internal scaling, relative to `scale`;
  cond   = cond_2(W), T = max(scale, |t0|): rounding of the tension space t0 = W^+ f, N moves
           tensions by about eps * cond * T (backward-stable QR; cdpr's block elimination
           switches to QR when its pivots spread), and we allow 64 m times that.
"""

from __future__ import annotations

import collections
import json
import os
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, assume, event, given, note, settings
from hypothesis import strategies as st
from scipy.optimize import linprog, nnls

import cdpr
import property_robots as pr
from cdpr.tension.solve import FEASIBILITY_TOLERANCE as FEAS, STATUSES  # not re-exported by the cdpr package

EPS = np.finfo(float).eps
ORACLE = 1e-9
HIGHS = {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10}
EXACT = ("sotda", "barycenter", "qp", "lp", "optimally_safe", "dykstra")
HEURISTIC = ("gradient", "closed_form", "improved_closed_form", "puncture")
assert set(EXACT + HEURISTIC) == set(cdpr.METHODS), cdpr.METHODS
# Python raises ValueError for invalid input: a returned status is one of the others.
RETURNED = tuple(s for s in STATUSES if s != "invalid_input")
# cdpr's rank test (tension_space.hpp): W is singular when some |R_kk| of the QR of W^T is
# <= 1e-10 max |R_kk|. Since sigma_min <= min |R_kk| and max |R_kk| <= sigma_max, a singular
# verdict implies cond(W) >= 1e10, and cond(W) < 1e10 forbids it. Both cond(W) here (SVD) and
# cdpr's |R_kk| carry absolute errors ~ eps sigma_max, i.e. ~ 1e-5 of the threshold 1e-10
# sigma_max: a relative band of 1e-3 around 1e10 covers them.
SINGULAR_COND = 1e10
SINGULAR_BAND = 1e-3

# ---- profiles ------------------------------------------------------------------------------
# CDPR_HYPOTHESIS_PROFILE=nightly selects the nightly budgets (>= 10 000 cases in all, random
# seeds, see docs/testing.md); the default is deterministic (derandomize) for CI. The profiles
# are applied per test (no global settings.load_profile), so other test files are unaffected.
PROFILE = os.environ.get("CDPR_HYPOTHESIS_PROFILE", "default")
if PROFILE not in ("default", "nightly"):
    raise RuntimeError(f"CDPR_HYPOTHESIS_PROFILE: expected 'default' or 'nightly', got {PROFILE!r}")
settings.register_profile("cdpr-default", derandomize=True, database=None, deadline=None, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
settings.register_profile("cdpr-nightly", derandomize=False, database=None, deadline=None, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


def budget(default: int, nightly: int, shrink: bool = True):
    """The settings of one property: `default` examples in CI, `nightly` in the nightly run.
    shrink=False skips minimising in CI only (for properties whose failures are known and pinned:
    shrinking them costs a minute); the nightly run always minimises."""
    extra = {}
    if PROFILE == "default" and not shrink:
        extra["phases"] = (Phase.explicit, Phase.reuse, Phase.generate)
    return settings(settings.get_profile(f"cdpr-{PROFILE}"), max_examples=nightly if PROFILE == "nightly" else default,
                    **extra)


# ---- statistics ----------------------------------------------------------------------------
# What the examples covered, per test: cases run (passed the assumptions), patterns and
# redundancies, statuses, excluded steps. Written as JSON to $CDPR_PROPERTY_STATS if set (the
# nightly run's figures in docs/testing.md come from there), and also given to hypothesis as
# events.
STATS: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)


def count(test: str, label: str) -> None:
    STATS[test][label] += 1
    event(label)


@pytest.fixture(scope="module", autouse=True)
def _write_stats():
    yield
    path = os.environ.get("CDPR_PROPERTY_STATS")
    if path:
        with open(path, "w") as fh:
            json.dump({"profile": PROFILE, "tests": {k: dict(sorted(v.items())) for k, v in sorted(STATS.items())}},
                      fh, indent=1)


# ---- helpers -------------------------------------------------------------------------------
def tension_space(W: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """t0 = pinv(W) f and an orthonormal basis of null(W), from the SVD (any orientation)."""
    _, s, Vt = np.linalg.svd(W)
    return np.linalg.pinv(W) @ f, Vt[len(s):].T


class Problem:
    """W t = f, lo <= t <= hi at a case's pose, with W and w_g from the arrays (checked against
    cdpr's) and the tolerances of the module docstring."""

    def __init__(self, case: pr.Case):
        spec, robot = case.spec, case.robot
        self.W = robot.wrench_matrix(case.pose)
        self.W_here = spec.wrench_matrix(case.pose)
        self.w_g = robot.gravity_wrench(case.pose)
        self.f = -(np.asarray(case.wrench, float) + self.w_g)
        self.lo, self.hi = robot.t_min, robot.t_max
        self.m, self.n = self.W.shape[1], self.W.shape[0]
        self.scale = max(1.0, np.abs(self.lo).max(), np.abs(self.hi).max())
        s = np.linalg.svd(self.W, compute_uv=False)
        self.cond = s[0] / s[-1] if s[-1] > 0 else np.inf
        self.min_length = spec.min_length(case.pose)
        self.t0, self.N = tension_space(self.W, self.f)
        self.T = max(self.scale, np.linalg.norm(self.t0)) if np.isfinite(self.cond) else self.scale
        self.rounding = 64 * self.m * EPS * self.cond * self.T  # tension-space rounding (N)
        self.band = (FEAS + ORACLE) * self.scale + self.rounding  # feasibility: either verdict inside it

    @property
    def well_posed(self) -> bool:
        """W of full rank by a margin (cond < 1e8: two decades inside cdpr's rank test) and no
        cable near zero length: the cases where every tolerance above is meaningful."""
        return self.cond < 1e8 and self.min_length > 1e-6

    def residual(self, t: np.ndarray) -> float:
        return float(np.linalg.norm(self.W @ t - self.f))

    def residual_rounding(self, t: np.ndarray) -> float:
        """Rounding of |W t - f| in floating point: each row is a dot product of m + 1 terms,
        |fl(x) - x| <= gamma_{m+1} (|W| |t| + |f|), gamma_k = k eps / (1 - k eps)."""
        k = self.m + 1
        gamma = k * EPS / (1 - k * EPS)
        return 4 * gamma * float(np.linalg.norm(np.abs(self.W) @ np.abs(t) + np.abs(self.f)))

    def equilibrium_tolerance(self, t: np.ndarray) -> float:
        """|W t - f| an exact method may leave on an Ok result: the clamp into the limits moves
        each tension by up to FEAS * scale (|W| sqrt(m) times that), plus the rounding of t itself
        (|W| x the tension-space rounding) and of the product."""
        W2 = np.linalg.norm(self.W, 2)
        return W2 * (np.sqrt(self.m) * FEAS * self.scale + self.rounding) + self.residual_rounding(t)

    def margin(self) -> tuple[float, np.ndarray] | None:
        """The oracle: max s s.t. W t = f, lo + s <= t <= hi - s (HiGHS); None when W t = f has
        no solution at all (singular W with f outside its range). Returns (s*, duals) with the
        duals' 1-norm used in the optimum's sensitivity."""
        m = self.m
        c = np.r_[np.zeros(m), -1.0]
        A_ub = np.block([[-np.eye(m), np.ones((m, 1))], [np.eye(m), np.ones((m, 1))]])
        b_ub = np.r_[-self.lo, self.hi]
        A_eq = np.c_[self.W, np.zeros(self.n)]
        res = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=self.f, bounds=[(None, None)] * (m + 1),
                      method="highs", options=HIGHS)
        if res.status != 0:
            return None
        duals = np.r_[res.ineqlin.marginals, res.eqlin.marginals]
        return -res.fun, duals

    def min_sum(self) -> tuple[float, float] | None:
        """The oracle LP: min sum(t) s.t. W t = f, lo <= t <= hi (HiGHS): (optimum, |duals|_1)."""
        res = linprog(np.ones(self.m), A_eq=self.W, b_eq=self.f, bounds=list(zip(self.lo, self.hi)), method="highs",
                      options=HIGHS)
        if res.status != 0:
            return None
        duals = np.r_[res.eqlin.marginals, res.lower.marginals, res.upper.marginals]
        return res.fun, float(np.abs(duals).sum())

    def min_norm(self) -> tuple[np.ndarray, float] | None:
        """The oracle QP: the minimum 2-norm t with W t = f, lo <= t <= hi, by least-distance
        programming (Lawson & Hanson, ch. 23): t = t0 + N lam with t0 orthogonal to N, so
        |t|^2 = |t0|^2 + |lam|^2 and the problem is min |lam| s.t. G lam >= h with G = [N; -N],
        h = [lo - t0; t0 - hi]; its dual is the NNLS min |E u - e|, u >= 0, E = [G^T; h^T],
        e = [0; 1], and lam = -res[:r] / res[r] for res = E u - e (empty set when res = 0).
        Returns (t, sigma): sigma = the smallest singular value of the active constraint rows,
        which bounds the solution's sensitivity to a shift of the bounds (dt <= dshift / sigma)."""
        r = self.N.shape[1]
        if r == 0:
            inside = np.all(self.t0 >= self.lo - self.band) and np.all(self.t0 <= self.hi + self.band)
            return (self.t0, 1.0) if inside else None
        G = np.vstack([self.N, -self.N])
        h = np.r_[self.lo - self.t0, self.t0 - self.hi]
        E = np.vstack([G.T, h[None, :]])
        e = np.zeros(r + 1)
        e[-1] = 1.0
        u, _ = nnls(E, e, maxiter=50 * E.shape[1])
        res = E @ u - e
        if abs(res[-1]) < 1e-12:
            return None
        lam = -res[:r] / res[-1]
        t = self.t0 + self.N @ lam
        active = np.flatnonzero(np.minimum(t - self.lo, self.hi - t) <= 1e-9 * self.scale)
        sigma = 1.0 if active.size == 0 else np.linalg.svd(self.N[active], compute_uv=False)[-1] \
            if active.size <= r else 0.0
        return t, float(sigma)


def feasible_verdict(p: Problem, margin: float | None) -> bool | None:
    """True (feasible), False (infeasible) or None (inside the band: either verdict accepted)."""
    if margin is None:
        return False
    if margin > p.band:
        return True
    if margin < -p.band:
        return False
    return None


def describe(case: pr.Case) -> str:
    s = case.spec
    return (f"{s.pattern} m={s.m} r={s.r} kind={s.kind} {s.defect}\n exit_points={s.exit_points.tolist()}\n"
            f" anchor_points={None if s.anchor_points is None else s.anchor_points.tolist()}\n"
            f" t_min={s.t_min.tolist()} t_max={s.t_max.tolist()} mass={s.mass} com={s.com.tolist()}\n"
            f" home={s.home_pose.tolist()} pose={case.pose.tolist()} wrench={case.wrench.tolist()}")


def unsupported(method: str, r: int) -> bool:
    """Method / redundancy pairs cdpr refuses with ValueError: SOTDA needs r >= 1 (its message
    says so, documented in the error); qp, lp and optimally_safe refuse r = 0 (a product gap,
    tested on its own by test_every_method_solves_a_unique_tension_set_or_says_why)."""
    return r == 0 and method in ("sotda", "qp", "lp", "optimally_safe")


# ---- 1. every method, every status ------------------------------------------------------------
@budget(default=100, nightly=2500)
@given(pr.cases())
def test_every_result_is_consistent(case):
    """For every method: a documented status; a message exactly when the status is not ok;
    finite tensions; `residual` and `bound_violation` equal to the values recomputed here; ok
    within the limits (to FEAS * scale); ok from an exact method in equilibrium; singular with
    zero tensions and only where W is rank-deficient or a cable has zero length."""
    note(describe(case))
    p = Problem(case)
    T = "every_result"
    count(T, "cases")
    count(T, f"{case.spec.pattern} r={case.spec.r}")
    count(T, f"kind {case.spec.kind}")
    # The geometry cdpr computes is the one of conventions.md (rounding: a few eps per entry).
    np.testing.assert_allclose(p.W, p.W_here, rtol=0, atol=1e-13)
    np.testing.assert_allclose(p.w_g, case.spec.gravity_wrench(case.pose), rtol=0,
                               atol=1e-12 * max(1.0, case.spec.mass))
    tda = cdpr.TensionDistribution(case.robot)
    for method in cdpr.METHODS:
        if unsupported(method, case.spec.r):
            with pytest.raises(ValueError, match=method):
                tda.solve(case.pose, case.wrench, method)
            continue
        sol = tda.solve(case.pose, case.wrench, method)
        count(T, f"{method}: {sol.status}")
        assert sol.status in RETURNED, (method, sol.status)
        assert (sol.message == "") == (sol.status == "ok"), (method, sol.status, sol.message)
        t = sol.tensions
        assert t.shape == (p.m,) and np.all(np.isfinite(t)), (method, t)
        # residual = |W t - f| to the rounding of the product (a 1e-3 N error in any tension
        # moves |W t - f| by ~1e-3 |u_i| >> this)
        assert abs(sol.residual - p.residual(t)) <= p.residual_rounding(t), (method, sol.residual, p.residual(t))
        viol = max(0.0, float(np.max(np.maximum(p.lo - t, t - p.hi))))
        assert sol.bound_violation == pytest.approx(viol, rel=0, abs=4 * EPS * p.scale), method
        if sol.status == "singular":
            assert np.all(t == 0.0), method
            assert p.cond >= SINGULAR_COND * (1 - SINGULAR_BAND) or p.min_length <= 1e-9, (method, p.cond, p.min_length)
        if p.cond < SINGULAR_COND * (1 - SINGULAR_BAND) and p.min_length > 1e-9:
            assert sol.status != "singular", (method, sol.message, p.cond)
        if sol.status == "ok":
            tol = FEAS * p.scale
            assert np.all(t >= p.lo - tol) and np.all(t <= p.hi + tol), (method, viol)
            if method in EXACT:
                assert p.residual(t) <= p.equilibrium_tolerance(t), (method, p.residual(t), p.equilibrium_tolerance(t))


def test_every_method_solves_a_unique_tension_set_or_says_why():
    """r = 0 (m = n): W is square and t = W^-1 f is the only equilibrium. Every method should
    return it (ok or infeasible), or refuse with a message that says why: qp, lp and
    optimally_safe need redundancy (m > n) and must say so, not a bare "invalid input";
    barycenter, dykstra and the heuristics solve it."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cdpr.RobotWarning)
        robot = cdpr.Robot.from_arrays([[-1, 0, 1], [1, 0, 1]], None, t_min=1.0, t_max=100.0, ES=1e4, mass=1.0,
                                       motion_pattern="2T", home_pose=[0.0, 0.0])
    t_expected = np.linalg.solve(robot.wrench_matrix(robot.home_pose), -robot.gravity_wrench(robot.home_pose))
    problems = []
    for method in cdpr.METHODS:
        try:
            sol = cdpr.solve(robot, robot.home_pose, [0.0, 0.0], method)
        except ValueError as e:
            reason = str(e).split(":", 1)[1].strip()
            if reason in ("", "invalid input"):
                problems.append(f"{method}: {e}")
            continue
        if sol.status == "ok" and np.abs(sol.tensions - t_expected).max() > 1e-9 * 100:
            problems.append(f"{method}: {sol.tensions} != {t_expected}")
    assert not problems, problems


# ---- 2. the exact methods agree with the LP oracle ------------------------------------------
@budget(default=100, nightly=2500)
@given(pr.cases())
def test_exact_methods_agree_on_feasibility(case):
    """barycenter, qp, lp, optimally_safe, dykstra and sotda say ok iff the oracle's largest
    margin s* is >= 0, with a band of +-(FEAS + ORACLE) scale + rounding where either verdict is
    accepted. optimally_safe's margin is s* (ok) and its infeasible tensions the least-violating
    ones (bound_violation = -s*); both to (1 + |duals|_1) x the band (LP sensitivity: a shift
    delta of the constraints moves the optimum by at most |duals|_1 delta)."""
    note(describe(case))
    p = Problem(case)
    assume(p.well_posed)
    out = p.margin()
    assert out is not None  # W has full rank: W t = f always has solutions, so s* exists
    s_star, duals = out
    verdict = feasible_verdict(p, s_star)
    T = "feasibility"
    count(T, "cases")
    count(T, f"{case.spec.pattern} r={case.spec.r}")
    count(T, f"oracle: {'band' if verdict is None else 'feasible' if verdict else 'infeasible'}")
    tda = cdpr.TensionDistribution(case.robot)
    sens = (1.0 + np.abs(duals).sum()) * p.band
    for method in EXACT:
        if unsupported(method, case.spec.r):
            continue
        sol = tda.solve(case.pose, case.wrench, method)
        if method == "dykstra" and sol.status == "not_converged":
            # an abstention, not a verdict; test_dykstra_converges_on_feasible_cases asks more
            count(T, f"dykstra not_converged, oracle {verdict}")
            continue
        if verdict is not None:
            assert (sol.status == "ok") == verdict, (method, sol.status, sol.message, s_star, p.band)
        if method == "optimally_safe":
            if sol.status == "ok":
                assert abs(sol.margin - s_star) <= sens, (sol.margin, s_star, sens)
            elif sol.status == "infeasible":
                assert abs(sol.bound_violation + s_star) <= sens, (sol.bound_violation, s_star, sens)


@budget(default=80, nightly=2000)
@given(pr.cases(r_min=1))
def test_qp_and_lp_optima_match_independent_solvers(case):
    """On feasible cases: QP's tensions are the minimum-norm point of the oracle (NNLS), to
    (FEAS + ORACLE) scale (1 + sqrt(k) / sigma) + rounding (a shift delta of k active bounds
    moves the projection by <= sqrt(k) delta / sigma, sigma the smallest singular value of the
    active rows of N; cases with sigma < 1e-3 or more than r active bounds are degenerate and
    skipped); LP's sum of tensions (its 1-norm: t >= t_min >= 0) is linprog's optimum to
    (1 + |duals|_1) x the band."""
    note(describe(case))
    p = Problem(case)
    assume(p.well_posed)
    s_star, _ = p.margin()
    assume(s_star > p.band)
    tda = cdpr.TensionDistribution(case.robot)
    qp = tda.solve(case.pose, case.wrench, "qp")
    assert qp.status == "ok", qp.message
    t_ref, sigma = p.min_norm()
    assume(sigma >= 1e-3)
    k = int(np.sum(np.minimum(t_ref - p.lo, p.hi - t_ref) <= 1e-9 * p.scale))
    T = "qp_lp_optima"
    count(T, "cases")
    count(T, f"{case.spec.pattern} r={case.spec.r}")
    count(T, f"QP active bounds {k}")
    tol = (FEAS + ORACLE) * p.scale * (1 + np.sqrt(k) / sigma) + p.rounding
    assert np.abs(qp.tensions - t_ref).max() <= tol, (np.abs(qp.tensions - t_ref).max(), tol, k, sigma)
    lp_ref, lp_duals = p.min_sum()
    lp = tda.solve(case.pose, case.wrench, "lp")
    assert lp.status == "ok", lp.message
    tol_lp = (1 + lp_duals) * p.band + p.residual_rounding(lp.tensions)
    assert abs(lp.tensions.sum() - lp_ref) <= tol_lp, (lp.tensions.sum(), lp_ref, tol_lp)


@budget(default=50, nightly=1500)
@given(pr.cases(r_min=1))
def test_dykstra_converges_on_feasible_cases(case):
    """On feasible cases (s* > band, W well conditioned) Dykstra's alternating projections say
    ok and return the projection of t_ref = 0, i.e. the QP oracle's point. Its stopping rule
    (step < 1e-13 scale) bounds the error only through the unknown linear convergence rate, so
    the comparison is to 1e-6 scale: 1e-3 N on a 1000 N robot, far below any physical effect and
    far above what converged runs give (~1e-11 scale). The hard cases are nearly symmetric
    plausible robots whose projection has several cables at or near t_min, where plain Dykstra
    needs more sweeps than the cap of 20 000 (docs/testing.md, "Cases the properties pin")."""
    note(describe(case))
    p = Problem(case)
    assume(p.well_posed)
    s_star, _ = p.margin()
    assume(s_star > p.band)
    count("dykstra", "cases")
    count("dykstra", f"{case.spec.pattern} r={case.spec.r}")
    dk = cdpr.TensionDistribution(case.robot).solve(case.pose, case.wrench, "dykstra")
    count("dykstra", f"status {dk.status}")
    assert dk.status == "ok", (dk.message, dk.iterations, dk.bound_violation, s_star)
    t_ref, _ = p.min_norm()
    assert np.abs(dk.tensions - t_ref).max() <= 1e-6 * p.scale, np.abs(dk.tensions - t_ref).max()


# ---- 3. the barycenter is inside the set ------------------------------------------------------
@budget(default=80, nightly=2000)
@given(pr.cases())
def test_barycenter_is_inside_the_feasible_set(case):
    """feasible_set(...).barycenter_tensions lie within the limits and hold the platform; for
    r = 2 they are the area centroid of fs.vertices (shoelace, here), for r = 1 the midpoint of
    the segment, for r >= 3 a convex combination of the vertices; the barycenter method returns
    the same tensions; the set's vertices are feasible and (r = 2) counter-clockwise."""
    note(describe(case))
    p = Problem(case)
    assume(p.well_posed)
    fs = cdpr.feasible_set(case.robot, case.pose, case.wrench)
    assume(fs.status == "ok")
    T = "barycenter_inside"
    count(T, "cases")
    count(T, f"{case.spec.pattern} r={case.spec.r} {fs.shape}")
    tol = FEAS * p.scale
    tb = fs.barycenter_tensions
    assert np.all(tb >= p.lo - tol) and np.all(tb <= p.hi + tol)
    assert p.residual(tb) <= p.equilibrium_tolerance(tb)
    r = case.spec.r
    bary = cdpr.solve(case.robot, case.pose, case.wrench, "barycenter")
    if r == 0:  # the unique solution, no vertices
        np.testing.assert_allclose(tb, p.t0, rtol=0, atol=p.rounding + tol)
        assert bary.status == "ok"
        np.testing.assert_array_equal(bary.tensions, tb)
        return
    V = fs.vertices
    # the vertices' tensions are feasible, in equilibrium, and t0 + N lam of fs's own basis
    assert np.all(fs.tensions >= p.lo - tol) and np.all(fs.tensions <= p.hi + tol)
    np.testing.assert_allclose(fs.tensions, fs.tensions_at(V), rtol=0, atol=tol + p.rounding)
    # N spans null(W) to the tension-space rounding (eps cond(W) |W| per entry, 64 m x that: a
    # block-elimination basis carries cond(W_B), QR's the m n eps of Householder)
    assert np.abs(p.W @ fs.N).max() <= 64 * p.m * EPS * p.cond * np.linalg.norm(p.W, 2)
    if r == 1:
        assert V.shape == (2, 1)
        np.testing.assert_allclose(fs.barycenter, V.mean(axis=0), rtol=0, atol=4 * EPS * np.abs(V).max())
    elif r == 2 and fs.shape == "polygon":
        x, y = V[:, 0], V[:, 1]
        cross = x * np.roll(y, -1) - np.roll(x, -1) * y
        area = cross.sum() / 2
        assert area > 0  # counter-clockwise
        c = np.array([((x + np.roll(x, -1)) * cross).sum(), ((y + np.roll(y, -1)) * cross).sum()]) / (6 * area)
        # rounding of the shoelace sums: k terms of size |V|^3 (and the area's k terms of |V|^2
        # scaling c), divided by 6 area: ~ k eps |V|^3 / area; 64x for the constants
        ctol = 64 * len(V) * EPS * np.abs(V).max() ** 3 / area
        assert np.abs(fs.barycenter - c).max() <= ctol, (fs.barycenter, c, ctol)
        assert fs.area == pytest.approx(area, rel=1e-9)
    elif r == 2:
        np.testing.assert_allclose(fs.barycenter, V.mean(axis=0), rtol=0, atol=4 * EPS * np.abs(V).max() + tol)
    elif r >= 3:
        # inside the convex hull of the vertices: a convex combination (an LP) reproduces it
        k = len(V)
        res = linprog(np.zeros(k), A_eq=np.vstack([V.T, np.ones((1, k))]), b_eq=np.r_[fs.barycenter, 1.0],
                      bounds=[(0, None)] * k, method="highs")
        assert res.status == 0
    assert bary.status == "ok"
    np.testing.assert_array_equal(bary.tensions, tb)


# ---- 4. continuity along small pose steps -------------------------------------------------------
STEP = 1e-4  # m and rad: the largest component of one step of the path
STEPS = 25
H = 0.1      # finite-difference step, in steps


@st.composite
def paths(draw, r_values):
    """An interior case (s* at both ends of the path > max(1 N, 1 % of the smallest range)),
    a straight path of STEPS steps from its pose, a direction with |dX|_inf = STEP, SOTDA's
    nu, dw_e and d."""
    case = draw(pr.cases(r_min=min(r_values), r_max=max(r_values), kinds=["plausible"]))
    assume(case.spec.r in r_values)
    n = case.spec.n
    v = np.array(draw(st.lists(st.floats(-1, 1), min_size=n, max_size=n)))
    assume(np.abs(v).max() > 0.1)
    delta = STEP * v / np.abs(v).max()
    nu = draw(st.floats(0.05, 0.95))
    dwe = np.array(draw(st.lists(st.floats(-1, 1), min_size=n, max_size=n))) * 20.0
    force = {"3R3T": [0, 1, 2], "1R2T": [0, 1], "3T": [0, 1, 2], "2T": [0, 1]}[case.spec.pattern]
    assume(np.abs(dwe[force]).max() > 1.0)
    d = np.array(draw(st.lists(st.floats(-1, 1), min_size=3, max_size=3)))
    if case.spec.pattern in ("1R2T", "2T"):
        d[1] = 0.0
    assume(np.abs(d).max() > 0.1)
    return case, delta, nu, dwe, d


def interior(case: pr.Case, delta: np.ndarray) -> bool:
    """The path's ends have a margin > max(1 N, 1 % of the smallest range) (oracle LP)."""
    need = max(1.0, 0.01 * float((case.robot.t_max - case.robot.t_min).min()))
    for pose in (case.pose, case.pose + STEPS * delta):
        p = Problem(pr.Case(case.spec, case.robot, pose, case.wrench))
        out = p.margin() if p.well_posed else None
        if out is None or out[0] <= need:
            return False
    return True


def step_bounds(values: np.ndarray, minus: np.ndarray, plus: np.ndarray, scale: float) -> np.ndarray:
    """The largest change each step of the path may make (N), from finite differences at the
    nodes. At node k the slope is min(|t(k + H) - t(k)|, |t(k) - t(k - H)|)_inf / H (N per
    step; the smaller one-sided difference, so that a jump within H of the node does not inflate
    it). On a step where t is C^1, |dt| <= max over the step of |t'|, which we bound by twice
    the larger of the two end slopes (the slope may change by 100 % over 0.1 mm), plus a floor
    of 2 FEAS scale: tensions are only defined to the feasibility tolerance (Ok results are
    clamped). A jump of a fraction of a newton between slopes of ~0.01 N per step fails."""
    slope = np.minimum(np.abs(plus - values).max(axis=1), np.abs(values - minus).max(axis=1)) / H
    return 2.0 * np.maximum(slope[:-1], slope[1:]) + 2 * FEAS * scale


def path_poses(case, delta):
    k = np.arange(STEPS + 1)[:, None]
    nodes = case.pose + k * delta
    return nodes, nodes - H * delta, nodes + H * delta


def _continuity_barycenter(data):
    case, delta, *_ = data
    note(describe(case) + f"\n delta={delta.tolist()}")
    assume(interior(case, delta))
    nodes, minus, plus = path_poses(case, delta)
    tda = cdpr.TensionDistribution(case.robot)
    out = [tda.solve_path(q, case.wrench, "barycenter") for q in (nodes, minus, plus)]
    for o in out:
        assert set(o.status) == {"ok"}, o.message
    t, tm, tp = (o.tensions for o in out)
    scale = max(1.0, np.abs(case.robot.t_max).max())
    allowed = step_bounds(t, tm, tp, scale)
    steps = np.abs(np.diff(t, axis=0)).max(axis=1)
    shapes = [cdpr.feasible_set(case.robot, q, case.wrench).shape for q in nodes] if case.spec.r == 2 else []
    bad = [k for k in range(STEPS) if steps[k] > allowed[k] and not (shapes and shapes[k] != shapes[k + 1])]
    T = f"barycenter_continuity r{'>=3' if case.spec.r >= 3 else '<=2'}"
    count(T, "cases")
    count(T, f"{case.spec.pattern} r={case.spec.r}")
    STATS[T]["steps"] += STEPS
    STATS[T]["steps excluded: shape changed"] += sum(1 for k in range(STEPS) if shapes and shapes[k] != shapes[k + 1])
    ratio = float((steps / allowed).max())
    count(T, f"largest step / bound: {'<0.6' if ratio < 0.6 else '0.6-1' if ratio <= 1 else '>1 (fails)'}")
    STATS[T]["steps failed"] += len(bad)
    assert not bad, [(k, steps[k], allowed[k]) for k in bad]


@budget(default=40, nightly=800)
@given(paths((0, 1, 2)))
def test_barycenter_is_continuous_along_small_pose_steps(data):
    """r <= 2: the barycenter (unique solution, segment midpoint, area centroid) changes by at
    most the finite-difference bound of step_bounds on every step of a path in the interior of
    the feasible workspace (where the set's shape cannot change: it contains a ball)."""
    _continuity_barycenter(data)


@budget(default=25, nightly=800)
@given(paths((3, 4)))
def test_barycenter_is_continuous_along_small_pose_steps_r3(data):
    """r >= 3: the same property. The volume centroid is continuous; the vertices' mean, which
    jumps when the vertex count changes, fails it."""
    _continuity_barycenter(data)


def _continuity_sotda(data):
    case, delta, nu, dwe, d = data
    note(describe(case) + f"\n delta={delta.tolist()} nu={nu} small_wrench={dwe.tolist()} d={d.tolist()}")
    assume(interior(case, delta))
    nodes, minus, plus = path_poses(case, delta)
    tda = cdpr.TensionDistribution(case.robot)
    opts = dict(nu=nu, small_wrench=dwe, direction=d)
    sols = [tda.solve(q, case.wrench, "sotda", **opts) for q in nodes]
    for s in sols:
        assert s.status == "ok", s.message
    tm = tda.solve_path(minus, case.wrench, "sotda", **opts).tensions
    tp = tda.solve_path(plus, case.wrench, "sotda", **opts).tensions
    t = np.array([s.tensions for s in sols])
    scale = max(1.0, np.abs(case.robot.t_max).max())
    allowed = step_bounds(t, tm, tp, scale)
    steps = np.abs(np.diff(t, axis=0)).max(axis=1)
    T = f"sotda_continuity r{'>=3' if case.spec.r >= 3 else '<=2'}"
    count(T, "cases")
    count(T, f"{case.spec.pattern} r={case.spec.r}")
    STATS[T]["steps"] += STEPS
    bad = []
    for k in range(STEPS):
        a, b = sols[k].sotda.candidates, sols[k + 1].sotda.candidates
        # Did the SO candidate switch from A (at k) to B (at k + 1)? Candidates are followed
        # from pose to pose by their tensions (vertices move by ~ the slope per step).
        A, B = a.chosen, b.chosen
        pred_B = int(np.argmin(np.abs(a.tensions - b.tensions[B]).max(axis=1)))
        succ_A = int(np.argmin(np.abs(b.tensions - a.tensions[A]).max(axis=1)))
        switched = pred_B != A
        if switched:
            STATS[T]["steps with an SO switch"] += 1
        if steps[k] <= allowed[k]:
            continue
        if sols[k].sotda.fallback_used != sols[k + 1].sotda.fallback_used:
            STATS[T]["steps excluded: candidate set changed (fallback)"] += 1
            continue
        if switched:
            # A genuine tie of the real-time rule: the two |d^T dp| differ at k by less than
            # their first-order change over the step, plus the rule's own tie tolerance (1e-9
            # relative, sotda.cpp's kTieTolerance: "the first of least |d^T dp|").
            gap = abs(abs(a.directional_displacements[pred_B]) - abs(a.directional_displacements[A]))
            change = abs(abs(b.directional_displacements[B]) - abs(a.directional_displacements[pred_B])) + abs(abs(b.directional_displacements[succ_A]) - abs(a.directional_displacements[A]))
            floor = 2e-9 * max(np.abs(a.directional_displacements).max(), np.abs(b.directional_displacements).max()) + 1e3 * EPS * np.abs(a.directional_displacements).max()
            if gap <= change + floor:
                STATS[T]["steps excluded: tie switch (jump)"] += 1
                continue
            bad.append((k, "switch without a tie", steps[k], allowed[k], gap, change))
        else:
            bad.append((k, "jump", steps[k], allowed[k]))
    STATS[T]["steps failed"] += len(bad)
    assert not bad, bad


@budget(default=40, nightly=800)
@given(paths((1, 2)))
def test_sotda_is_continuous_along_small_pose_steps(data):
    """r = 1, 2, nu in (0, 1): t_IS changes by at most the bound of step_bounds on every step,
    except where the stiffness-oriented candidate switches between two candidates whose
    |d^T dp| differ by less than their first-order change over the step (a tie of the
    real-time rule, detected from sol.sotda.candidates and counted as an event), or where the
    candidate set itself changes (no vertex with a cable at t_max: the documented fallback)."""
    _continuity_sotda(data)


@budget(default=15, nightly=500)
@given(paths((3, 4)))
def test_sotda_is_continuous_along_small_pose_steps_r3(data):
    """r >= 3: the same property; t_IS inherits the barycenter's jumps."""
    _continuity_sotda(data)


# ---- 4b. continuity through symmetric poses ------------------------------------------------------
@budget(default=10, nightly=300)
@given(pr.symmetric_cases(), st.sampled_from([1e-11, 1e-10, 1e-9]),
       st.lists(st.floats(-1, 1), min_size=6, max_size=6))
def test_barycenter_is_continuous_through_a_symmetric_pose(case, step, direction):
    """r = 3, 4 on mirror-symmetric robots: 21 steps of `step` (m and rad, along a drawn
    direction) through the symmetric home pose, where bounds coincide and the steps split the
    degenerate vertices into clusters of size ~step. Each step moves the barycenter by at most
    1e-6 N plus 1e4 N per m (rad) times the step, well above its slope; a decomposition misled by
    the clusters jumps by newtons."""
    v = np.asarray(direction)
    assume(np.abs(v).max() > 0.1)
    delta = step * v / np.abs(v).max()
    note(describe(case) + f"\n delta={delta.tolist()}")
    home = case.pose
    fs0 = cdpr.feasible_set(case.robot, home, np.zeros(6))
    assume(fs0.status == "ok" and fs0.dimension == case.spec.r)
    tda = cdpr.TensionDistribution(case.robot)
    out = tda.solve_path(home + np.arange(-10, 11)[:, None] * delta, np.zeros(6), "barycenter")
    assert set(out.status) == {"ok"}, out.message
    steps = np.abs(np.diff(out.tensions, axis=0)).max(axis=1)
    T = "barycenter_continuity symmetric"
    count(T, f"r={case.spec.r}")
    count(T, f"step {step:g}")
    assert steps.max() <= 1e-6 + 1e4 * step, steps.max()


# ---- 4c. settle keeps an equilibrium, whatever the stiffness and inertia ----------------------
@budget(default=8, nightly=300)
@given(pr.cases(patterns=("3R3T",), kinds=["plausible"]), st.floats(3.0, 6.0), st.floats(-3.0, 0.0),
       st.floats(0.0, 1.0))
def test_settle_keeps_an_equilibrium_whatever_the_stiffness_and_inertia(case, log_es, log_inertia, zeta):
    """A platform started at rest where its cables hold it (the barycenter's tensions at home
    under gravity) stays there, to round-off, with settle's defaults: E S from 1e3 to 1e6 N,
    inertias from 1e-3 to 1 of the template's, damping ratio 0 to 1. (A fixed 0.25 ms step let a
    light platform on stiff cables settle 0.5 mm away.)"""
    base = case.robot
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cdpr.RobotWarning)
        robot = base.replace(ES=10.0**log_es, inertia=np.eye(3) * max(base.mass * 0.01 * 10.0**log_inertia, 1e-6))
    home = robot.home_pose
    sol = cdpr.solve(robot, home, np.zeros(6), "barycenter")
    assume(sol.status == "ok")
    note(describe(case) + f"\n ES={10.0**log_es:g} inertia={robot.inertia[0, 0]:g} zeta={zeta:g}")
    x = cdpr.settle(robot, home, sol.tensions, np.zeros(6), duration=0.05, damping_ratio=zeta)
    count("settle_equilibrium", f"ES 1e{int(log_es)}")
    # round-off of the cable law and of 0.05 s of steps: far below 1e-9 m
    assert np.abs(x - home).max() <= 1e-9, x - home


# ---- pinned failures ---------------------------------------------------------------------------
# The minimised cases hypothesis found, as plain tests so that CI runs them every time (an
# @example that fails would stop the property before its random phase). Built inside the test
# (a robot held by a module global outlives nanobind's module at exit and is reported as leaked).
def _dykstra_cap():
    """ROWC's crossed layout, the platform box off-centre by 0.2 mm, t in [0, 6] N, at home
    without external wrench: s* = 0.46 N, yet Dykstra stops at its cap of 20 000 sweeps (it
    converges after 20 115) with t_min violated by 2.5e-4 N."""
    corners = np.array([(-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, -1),
                        (1, 1, -1)], float)
    b = corners * [1, 1, -1] * [0.25, 0.25, 0.1875] + [0.0001953125, 0.0001953125, 0.000146484375]
    return pr.case_from("3R3T", corners * [2.0, 1.5, 1.0] + [0, 0, 1], b, t_min=0.0, t_max=6.0, mass=1.0,
                        home_pose=[0.0, 0.0, 1.0, 0.0, 0.0, 0.0])


def _optimally_safe_singular():
    """A 3T robot with five cables (a tetrahedron of cube corners plus one top corner, W of
    condition number 1.3 everywhere near), t in [0, 20] N, mass 1 kg, no external wrench, 1 um
    from the centre along (-1, -1, -1): the set is a polygon with margin s* = 5.75 N, yet
    optimally_safe says "singular: the wrench matrix W is rank deficient" with tensions that
    violate t_min by 4.85 N (documented: singular gives zeros). Offsets of 1e-8 to 1e-6 m along
    that ray do it, 0 and 1e-9, 1e-5 m and more do not (a degenerate LP: several bounds meet at
    the optimum); qp and lp inherit it through their least-violating fallback when t_max < 5 N."""
    d = 1e-6
    return pr.case_from("3T", [[-1, -1, 2], [1, 1, 2], [1, -1, 0], [-1, 1, 0], [1, -1, 2]], None, t_min=0.0,
                        t_max=20.0, mass=1.0, home_pose=[0.0, 0.0, 1.0], pose=[-d, -d, 1.0 - d])


def _r3_path(half, plat, t_max, pose):
    """ROWC's crossed layout plus a ninth cable from the middle of a top edge (r = 3), t in
    [0, t_max], no external wrench, turning about z by STEP per step; SOTDA with nu = 0.5,
    dw_e = 20 N along z, d = z."""
    corners = np.array([(-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, -1),
                        (1, 1, -1), (0, -1, 1)], float)
    b = corners * [1, 1, -1] * plat
    b[8] = [0.5 * plat[0], -plat[1], -plat[2]]
    case = pr.case_from("3R3T", corners * half + [0, 0, 1], b, t_min=0.0, t_max=t_max, mass=1.0,
                        home_pose=[0.0, 0.0, 1.0, 0.0, 0.0, 0.0], pose=pose)
    return case, np.array([0.0, 0, 0, 0, 0, STEP]), 0.5, np.array([0.0, 0, 20, 0, 0, 0]), np.array([0.0, 0, 1])



# One run each, inside hypothesis (the properties use note() and assume()), without shrinking.
pinned = settings(settings.get_profile("cdpr-default"), max_examples=1, phases=(Phase.generate,))


@pinned
@given(st.just(None))
def test_pinned_dykstra_reaches_its_cap_on_a_feasible_case(_):
    """test_dykstra_converges_on_feasible_cases, minimised (product defect, see the docstring)."""
    test_dykstra_converges_on_feasible_cases.hypothesis.inner_test(_dykstra_cap())


@pinned
@given(st.just(None))
def test_pinned_optimally_safe_says_singular_on_a_full_rank_w(_):
    """test_every_result_is_consistent (and test_exact_methods_agree_on_feasibility), minimised
    from the nightly run (product defect, see _optimally_safe_singular)."""
    test_every_result_is_consistent.hypothesis.inner_test(_optimally_safe_singular())


@pinned
@given(st.just(None))
def test_pinned_optimally_safe_agrees_on_feasibility(_):
    test_exact_methods_agree_on_feasibility.hypothesis.inner_test(_optimally_safe_singular())


@pinned
@given(st.just(None))
def test_pinned_r3_barycenter_jump(_):
    """A 0.1 mrad step where the vertex count goes 12 -> 10: the vertices' mean jumps 0.72 N
    there (t_max = 9 N), the volume centroid moves 0.007 N."""
    _continuity_barycenter(_r3_path([1.0, 0.75, 1.0], [0.28125, 0.1875, 0.125], 9.0, [0.075, 0, 1, 0, 0, 0]))


@pinned
@given(st.just(None))
def test_pinned_r3_sotda_jump(_):
    """A 0.1 mrad step where SOTDA's t_IS (nu = 0.5) on the vertices' mean would jump 3.46 N
    (t_max = 63 N: (1 - nu) times that mean's jump; the SO candidate does not switch)."""
    _continuity_sotda(_r3_path([1.5, 1.0, 1.0], [0.25, 0.25, 0.125], 63.0, [0.0, 0, 1, 0, 0, 0]))


# ---- 5. the wrench rule -----------------------------------------------------------------------
WRENCH_NAMES = ("fx", "fy", "fz", "mx", "my", "mz")


@budget(default=50, nightly=1200)
@given(pr.cases(), st.integers(0, 5), st.floats(0.5, 50.0))
def test_wrench_rule(case, off_row, off_value):
    """The n-coordinate and 6-D forms of a wrench give identical results (tensions, status,
    residual: bit for bit, they are the same numbers) for every method and for feasible_set; a
    6-D wrench with a non-zero component the pattern cannot take raises ValueError naming it."""
    note(describe(case))
    rows = pr.ROWS[case.spec.pattern]
    T = "wrench_rule"
    count(T, "cases")
    count(T, f"{case.spec.pattern} r={case.spec.r}")
    full = np.zeros(6)
    full[rows] = case.wrench
    tda = cdpr.TensionDistribution(case.robot)
    for method in cdpr.METHODS:
        if unsupported(method, case.spec.r):
            continue
        a = tda.solve(case.pose, case.wrench, method)
        b = tda.solve(case.pose, full, method)
        assert a.status == b.status and a.residual == b.residual, method
        np.testing.assert_array_equal(a.tensions, b.tensions)
    fa = cdpr.feasible_set(case.robot, case.pose, case.wrench)
    fb = cdpr.feasible_set(case.robot, case.pose, full)
    np.testing.assert_array_equal(fa.barycenter_tensions, fb.barycenter_tensions)
    np.testing.assert_array_equal(fa.vertices, fb.vertices)
    if off_row in rows:
        return
    bad = full.copy()
    bad[off_row] = off_value
    name = WRENCH_NAMES[off_row]
    for call in (lambda: tda.solve(case.pose, bad, "qp" if case.spec.r else "barycenter"),
                 lambda: cdpr.feasible_set(case.robot, case.pose, bad)):
        with pytest.raises(ValueError, match=rf"\b{name} = {off_value:g} cannot act on a {case.spec.pattern} robot"):
            call()


# ---- 6. robots of every redundancy ------------------------------------------------------------
@budget(default=10, nightly=200)
@given(pr.specs(patterns=("3R3T", "3T"), r_min=pr.MAX_BUILDABLE_R + 1, r_max=6, kinds=["plausible"]))
def test_robots_of_any_redundancy_build(spec):
    """A valid robot description builds whatever its redundancy (r >= 5 here, beyond the feasible
    set's vertices, which stop at r = 4), as its arrays describe it: the same arrays; W and w_g at
    home as conventions.md gives them from the arrays; and its load-time verdict on the home pose
    (a RobotWarning when no tensions within the limits hold the platform there under gravity)
    is the margin oracle's."""
    note(f"{spec.pattern} m={spec.m} r={spec.r}")
    count("any_redundancy_builds", "cases")
    count("any_redundancy_builds", f"{spec.pattern} r={spec.r}")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = spec.new_robot()
    assert robot.n_cables == spec.m and robot.redundancy == spec.r
    np.testing.assert_array_equal(robot.exit_points, spec.exit_points)
    np.testing.assert_array_equal(robot.anchor_points, np.zeros((spec.m, 3)) if spec.anchor_points is None
                                  else spec.anchor_points)  # a point mass: its cables meet at P
    np.testing.assert_array_equal(robot.t_min, np.broadcast_to(spec.t_min, (spec.m,)))
    np.testing.assert_array_equal(robot.t_max, np.broadcast_to(spec.t_max, (spec.m,)))
    np.testing.assert_array_equal(robot.home_pose, spec.home_pose)
    home = pr.Case(spec, robot, np.asarray(spec.home_pose, dtype=float), np.zeros(spec.n))
    p = Problem(home)
    np.testing.assert_allclose(p.W, p.W_here, rtol=0, atol=1e-13)
    np.testing.assert_allclose(p.w_g, spec.gravity_wrench(home.pose), rtol=0, atol=1e-12 * max(1.0, spec.mass))
    unheld = [w for w in caught if issubclass(w.category, cdpr.RobotWarning) and "hold the platform" in str(w.message)]
    verdict = feasible_verdict(p, p.margin()[0]) if p.well_posed else None
    count("any_redundancy_builds", f"home: {'band or ill-posed' if verdict is None else 'held' if verdict else 'not held'}")
    if verdict is not None:
        assert bool(unheld) == (not verdict), ([str(w.message) for w in caught], p.margin()[0], p.band)