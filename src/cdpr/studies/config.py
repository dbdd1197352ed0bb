"""A study: a product of axes (positions, and parameters from :data:`PARAMETERS`) and the
quantities to compute over it; read from a YAML file with errors that name the field."""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from cdpr.analysis.grid import Grid
from cdpr.analysis.workspace import QUANTITIES, poses_from_positions
from cdpr.analysis.wrench_sets import wrench_set
from cdpr.model.robot import Robot, load_robot
from cdpr.studies.parameters import PARAMETERS, check_parameter
from cdpr._checks import shown

__all__ = ["ClosedLoop", "Study", "StudyError", "STUDY_QUANTITIES", "load_study", "shipped_studies"]

#: Quantities of a study: the workspace's (:data:`cdpr.analysis.QUANTITIES`) and "closed_loop".
STUDY_QUANTITIES: tuple[str, ...] = (*QUANTITIES, "closed_loop")
_KEYS = {"robot", "positions", "orientation", "wrenches", "load", "axes", "quantities", "options", "closed_loop",
         "chunk_cases", "description"}


class StudyError(ValueError):
    """A study description that cannot be used; the message names the field."""


@dataclass(frozen=True)
class ClosedLoop:
    """The closed-loop experiment of the "closed_loop" quantity, run at every case: the platform
    held at the position for ``duration`` s, the push (default: the study's load) applied as a
    step at ``push_at`` s, with SOTDA at nu = 0 (the barycenter) and at the study's nu (default
    1); the displacement is d^T (p_end - p_desired) along SOTDA's direction d (default: the
    push's force direction). A run with events (saturation, slack, a failed solve: see
    :meth:`SimulationResult.problems`) has no steady displacement: NaN, and ``closed_loop_ok``
    False. A tension above t_max in the transient does not void it (SOTDA at nu = 1 commands a
    cable at t_max, so the plant overshoots by design): ``closed_loop_peak_over_t_max`` gives the
    largest tension minus t_max over both runs, N.

    Parameters
    ----------
    duration : float, default 2.5
        The run's duration, s.
    push_at : float, default 0.2
        When the push starts, s (0 <= push_at < duration).
    push : tuple of float, optional
        The push's wrench, by the rule of :mod:`cdpr.patterns` (default: the study's load).

    Raises
    ------
    StudyError
        If not 0 <= push_at < duration (both finite).

    Examples
    --------
    >>> from cdpr.studies import ClosedLoop, StudyError
    >>> ClosedLoop(duration=1.0, push_at=0.1)
    ClosedLoop(duration=1.0, push_at=0.1, push=None)
    >>> try:
    ...     ClosedLoop(duration=0.1, push_at=0.2)
    ... except StudyError as e:
    ...     print(e)
    closed_loop: expected 0 <= push_at < duration, got 0.2, 0.1
    """

    duration: float = 2.5
    push_at: float = 0.2
    push: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        if not (np.isfinite(self.duration) and np.isfinite(self.push_at) and 0 <= self.push_at < self.duration):
            raise StudyError(f"closed_loop: expected 0 <= push_at < duration, got {self.push_at}, {self.duration}")


@dataclass(frozen=True, eq=False)
class Study:
    """A product of axes and the quantities to compute over it.

    Parameters
    ----------
    robot : Robot
    positions : Grid or (N, k) array_like
        The positions (dimensions x, y, z of a grid, or ``point``).
    axes : mapping of str to sequence of float
        Parameter axes, in order (names from :data:`cdpr.studies.PARAMETERS`).
    quantities : sequence of str
        Any of :data:`STUDY_QUANTITIES`; feasible and margin are always computed.
    wrenches, orientation, load, options
        As for :func:`cdpr.workspace` (a wrench parameter axis needs a single wrench or none).
    closed_loop : ClosedLoop, optional
        The experiment of the "closed_loop" quantity (default: ``ClosedLoop()``).
    chunk_cases : int, optional
        Cases per chunk; default: about 0.3 s of work, measured on the first chunk's robot.

    Raises
    ------
    StudyError
        For an unknown axis or quantity, an empty axis, a wrench axis with a wrench set, or any
        value :func:`cdpr.workspace` refuses, named.

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.studies import Study
    >>> rowc = cdpr.load_robot("rowc")
    >>> study = Study(rowc, cdpr.Grid(lower=(1.0, 0.35, 0.4), upper=(2.0, 0.35, 0.8), points=(3, 1, 2)),
    ...               axes={"t_max": [150.0, 200.0]}, quantities=["so_gain"])
    >>> study.dims, study.shape, study.cases
    (['t_max', 'x', 'y', 'z'], (2, 3, 1, 2), 12)
    """

    robot: Robot
    positions: Any
    axes: Mapping[str, Sequence[float]] = field(default_factory=dict)
    quantities: Sequence[str] = ()
    wrenches: Any = None
    orientation: Any = None
    load: Any = None
    options: Mapping[str, Any] = field(default_factory=dict)
    closed_loop: ClosedLoop | None = None
    chunk_cases: int | None = None
    description: str = ""

    def __post_init__(self) -> None:
        pattern = self.robot.motion_pattern
        pos = self.positions if isinstance(self.positions, Grid) else np.asarray(self.positions, dtype=float)
        try:
            poses_from_positions(self.robot, _checked_positions(pos, self.orientation), self.orientation)
            base = wrench_set(pattern, self.wrenches)
        except ValueError as e:
            raise StudyError(str(e)) from None
        object.__setattr__(self, "positions", pos)
        axes: dict[str, np.ndarray] = {}
        for name, values in dict(self.axes).items():
            try:
                p = check_parameter(str(name), pattern, "axes")
            except ValueError as e:
                raise StudyError(str(e)) from None
            v = np.atleast_1d(np.asarray(values, dtype=float)) if _numeric(values) else None
            if v is None or v.ndim != 1 or v.size < 1 or not np.all(np.isfinite(v)):
                raise StudyError(f"axes.{name}: expected a non-empty list of finite numbers, got {shown(values)}")
            if len(np.unique(v)) != v.size:
                raise StudyError(f"axes.{name}: values repeat")
            if p.kind == "wrench" and base.shape[0] != 1:
                raise StudyError(f"axes.{name}: a wrench component axis needs a single wrench (or none), not a set of "
                                 f"{base.shape[0]}")
            axes[str(name)] = v
        object.__setattr__(self, "axes", axes)
        asked = tuple(dict.fromkeys(self.quantities))
        unknown = [q for q in asked if q not in STUDY_QUANTITIES]
        if unknown:
            raise StudyError(f"quantities: unknown {', '.join(map(repr, unknown))} (expected any of "
                             f"{', '.join(STUDY_QUANTITIES)})")
        object.__setattr__(self, "quantities", asked)
        controller = [a for a in axes if PARAMETERS[a].kind == "controller"]
        if controller and "closed_loop" not in asked:
            raise StudyError(f"axes.{controller[0]}: a controller axis needs the closed_loop quantity")
        if "closed_loop" in asked and self.closed_loop is None:
            object.__setattr__(self, "closed_loop", ClosedLoop())
        if self.chunk_cases is not None and (not isinstance(self.chunk_cases, (int, np.integer)) or self.chunk_cases < 1):
            raise StudyError(f"chunk_cases: expected a positive integer, got {shown(self.chunk_cases)}")
        object.__setattr__(self, "options", dict(self.options))

    @property
    def position_dims(self) -> list[str]:
        return list(self.robot.pattern.translation_names) if isinstance(self.positions, Grid) else ["point"]

    @property
    def dims(self) -> list[str]:
        """The dataset's dimensions: the parameter axes, then the positions'."""
        return [*self.axes, *self.position_dims]

    @property
    def shape(self) -> tuple[int, ...]:
        pos = self.positions.points if isinstance(self.positions, Grid) else (self.positions.shape[0],)
        return (*(v.size for v in self.axes.values()), *pos)

    @property
    def cases(self) -> int:
        return int(np.prod(self.shape))

    def fingerprint(self) -> str:
        """A hash of everything that determines the results (a restarted study must match it).

        It covers the robot (as its robot file), the positions, axes, quantities, wrenches,
        orientation, load, options and closed-loop experiment; not ``chunk_cases`` or the
        description. Computed once per study.

        Returns
        -------
        str
            16 hexadecimal digits (the start of a SHA-256).

        Examples
        --------
        >>> from cdpr.studies import load_study
        >>> spec = {"robot": "planar5", "positions": {"frame": {"points": 4}}, "axes": {"t_max": [100, 200]}}
        >>> fp = load_study(spec).fingerprint()
        >>> len(fp), fp == load_study(spec).fingerprint()
        (16, True)
        >>> fp == load_study({**spec, "axes": {"t_max": [100, 300]}}).fingerprint()
        False
        """
        cached = self.__dict__.get("_fingerprint")
        if cached is None:
            cached = self._hash()
            object.__setattr__(self, "_fingerprint", cached)
        return cached

    def _hash(self) -> str:
        from cdpr.io.yaml_format import robot_to_dict

        def plain(v: Any) -> Any:
            if isinstance(v, np.ndarray):
                return v.tolist()
            if isinstance(v, Mapping):
                return {str(k): plain(x) for k, x in v.items()}
            if isinstance(v, (list, tuple)):
                return [plain(x) for x in v]
            return v

        pos = ({"grid": [self.positions.lower, self.positions.upper, self.positions.points]}
               if isinstance(self.positions, Grid) else self.positions.tolist())
        data = {"robot": plain(robot_to_dict(self.robot)), "positions": pos, "axes": plain(self.axes),
                "quantities": list(self.quantities), "wrenches": plain(self.wrenches), "orientation": plain(self.orientation),
                "load": plain(self.load), "options": plain(self.options),
                "closed_loop": None if self.closed_loop is None else plain(vars(self.closed_loop))}
        return hashlib.sha256(json.dumps(data, sort_keys=True, default=str).encode()).hexdigest()[:16]


def _checked_positions(positions: Any, orientation: Any) -> Any:
    """What a study checks its positions and orientation on: a grid's two corners (its every
    point is between them; a grid of 10^15 points is not built to be checked), or every point."""
    if not isinstance(positions, Grid):
        return positions
    per_position = orientation is not None and np.ndim(orientation) == 2
    return positions.positions if per_position else np.array([positions.lower, positions.upper], dtype=float)


def _numeric(values: Any) -> bool:
    try:
        np.asarray(values, dtype=float)
        return not isinstance(values, (str, Mapping))
    except (TypeError, ValueError):
        return False


def _positions(spec: Any) -> Any:
    if isinstance(spec, Mapping) and "grid" in spec:
        if set(spec) != {"grid"}:
            raise StudyError(f"positions: 'grid' stands alone, got the keys {sorted(map(str, spec))}")
        try:
            return Grid.from_spec(spec["grid"], "positions.grid")
        except ValueError as e:
            raise StudyError(str(e)) from None
    if isinstance(spec, Mapping) and set(spec) == {"frame"}:
        return spec  # resolved against the robot
    if isinstance(spec, Mapping) and "points" in spec and set(spec) == {"points"}:
        spec = spec["points"]
    if not _numeric(spec):
        raise StudyError(f"positions: expected {{grid: {{lower, upper, points}}}}, {{frame: {{points, inset}}}} or "
                         f"{{points: [[...], ...]}}, got {shown(spec)}")
    return np.atleast_2d(np.asarray(spec, dtype=float))


SHIPPED = Path(__file__).parent / "shipped"


def shipped_studies() -> list[str]:
    """The names of the studies that ship with cdpr (``load_study(name)`` reads one).

    Returns
    -------
    list of str
        The names, sorted.

    Examples
    --------
    >>> from cdpr.studies import shipped_studies
    >>> "rowc_workspace" in shipped_studies()
    True
    """
    return sorted(p.stem for p in SHIPPED.glob("*.yaml"))


def load_study(source: str | os.PathLike | Mapping[str, Any]) -> Study:
    """A study from a YAML file, a shipped study's name (:func:`shipped_studies`), or the dict a
    file holds.

    The file's keys: ``robot`` (a shipped model's name, or a robot file's path relative to the
    study file), ``positions`` (``{grid: {lower, upper, points}}``, ``{frame: {points, inset}}``
    for a grid over the frame, or ``{points: [[x, y, z], ...]}``), and optionally ``axes``,
    ``quantities``, ``wrenches``, ``orientation``, ``load``, ``options``, ``closed_loop``
    (``{duration, push_at, push}``), ``chunk_cases`` and ``description``.

    Parameters
    ----------
    source : str, os.PathLike or mapping
        A study file's path, a shipped study's name (tried when the path has no suffix and does
        not exist), or the study as a dict (robot file paths then relative to the current
        directory).

    Returns
    -------
    Study

    Raises
    ------
    StudyError
        For a file that cannot be read or a field that cannot be used, named.

    Examples
    --------
    >>> s = load_study({"robot": "planar5", "positions": {"frame": {"points": 4}}, "axes": {"t_max": [100, 200]}})
    >>> s.dims, s.shape
    (['t_max', 'x', 'z'], (2, 4, 4))
    >>> from cdpr.studies import StudyError
    >>> try:
    ...     load_study({"robot": "planar5"})
    ... except StudyError as e:
    ...     print(e)
    positions: missing (a study needs a robot and positions)
    """
    if isinstance(source, Mapping):
        return _study_from(source, Path("."))
    path = Path(source)
    if not path.suffix and not path.exists() and (SHIPPED / f"{path.name}.yaml").is_file():
        path = SHIPPED / f"{path.name}.yaml"
    where = shown(os.fspath(path))
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as e:
        raise StudyError(f"{where}: cannot read the study file ({e.__class__.__name__})") from None
    except yaml.YAMLError as e:
        raise StudyError(f"{where}: not valid YAML ({str(e).splitlines()[0]})") from None
    try:
        return _study_from(data, path.parent)
    except StudyError as e:
        raise StudyError(f"{where}: {e}") from None


def _study_from(data: Any, base: Path) -> Study:
    if not isinstance(data, Mapping):
        raise StudyError(f"study: expected a mapping of keys, got {shown(data)}")
    unknown = sorted(set(map(str, data)) - _KEYS)
    if unknown:
        raise StudyError(f"study: unknown key(s) {', '.join(unknown)} (allowed: {', '.join(sorted(_KEYS))})")
    for key in ("robot", "positions"):
        if key not in data:
            raise StudyError(f"{key}: missing (a study needs a robot and positions)")
    robot_ref = data["robot"]
    if not isinstance(robot_ref, str):
        raise StudyError(f"robot: expected a shipped model's name or a robot file's path, got {shown(robot_ref)}")
    candidate = base / robot_ref
    try:
        robot = load_robot(candidate if Path(robot_ref).suffix and candidate.exists() else robot_ref)
    except ValueError as e:
        raise StudyError(f"robot: {e}") from None
    positions = _positions(data["positions"])
    if isinstance(positions, Mapping):
        frame = positions["frame"]
        if not isinstance(frame, Mapping) or "points" not in frame or set(frame) - {"points", "inset"}:
            raise StudyError(f"positions.frame: expected {{points, inset}}, got {shown(frame)}")
        try:
            positions = Grid.over_frame(robot, frame["points"], inset=float(frame.get("inset", 0.0)))
        except (TypeError, ValueError) as e:
            raise StudyError(f"positions.frame: {e}") from None
    for key, kind in (("axes", Mapping), ("options", Mapping), ("quantities", list)):
        if key in data and not isinstance(data[key], kind):
            raise StudyError(f"{key}: expected a {'mapping' if kind is Mapping else 'list'}, got {shown(data[key])}")
    closed = data.get("closed_loop")
    if closed is not None:
        if not isinstance(closed, Mapping) or set(closed) - {"duration", "push_at", "push"}:
            raise StudyError(f"closed_loop: expected {{duration, push_at, push}}, got {shown(closed)}")
        try:
            closed = ClosedLoop(float(closed.get("duration", 2.5)), float(closed.get("push_at", 0.2)),
                                None if closed.get("push") is None else tuple(map(float, closed["push"])))
        except (TypeError, ValueError) as e:
            raise StudyError(f"closed_loop: {e}") from None
    try:
        return Study(robot, positions, axes=data.get("axes", {}), quantities=data.get("quantities", []),
                     wrenches=data.get("wrenches"), orientation=data.get("orientation"), load=data.get("load"),
                     options=data.get("options", {}), closed_loop=closed, chunk_cases=data.get("chunk_cases"),
                     description=str(data.get("description", "")))
    except StudyError:
        raise
    except (TypeError, ValueError) as e:
        raise StudyError(str(e)) from None
