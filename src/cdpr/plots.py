"""Every figure of cdpr in one place (matplotlib). The figures use whatever backend the program
has chosen (matplotlib falls back to a non-interactive one where there is no display)."""

from __future__ import annotations

from typing import Any, Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.path import Path as MplPath
from numpy.typing import ArrayLike

from cdpr.model.patterns import pattern_wrench, rows
from cdpr.model.robot import Robot
from cdpr.tension.feasible import FeasibleSet, feasible_polygon
from cdpr.tension.solve import TensionDistribution

__all__ = ["displacement_map", "plot_polygon"]


def displacement_map(robot: Robot, pose: ArrayLike, polygon: FeasibleSet, small_wrench: ArrayLike, direction: ArrayLike,
                     grid: int = 120) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """d^T dp (m) on a grid x grid mesh over the polygon's bounding box (NaN outside), with
    dX = K(t)^-1 dw_e and t = t0 + N lam (dw_e in the pattern's coordinates, d a 3-vector in F_b):
    returns (lam1 mesh, lam2 mesh, values)."""
    V = polygon.vertices
    lo, hi = V.min(axis=0), V.max(axis=0)
    L1, L2 = np.meshgrid(np.linspace(lo[0], hi[0], grid), np.linspace(lo[1], hi[1], grid))
    lam = np.c_[L1.ravel(), L2.ravel()]
    inside = MplPath(V).contains_points(lam, radius=1e-9 * max(1.0, np.ptp(V)))
    values = np.full(lam.shape[0], np.nan)
    if inside.any():
        t = polygon.tensions_at(lam[inside])
        q = np.broadcast_to(np.asarray(pose, float), (len(t), robot.dof))
        K = robot.stiffness(q, t)
        w = pattern_wrench(robot.motion_pattern, small_wrench, "small_wrench")
        dX = np.linalg.solve(K, np.broadcast_to(w, (len(t), robot.dof))[..., None])[..., 0]
        d = np.asarray(direction, float) / np.linalg.norm(direction)
        # d^T dp: the pattern's translation coordinates are the rows < 3 of a 6-D screw.
        values[inside] = sum(d[r] * dX[:, c] for c, r in enumerate(rows(robot.motion_pattern)) if r < 3)
    return L1, L2, values.reshape(L1.shape)


def plot_polygon(robot: Robot, pose: ArrayLike, wrench: ArrayLike, *, nu: Sequence[float] = (0.5,),
                 direction: ArrayLike | None = None, small_wrench: ArrayLike | None = None, grid: int = 120,
                 ax: Any = None) -> Any:
    """The feasible polygon in lam coordinates with the colour map of d^T dp (mm), the numbered
    vertices, the barycenter, the SO solution and the IS points for each ``nu``. ``direction``
    and ``small_wrench`` are SOTDA's (default: dw_e = the wrench, d = its force's direction, else the
    pattern's lateral axis; see :func:`cdpr.solve`).

    Returns the matplotlib Figure.

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.plots import plot_polygon
    >>> robot = cdpr.load_robot("rowc")
    >>> fig = plot_polygon(robot, robot.home_pose, [0, 50, 0, 0, 0, 0], nu=[0.5, 0.9], grid=40)
    """
    fp = feasible_polygon(robot, pose, wrench)
    if fp.is_empty:
        raise ValueError("the feasible polygon is empty: no tension set within the limits holds the platform")
    small_wrench = wrench if small_wrench is None else small_wrench
    tda = TensionDistribution(robot)
    so = tda.solve(pose, wrench, "sotda", nu=1.0, direction=direction, small_wrench=small_wrench)
    direction = so.direction  # the d SOTDA used, so that the map and its SO point agree
    fig, ax = (ax.figure, ax) if ax is not None else plt.subplots(figsize=(7, 5.5))
    L1, L2, values = displacement_map(robot, pose, fp, small_wrench, direction, grid)
    mesh = ax.pcolormesh(L1, L2, values * 1e3, shading="auto", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label="d$^T$ dp (mm)")
    V = np.vstack([fp.vertices, fp.vertices[:1]])
    ax.plot(V[:, 0], V[:, 1], "k-", lw=1.2)
    for k, v in enumerate(fp.vertices):
        ax.annotate(str(k + 1), v, textcoords="offset points", xytext=(4, 4), fontsize=9)
    ax.plot(*fp.vertices.T, "ko", ms=4)
    ax.plot(*fp.barycenter, "ws", mec="k", ms=8, label="barycenter")
    ax.plot(*so.point_so, "r*", mec="k", ms=14, label="SO (real-time rule)")
    for v in nu:
        lam = so.point_bary + v * (so.point_so - so.point_bary)
        ax.plot(*lam, "o", color="orange", mec="k", ms=6)
        ax.annotate(f"{v:g}", lam, textcoords="offset points", xytext=(4, -10), fontsize=8)
    ax.plot([], [], "o", color="orange", mec="k", label="IS points (nu)")
    ax.set_xlabel(r"$\lambda_1$ (N)")
    ax.set_ylabel(r"$\lambda_2$ (N)")
    ax.set_title(f"{robot.name}: feasible polygon, d = {np.round(np.asarray(direction, float), 3).tolist()}")
    ax.legend(loc="best", fontsize=8)
    ax.set_aspect("equal", adjustable="datalim")
    fig.tight_layout()
    return fig
