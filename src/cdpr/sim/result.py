"""The logs of a closed-loop simulation: :class:`SimulationResult`, its files and its figures.

Every log is sampled at the control ticks: k ticks, m cables, n pose coordinates (the motion
pattern's, e.g. [x, y, z, phi, theta, psi] for 3R3T). Arrays are indexed [tick, coordinate] or
[tick, cable].
"""

from __future__ import annotations

import csv
import io
import json
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from cdpr.model.patterns import PATTERNS, coordinate_names as pattern_coordinates

__all__ = ["SimulationResult", "Event", "EVENT_KINDS", "event_log", "PLOT_KINDS", "coordinate_names", "same_values",
           "FieldsEqual"]

PLOT_KINDS = ("tensions", "pose_error", "displacement")

# Pose coordinate names of each motion pattern (cdpr.patterns).
_COORDINATES = {pattern: tuple(pattern_coordinates(pattern)) for pattern in PATTERNS}
_FORMAT_VERSION = 3
_FLOAT_FORMAT = "%.9g"

# What the event log records (per cable, or for the whole robot where cable is None).
EVENT_KINDS = {
    "slack": "slack (no tension)",
    "above_t_max": "tension above t_max (by more than 0.1 %)",
    "motor_saturated": "motor at its torque limit (the commanded tension is more than the winch gives)",
    "speed_limited": "motor held back by its speed limit",
    "tda_infeasible": "tension distribution infeasible (least-violating tensions commanded)",
    "tda_failed": "tension distribution failed (previous command kept)",
    "fk_failed": "encoder forward geometry failed",
    "cable_snapped": "cable snapped (fault)",
    "encoder_frozen": "encoder frozen (fault)",
}


@dataclass(frozen=True)
class Event:
    """A stretch of ticks with something wrong: ``kind`` (one of EVENT_KINDS), ``cable`` (0-based,
    or None for the whole robot), the first and last tick times ``start`` and ``end`` (s) and the
    number of ticks."""

    kind: str
    cable: int | None
    start: float
    end: float
    ticks: int

    def describe(self, cable_names: list[str] | None = None) -> str:
        """One line: the cable (by its label in ``cable_names``, else "cable i" counted from 1),
        what happened and when."""
        label = f"cable {self.cable + 1}" if self.cable is not None and not cable_names else \
            (cable_names[self.cable] if self.cable is not None else "")
        who = f"{label}: " if label else ""
        when = f"{self.start:.3f} s" if self.ticks == 1 else f"{self.start:.3f}-{self.end:.3f} s ({self.ticks} ticks)"
        return f"{who}{EVENT_KINDS.get(self.kind, self.kind)}, {when}"


def _stretches(flags: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) tick of every run of True in a 1-D boolean array."""
    k = np.flatnonzero(flags)
    if k.size == 0:
        return []
    breaks = np.flatnonzero(np.diff(k) > 1)
    return list(zip(k[np.r_[0, breaks + 1]].tolist(), k[np.r_[breaks, k.size - 1]].tolist()))


# A cable tension above t_max by more than this fraction of t_max is an event: the plant's
# tensions follow the commands through the cables' and winches' dynamics, and a tension at its
# limit wobbles by far less than that in a steady run.
ABOVE_T_MAX = 1e-3


def event_log(time: np.ndarray, *, slack: np.ndarray, saturated: np.ndarray, speed_limited: np.ndarray,
              tda_status: np.ndarray, fk_failed: np.ndarray, faults: Any = (), tensions: np.ndarray | None = None,
              t_max: np.ndarray | None = None) -> tuple[Event, ...]:
    """The events of a run from its per-tick flags ((k, m) per cable, (k,) for the robot), its
    tensions against t_max (above by more than ABOVE_T_MAX of t_max) and the faults it injected
    (cdpr.Fault), in time order."""
    time = np.asarray(time)
    events: list[Event] = []

    def add(kind: str, cable: int | None, flags: np.ndarray) -> None:
        for a, b in _stretches(np.asarray(flags, bool)):
            events.append(Event(kind, cable, float(time[a]), float(time[b]), b - a + 1))

    above = np.zeros_like(np.asarray(slack, bool)) if tensions is None else \
        np.asarray(tensions) > np.asarray(t_max) * (1.0 + ABOVE_T_MAX)
    for kind, flags in (("slack", slack), ("above_t_max", above), ("motor_saturated", saturated),
                        ("speed_limited", speed_limited)):
        flags = np.asarray(flags, bool)
        for i in range(flags.shape[1]):
            add(kind, i, flags[:, i])
    status = np.asarray(tda_status)
    add("tda_infeasible", None, status == "infeasible")
    add("tda_failed", None, (status != "ok") & (status != "infeasible"))
    add("fk_failed", None, np.asarray(fk_failed, bool))
    for f in faults:
        kind = {"cable_snap": "cable_snapped", "encoder_freeze": "encoder_frozen"}[f.kind]
        during = (time >= f.at) & (time < f.until)
        if during.any():
            add(kind, f.cable, during)
    return tuple(sorted(events, key=lambda e: (e.start, e.kind, -1 if e.cable is None else e.cable)))


def coordinate_names(n: int, motion_pattern: str | None = None) -> tuple[str, ...]:
    """Names of the n pose coordinates: the motion pattern's, or guessed from n when the pattern
    is not given (6: 3R3T, 3: 3T, 2: 2T; else q1..qn).

    Examples
    --------
    >>> from cdpr.sim.result import coordinate_names
    >>> coordinate_names(3, "1R2T"), coordinate_names(2)
    (('x', 'z', 'theta'), ('x', 'z'))
    """
    if motion_pattern is not None:
        names = _COORDINATES.get(motion_pattern)
        if names is None:
            raise ValueError(f"motion_pattern: expected one of {', '.join(_COORDINATES)}, got {motion_pattern!r}")
        if len(names) != n:
            raise ValueError(f"motion_pattern: {motion_pattern} has {len(names)} coordinates, the logs have {n}")
        return names
    guess = {6: "3R3T", 3: "3T", 2: "2T"}.get(n)
    return _COORDINATES[guess] if guess else tuple(f"q{i + 1}" for i in range(n))


def _is_angle(name: str) -> bool:
    return name in ("phi", "theta", "psi")


def _private(value: Any, a: np.ndarray) -> np.ndarray:
    """``a`` (converted from ``value``) as an array no caller can write to: a copy when ``a`` is
    the caller's own writable array, else a view."""
    return a.copy() if a is value and a.flags.writeable else a.view()


def _array(value: ArrayLike, name: str, shape: tuple[int | None, ...], kind: str = "float") -> np.ndarray:
    """``value`` as a read-only array of ``shape`` (None: any size), or a ValueError naming it.

    A read-only array of the right dtype is kept without a copy (``simulate`` hands over its logs,
    megabytes per run, that way); a writable one is copied, so that the result stays unchanged
    whatever happens to the caller's arrays.
    """
    try:
        if kind == "float":
            a = _private(value, np.asarray(value, dtype=float))
        elif kind == "bool":
            raw = np.array(value)
            if raw.dtype != bool and (raw.dtype.kind not in "iuf" or not np.all((raw == 0) | (raw == 1))):
                raise ValueError
            a = raw.astype(bool)
        else:
            raw = np.array(value)
            if raw.dtype.kind not in "UO" and raw.size:
                raise ValueError
            a = _private(value, raw) if raw.dtype.kind == "U" else raw.astype(str) if raw.size else raw.astype("<U1")
    except (TypeError, ValueError):
        what = {"float": "numbers", "bool": "booleans (or 0/1)", "str": "strings"}[kind]
        raise ValueError(f"{name}: expected an array of {what}") from None
    want = "(" + ", ".join("?" if s is None else str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"
    if a.ndim != len(shape) or any(s is not None and s != d for s, d in zip(shape, a.shape)):
        raise ValueError(f"{name}: expected shape {want}, got {a.shape}")
    a.setflags(write=False)
    return a


def same_values(a: Any, b: Any) -> bool:
    """Whether two field values are equal: arrays element by element (and of one shape),
    mappings and sequences item by item, anything else by ==."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.shape(a) == np.shape(b) and bool(np.array_equal(a, b))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same_values(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(same_values(x, y) for x, y in zip(a, b))
    return bool(a == b)


class FieldsEqual:
    """A dataclass's equality field by field (:func:`same_values`); not hashable (its arrays)."""

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, type(self)):
            return NotImplemented
        return all(same_values(getattr(self, f.name), getattr(other, f.name)) for f in fields(self))

    __hash__ = None  # type: ignore[assignment]


class _MetaEncoder(json.JSONEncoder):
    def default(self, o: Any) -> Any:
        if isinstance(o, np.ndarray):
            return {"__ndarray__": o.tolist(), "dtype": o.dtype.str, "shape": list(o.shape)}
        if isinstance(o, np.generic):
            return o.item()
        return super().default(o)


def _meta_hook(d: dict[str, Any]) -> Any:
    if set(d) == {"__ndarray__", "dtype", "shape"}:
        return np.array(d["__ndarray__"], dtype=np.dtype(d["dtype"])).reshape(d["shape"])
    return d


@dataclass(frozen=True, eq=False)
class SimulationResult(FieldsEqual):
    """The logs of a closed-loop simulation, at the control ticks (k ticks, m cables, n coordinates).

    Arrays are stored read-only; the shapes are checked at construction.

    Parameters
    ----------
    time : array_like, shape (k,)
        Tick times (s), finite and strictly increasing.
    pose : array_like, shape (k, n)
        True platform pose.
    pose_desired : array_like, shape (k, n)
        Desired pose (the trajectory).
    pose_measured : array_like, shape (k, n)
        The pose the controller saw (forward geometry of the encoders, or the true pose).
    tensions : array_like, shape (k, m)
        Actual cable tensions (N).
    tensions_cmd : array_like, shape (k, m)
        Commanded tensions, the TDA's output (N).
    l0 : array_like, shape (k, m)
        Unstrained cable lengths (m): the plant's, at the drums.
    motor_torque : array_like, shape (k, m)
        Winch motor torques (N m).
    slack : array_like of bool, shape (k, m)
        True where a cable is slack.
    tda_status : array_like of str, shape (k,)
        The TDA status at each tick ("ok", "infeasible", ...).
    events : dict[str, int]
        Event counts, e.g. {"tda_infeasible": 3, "slack_ticks": 0}.
    event_log : sequence of Event (or dicts with its fields)
        Each event with its kind, cable and times (:func:`event_log`).
    l0_measured : array_like, shape (k, m), optional
        The unstrained lengths the encoders read (m): ``l0`` but where an encoder froze, when it
        holds its last reading (default: ``l0``).
    meta : dict
        Run description: robot name, method, nu, dt, control_rate, feedback, ... Known keys used
        here: "cable_names" (m strings, for legends), "t_min" / "t_max" (scalar or m values, N,
        for the tension plot) and "motion_pattern" (for the coordinate names; otherwise guessed
        from n). Values must be JSON-serialisable or numpy arrays (for :meth:`to_npz`).

    Raises
    ------
    ValueError
        Naming the field whose shape or type is inconsistent.

    Examples
    --------
    >>> import numpy as np
    >>> from cdpr.sim.result import SimulationResult
    >>> k, m, n = 4, 8, 6
    >>> pose = np.zeros((k, n))
    >>> res = SimulationResult(
    ...     time=np.arange(k) * 1e-3, pose=pose, pose_desired=pose + 0.001, pose_measured=pose,
    ...     tensions=np.full((k, m), 100.0), tensions_cmd=np.full((k, m), 100.0), l0=np.ones((k, m)),
    ...     motor_torque=np.full((k, m), 2.0), slack=np.zeros((k, m), bool), tda_status=["ok"] * k,
    ...     events={"tda_infeasible": 0}, meta={"robot": "demo", "t_min": 10.0, "t_max": 1000.0})
    >>> res.n_ticks, res.n_cables, res.dof
    (4, 8, 6)
    >>> round(float(res.position_error_norm[0]), 6)  # sqrt(3) mm
    0.001732
    """

    time: np.ndarray
    pose: np.ndarray
    pose_desired: np.ndarray
    pose_measured: np.ndarray
    tensions: np.ndarray
    tensions_cmd: np.ndarray
    l0: np.ndarray
    motor_torque: np.ndarray
    slack: np.ndarray
    tda_status: np.ndarray
    events: dict[str, int] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)
    event_log: tuple[Event, ...] = ()
    l0_measured: np.ndarray | None = None

    def __post_init__(self) -> None:
        def put(name: str, value: Any) -> None:  # the dataclass is frozen
            object.__setattr__(self, name, value)

        time = _array(self.time, "time", (None,))
        if time.size == 0:
            raise ValueError("time: expected at least one tick, got none")
        if not np.all(np.isfinite(time)) or np.any(np.diff(time) <= 0):
            raise ValueError("time: expected finite, strictly increasing tick times")
        k = time.size
        put("time", time)
        pose = _array(self.pose, "pose", (k, None))
        tensions = _array(self.tensions, "tensions", (k, None))
        n, m = pose.shape[1], tensions.shape[1]
        if n == 0:
            raise ValueError("pose: expected at least one coordinate, got shape (k, 0)")
        if m == 0:
            raise ValueError("tensions: expected at least one cable, got shape (k, 0)")
        put("pose", pose)
        put("tensions", tensions)
        for name in ("pose_desired", "pose_measured"):
            put(name, _array(getattr(self, name), name, (k, n)))
        if self.l0_measured is None:
            put("l0_measured", self.l0)
        for name in ("tensions_cmd", "l0", "l0_measured", "motor_torque"):
            put(name, _array(getattr(self, name), name, (k, m)))
        put("slack", _array(self.slack, "slack", (k, m), "bool"))
        put("tda_status", _array(self.tda_status, "tda_status", (k,), "str"))

        if not isinstance(self.events, dict):
            raise ValueError(f"events: expected a dict of str -> int, got {type(self.events).__name__}")
        events: dict[str, int] = {}
        for key, value in self.events.items():
            if not isinstance(key, str) or isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                raise ValueError(f"events: expected str -> int items, got {key!r}: {value!r}")
            events[key] = int(value)
        put("events", events)
        log = []
        for k, e in enumerate(self.event_log):
            try:
                e = e if isinstance(e, Event) else Event(**e)
            except TypeError:
                raise ValueError(f"event_log[{k}]: expected an Event or a dict of its fields, got {e!r}") from None
            if e.cable is not None and not 0 <= e.cable < m:
                raise ValueError(f"event_log[{k}]: cable {e.cable} does not exist ({m} cables)")
            log.append(e)
        put("event_log", tuple(log))
        if not isinstance(self.meta, dict) or not all(isinstance(key, str) for key in self.meta):
            raise ValueError("meta: expected a dict with str keys")
        meta = dict(self.meta)
        try:
            json.dumps(meta, cls=_MetaEncoder)
        except (TypeError, ValueError) as e:
            raise ValueError(f"meta: not serialisable ({e})") from None
        if "cable_names" in meta and len(meta["cable_names"]) != m:
            raise ValueError(f"meta: 'cable_names' has {len(meta['cable_names'])} names for {m} cables")
        for key in ("t_min", "t_max"):
            if key in meta and np.shape(meta[key]) not in ((), (m,)):
                raise ValueError(f"meta: '{key}' must be a scalar or {m} values, got shape {np.shape(meta[key])}")
        put("meta", meta)
        try:
            coordinate_names(n, meta.get("motion_pattern"))
        except ValueError as e:
            raise ValueError(f"meta: {e}") from None

    # --- equality and repr ----------------------------------------------------------------------
    # (FieldsEqual: every field equal, the logs element by element, the events, the event log and
    # meta)

    def __repr__(self) -> str:
        """The run in one line: robot and method, ticks and duration, sizes, events.

        Examples
        --------
        >>> import numpy as np
        >>> from cdpr.sim.result import SimulationResult, Event
        >>> z = np.zeros((3, 2))
        >>> SimulationResult([0, 1, 2], z, z, z, z + 5, z, z, z, z, ["ok"] * 3, meta={"robot": "demo"},
        ...                  event_log=[Event("slack", 1, 1.0, 2.0, 2)])
        SimulationResult(demo, 3 ticks over 3 s, 2 coordinates, 2 cables, 1 event: slack)
        """
        what = " ".join(str(self.meta[key]) for key in ("robot", "method") if key in self.meta) or "run"
        kinds = sorted({e.kind for e in self.event_log})
        events = f"{len(self.event_log)} event{'s' if len(self.event_log) != 1 else ''}: {', '.join(kinds)}" \
            if self.event_log else "no events"
        duration = float(self.time[-1] - self.time[0]) + self._period()
        return (f"SimulationResult({what}, {self.n_ticks} ticks over {duration:.4g} s, {self.dof} coordinates, "
                f"{self.n_cables} cables, {events})")

    # --- sizes and derived logs ---------------------------------------------------------------
    @property
    def n_ticks(self) -> int:
        return int(self.time.size)

    @property
    def n_cables(self) -> int:
        return int(self.tensions.shape[1])

    @property
    def dof(self) -> int:
        return int(self.pose.shape[1])

    @property
    def coordinates(self) -> tuple[str, ...]:
        """Names of the pose coordinates (from meta["motion_pattern"], else guessed from n)."""
        return coordinate_names(self.dof, self.meta.get("motion_pattern"))

    @property
    def cable_names(self) -> list[str]:
        """meta["cable_names"], or "cable 1".."cable m"."""
        return [str(c) for c in self.meta.get("cable_names", [f"cable {i + 1}" for i in range(self.n_cables)])]

    @property
    def pose_error(self) -> np.ndarray:
        """pose_desired - pose, (k, n) (coordinate differences: m and rad)."""
        return self.pose_desired - self.pose

    @property
    def position_error_norm(self) -> np.ndarray:
        """|position part of pose_error| (k,) (m)."""
        cols = [i for i, c in enumerate(self.coordinates) if not _is_angle(c)]
        return np.linalg.norm(self.pose_error[:, cols], axis=1)

    # --- what happened ------------------------------------------------------------------------
    def problems(self) -> list[str]:
        """One line per kind of event that did occur (the run did not do what was asked): the
        cables, how many ticks in how many stretches, and when; empty for a clean run. (One event
        of a kind is described in full.)

        Returns
        -------
        list of str
            One line per kind of event in :attr:`event_log`, in the order of ``EVENT_KINDS``.

        Examples
        --------
        >>> import numpy as np
        >>> from cdpr.sim.result import SimulationResult, Event
        >>> z = np.zeros((4, 2))
        >>> res = SimulationResult([0, 1, 2, 3], z, z, z, z + 5, z, z, z, z, ["ok"] * 4,
        ...                        event_log=[Event("slack", 1, 0.0, 1.0, 2), Event("slack", 1, 3.0, 3.0, 1),
        ...                                   Event("fk_failed", None, 2.0, 2.0, 1)])
        >>> for line in res.problems():
        ...     print(line)
        slack (no tension) on cable 2: 3 cable-ticks in 2 stretches, 0.000-3.000 s
        encoder forward geometry failed, 2.000 s
        >>> SimulationResult([0, 1], z[:2], z[:2], z[:2], z[:2], z[:2], z[:2], z[:2], z[:2], ["ok"] * 2).problems()
        []
        """
        lines = []
        labels = [c if c.startswith("cable") else f"cable {c}" for c in self.cable_names]
        for kind, what in EVENT_KINDS.items():
            found = [e for e in self.event_log if e.kind == kind]
            if not found:
                continue
            if len(found) == 1:
                lines.append(found[0].describe(labels))
                continue
            cables = sorted({e.cable for e in found if e.cable is not None})
            names = [self.cable_names[c].removeprefix("cable ") for c in cables]
            on = f" on cable{'s' if len(cables) > 1 else ''} {', '.join(names)}" if cables else ""
            ticks = sum(e.ticks for e in found)
            unit = "cable-ticks" if cables else "ticks"
            lines.append(f"{what}{on}: {ticks} {unit} in {len(found)} stretches, "
                         f"{found[0].start:.3f}-{max(e.end for e in found):.3f} s")
        return lines

    def summary(self) -> str:
        """What the run did, in a few lines: duration, largest position error and tensions, the
        path check's findings, and one line per kind of event (:meth:`problems`; every event is
        in :attr:`event_log`).

        Returns
        -------
        str
            The lines, joined by newlines (no final newline).

        Examples
        --------
        >>> import numpy as np
        >>> from cdpr.sim.result import SimulationResult, Event
        >>> z = np.zeros((3, 2))
        >>> res = SimulationResult([0, 1, 2], z, z, z, z + 5, z, z, z, z, ["ok"] * 3,
        ...                        event_log=[Event("slack", 1, 1.0, 2.0, 2)])
        >>> print(res.summary().splitlines()[-1])
          cable 2: slack (no tension), 1.000-2.000 s (2 ticks)
        """
        lines = [f"{self.meta.get('robot', 'robot')}: {self.time[-1] - self.time[0] + self._period():.3f} s, "
                 f"largest position error {self.position_error_norm.max() * 1e3:.3f} mm, tensions "
                 f"{self.tensions.min():.1f} to {self.tensions.max():.1f} N"]
        for reason in self.meta.get("path_check", []):
            lines.append(f"  path check: {reason}")
        problems = self.problems()
        lines += [f"  {line}" for line in problems] if problems else ["  no events: every tick ok"]
        if len(self.event_log) > len(problems):
            lines.append(f"  (event_log lists all {len(self.event_log)} events)")
        return "\n".join(lines)

    def _period(self) -> float:
        return float(self.time[1] - self.time[0]) if self.n_ticks > 1 else 0.0

    # --- files --------------------------------------------------------------------------------
    _ARRAYS = ("time", "pose", "pose_desired", "pose_measured", "tensions", "tensions_cmd", "l0", "l0_measured",
               "motor_torque", "slack", "tda_status")

    def to_npz(self, path: str | Path) -> None:
        """Writes every field to a NumPy ``.npz`` file (``events`` and ``meta`` as JSON), read back
        exactly by :meth:`from_npz`.

        Parameters
        ----------
        path : str or pathlib.Path
            The file to write (replaced if it exists; no ".npz" is appended).

        Examples
        --------
        >>> import numpy as np, tempfile, os
        >>> from cdpr.sim.result import SimulationResult
        >>> z = np.zeros((2, 3))
        >>> res = SimulationResult([0.0, 0.1], z, z, z, z, z, z, z, z.astype(bool), ["ok", "ok"])
        >>> path = os.path.join(tempfile.mkdtemp(), "run.npz")
        >>> res.to_npz(path)
        >>> SimulationResult.from_npz(path).tda_status.tolist()
        ['ok', 'ok']
        """
        arrays = {name: getattr(self, name) for name in self._ARRAYS}
        with open(path, "wb") as f:  # a file object: numpy would append ".npz" to a bare name
            np.savez(f, format_version=np.array(_FORMAT_VERSION), events=np.array(json.dumps(self.events)),
                     meta=np.array(json.dumps(self.meta, cls=_MetaEncoder)),
                     event_log=np.array(json.dumps([asdict(e) for e in self.event_log])), **arrays)

    @classmethod
    def from_npz(cls, path: str | Path) -> "SimulationResult":
        """Reads a file written by :meth:`to_npz`.

        Parameters
        ----------
        path : str or pathlib.Path
            A file written by :meth:`to_npz` (format version 1, 2 or 3; version 1 has no event log,
            versions 1 and 2 no ``l0_measured``).

        Returns
        -------
        SimulationResult
            Equal in every field to the one written.

        Raises
        ------
        ValueError
            If the file is not a SimulationResult file (missing fields, unknown version), or its
            fields are inconsistent (as at construction).

        Examples
        --------
        >>> import numpy as np, tempfile, os
        >>> from cdpr.sim.result import SimulationResult, Event
        >>> z = np.zeros((2, 3))
        >>> res = SimulationResult([0.0, 0.1], z, z, z, z + 7, z, z, z, z.astype(bool), ["ok", "ok"],
        ...                        events={"slack_ticks": 1}, meta={"robot": "demo"},
        ...                        event_log=[Event("slack", 0, 0.1, 0.1, 1)])
        >>> path = os.path.join(tempfile.mkdtemp(), "run.npz")
        >>> res.to_npz(path)
        >>> back = SimulationResult.from_npz(path)
        >>> back.events, back.meta["robot"], back.event_log[0].kind, float(back.tensions[1, 2])
        ({'slack_ticks': 1}, 'demo', 'slack', 7.0)
        """
        with np.load(path, allow_pickle=False) as data:
            version = int(data["format_version"]) if "format_version" in data.files else 0
            names = [n for n in cls._ARRAYS if n != "l0_measured" or version >= 3]  # versions 1, 2: l0 only
            missing = [name for name in (*names, "events", "meta", "format_version") if name not in data.files]
            if missing:
                raise ValueError(f"path: not a SimulationResult file (missing {', '.join(missing)})")
            if version not in (1, 2, _FORMAT_VERSION):
                raise ValueError(f"path: unknown SimulationResult format version {version}")
            arrays = {name: data[name] for name in names}
            events = json.loads(str(data["events"]))
            meta = json.loads(str(data["meta"]), object_hook=_meta_hook)
            log = json.loads(str(data["event_log"])) if version >= 2 else []  # version 1 had no event log
        return cls(**arrays, events=events, meta=meta, event_log=log)

    def csv_header(self) -> list[str]:
        """The CSV column names: time, the pose (x, y, ...), the desired pose (x_d, ...), the measured
        pose (x_m, ...), then per cable t_i, t_cmd_i, l0_i, l0_m_i (as the encoders read it), tau_i,
        slack_i (i = 1..m), tda_status.

        Returns
        -------
        list of str
            1 + 3 n + 6 m + 1 names, the pose coordinates named as :attr:`coordinates`.

        Examples
        --------
        >>> import numpy as np
        >>> from cdpr.sim.result import SimulationResult
        >>> z = np.zeros((2, 2))
        >>> res = SimulationResult([0.0, 0.1], z, z, z, z, z, z, z, z, ["ok", "ok"])
        >>> res.csv_header()
        ['time', 'x', 'z', 'x_d', 'z_d', 'x_m', 'z_m', 't_1', 't_2', 't_cmd_1', 't_cmd_2', 'l0_1', 'l0_2',
         'l0_m_1', 'l0_m_2', 'tau_1', 'tau_2', 'slack_1', 'slack_2', 'tda_status']
        """
        c, r = self.coordinates, range(1, self.n_cables + 1)
        return ["time", *c, *(f"{q}_d" for q in c), *(f"{q}_m" for q in c),
                *(f"t_{i}" for i in r), *(f"t_cmd_{i}" for i in r), *(f"l0_{i}" for i in r),
                *(f"l0_m_{i}" for i in r), *(f"tau_{i}" for i in r), *(f"slack_{i}" for i in r), "tda_status"]

    def to_csv(self, path: str | Path, every: int = 1) -> None:
        """Writes one row per tick (or every ``every``-th tick, from the first) under a header row
        (:meth:`csv_header`), in SI units.

        Floats are written with "%.9g", slack as 0/1, so the same result always gives the same
        bytes (Unix line ends, UTF-8).

        Parameters
        ----------
        path : str or pathlib.Path
            The file to write (replaced if it exists).
        every : int, default 1
            Write every ``every``-th tick, starting with the first.

        Raises
        ------
        ValueError
            If ``every`` is not a whole number >= 1.

        Examples
        --------
        >>> import numpy as np, tempfile, os
        >>> from cdpr.sim.result import SimulationResult
        >>> z = np.zeros((2, 1))
        >>> res = SimulationResult([0.0, 0.1], z, z, z, z + 50, z, z, z, z.astype(bool), ["ok", "infeasible"])
        >>> path = os.path.join(tempfile.mkdtemp(), "run.csv")
        >>> res.to_csv(path)
        >>> print(open(path).read().strip())
        time,q1,q1_d,q1_m,t_1,t_cmd_1,l0_1,l0_m_1,tau_1,slack_1,tda_status
        0,0,0,0,50,0,0,0,0,0,ok
        0.1,0,0,0,50,0,0,0,0,0,infeasible
        """
        if isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1:
            raise ValueError(f"every: expected a whole number of ticks >= 1, got {every!r}")
        floats = np.hstack([self.time[:, None], self.pose, self.pose_desired, self.pose_measured, self.tensions,
                            self.tensions_cmd, self.l0, self.l0_measured, self.motor_torque])[::every]
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(self.csv_header())
        for row, slack, status in zip(floats, self.slack[::every], self.tda_status[::every]):
            writer.writerow([*(_FLOAT_FORMAT % v for v in row), *("1" if s else "0" for s in slack), str(status)])
        Path(path).write_bytes(buf.getvalue().encode("utf-8"))

    # --- figures ------------------------------------------------------------------------------
    def plot(self, kind: str = "tensions", ax: Any = None) -> Any:
        """A figure of the logs against time.

        Parameters
        ----------
        kind : {"tensions", "pose_error", "displacement"}
            ``"tensions"``: the actual tensions of every cable (N), the limits meta["t_min"] and
            meta["t_max"] (when given) as dashed lines, a legend of cable names.
            ``"pose_error"``: pose_desired - pose, positions in mm (left axis), angles in mrad
            (dashed, right axis).
            ``"displacement"``: pose - pose_desired along each position axis (mm).
        ax : matplotlib Axes, optional
            Draw into this axes (default: a new figure).

        Returns
        -------
        matplotlib.figure.Figure

        Raises
        ------
        ValueError
            For an unknown ``kind``.

        Examples
        --------
        >>> import numpy as np
        >>> from cdpr.sim.result import SimulationResult
        >>> z = np.zeros((3, 2))
        >>> res = SimulationResult([0, 1, 2], z, z, z, z + 5, z, z, z, z, ["ok"] * 3, meta={"t_min": 1, "t_max": 9})
        >>> fig = res.plot("tensions")
        """
        if kind not in PLOT_KINDS:
            raise ValueError(f"kind: expected one of {', '.join(PLOT_KINDS)}, got {kind!r}")
        import matplotlib.pyplot as plt  # only where a figure is drawn: `import cdpr` does not load matplotlib

        fig, ax = (ax.figure, ax) if ax is not None else plt.subplots(figsize=(8, 4.5))
        title = " ".join(str(self.meta[key]) for key in ("robot", "method") if key in self.meta)
        if kind == "tensions":
            self._plot_tensions(ax)
        elif kind == "pose_error":
            self._plot_pose_error(ax)
        else:
            self._plot_displacement(ax)
        ax.set_xlabel("time (s)")
        ax.set_title(f"{title}: {kind.replace('_', ' ')}" if title else kind.replace("_", " "))
        ax.grid(True, alpha=0.3)
        fig.tight_layout()
        return fig

    def _plot_tensions(self, ax: Any) -> None:
        for i, name in enumerate(self.cable_names):
            ax.plot(self.time, self.tensions[:, i], lw=1.2, label=name)
        for key in ("t_min", "t_max"):
            if key in self.meta:
                for j, value in enumerate(np.unique(np.asarray(self.meta[key], dtype=float))):
                    ax.axhline(value, color="k", ls="--", lw=1.0, label=key if j == 0 else None)
        ax.set_ylabel("tension (N)")
        ax.legend(loc="best", fontsize=8, ncol=2 if self.n_cables > 4 else 1)

    def _plot_pose_error(self, ax: Any) -> None:
        err = self.pose_error
        lines = []
        angles = [i for i, c in enumerate(self.coordinates) if _is_angle(c)]
        for i, c in enumerate(self.coordinates):
            if i not in angles:
                lines += ax.plot(self.time, err[:, i] * 1e3, lw=1.2, label=f"{c} (mm)")
        ax.set_ylabel("position error (mm)")
        if angles:
            ax2 = ax.twinx()
            for i in angles:
                lines += ax2.plot(self.time, err[:, i] * 1e3, ls="--", lw=1.2, color=f"C{i}",
                                  label=f"{self.coordinates[i]} (mrad)")
            ax2.set_ylabel("orientation error (mrad)")
        ax.legend(lines, [ln.get_label() for ln in lines], loc="best", fontsize=8)

    def _plot_displacement(self, ax: Any) -> None:
        d = self.pose - self.pose_desired
        for i, c in enumerate(self.coordinates):
            if not _is_angle(c):
                ax.plot(self.time, d[:, i] * 1e3, lw=1.2, label=c)
        ax.set_ylabel("displacement from desired pose (mm)")
        ax.legend(loc="best", fontsize=8)
