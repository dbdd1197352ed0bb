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

__all__ = ["displacement_map", "plot_polygon", "robot_3d", "workspace_slices", "workspace_cloud"]


def displacement_map(robot: Robot, pose: ArrayLike, wrench: ArrayLike, *, small_wrench: ArrayLike | None = None,
                     direction: ArrayLike | None = None, grid: int = 120) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """d^T dp (m) on a grid x grid mesh over the feasible polygon's bounding box (NaN outside the
    polygon), dX = K(t)^-1 dw_e at t = t0 + N lam: the core's SOTDA "grid" candidates (its
    K(lam) = K0 + sum lam_j K_j), for the robot at ``pose`` under the external ``wrench``.
    ``small_wrench`` (dw_e, default ``wrench``) and ``direction`` (d) are SOTDA's.

    Parameters
    ----------
    robot : Robot
        A robot of redundancy 2.
    pose : array_like, shape (n,)
        The pose in the pattern's coordinates (m, rad).
    wrench : array_like, shape (n,) or (6,)
        The external wrench w_e (N, N m); gravity is added from the robot.
    small_wrench : array_like, optional
        dw_e, the small change of the external wrench the displacement is for (default:
        ``wrench``).
    direction : array_like, shape (3,), optional
        d in F_b (default: SOTDA's, the direction of dw_e's force).
    grid : int, default 120
        Nodes per axis of the mesh.

    Returns
    -------
    lam1, lam2, values : ndarray, shape (grid, grid)
        The mesh (lam1 along the columns) and d^T dp at each node (m).

    Raises
    ------
    ValueError
        If the robot's redundancy is not 2, or the polygon is empty or the pose singular.

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> from cdpr.plots import displacement_map
    >>> robot = cdpr.load_robot("rowc")
    >>> lam1, lam2, values = displacement_map(robot, robot.home_pose, [0, 50, 0, 0, 0, 0], grid=20)
    >>> values.shape, bool(np.isnan(values).any()), round(float(np.nanmin(values)) * 1e3, 1)
    ((20, 20), True, 15.6)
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
    if not sol.sotda.fallback_used:  # (a polygon thinner than the mesh has no node inside: the vertices were used)
        c = sol.sotda.candidates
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
    pattern's lateral axis; see :func:`cdpr.solve`). When no tensions within the limits hold the
    platform (an empty polygon), the figure shows the least-violating tensions against each
    cable's limits instead, and says why.

    Parameters
    ----------
    robot : Robot
        A robot of redundancy 2.
    pose : array_like, shape (n,)
        The pose in the pattern's coordinates (m, rad).
    wrench : array_like, shape (n,) or (6,)
        The external wrench w_e (N, N m); gravity is added from the robot.
    nu : sequence of float, default (0.5,)
        The values of nu whose IS points are drawn, each in [0, 1].
    direction : array_like, shape (3,), optional
        SOTDA's d in F_b.
    small_wrench : array_like, optional
        SOTDA's dw_e (default: ``wrench``).
    grid : int, default 120
        Nodes per axis of the colour map (:func:`displacement_map`).
    ax : matplotlib Axes, optional
        The axes to draw in (default: a new figure).

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn in (``ax``'s when given).

    Raises
    ------
    ValueError
        If the robot's redundancy is not 2, a value of ``nu`` is outside [0, 1], the pose is
        singular, or the pose or wrench is of the wrong shape or not finite.

    Examples
    --------
    >>> import cdpr
    >>> import matplotlib.pyplot as plt
    >>> from cdpr.plots import plot_polygon
    >>> robot = cdpr.load_robot("rowc")
    >>> fig = plot_polygon(robot, robot.home_pose, [0, 50, 0, 0, 0, 0], nu=[0.5, 0.9], grid=40)
    >>> type(fig).__name__, fig.axes[1].get_ylabel()  # the colour bar's
    ('Figure', 'd$^T$ dp (mm)')
    >>> plt.close(fig)
    """
    nu = _checked_nu(nu)
    fp = feasible_polygon(robot, pose, wrench)
    own = ax is None  # a figure of our own: its legend below the plot, its layout constrained
    fig, ax = (ax.figure, ax) if not own else plt.subplots(figsize=(7.2, 6.2), layout="constrained")
    if fp.is_empty:
        _draw_infeasible(ax, robot, fp, wrench)
        return fig
    small_wrench = wrench if small_wrench is None else small_wrench
    tda = TensionDistribution(robot)
    so = tda.solve(pose, wrench, "sotda", nu=1.0, direction=direction, small_wrench=small_wrench)
    direction = so.sotda.direction  # the d SOTDA used, so that the map and its SO point agree
    L1, L2, values = displacement_map(robot, pose, wrench, small_wrench=small_wrench, direction=direction, grid=grid)
    # Grid nodes just outside the polygon are NaN; filled from their inside neighbours and clipped
    # to the polygon itself, the colours reach its edges (no white notches along them).
    from matplotlib.patches import Polygon

    outline = Polygon(fp.vertices, closed=True, facecolor="none", edgecolor="k", lw=1.2, zorder=3)
    ax.add_patch(outline)
    # rasterised inside a vector file (SVG, PDF): the mesh has grid^2 cells; the lines stay vectors
    mesh = ax.pcolormesh(L1, L2, _fill_outside(values) * 1e3, shading="nearest", cmap="viridis", rasterized=True,
                         vmin=np.nanmin(values) * 1e3, vmax=np.nanmax(values) * 1e3)
    mesh.set_clip_path(outline)
    fig.colorbar(mesh, ax=ax, label="d$^T$ dp (mm)")
    centre = fp.vertices.mean(axis=0)
    for k, v in enumerate(fp.vertices):  # the vertex numbers outside the polygon, clear of the markers
        out = (v - centre) / max(float(np.linalg.norm(v - centre)), 1e-12)
        ax.annotate(str(k + 1), v, textcoords="offset points", xytext=tuple(10 * out), fontsize=9,
                    ha="center", va="center", clip_on=True)
    ax.plot(*fp.vertices.T, "ko", ms=4, zorder=4)
    ax.plot(*fp.barycenter, "ws", mec="k", ms=9, label="barycenter (= IS at nu = 0)", zorder=6)
    ax.plot(*so.sotda.point_so, "r*", mec="k", ms=14, label="SO (real-time rule)", zorder=5)
    for v in nu:
        lam = so.sotda.point_bary + v * (so.sotda.point_so - so.sotda.point_bary)
        ax.plot(*lam, "o", color="orange", mec="k", ms=6, zorder=5)
    ax.plot([], [], "o", color="orange", mec="k", label=_nu_label(nu))
    ax.set_xlabel(r"$\lambda_1$ (N)")
    ax.set_ylabel(r"$\lambda_2$ (N)")
    ax.set_title(_wrapped(f"{robot.name}: d$^T$ dp over the feasible polygon, w$_e$ = {_wrench_text(robot, wrench)}, "
                          f"dw$_e$ = {_wrench_text(robot, small_wrench)}")
                 + f"\nd = {np.round(np.asarray(direction, float), 3).tolist()}", fontsize=10)
    _padded_limits(ax, fp.vertices)
    if own:  # below the plot, in the figure's layout (an axes' legend there would widen the plot's share)
        fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=3, fontsize=8, frameon=False)
    else:
        ax.legend(loc="best", fontsize=8)
    return fig


def _checked_nu(nu: Sequence[float]) -> list[float]:
    """The nu values of the IS points, each in [0, 1] (an IS point lies between the barycenter,
    nu = 0, and the SO point, nu = 1)."""
    try:
        values = [float(v) for v in np.atleast_1d(np.asarray(nu, dtype=float))]
    except (TypeError, ValueError):
        raise ValueError(f"nu: expected numbers in [0, 1], got {nu!r}") from None
    bad = [v for v in values if not 0.0 <= v <= 1.0]  # (NaN fails both comparisons)
    if bad:
        raise ValueError(f"nu: expected values in [0, 1] (0: the barycenter, 1: the SO point), got "
                         f"{', '.join(f'{v:g}' for v in bad)}")
    return values


def _nu_label(nu: Sequence[float]) -> str:
    """The IS points' legend entry: every nu, or the range when there are many."""
    if len(nu) > 4:
        return f"IS points, {len(nu)} values of nu from {min(nu):g} to {max(nu):g}"
    return f"IS points, nu = {', '.join(f'{v:g}' for v in nu)}"


def _wrapped(text: str, width: int = 80) -> str:
    import textwrap

    return textwrap.fill(text, width)


def _padded_limits(ax: Any, points: np.ndarray, pad: float = 0.12) -> None:
    """Limits around ``points`` with ``pad`` of the larger span on every side (room for the
    markers and the vertex numbers), equal scales on both axes: the axes keep their box and the
    limits grow to fit it (no gap beside a colour bar)."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    margin = pad * max(float(np.max(hi - lo)), 1e-9)
    # the padded corners join the data limits, so that the limits stay automatic (matplotlib
    # adjusts automatic limits, not fixed ones, to an equal aspect)
    ax.update_datalim([lo - margin, hi + margin])
    ax.margins(0.0)
    ax.autoscale_view()
    ax.set_aspect("equal", adjustable="datalim")


def _draw_infeasible(ax: Any, robot: Robot, fp: Any, wrench: ArrayLike) -> None:
    """No feasible polygon: the least-violating tensions against each cable's limits, and why.

    Raises
    ------
    ValueError
        When the feasible set has no tensions to show (a singular pose).
    """
    t = np.asarray(fp.barycenter_tensions, dtype=float)
    if t.shape != (robot.n_cables,) or not np.all(np.isfinite(t)):
        raise ValueError(f"no feasible polygon ({fp.status}): {fp.message or 'no tensions to draw'}")
    cables = np.arange(1, robot.n_cables + 1)
    t_min, t_max = np.asarray(robot.t_min, dtype=float), np.asarray(robot.t_max, dtype=float)
    over = np.maximum(t - t_max, t_min - t)
    worst = int(np.argmax(over))
    ax.bar(cables, t, width=0.6, color=np.where(over > 0, "tab:red", "tab:blue"))
    for limits, name in ((t_max, "t_max"), (t_min, "t_min")):  # one segment a cable: x, x, gap
        x = np.column_stack([cables - 0.4, cables + 0.4, np.full(len(cables), np.nan)]).ravel()
        y = np.column_stack([limits, limits, np.full(len(cables), np.nan)]).ravel()
        ax.plot(x, y, "k--" if name == "t_max" else "k:", lw=1.2, label=name, zorder=3)
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.set_xticks(cables)
    ax.set_xlim(0.4, robot.n_cables + 0.6)
    top, bottom = max(float(t.max()), float(t_max.max()), 0.0), min(float(t.min()), float(t_min.min()), 0.0)
    ax.set_ylim(bottom - 0.08 * (top - bottom), top + 0.08 * (top - bottom))
    ax.set_xlabel("cable")
    ax.set_ylabel("least-violating tension (N)")
    ax.set_title(_wrapped(f"{robot.name}: no feasible polygon for w$_e$ = {_wrench_text(robot, wrench)}")
                 + "\n" + _wrapped(f"{fp.message or fp.status}; cable {worst + 1} is {over[worst]:.4g} N outside "
                                    "its limits"), fontsize=10)
    ax.legend(loc="best", fontsize=8)


def _fill_outside(values: np.ndarray, steps: int = 3) -> np.ndarray:
    """NaN nodes next to finite ones take the mean of their finite neighbours, ``steps`` times."""
    out = values.copy()
    for _ in range(steps):
        nan = ~np.isfinite(out)
        if not nan.any():
            break
        padded = np.pad(out, 1, constant_values=np.nan)
        neigh = np.stack([padded[1 + di:padded.shape[0] - 1 + di, 1 + dj:padded.shape[1] - 1 + dj]
                          for di in (-1, 0, 1) for dj in (-1, 0, 1) if di or dj])
        finite = np.isfinite(neigh)
        count = finite.sum(axis=0)
        total = np.where(finite, neigh, 0.0).sum(axis=0)
        out = np.where(nan & (count > 0), total / np.maximum(count, 1), out)
    return out


def _wrench_text(robot: Robot, wrench: ArrayLike) -> str:
    """The non-zero components of a wrench, e.g. "fy 50 N"."""
    from cdpr.model import patterns

    w = robot.pattern.pattern_wrench(wrench)
    parts = [f"{name} {value:g} {'N' if name.startswith('f') else 'N m'}"
             for name, value in zip(robot.pattern.wrench_names, w) if value != 0]
    return ", ".join(parts) or "0"


def _workspace_data(data: Any, robot: Robot | None) -> tuple[Any, Robot]:
    """A workspace's dataset and robot, from a Workspace or from a Dataset with its robot."""
    from cdpr.analysis.workspace import Workspace

    if isinstance(data, Workspace):
        return data.dataset, data.robot
    if robot is None:
        raise ValueError("workspace figure: a Dataset needs its robot (robot=...)")
    return data, robot


def workspace_slices(data: Any, quantity: str = "margin", *, robot: Robot | None = None, axis: str | None = None,
                     count: int = 3, title: str | None = None) -> Any:
    """Slices of a workspace on a grid, coloured by ``quantity`` (inside the feasible region; the
    margin everywhere, on a scale centred at 0), with the feasible region's boundary, the exit
    points (projected) and the frame's outline.

    Parameters
    ----------
    data : Workspace or xarray.Dataset
        A grid workspace (:func:`cdpr.workspace` with a :class:`cdpr.Grid`), or a dataset with
        x, (y,) z dimensions, e.g. one parameter value of a study (``ds.sel(t_max=200)``).
    quantity : str
        The variable to colour by.
    robot : Robot, optional
        Needed with a Dataset.
    axis : str, optional
        The axis across the slices for 3-D grids (default: the one with the fewest points).
    count : int
        Number of slices (evenly spread along ``axis``).
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        For a dataset without a grid's dimensions, an unknown quantity or axis, or a dataset
        without ``robot``.

    Examples
    --------
    >>> import cdpr
    >>> import matplotlib.pyplot as plt
    >>> from cdpr.plots import workspace_slices
    >>> rowc = cdpr.load_robot("rowc")
    >>> ws = cdpr.workspace(rowc, cdpr.Grid(lower=(0.5, 0.15, 0.2), upper=(2.5, 0.55, 1.3), points=(5, 3, 4)))
    >>> fig = workspace_slices(ws, count=2)
    >>> [ax.get_title() for ax in fig.axes[:2]]
    ['y = 0.15 m', 'y = 0.55 m']
    >>> plt.close(fig)
    """
    ds, robot = _workspace_data(data, robot)
    if quantity not in ds:
        raise ValueError(f"quantity: {quantity!r} is not in the workspace (it has {', '.join(map(str, ds.data_vars))})")
    dims = [d for d in ("x", "y", "z") if d in ds[quantity].dims]
    if len(dims) not in (2, 3) or set(ds[quantity].dims) != set(dims):
        raise ValueError(f"workspace figure: expected a grid with dimensions x, (y,) z only, got {ds[quantity].dims}")
    if len(dims) == 3:
        axis = min(dims, key=lambda d: ds.sizes[d]) if axis is None else axis
        if axis not in dims:
            raise ValueError(f"axis: expected one of {', '.join(dims)}, got {axis!r}")
        picks = np.unique(np.linspace(0, ds.sizes[axis] - 1, count).round().astype(int))
        slices = [(f"{axis} = {float(ds[axis][i]):.3g} m", ds.isel({axis: i})) for i in picks]
    else:
        axis, slices = None, [("", ds)]
    plane = [d for d in dims if d != axis]
    a = np.asarray(robot.exit_points)
    h, v = "xyz".index(plane[0]), "xyz".index(plane[1])
    values = ds[quantity].values.astype(float)
    diverging = quantity.endswith("margin")
    if diverging:
        top = float(np.nanmax(np.abs(values))) or 1.0
        limits = {"vmin": -top, "vmax": top, "cmap": "RdBu"}
    else:
        shown_values = np.where(ds["feasible"].values, values, np.nan)
        finite = shown_values[np.isfinite(shown_values)]
        lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
        limits = {"vmin": lo, "vmax": hi if hi > lo else lo + 1.0, "cmap": "viridis"}
    fig, axes = plt.subplots(1, len(slices), figsize=(4.6 * len(slices) + 0.8, 4.2), squeeze=False, constrained_layout=True)
    mesh = None
    for ax, (label, part) in zip(axes[0], slices):
        grid = part[quantity].transpose(plane[1], plane[0]).values.astype(float)
        feasible = part["feasible"].transpose(plane[1], plane[0]).values
        if not diverging:
            grid = np.where(feasible, grid, np.nan)
        X, Y = part[plane[0]].values, part[plane[1]].values
        mesh = ax.pcolormesh(X, Y, grid, shading="nearest", rasterized=True, **limits)
        if feasible.any() and not feasible.all():
            ax.contour(X, Y, feasible.astype(float), levels=[0.5], colors="k", linewidths=1.0)
        ax.plot(a[:, h], a[:, v], "k^", ms=6, label="exit points")
        ax.plot([a[:, h].min(), a[:, h].max(), a[:, h].max(), a[:, h].min(), a[:, h].min()],
                [a[:, v].min(), a[:, v].min(), a[:, v].max(), a[:, v].max(), a[:, v].min()], "k:", lw=0.8, label="frame")
        ax.set_xlabel(f"{plane[0]} (m)")
        ax.set_ylabel(f"{plane[1]} (m)")
        ax.set_aspect("equal")
        ax.set_title(label, fontsize=10)
    units = ds[quantity].attrs.get("units", "")
    fig.colorbar(mesh, ax=axes[0].tolist(), label=f"{quantity} ({units})" if units else quantity, shrink=0.9)
    fig.legend(*axes[0][0].get_legend_handles_labels(), loc="outside lower center", ncol=2, fontsize=8, frameon=False)
    fig.suptitle(title or f"{robot.name}: {quantity} over the workspace (black line: its boundary)")
    return fig


def workspace_cloud(data: Any, quantity: str | None = None, *, robot: Robot | None = None, title: str | None = None) -> Any:
    """The feasible points of a workspace in 3-D (coloured by ``quantity`` if given), with the
    exit points, in the frame's true proportions (no axis thinner than 0.3 of the longest).

    Parameters
    ----------
    data : Workspace or xarray.Dataset
        A workspace of a spatial pattern (x, y, z).
    quantity : str, optional
    robot : Robot, optional
        Needed with a Dataset.
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        For a workspace without x, y and z (a planar pattern's), or a dataset without ``robot``.

    Examples
    --------
    >>> import cdpr
    >>> import matplotlib.pyplot as plt
    >>> from cdpr.plots import workspace_cloud
    >>> rowc = cdpr.load_robot("rowc")
    >>> ws = cdpr.workspace(rowc, cdpr.Grid(lower=(0.5, 0.15, 0.2), upper=(2.5, 0.55, 1.3), points=(5, 3, 4)))
    >>> fig = workspace_cloud(ws, "margin")
    >>> fig.axes[0].get_title() == f"rowc: feasible positions ({int(ws.feasible.sum())} of 60)"
    True
    >>> plt.close(fig)
    """
    ds, robot = _workspace_data(data, robot)
    if not all(d in ds.coords for d in ("x", "y", "z")):
        raise ValueError("workspace cloud: the workspace has no x, y and z (a spatial pattern is needed)")
    flat = ds.to_dataframe().reset_index()
    inside = flat[flat["feasible"].astype(bool)]
    fig = plt.figure(figsize=(6.4, 5.2), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    colour = inside[quantity].to_numpy() if quantity else None
    # rasterised inside a vector file: thousands of dots (the axes and labels stay vectors)
    dots = ax.scatter(inside["x"], inside["y"], inside["z"], c=colour, s=4, alpha=0.6, cmap="viridis",
                      label="feasible positions", rasterized=True)
    a = np.asarray(robot.exit_points)
    ax.scatter(a[:, 0], a[:, 1], a[:, 2], marker="^", color="k", s=30, label="exit points")
    if quantity:
        units = ds[quantity].attrs.get("units", "")
        fig.colorbar(dots, ax=ax, shrink=0.7, pad=0.12, label=f"{quantity} ({units})" if units else quantity)
    _limits_3d(ax, np.vstack([a, inside[["x", "y", "z"]].to_numpy(dtype=float)]))
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(_wrapped(title or f"{robot.name}: feasible positions ({len(inside)} of {len(flat)})", 56), fontsize=11)
    return fig


def _full_pose(robot: Robot, pose: ArrayLike) -> np.ndarray:
    """The pattern's pose as [x, y, z, phi, theta, psi] (zeros where the pattern has none)."""
    from cdpr.model import patterns

    q = np.asarray(pose, dtype=float)
    if q.shape != (robot.dof,) or not np.all(np.isfinite(q)):
        raise ValueError(f"pose: expected {robot.dof} finite values ({', '.join(robot.pattern.coordinate_names)}), "
                         f"got {np.asarray(pose).tolist()!r}")
    full = np.zeros(6)
    full[list(robot.pattern.rows)] = q
    return full


def _box_edges(lo: np.ndarray, hi: np.ndarray) -> list[np.ndarray]:
    """The edges (2 x 3 each) of the axis-aligned box [lo, hi]: the corner pairs that differ in
    one coordinate (a flat box's coincident corners give no edge)."""
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    return [corners[[i, j]] for i in range(8) for j in range(i + 1, 8)
            if np.count_nonzero(corners[i] != corners[j]) == 1]


def _limits_3d(ax: Any, points: np.ndarray) -> None:
    """Limits holding every point drawn, in true proportions, but no axis thinner than 0.3 of
    the longest (a flat frame stays readable)."""
    finite = points[np.all(np.isfinite(points), axis=1)]
    lo, hi = finite.min(axis=0), finite.max(axis=0)
    centre, half = (lo + hi) / 2, np.maximum((hi - lo) / 2, 0.15 * max(float(np.max(hi - lo)), 1e-9))
    ax.set_xlim(centre[0] - half[0], centre[0] + half[0])
    ax.set_ylim(centre[1] - half[1], centre[1] + half[1])
    ax.set_zlim(centre[2] - half[2], centre[2] + half[2])
    ax.set_box_aspect(half)
    _ticks_3d(ax, half / float(np.max(half)))


def _ticks_3d(ax: Any, share: np.ndarray) -> None:
    """Ticks by each axis' drawn length (``share``: its length over the longest's), about one
    interval per 0.7 inch: a short axis or a small panel gets few, so that its labels do not
    collide; x loses its last tick, at the corner where y's labels start. The axis labels are
    set off from the tick labels."""
    from matplotlib.ticker import MaxNLocator

    box = ax.get_position()
    inches = min(box.width * ax.figure.get_figwidth(), box.height * ax.figure.get_figheight())
    for k, (axis, name, least) in enumerate(((ax.xaxis, "x", 2), (ax.yaxis, "y", 1), (ax.zaxis, "z", 2))):
        count = int(np.clip(np.floor(share[k] * inches / 0.7), least, 6))
        axis.set_major_locator(MaxNLocator(count, steps=[1, 2, 5, 10], min_n_ticks=1, prune="upper" if name == "x" else None))
        axis.set_label_text(f"{name} (m)")
        axis.labelpad = 12


def _cable_polylines(robot: Robot, paths: np.ndarray) -> list[np.ndarray]:
    """Each cable's points to draw, from ``robot.cable_paths`` at a pose: the whole path (the arc
    over the pulley, the free segment) for a cable over a pulley, its two ends for a point exit
    (whose arc points all sit at the exit point)."""
    radius = np.asarray(robot.pulley_radius, dtype=float)
    return [paths[i] if radius[i] > 0 else paths[i, [0, -1]] for i in range(robot.n_cables)]


def _pulley_outlines(robot: Robot, pose: np.ndarray, points: int = 49) -> list[tuple[int, np.ndarray, np.ndarray]]:
    """The pulleys at a pose, for drawing: (cable index, its circle as ``points`` points closing
    on themselves, a stretch of its swivel axis through the exit point as 2 points), for every
    cable over a pulley.

    The circle lies in the pulley's plane, the one that holds the swivel axis e_i and the anchor
    point B_i at ``pose``: its centre is C_i = A_i + r_i n_i, n_i the unit vector across the axis
    towards B_i (``robot.swivel_directions``), so that the circle
    passes through the exit point A_i with the axis as its tangent there. The axis' stretch
    reaches 3 r_i to each side of A_i."""
    a = np.asarray(robot.exit_points, dtype=float)
    radius, axis = np.asarray(robot.pulley_radius, dtype=float), np.asarray(robot.pulley_axis, dtype=float)
    angle = np.linspace(0.0, 2 * np.pi, points)[:, None]
    swivel = robot.swivel_directions(pose)
    out = []
    for i in np.flatnonzero(radius > 0):
        r, e, n = radius[i], axis[i], swivel[i]
        circle = a[i] + r * n + r * (np.cos(angle) * n + np.sin(angle) * e)
        out.append((int(i), circle, a[i] + 3 * r * np.outer([-1.0, 1.0], e)))
    return out


def robot_3d(robot: Robot, pose: ArrayLike | None = None, tensions: ArrayLike | None = None, *,
             path: ArrayLike | None = None, ax: Any = None, title: str | None = None) -> Any:
    """The robot in 3-D: the frame (exit points and their bounding box), the platform (its
    anchor points' box, at the pose), the cables coloured by tension with a colour bar from
    t_min to t_max, and optionally a path of the platform's reference point. The axes' limits
    hold everything drawn.

    A cable over a swivelling pulley is drawn along its path (:meth:`Robot.cable_paths`): the
    arc it wraps from the exit point to the tangent point, then its free segment to the anchor
    point; each pulley is drawn as its circle in its plane, with a short stretch of its swivel
    axis through the exit point (true size: zoom in to see a small pulley).

    Parameters
    ----------
    robot : Robot
    pose : array_like, optional
        In the pattern's coordinates (default: the home pose).
    tensions : array_like (m,), optional
        Cable tensions (N); without them the cables are drawn grey.
    path : array_like (k, 3) or (k, n), optional
        Positions (x, y, z) or poses of the platform to draw as a line.
    ax : a 3-D matplotlib Axes, optional
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        For a pose or tensions of the wrong size or not finite.

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.plots import robot_3d
    >>> rowc = cdpr.load_robot("rowc")
    >>> t = cdpr.solve(rowc, rowc.home_pose, [0, 12.5, 0, 0, 0, 0], "sotda", nu=0.5).tensions
    >>> fig = robot_3d(rowc, rowc.home_pose, t)
    >>> pulleys = cdpr.load_robot("rowc_pulleys")
    >>> fig = robot_3d(pulleys)
    >>> sum(line.get_label() == "pulleys" for line in fig.axes[0].get_lines())
    1
    """
    from matplotlib import cm, colors

    from cdpr.model.pose import rotation_matrix

    pose = np.asarray(robot.home_pose if pose is None else pose, dtype=float)
    full = _full_pose(robot, pose)
    R, p = rotation_matrix(full), full[:3]
    a = np.asarray(robot.exit_points, dtype=float)
    paths = np.asarray(robot.cable_paths(pose))  # A_i, the arc over the pulley to T_i, B_i = p + R b_i^p
    anchors = paths[:, -1]
    if ax is None:
        fig = plt.figure(figsize=(7.2, 5.6))
        ax = fig.add_subplot(projection="3d")
    fig = ax.figure
    for edge in _box_edges(a.min(axis=0), a.max(axis=0)):  # the frame's box
        ax.plot(*edge.T, color="0.6", lw=0.7, ls=":")
    ax.scatter(*a.T, marker="^", color="k", s=28, label="exit points", depthshade=False)
    drawn = [a, anchors, p[None]]  # every point drawn, for the limits
    for k, (_, circle, swivel) in enumerate(_pulley_outlines(robot, pose)):
        ax.plot(*circle.T, color="k", lw=0.9, label="pulleys" if k == 0 else None)
        ax.plot(*swivel.T, color="0.35", lw=0.7, ls="--", label="swivel axes" if k == 0 else None)
        drawn += [circle, swivel]
    b = np.asarray(robot.anchor_points, dtype=float)
    if np.any(b.max(axis=0) > b.min(axis=0)):  # the platform: its anchor points' box in F_p, at the pose
        for edge in _box_edges(b.min(axis=0), b.max(axis=0)):
            drawn.append(p + edge @ R.T)
            ax.plot(*drawn[-1].T, color="tab:blue", lw=1.2)
    ax.scatter(*p, color="tab:blue", s=30, label="platform (P)", depthshade=False)
    t_lo, t_hi = float(np.min(robot.t_min)), float(np.max(robot.t_max))
    norm = colors.Normalize(vmin=t_lo, vmax=t_hi)
    cmap = plt.get_cmap("plasma")
    if tensions is not None:
        t = np.asarray(tensions, dtype=float)
        if t.shape != (robot.n_cables,) or not np.all(np.isfinite(t)):
            raise ValueError(f"tensions: expected {robot.n_cables} finite values, got shape {t.shape}")
    for i, line in enumerate(_cable_polylines(robot, paths)):
        colour = "0.45" if tensions is None else cmap(norm(t[i]))
        ax.plot(*line.T, color=colour, lw=1.8)
        ax.text(*a[i], f" {i + 1}", fontsize=8)
    if tensions is not None:
        bar = fig.colorbar(cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax, shrink=0.65, pad=0.2)
        bar.set_label(f"tension (N), from t_min {t_lo:g} to t_max {t_hi:g}")
    if path is not None:
        q = np.asarray(path, dtype=float)
        xyz = q if q.ndim == 2 and q.shape[1] == 3 and robot.dof != 3 else np.array([_full_pose(robot, r)[:3] for r in q])
        ax.plot(*xyz.T, color="tab:red", lw=2, label="path")
        drawn.append(xyz)
    _limits_3d(ax, np.vstack(drawn))
    ax.view_init(elev=22, azim=-68)
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(_wrapped(title or f"{robot.name} at pose {np.round(pose, 3).tolist()}", 64), fontsize=10)
    return fig
