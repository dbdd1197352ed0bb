"""The wrench-feasible workspace and per-pose quantities, evaluated by the C++ core in batches
on all cores (cdpr/workspace/workspace.hpp for the definitions).

>>> import cdpr
>>> robot = cdpr.load_robot("planar5")
>>> ws = cdpr.workspace(robot, cdpr.Grid.over_frame(robot, 5, inset=0.05))
>>> ws.feasible.shape
(25,)
"""

from __future__ import annotations

import os
import queue
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from cdpr import _core
from cdpr.analysis.grid import Grid, translation_names
from cdpr.analysis.wrench_sets import wrench_set
from cdpr.model import patterns
from cdpr.model.robot import Robot, checked_robot
from cdpr.tension.solve import TensionDistribution
from cdpr._checks import shown

__all__ = ["QUANTITIES", "Workspace", "workspace", "evaluate_poses", "poses_from_positions"]

# Quantity name (the core's output's) -> the WorkspaceSettings flag that computes it.
_QUANTITIES: dict[str, str] = {
    "closure": "closure",
    "set_size": "set_size",
    "k_min": "stiffness",
    "k_condition": "stiffness",
    "directional_displacement_bary": "sotda",
    "directional_displacement_so": "sotda",
    "directional_displacement_is": "sotda",
    "so_gain": "sotda",
    "rule_gap": "rule_gap",
}
#: Every optional quantity :func:`workspace` computes per pose ("static": gravity-only feasibility
#: and margin beside the wrench set's).
QUANTITIES: tuple[str, ...] = ("static", *_QUANTITIES)
_UNITS = {"margin": "N", "closure": "1", "set_size": "N^r", "k_min": "SI (N/m, N m/rad)", "k_condition": "1",
          "directional_displacement_bary": "m", "directional_displacement_so": "m",
          "directional_displacement_is": "m", "so_gain": "%", "rule_gap": "m", "static_margin": "N"}
_SOTDA_OPTIONS = ("nu", "direction", "small_wrench")


def poses_from_positions(robot: Robot, positions: ArrayLike, orientation: ArrayLike | None = None,
                         name: str = "positions") -> np.ndarray:
    """Poses (N, n) from positions (N, k) of the pattern's translations and an orientation (the
    pattern's rotation coordinates, one for all points or (N, n - k)); default: the home pose's."""
    pattern = robot.motion_pattern
    names = patterns.coordinate_names(pattern)
    trans = [i for i, c in enumerate(names) if c in ("x", "y", "z")]
    rot = [i for i, c in enumerate(names) if c not in ("x", "y", "z")]
    p = np.asarray(positions, dtype=float)
    if p.ndim == 1 and len(trans) == 1:
        p = p[:, None]
    if p.ndim != 2 or p.shape[1] != len(trans) or p.shape[0] < 1:
        raise ValueError(f"{name}: expected an (N, {len(trans)}) array of {', '.join(translation_names(pattern))} "
                         f"positions, got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"{name}: row {int(np.argmax(~np.isfinite(p).all(axis=1)))} is not finite")
    poses = np.repeat(np.asarray(robot.home_pose, dtype=float)[None, :], p.shape[0], axis=0)
    poses[:, trans] = p
    if orientation is not None:
        o = np.asarray(orientation, dtype=float)
        if not rot:
            raise ValueError(f"orientation: the {pattern} pattern has no rotation (omit it)")
        if o.ndim == 1 and o.shape == (len(rot),):
            o = np.broadcast_to(o, (p.shape[0], len(rot)))
        if o.shape != (p.shape[0], len(rot)) or not np.all(np.isfinite(o)):
            raise ValueError(f"orientation: expected {len(rot)} finite values ({', '.join(names[i] for i in rot)}) "
                             f"or one row per position, got {shown(orientation)}")
        poses[:, rot] = o
    return poses


def _settings(robot: Robot, flags: set[str], options: dict[str, Any]) -> Any:
    unknown = sorted(set(options) - set(_SOTDA_OPTIONS))
    if unknown:
        raise ValueError(f"options: unknown option(s) {', '.join(map(repr, unknown))} (allowed: {', '.join(_SOTDA_OPTIONS)})")
    s = _core.WorkspaceSettings()
    for flag in flags:
        setattr(s, flag, True)
    s.sotda_settings = TensionDistribution(robot)._settings("sotda", dict(options)).sotda
    return s


def evaluate_poses(robot: Robot, poses: np.ndarray, wrenches: np.ndarray, load: np.ndarray, settings: Any,
                   threads: int | None = None) -> dict[str, np.ndarray]:
    """The core's workspace outputs at every pose, in batches over ``threads`` threads (default:
    every core). The result does not depend on the number of threads: every pose is evaluated
    on its own, by the same code."""
    threads = (os.cpu_count() or 1) if threads is None else int(threads)
    if threads < 1:
        raise ValueError(f"threads: expected at least 1, got {threads}")
    N = poses.shape[0]
    poses = np.ascontiguousarray(poses, dtype=float)
    wrenches = np.ascontiguousarray(wrenches, dtype=float)
    load = np.ascontiguousarray(load, dtype=float)
    size = max(16, -(-N // (4 * threads)))
    starts = list(range(0, N, size))
    if threads == 1 or len(starts) == 1:
        parts = [_core.WorkspaceEvaluator(robot.core).evaluate(poses, wrenches, load, settings)]
    else:
        pool: queue.SimpleQueue = queue.SimpleQueue()
        for _ in range(min(threads, len(starts))):
            pool.put(_core.WorkspaceEvaluator(robot.core))

        def run(start: int) -> dict:
            ev = pool.get()
            try:
                return ev.evaluate(poses[start:start + size], wrenches, load, settings)
            finally:
                pool.put(ev)

        with ThreadPoolExecutor(max_workers=threads) as ex:
            parts = list(ex.map(run, starts))
    out: dict[str, np.ndarray] = {}
    for key in (*_core.WORKSPACE_OUTPUTS, "feasible", "status_code", "limiting_wrench"):
        out[key] = np.concatenate([np.asarray(p[key]) for p in parts])
    out["feasible"] = out["feasible"].astype(bool)
    messages = np.array([""] * N, dtype=object)
    offset = 0
    for p in parts:
        texts = np.array(list(p["messages"]) or [""], dtype=object)
        codes = np.asarray(p["message_code"])
        messages[offset:offset + codes.size] = texts[codes]
        offset += codes.size
    out["message"] = messages
    out["status"] = np.array(_core.STATUSES, dtype=object)[out["status_code"]]
    return out


@dataclass(frozen=True, eq=False)
class Workspace:
    """What :func:`workspace` found.

    Attributes
    ----------
    robot : Robot
    positions : (N, k) array
        The positions evaluated (the pattern's translations, m).
    poses : (N, n) array
        The full poses (positions with the orientation).
    wrenches : (K, n) array
        The wrench set's vertices (pattern coordinates).
    load : (n,) array
        The wrench of the load quantities.
    feasible : (N,) bool array
        Every wrench of the set balanced within the tension limits (False at singular poses).
    margin : (N,) array
        The smallest optimally-safe margin over the wrench set (N; < 0 outside, NaN where
        ``status`` is not "ok").
    status : (N,) array of str
        "ok", or why a pose could not be evaluated ("singular", ...); ``message`` says more.
    quantities : dict
        Each quantity asked, an (N,) array (NaN where it is undefined: outside the feasible set
        of the load, or K singular); "static" gives "static_feasible" and "static_margin".
    grid : Grid or None
        The grid when positions came from one (then ``dataset`` has its axes as dimensions).
    """

    robot: Robot
    positions: np.ndarray
    poses: np.ndarray
    wrenches: np.ndarray
    load: np.ndarray
    feasible: np.ndarray
    margin: np.ndarray
    status: np.ndarray
    message: np.ndarray
    limiting_wrench: np.ndarray
    quantities: dict[str, np.ndarray] = field(default_factory=dict)
    grid: Grid | None = None

    @property
    def fraction(self) -> float:
        """The fraction of the positions evaluated that are feasible."""
        return float(np.mean(self.feasible))

    @property
    def volume(self) -> float:
        """The feasible volume (m^3; an area in m^2 for planar patterns), from a grid: feasible
        points times the cell volume. For a sample, the fraction times the sample's bounding box."""
        if self.grid is not None:
            return float(np.count_nonzero(self.feasible) * self.grid.cell_volume)
        span = self.positions.max(axis=0) - self.positions.min(axis=0)
        return self.fraction * float(np.prod(span))

    @property
    def frame_fraction(self) -> float:
        """The feasible volume over the volume of the box the exit points span (the frame)."""
        names = list(self.robot.pattern.translation_names)
        a = np.asarray(self.robot.exit_points)[:, ["xyz".index(n) for n in names]]
        return self.volume / float(np.prod(a.max(axis=0) - a.min(axis=0)))

    @property
    def dataset(self) -> Any:
        """Every result as an ``xarray.Dataset``: dimensions the grid's axes (x, y, z) or
        ``point``, variables feasible, margin, status and each quantity, with units in attrs.

        """
        import xarray as xr  # (imported here: `import cdpr` stays light)

        names = list(self.robot.pattern.translation_names)
        variables = {"feasible": self.feasible, "margin": self.margin, "status": self.status.astype(str),
                     "limiting_wrench": self.limiting_wrench, **self.quantities}
        if self.grid is not None:
            shape = self.grid.points
            dims = tuple(names)
            coords = dict(zip(names, self.grid.axes))
        else:
            shape, dims = (self.positions.shape[0],), ("point",)
            coords = {n: ("point", self.positions[:, j]) for j, n in enumerate(names)}
        data = {k: (dims, np.asarray(v).reshape(shape), {"units": _UNITS[k]} if k in _UNITS else {})
                for k, v in variables.items()}
        return xr.Dataset(data, coords=coords, attrs={
            "robot": self.robot.name, "motion_pattern": self.robot.motion_pattern,
            "wrenches": self.wrenches.tolist(), "load": self.load.tolist(),
            "wrench_names": list(self.robot.pattern.wrench_names)})


def workspace(robot: Robot, positions: ArrayLike | Grid, *, wrenches: Any = None, orientation: ArrayLike | None = None,
              quantities: Sequence[str] = (), load: ArrayLike | None = None, options: dict[str, Any] | None = None,
              threads: int | None = None) -> Workspace:
    """The wrench-feasible workspace over a set of positions, with optional per-pose quantities.

    Parameters
    ----------
    robot : Robot
    positions : (N, k) array_like or Grid
        Positions of the pattern's translations (x, y, z; x, z for planar patterns), m, or a
        :class:`Grid`.
    wrenches : None, wrench, (K, n) list or {"lower", "upper"} box
        The external wrench set every pose must balance (:func:`cdpr.analysis.wrench_set`);
        None: gravity only (the static workspace).
    orientation : array_like, optional
        The pattern's rotation coordinates for every position (or one row per position);
        default: the robot's home orientation.
    quantities : sequence of str
        Any of :data:`QUANTITIES`: "static", "closure" (the wrench-closure index), "set_size",
        "k_min", "k_condition", "directional_displacement_bary" / "_so" / "_is", "so_gain",
        "rule_gap" (workspace.hpp defines each).
    load : array_like, optional
        The wrench of the load quantities (set size, stiffness, SOTDA); default: the mean of
        the wrench set (the wrench itself for one, a box's centre).
    options : dict, optional
        SOTDA options for the SOTDA quantities: nu, direction, small_wrench (default: the load;
        where that is zero, 1 N along the direction, as cdpr.solve takes it).
    threads : int, optional
        Threads to evaluate on (default: every core); the result does not depend on it.

    Returns
    -------
    Workspace

    Raises
    ------
    ValueError
        For positions of the wrong shape, an unknown quantity or option, a quantity the robot
        cannot have (a feasible-set quantity with r > 4, the rule gap with r > 2), or SOTDA
        quantities with a zero small wrench.

    Examples
    --------
    >>> import cdpr
    >>> rowc = cdpr.load_robot("rowc")
    >>> ws = cdpr.workspace(rowc, [[1.5, 0.35, 0.59]], wrenches=[0, 12.5, 0, 0, 0, 0],
    ...                     quantities=["so_gain"])
    >>> bool(ws.feasible[0]), round(float(ws.quantities["so_gain"][0]), 1)
    (True, 9.3)
    """
    robot = checked_robot(robot)
    grid = positions if isinstance(positions, Grid) else None
    pos = grid.positions if grid is not None else np.asarray(positions, dtype=float)
    poses = poses_from_positions(robot, pos, orientation)
    pattern, n, r = robot.motion_pattern, robot.dof, robot.redundancy
    w = wrench_set(pattern, wrenches)
    w_load = w.mean(axis=0) if load is None else patterns.pattern_wrench(pattern, load, "load")
    asked = list(dict.fromkeys(quantities))
    unknown = [q for q in asked if q not in QUANTITIES]
    if unknown:
        raise ValueError(f"quantities: unknown {', '.join(map(repr, unknown))} (expected any of {', '.join(QUANTITIES)})")
    flags = {_QUANTITIES[q] for q in asked if q in _QUANTITIES}
    options = dict(options or {})
    if flags - {"closure"} and r > 4:
        raise ValueError(f"quantities: {', '.join(q for q in asked if q not in ('static', 'closure'))} need the "
                         f"feasible set, computed for redundancy r <= 4 (this robot: r = {r})")
    if "rule_gap" in flags and r > 2:
        raise ValueError(f"quantities: rule_gap needs SOTDA's optimal mode, which supports r <= 2 (this robot: r = {r})")
    settings = _settings(robot, flags, options)
    out = evaluate_poses(robot, poses, w, w_load, settings, threads)
    q: dict[str, np.ndarray] = {name: out[name] for name in asked if name in _QUANTITIES}
    if "static" in asked:
        static = evaluate_poses(robot, poses, np.zeros((1, n)), w_load, _core.WorkspaceSettings(), threads)
        q = {"static_feasible": static["feasible"], "static_margin": static["margin"], **q}
    return Workspace(robot, pos, poses, w, w_load, out["feasible"], out["margin"], out["status"], out["message"],
                     out["limiting_wrench"], q, grid)
