"""Independent oracles for the tension distribution tests, in numpy/scipy only: an SVD null
space, the feasible polygon by enumerating every pair of bound lines, the exact minimum-norm
point of the polygon, and scipy's HiGHS for the LPs."""

from __future__ import annotations

import itertools

import warnings

import numpy as np
from scipy.optimize import linprog

import cdpr


def tension_space(W: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """t0 = pinv(W) f and an orthonormal null-space basis from the SVD (any orientation)."""
    _, s, Vt = np.linalg.svd(W)
    return np.linalg.pinv(W) @ f, Vt[len(s):].T


def problem(robot: cdpr.Robot, pose: np.ndarray, wrench: np.ndarray) -> dict:
    W = robot.wrench_matrix(pose)
    f = -(np.asarray(wrench, float) + robot.gravity_wrench(pose))
    t0, N = tension_space(W, f)
    return {"W": W, "f": f, "t0": t0, "N": N, "lo": robot.t_min, "hi": robot.t_max}


def polygon(p: dict, rel: float = 1e-9) -> dict:
    """Vertices (k, 2) counter-clockwise, their tensions, area and area centroid, by pair
    enumeration of the 2m bound lines N_i lam = bound_i - t0_i."""
    t0, N, lo, hi = p["t0"], p["N"], p["lo"], p["hi"]
    scale = max(1.0, np.abs(hi).max())
    lines = [(N[i], b - t0[i]) for i in range(len(t0)) for b in (lo[i], hi[i])]
    pts = []
    for (a1, b1), (a2, b2) in itertools.combinations(lines, 2):
        M = np.array([a1, a2])
        if abs(np.linalg.det(M)) < 1e-12:
            continue
        lam = np.linalg.solve(M, [b1, b2])
        t = t0 + N @ lam
        if np.all(t >= lo - rel * scale) and np.all(t <= hi + rel * scale):
            if not any(np.linalg.norm(lam - q) < 1e-7 * scale for q in pts):
                pts.append(lam)
    if not pts:
        return {"vertices": np.zeros((0, 2)), "tensions": np.zeros((0, len(t0))), "area": 0.0, "centroid": None}
    V = np.array(pts)
    c = V.mean(axis=0)
    V = V[np.argsort(np.arctan2(V[:, 1] - c[1], V[:, 0] - c[0]))]
    if len(V) >= 3:
        x, y = V[:, 0], V[:, 1]
        cross = x * np.roll(y, -1) - np.roll(x, -1) * y
        area = cross.sum() / 2
        centroid = np.array([((x + np.roll(x, -1)) * cross).sum(), ((y + np.roll(y, -1)) * cross).sum()]) / (6 * area)
    else:
        area, centroid = 0.0, V.mean(axis=0)
    return {"vertices": V, "tensions": t0 + V @ N.T, "area": area, "centroid": centroid}


def min_norm_on_polygon(p: dict, poly: dict) -> np.ndarray:
    """The minimum 2-norm tensions: the point of the polygon closest to lam = 0 (t0 is orthogonal
    to N, so |t|^2 = |t0|^2 + |lam|^2), exactly: lam = 0 if inside, else the closest edge point."""
    V = poly["vertices"]
    t0, N = p["t0"], p["N"]
    t = t0
    if np.all(t >= p["lo"] - 1e-9) and np.all(t <= p["hi"] + 1e-9):
        return t0
    best, best_lam = np.inf, None
    for a, b in zip(V, np.roll(V, -1, axis=0)):
        d = b - a
        s = 0.0 if d @ d == 0 else np.clip(-(a @ d) / (d @ d), 0.0, 1.0)
        q = a + s * d
        if q @ q < best:
            best, best_lam = q @ q, q
    return t0 + N @ best_lam


def equilibrium_rows(p: dict) -> tuple[np.ndarray, np.ndarray]:
    """W t = f with each row scaled to a largest entry of 1: the same equations, which HiGHS then
    holds to its tolerance in every row (unscaled, the moment rows of a platform 1e-6 m across,
    entries ~1e-6, may be broken by 1e-3 N m at tensions of 1e6 N)."""
    scale = 1.0 / np.maximum(np.abs(p["W"]).max(axis=1), 1e-300)
    return p["W"] * scale[:, None], p["f"] * scale


def lp_min_sum(p: dict) -> tuple[float, np.ndarray] | None:
    A_eq, b_eq = equilibrium_rows(p)
    res = linprog(np.ones(len(p["lo"])), A_eq=A_eq, b_eq=b_eq, bounds=list(zip(p["lo"], p["hi"])),
                  method="highs", options={"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10})
    return (res.fun, res.x) if res.status == 0 else None


def lp_max_margin(p: dict) -> float:
    """max s s.t. W t = f, t_min + s <= t <= t_max - s (s may be negative)."""
    m = len(p["lo"])
    c = np.r_[np.zeros(m), -1.0]
    A_ub = np.block([[-np.eye(m), np.ones((m, 1))], [np.eye(m), np.ones((m, 1))]])
    b_ub = np.r_[-p["lo"], p["hi"]]
    W, f = equilibrium_rows(p)
    A_eq = np.c_[W, np.zeros(len(f))]
    res = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=f, bounds=[(None, None)] * (m + 1), method="highs",
                  options={"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10})
    assert res.status == 0
    return -res.fun


def random_rowc_like(rng: np.random.Generator) -> cdpr.Robot:
    """A random 8-cable spatial robot: ROWC's layout with every point moved and random limits."""
    base = cdpr.load_robot("rowc")
    a = base.exit_points + rng.uniform(-0.15, 0.15, (8, 3))
    b = base.anchor_points + rng.uniform(-0.03, 0.03, (8, 3))
    t_min = rng.uniform(0.0, 20.0, 8)
    with warnings.catch_warnings():  # random robots: infeasible at home or beyond the winches at times
        warnings.simplefilter("ignore", cdpr.RobotWarning)
        return cdpr.Robot.from_arrays(a, b, t_min=t_min, t_max=t_min + rng.uniform(80.0, 400.0, 8),
                                      ES=rng.uniform(3e4, 1e5, 8), mass=rng.uniform(1.0, 6.0),
                                      com=rng.uniform(-0.02, 0.02, 3), inertia=np.diag([0.02, 0.03, 0.01]),
                                      home_pose=base.home_pose)


def random_case(rng: np.random.Generator) -> tuple[cdpr.Robot, np.ndarray, np.ndarray]:
    robot = random_rowc_like(rng)
    pose = robot.home_pose + np.r_[rng.uniform(-0.4, 0.4), rng.uniform(-0.05, 0.05), rng.uniform(-0.2, 0.2),
                                   rng.uniform(-0.1, 0.1, 3)]
    wrench = np.r_[rng.normal(0, 30, 3), rng.normal(0, 2, 3)]
    return robot, pose, wrench
