"""Every figure of cdpr in one place (matplotlib). The figures use whatever backend the program
has chosen (matplotlib falls back to a non-interactive one where there is no display)."""

from __future__ import annotations

from typing import Any, Sequence

import matplotlib.pyplot as plt
import numpy as np
from numpy.typing import ArrayLike

from cdpr.model.robot import Robot
from cdpr.tension.feasible import feasible_polygon
from cdpr.tension.solve import TensionDistribution

__all__ = ["displacement_map", "plot_polygon"]


def displacement_map(robot: Robot, pose: ArrayLike, wrench: ArrayLike, *, small_wrench: ArrayLike | None = None,
                     direction: ArrayLike | None = None, grid: int = 120) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """d^T dp (m) on a grid x grid mesh over the feasible polygon's bounding box (NaN outside the
    polygon), dX = K(t)^-1 dw_e at t = t0 + N lam: the core's SOTDA "grid" candidates (its
    K(lam) = K0 + sum lam_j K_j), for the robot at ``pose`` under the external ``wrench``.
    ``small_wrench`` (dw_e, default ``wrench``) and ``direction`` (d) are SOTDA's.

    Returns
    -------
    lam1, lam2, values : ndarray, shape (grid, grid)
        The mesh (lam1 along the columns) and d^T dp at each node (m).

    Raises
    ------
    ValueError
        If the robot's redundancy is not 2, or the polygon is empty or the pose singular.
    """
    if robot.redundancy != 2:
        raise ValueError(f"displacement map: robot '{robot.name}' has redundancy {robot.redundancy}; the map is of a "
                         "feasible polygon (redundancy 2)")
    fp = feasible_polygon(robot, pose, wrench)
    if fp.is_empty:
        raise ValueError(f"displacement map: no feasible polygon ({fp.message or fp.status})")
    tda = TensionDistribution(robot, sotda_capacity=grid * grid)
    sol = tda.solve(pose, wrench, "sotda", mode="grid", grid=grid, nu=1.0, direction=direction,
                    small_wrench=wrench if small_wrench is None else small_wrench)
    lo, hi = fp.vertices.min(axis=0), fp.vertices.max(axis=0)
    steps = np.arange(grid)
    # the nodes as the core places them: lo + (hi - lo) g / (grid - 1), the same operations
    L1, L2 = np.meshgrid(lo[0] + (hi[0] - lo[0]) * steps / (grid - 1), lo[1] + (hi[1] - lo[1]) * steps / (grid - 1))
    values = np.full(L1.shape, np.nan)
    if not sol.fallback_used:  # (a polygon thinner than the mesh has no node inside: the vertices were used)
        c = sol.candidates
        gx = np.rint((c.points[:, 0] - lo[0]) / (hi[0] - lo[0]) * (grid - 1)).astype(int)
        gy = np.rint((c.points[:, 1] - lo[1]) / (hi[1] - lo[1]) * (grid - 1)).astype(int)
        values[gy, gx] = c.directional_displacements
    return L1, L2, values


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
    L1, L2, values = displacement_map(robot, pose, wrench, small_wrench=small_wrench, direction=direction, grid=grid)
    # rasterised inside a vector file (SVG, PDF): the mesh has grid^2 cells; the lines stay vectors
    mesh = ax.pcolormesh(L1, L2, values * 1e3, shading="auto", cmap="viridis", rasterized=True)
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
