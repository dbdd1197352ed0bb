"""Every TDA method against the independent oracles of tests/tda_oracles.py on random robots,
poses and wrenches (fixed seeds), and the invariants every result must satisfy."""

import warnings

import numpy as np
import pytest

import cdpr
from test_polytope_centroid import qhull_centroid
import tda_oracles as oracle

N_CASES = 300


@pytest.fixture(scope="module")
def cases():
    rng = np.random.default_rng(3)
    out = []
    for _ in range(N_CASES):
        robot, pose, wrench = oracle.random_case(rng)
        p = oracle.problem(robot, pose, wrench)
        out.append((robot, pose, wrench, p, oracle.polygon(p)))
    n_feasible = sum(len(c[4]["vertices"]) > 0 for c in out)
    assert 100 < n_feasible < N_CASES - 30, n_feasible  # a real mix of feasible and infeasible cases
    return out


def match_rows(A: np.ndarray, B: np.ndarray) -> float:
    """Largest distance from a row of A to the nearest row of B, and back (a set distance)."""
    if len(A) == 0 and len(B) == 0:
        return 0.0
    D = np.linalg.norm(A[:, None, :] - B[None, :, :], axis=2)
    return max(D.min(axis=1).max(), D.min(axis=0).max())


def test_feasible_polygon_matches_pair_enumeration(cases):
    for robot, pose, wrench, p, poly in cases:
        fp = cdpr.feasible_polygon(robot, pose, wrench)
        scale = robot.t_max.max()
        assert fp.is_empty == (len(poly["vertices"]) == 0)
        if fp.is_empty:
            assert fp.status == "infeasible"
            continue
        assert fp.status == "ok"
        # Basis-independent comparison: vertex tensions as sets, area, barycenter tensions.
        assert len(fp.vertices) == len(poly["vertices"])
        assert match_rows(fp.tensions, poly["tensions"]) < 1e-9 * scale
        assert abs(fp.area - poly["area"]) <= 1e-9 * max(poly["area"], 1.0)
        if poly["centroid"] is not None:
            t_bary = p["t0"] + p["N"] @ poly["centroid"]
            assert np.abs(fp.barycenter_tensions - t_bary).max() < 1e-9 * scale
        # The library's own t0, N: same null space, min-norm t0, counter-clockwise vertices.
        np.testing.assert_allclose(fp.t0, p["t0"], atol=1e-9 * scale)
        assert np.abs(p["W"] @ fp.N).max() < 1e-12
        x, y = fp.vertices[:, 0], fp.vertices[:, 1]
        if len(x) >= 3:
            assert (x * np.roll(y, -1) - np.roll(x, -1) * y).sum() > 0
        # Each vertex's tagged cables are at their tagged bounds.
        for k, (cables, bounds) in enumerate(zip(fp.active, fp.bounds)):
            for c, b in zip(cables, bounds):
                limit = robot.t_max[c] if b == "max" else robot.t_min[c]
                assert abs(fp.tensions[k, c] - limit) < 1e-8 * scale


def test_every_ok_result_is_in_equilibrium_and_within_limits(cases):
    counts = {m: 0 for m in cdpr.METHODS}
    for robot, pose, wrench, p, poly in cases:
        tda = cdpr.TensionDistribution(robot)
        feasible = len(poly["vertices"]) > 0
        for method in cdpr.METHODS:
            sol = tda.solve(pose, wrench, method)
            assert np.all(np.isfinite(sol.tensions))
            if sol.status == "ok":
                counts[method] += 1
                assert np.linalg.norm(p["W"] @ sol.tensions - p["f"]) <= 1e-9 * max(1.0, np.linalg.norm(p["f"]))
                assert np.all(sol.tensions >= robot.t_min - 1e-9) and np.all(sol.tensions <= robot.t_max + 1e-9)
            if not feasible:
                assert sol.status != "ok", method  # never "ok" outside the limits
            elif method in ("barycenter", "qp", "lp", "optimally_safe", "sotda"):
                assert sol.status == "ok", method  # exact methods find every feasible case
    assert all(v > 0 for v in counts.values()), counts


def test_qp_lp_and_margin_optima(cases):
    checked = 0
    for robot, pose, wrench, p, poly in cases:
        if len(poly["vertices"]) == 0:
            continue
        scale = robot.t_max.max()
        tda = cdpr.TensionDistribution(robot)
        t_qp = oracle.min_norm_on_polygon(p, poly)
        qp = tda.solve(pose, wrench, "qp")
        assert np.abs(qp.tensions - t_qp).max() < 1e-7 * scale
        dk = tda.solve(pose, wrench, "dykstra")  # Dykstra converges to the same projection
        assert dk.status == "ok" and np.abs(dk.tensions - t_qp).max() < 1e-6 * scale
        lp_fun, _ = oracle.lp_min_sum(p)
        lp = tda.solve(pose, wrench, "lp")
        assert abs(lp.tensions.sum() - lp_fun) < 1e-7 * max(1.0, abs(lp_fun))
        margin = oracle.lp_max_margin(p)
        safe = tda.solve(pose, wrench, "optimally_safe")
        assert abs(safe.margin - margin) < 1e-7 * scale
        gap = np.minimum(safe.tensions - robot.t_min, robot.t_max - safe.tensions).min()
        assert abs(gap - margin) < 1e-7 * scale
        checked += 1
    assert checked > 100


def test_infeasible_cases_give_least_violating_tensions(cases):
    checked = 0
    for robot, pose, wrench, p, poly in cases:
        if len(poly["vertices"]) > 0:
            continue
        least = -oracle.lp_max_margin(p)  # the smallest achievable largest bound violation
        assert least > 0
        for method in ("optimally_safe", "qp", "lp", "barycenter"):
            sol = cdpr.solve(robot, pose, wrench, method)
            assert sol.status == "infeasible"
            assert abs(sol.bound_violation - least) < 1e-6 * robot.t_max.max(), method
        checked += 1
    assert checked > 20


def test_closed_form_and_gradient(cases):
    from scipy.optimize import minimize

    for robot, pose, wrench, p, poly in cases[:120]:
        tm = (robot.t_min + robot.t_max) / 2
        expected = tm + np.linalg.pinv(p["W"]) @ (p["f"] - p["W"] @ tm)
        cf = cdpr.solve(robot, pose, wrench, "closed_form")
        np.testing.assert_allclose(cf.tensions, expected, atol=1e-9 * robot.t_max.max())
        inside = np.all(expected >= robot.t_min - 1e-9) and np.all(expected <= robot.t_max + 1e-9)
        assert (cf.status == "ok") == inside  # "infeasible" here: the closed form's point is outside
        half = (robot.t_max - robot.t_min) / 2
        obj = lambda lam: np.sum(((p["t0"] + p["N"] @ lam - tm) / half) ** 4)
        lam = minimize(obj, p["N"].T @ (tm - p["t0"]), method="BFGS", options={"gtol": 1e-12}).x
        gr = cdpr.solve(robot, pose, wrench, "gradient", p=4)
        if gr.status in ("ok", "infeasible"):
            lam_lib = p["N"].T @ (gr.tensions - p["t0"])
            assert obj(lam_lib) <= obj(lam) * (1 + 1e-8) + 1e-12


def test_barycenter_for_redundancy_1_and_3(rng):
    base = cdpr.load_robot("rowc")
    for m, r in ((7, 1), (9, 3)):
        checked = 0
        for _ in range(40):
            a = np.vstack([base.exit_points, base.exit_points[:1] + [0, 0.2, 0]])[:m] + rng.uniform(-0.1, 0.1, (m, 3))
            b = np.vstack([base.anchor_points, [[0.0, 0.05, 0.0]]])[:m]
            with warnings.catch_warnings():  # random robots may be infeasible at home, or beyond the winches
                warnings.simplefilter("ignore", cdpr.RobotWarning)
                robot = cdpr.Robot.from_arrays(a, b, t_min=5.0, t_max=300.0, ES=6e4, mass=3.0, inertia=base.inertia,
                                               home_pose=base.home_pose)
            pose = base.home_pose + np.r_[rng.uniform(-0.2, 0.2, 3), 0, 0, 0]
            p = oracle.problem(robot, pose, [0, 20, 0, 0, 0, 0])
            fs = cdpr.feasible_set(robot, pose, [0, 20, 0, 0, 0, 0])
            assert fs.vertices.shape[1] == r
            # Oracle vertices: every choice of r active bounds, kept when feasible.
            rows = [(p["N"][i], bnd - p["t0"][i]) for i in range(m) for bnd in (5.0, 300.0)]
            verts = []
            for combo in __import__("itertools").combinations(rows, r):
                A = np.array([c[0] for c in combo])
                if abs(np.linalg.det(A)) < 1e-10:
                    continue
                lam = np.linalg.solve(A, [c[1] for c in combo])
                t = p["t0"] + p["N"] @ lam
                if np.all(t > 5 - 1e-7) and np.all(t < 300 + 1e-7) and not any(np.linalg.norm(t - v) < 1e-6 for v in verts):
                    verts.append(t)
            if not verts:
                assert fs.status == "infeasible"
                continue
            verts = np.array(verts)
            assert match_rows(fs.tensions, verts) < 1e-7
            # r = 1: the segment's midpoint; r = 3: the volume centroid of the polytope, from Qhull's
            # Delaunay simplices of the oracle's vertices in lam (test_polytope_centroid.py).
            if r == 1 or len(verts) <= r:
                expected = verts.mean(axis=0)
            else:
                lam = (verts - p["t0"]) @ p["N"]
                try:
                    centroid, _ = qhull_centroid(lam)
                except Exception:  # a flat polytope: Qhull needs a full-dimensional set
                    continue
                expected = p["t0"] + p["N"] @ centroid
            np.testing.assert_allclose(fs.barycenter_tensions, expected, atol=1e-7)
            np.testing.assert_allclose(cdpr.solve(robot, pose, [0, 20, 0, 0, 0, 0], "barycenter").tensions, expected,
                                       atol=1e-7)
            checked += 1
        assert checked > 10


def test_near_point_platforms_get_least_violating_tensions():
    """Platforms 1e-6 to 1e-4 m across (moment rows of W that small, condition numbers 1e5 to 1e7)
    under wrenches they cannot hold: tensions of 1e5 to 1e7 N against limits of 10 to 550 N. Every
    method's least violation is the LP optimum (HiGHS on the same tension space, independent of
    cdpr) to 1e-9 of itself. (A bisection that tests emptiness at a fixed 1e-13 of the limits,
    below those tensions' round-off, stops up to 5 % high for r = 3, 4: the tolerance follows the
    tensions' own magnitude.)"""
    rng = np.random.default_rng(11)
    rowc = cdpr.load_robot("rowc")
    checked = 0
    for _ in range(400):
        m = int(rng.integers(7, 11))
        anchors = rng.uniform(-1, 1, (m, 3)) * 10 ** rng.uniform(-6, -4)
        exits = rng.uniform(-1, 1, (m, 3)) * [1.5, 1, 1] + [1.5, 0.35, 0.6]
        t_min = rng.uniform(0, 50, m)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", cdpr.RobotWarning)
            robot = cdpr.Robot.from_arrays(exits, anchors, t_min=t_min, t_max=t_min + rng.uniform(10, 500), ES=6e4,
                                           mass=rng.uniform(0.2, 10), inertia=np.eye(3) * 0.01,
                                           home_pose=rowc.home_pose)
        pose = rowc.home_pose + np.r_[rng.uniform(-0.2, 0.2, 3), rng.uniform(-0.1, 0.1, 3)]
        wrench = np.r_[rng.uniform(-300, 300, 3), rng.uniform(-10, 10, 3)]
        p = oracle.problem(robot, pose, wrench)
        least = -oracle.lp_max_margin(p)
        if least <= 0:
            continue
        methods = ["barycenter", "qp", "lp", "optimally_safe"] + (["sotda"] if m - 6 <= 2 else [])
        for method in methods:
            sol = cdpr.solve(robot, pose, wrench, method)
            assert sol.status == "infeasible", (method, sol.status)
            assert sol.bound_violation <= least * (1 + 1e-9), (method, m, sol.bound_violation, least)
        checked += 1
    assert checked > 300
