"""An independent numpy implementation of conventions.md's geometry, for tests only: cable
vectors, the wrench matrix and the elastic cable wrench, written from the formulas (not from the
library), plus a finite-difference stiffness. Cables over swivelling pulleys take the wrap angle
by WireX's formulation (two arc cosines in the pulley's cylinder coordinates), not the library's
algebraic sine and cosine."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

import cdpr

# Rows of the 6-D screw/wrench kept by each motion pattern.
PATTERN_ROWS = {"3R3T": [0, 1, 2, 3, 4, 5], "1R2T": [0, 2, 4], "3T": [0, 1, 2], "2T": [0, 2]}


def full_pose(pattern: str, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(p, R) of a pose in a pattern's coordinates; R = Rz(psi) Ry(theta) Rx(phi)."""
    if pattern == "3R3T":
        return q[:3].copy(), Rotation.from_euler("ZYX", [q[5], q[4], q[3]]).as_matrix()
    if pattern == "1R2T":
        return np.array([q[0], 0.0, q[1]]), Rotation.from_euler("Y", q[2]).as_matrix()
    if pattern == "3T":
        return q.copy(), np.eye(3)
    return np.array([q[0], 0.0, q[1]]), np.eye(3)


def _over_pulleys(robot: cdpr.Robot, B: np.ndarray, L: np.ndarray, l: np.ndarray) -> None:
    """L and l of each cable over its pulley, in place: in the pulley's cylinder coordinates
    (b_z along the axis e, b_xy from it), |BM| = hypot(b_xy - r, b_z), the free length
    l_f = sqrt(|BM|^2 - r^2) and the wrap beta = acos(l_f / |BM|) + acos(b_z / |BM|)."""
    for i in np.flatnonzero(robot.pulley_radius > 0):
        a, e, r = robot.exit_points[i], robot.pulley_axis[i], robot.pulley_radius[i]
        d = B[i] - a
        bz = d @ e
        radial = d - bz * e
        bxy = np.linalg.norm(radial)
        n = radial / bxy
        BM = np.hypot(bxy - r, bz)
        lf = np.sqrt(BM ** 2 - r ** 2)
        beta = np.arccos(lf / BM) + np.arccos(bz / BM)
        T = a + r * (1 - np.cos(beta)) * n + r * np.sin(beta) * e
        L[i] = T - B[i]
        l[i] = r * beta + lf


def geometry(robot: cdpr.Robot, p: np.ndarray, R: np.ndarray) -> dict:
    b = robot.anchor_points @ R.T  # b_i = R b_i^p
    L = robot.exit_points - p - b  # L_i = a_i - p - b_i
    l = np.linalg.norm(L, axis=1)
    _over_pulleys(robot, p + b, L, l)  # over a pulley: the free segment T_i - B_i, r beta + l_f
    u = L / np.linalg.norm(L, axis=1)[:, None]
    W6 = np.vstack([u.T, np.cross(b, u).T])  # column i = [u_i; b_i x u_i]
    mg = robot.mass * robot.gravity
    wg6 = np.concatenate([mg, np.cross(R @ robot.com, mg)])
    return {"b": b, "L": L, "l": l, "u": u, "W6": W6, "wg6": wg6, "k": robot.ES / (l + robot.l_extra)}


def fd_stiffness(robot: cdpr.Robot, q: np.ndarray, t: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """-d(W t + w_g)/dX by central differences, cables elastic at fixed unstrained length:
    t_i(X) = t_i + k_i (l_i(X) - l_i(q)), k_i frozen at q; X perturbed by a screw
    (p + dp, exp([dphi]x) R), in the pattern's rows."""
    p0, R0 = full_pose(robot.motion_pattern, q)
    g0 = geometry(robot, p0, R0)
    rows = PATTERN_ROWS[robot.motion_pattern]

    def wrench(dX: np.ndarray) -> np.ndarray:
        p = p0 + dX[:3]
        R = Rotation.from_rotvec(dX[3:]).as_matrix() @ R0
        g = geometry(robot, p, R)
        tension = t + g0["k"] * (g["l"] - g0["l"])
        return (g["W6"] @ tension + g["wg6"])[rows]

    K = np.zeros((len(rows), len(rows)))
    for c, j in enumerate(rows):
        e = np.zeros(6)
        e[j] = h
        K[:, c] = -(wrench(e) - wrench(-e)) / (2 * h)
    return K


def anchor_points(robot: cdpr.Robot, q) -> np.ndarray:
    """B_i = p + R b_i^p in F_b (m, 3) at a pose in the pattern's coordinates."""
    p, R = full_pose(robot.motion_pattern, np.asarray(q, dtype=float))
    return p + robot.anchor_points @ R.T
