"""The Robot: an immutable cable-driven parallel robot model with its geometry and stiffness.

Every per-pose function takes a pose in the motion pattern's coordinates, either one pose
(shape (n,)) or a batch (shape (N, n)); batches are looped over in C++, and the result gains a
leading axis of size N.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from cdpr import _core
from cdpr.model.patterns import PATTERNS, MotionPattern, rows
from cdpr._checks import shown, vector
from cdpr.model.robot_file import RobotFileError, RobotSpec, parse_robot_dict, read_robot_file
from cdpr.model.winch import WinchParameters

__all__ = ["Robot", "RobotWarning", "ForwardGeometryResult", "load_robot", "checked_robot", "MODELS_DIR", "shipped_models"]


class RobotWarning(UserWarning):
    """A robot that loads but will not work as it stands (singular or infeasible at its home pose)."""

MODELS_DIR = Path(__file__).parent / "models"


def shipped_models() -> list[str]:
    """Names of the robot models shipped with cdpr (loadable by ``load_robot(name)``).

    Returns
    -------
    list of str
        The names, sorted.

    Examples
    --------
    >>> import cdpr
    >>> "rowc" in cdpr.shipped_models()
    True
    """
    return sorted(p.stem for p in MODELS_DIR.glob("*.yaml"))


def _plain(value: Any, name: str) -> Any:
    """A number as the file format holds it (numpy scalars become Python numbers)."""
    return value.item() if isinstance(value, np.generic) else value


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


def _per_cable(value: ArrayLike, m: int, name: str) -> np.ndarray:
    a = _array(value, name)
    if a.ndim == 0:
        return np.full(m, float(a))
    if a.shape != (m,):
        raise ValueError(f"{name}: expected a scalar or {m} values (one per cable), got shape {a.shape}")
    return a.copy()


def _pulleys(spec: RobotSpec) -> tuple[np.ndarray, np.ndarray]:
    """The spec's pulley radii (m,) and axes (m, 3), zeros where it has none (point exits)."""
    m = len(spec.exit_points)
    radius = np.zeros(m) if spec.pulley_radius is None else np.asarray(spec.pulley_radius, dtype=float)
    axis = np.zeros((m, 3)) if spec.pulley_axis is None else np.asarray(spec.pulley_axis, dtype=float)
    return radius, np.ascontiguousarray(axis.reshape(-1, 3))


def _array(value: ArrayLike, name: str) -> np.ndarray:
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected numbers, got {value!r}") from None


@dataclass(frozen=True)
class ForwardGeometryResult:
    """Result of :meth:`Robot.forward_geometry`."""

    pose: np.ndarray
    status: str  # "ok", "not_converged" or "singular"
    iterations: int
    residual: float  # |l(pose) - lengths| (m)
    message: str = ""  # why the status is not "ok"


class Robot:
    """A cable-driven parallel robot (immutable).

    Build one with :func:`load_robot` (a shipped model name or a YAML file) or
    :meth:`Robot.from_arrays`. Attributes are read-only arrays.

    Parameters
    ----------
    spec : RobotSpec
        A checked robot description (what :mod:`cdpr.model.robot_file` reads from a robot file).

    Raises
    ------
    RobotFileError
        If the C++ core refuses the description, or its numbers overflow at the home pose.

    Warns
    -----
    RobotWarning
        If the home pose is singular or cannot be held under gravity, or t_max exceeds what the
        winches give.

    Examples
    --------
    >>> import cdpr
    >>> rowc = cdpr.load_robot("rowc")
    >>> rowc.name, rowc.motion_pattern, rowc.n_cables, rowc.dof, rowc.redundancy
    ('rowc', '3R3T', 8, 6, 2)
    >>> rowc.exit_points.shape, rowc.exit_points.flags.writeable
    ((8, 3), False)
    """

    __slots__ = ("_model", "_spec")

    def __init__(self, spec: RobotSpec):
        try:
            model = _core.Robot(
                spec.name, spec.motion_pattern, np.ascontiguousarray(spec.exit_points), np.ascontiguousarray(spec.anchor_points),
                spec.t_min, spec.t_max, spec.ES, spec.l_extra, float(spec.mass), spec.com, spec.inertia,
                spec.gravity, spec.home_pose, spec.winch.core(), *_pulleys(spec),
                np.full(len(spec.exit_points), np.inf) if spec.frame_stiffness is None else spec.frame_stiffness,
            )
        except ValueError as e:
            raise RobotFileError(f"{spec.origin or spec.name}: {spec.named_as_written(str(e))}") from None
        object.__setattr__(self, "_model", model)
        object.__setattr__(self, "_spec", spec)
        self._warn_if_unusable()

    def __reduce__(self) -> tuple:
        """Pickled as its description (a study's robot crosses to Dask workers this way)."""
        return (_unpickle_robot, (self._spec,))

    def _warn_if_unusable(self) -> None:
        """A RobotWarning when the robot loads (its description is valid) but will not work as
        it stands: a home pose that is singular or cannot be held under gravity (solve, polygon
        and simulate fail there), or tension limits above what its winches give."""
        where = self._spec.origin or self.name
        cap = self.winch.max_tension
        if self.t_max.max() > cap * (1 + 1e-12):
            warnings.warn(f"{where}: t_max reaches {self.t_max.max():g} N but the winches give at most {cap:.4g} N "
                          "(G torque_limit / r): tensions above that are commanded but not delivered; give the "
                          "robot its winch (robot file 'winch' section)", RobotWarning, stacklevel=4)
        # The margin LP decides feasibility for any redundancy (the feasible set's vertices only up
        # to r = 4); a square robot (r = 0) has one tension set, the barycenter's.
        method = "optimally_safe" if self.redundancy >= 1 else "barycenter"
        # The core's solver directly: the model does not depend on the tension package above it.
        answer = _core.TensionDistribution(self.core, 1).solve(
            _core.METHODS.index(method), np.array(self.home_pose, dtype=float), np.zeros(self.dof), _core.TdaSettings(),
            np.empty(self.n_cables))
        status, message, violation = _core.STATUSES[answer.status_code], answer.message, answer.bound_violation
        if status == "invalid_input":  # numbers that overflow at the home pose (tension limits near 1e308)
            e = f"{method}: {message}"
            limits = np.maximum(np.abs(self.t_min), np.abs(self.t_max))
            i = int(np.argmax(limits))
            field = f"cables[{i}].{'t_max' if abs(self.t_max[i]) >= abs(self.t_min[i]) else 't_min'}"
            raise RobotFileError(f"{where}: {field if limits[i] > 1e150 else 'the robot'}: its numbers overflow at "
                                 f"the home pose ({e})")
        if status == "singular":
            warnings.warn(f"{where}: the home pose is singular ({message.removeprefix('singular: ')}); "
                          "no tension distribution exists there", RobotWarning, stacklevel=4)
        elif status == "infeasible":
            warnings.warn(f"{where}: no tensions within [t_min, t_max] hold the platform at its home pose under "
                          f"gravity (the least-violating ones exceed a limit by {violation:.3g} N)",
                          RobotWarning, stacklevel=4)

    def __setattr__(self, key: str, value: Any) -> None:
        raise AttributeError("a Robot is immutable; build a new one instead")

    # --- construction -------------------------------------------------------------------------
    @classmethod
    def from_arrays(
        cls,
        exit_points: ArrayLike,
        anchor_points: ArrayLike | None,
        *,
        t_min: ArrayLike,
        t_max: ArrayLike,
        ES: ArrayLike,
        mass: float,
        com: ArrayLike = (0.0, 0.0, 0.0),
        inertia: ArrayLike | None = None,
        gravity: ArrayLike = (0.0, 0.0, -9.81),
        motion_pattern: str = "3R3T",
        home_pose: ArrayLike | None = None,
        l_extra: ArrayLike = 0.0,
        winch: WinchParameters | None = None,
        pulley_radius: ArrayLike = 0.0,
        pulley_axis: ArrayLike | None = None,
        frame_stiffness: ArrayLike = np.inf,
        name: str = "robot",
        cable_names: tuple[str, ...] | None = None,
    ) -> "Robot":
        """A robot from arrays, by the rules of the robot file format (docs/robot-files.md): the
        arguments become a robot file's fields and go through the same checks, and errors name
        those fields (``platform.mass``, ``cables[2].t_min``, ``winch.drum_radius``).

        Parameters
        ----------
        exit_points : array_like, shape (m, 3)
            Cable exit points a_i in F_b (m).
        anchor_points : array_like, shape (m, 3), or None
            Anchor points b_i^p in F_p (m); None for point-mass patterns (all at P).
        t_min, t_max, ES : float or array_like, shape (m,)
            Tension limits (N) and axial stiffness E S (N), a scalar applying to every cable.
        mass : float
            Platform mass (kg), required (as in a robot file).
        com, inertia, gravity
            Centre of mass in F_p (m), inertia at the centre of mass in F_p (3x3 matrix or its 3
            diagonal values, kg m^2; required except for the point-mass patterns 3T and 2T) and
            gravity (m/s^2).
        motion_pattern : {"3R3T", "1R2T", "3T", "2T"}
        home_pose : array_like, optional
            In the pattern's coordinates; default: the centroid of the exit points, no rotation.
        l_extra : float or array_like
            Extra cable length from drum to exit point (m), in k_i = E S / (l_i + l_extra,i).
        winch : WinchParameters, optional
            Every cable's winch and motor (default: ROWC's, :class:`cdpr.WinchParameters`).
        pulley_radius : float or array_like, shape (m,)
            Radius r_p of a swivelling pulley at each exit point (m); 0 (the default) for a cable
            that leaves from its exit point (docs/robot-files.md, "Pulleys").
        pulley_axis : array_like, shape (3,) or (m, 3), optional
            The swivel axes in F_b, pointing the way each cable arrives from its winch (normalised;
            required where a radius is > 0).
        frame_stiffness : float or array_like, shape (m,)
            The frame's stiffness at each exit point along the cable (N/m), in series with the
            cable; ``inf`` (the default) for a rigid frame.

        name : str, default "robot"
            The robot's name (in messages and its repr).
        cable_names : tuple of str, optional
            One name per cable (default: "1", "2", ...).

        Returns
        -------
        Robot

        Raises
        ------
        RobotFileError
            A ValueError naming the field and the problem (shape, non-finite number, limits, ...).

        Warns
        -----
        RobotWarning
            If the home pose is singular or cannot be held under gravity, or t_max exceeds what
            the winches give.

        Examples
        --------
        >>> import numpy as np, cdpr
        >>> a = [[0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1], [0.5, 0.5, 0]]
        >>> r = cdpr.Robot.from_arrays(a, None, t_min=1, t_max=100, ES=1e4, mass=1.0,
        ...                            motion_pattern="3T", home_pose=[0.5, 0.4, 0.5])
        >>> r.n_cables, r.dof
        (5, 3)
        """
        if motion_pattern not in PATTERNS:
            raise RobotFileError(f"motion_pattern: expected one of {', '.join(PATTERNS)}, got {motion_pattern!r}")
        a = _array(exit_points, "exit_points")
        if a.ndim != 2 or a.shape[1] != 3:
            raise RobotFileError(f"exit_points: expected an (m, 3) array, got shape {a.shape}")
        m = a.shape[0]
        b = None if anchor_points is None else _array(anchor_points, "anchor_points")
        if b is not None and b.shape != a.shape:
            raise RobotFileError(f"anchor_points: expected shape {a.shape} (one per exit point), got {b.shape}")
        if home_pose is None:
            c = a.mean(axis=0) if m else np.zeros(3)
            # the centre of the exit points, not turned: the pattern's rows of the screw [c; 0]
            home_pose = np.r_[c, 0.0, 0.0, 0.0][rows(motion_pattern)].tolist()
        per = {key: _per_cable(value, m, key).tolist() for key, value in
               (("t_min", t_min), ("t_max", t_max), ("EA", ES), ("l_extra", l_extra))}
        frame = _per_cable(frame_stiffness, m, "frame_stiffness")
        radius = _per_cable(pulley_radius, m, "pulley_radius")
        axis = None if pulley_axis is None else _array(pulley_axis, "pulley_axis")
        if axis is not None:
            if axis.shape == (3,):
                axis = np.tile(axis, (m, 1))
            if axis.shape != (m, 3):
                raise RobotFileError(f"pulley_axis: expected shape (3,) or ({m}, 3), got {axis.shape}")
        cables = []
        for i in range(m):
            cable: dict[str, Any] = {"exit_point": a[i].tolist(), **{key: per[key][i] for key in per}}
            if frame[i] != np.inf:
                cable["frame_stiffness"] = float(frame[i])
            if radius[i] != 0.0 or axis is not None:
                cable["pulley"] = {"radius": float(radius[i]), **({} if axis is None else {"axis": axis[i].tolist()})}
            if b is not None:
                cable["anchor_point"] = b[i].tolist()
            if cable_names is not None:
                cable["name"] = cable_names[i]
            cables.append(cable)
        platform: dict[str, Any] = {"mass": _plain(mass, "mass"), "com": _array(com, "com").tolist()}
        if inertia is not None:
            platform["inertia"] = _array(inertia, "inertia").tolist()
        data = {"name": name, "motion_pattern": motion_pattern, "home_pose": _array(home_pose, "home_pose").tolist(),
                "gravity": _array(gravity, "gravity").tolist(), "platform": platform, "cables": cables,
                "winch": (winch or WinchParameters()).as_dict()}
        return cls(parse_robot_dict(data, "Robot.from_arrays"))

    def replace(self, **changes: Any) -> "Robot":
        """A new robot with some fields changed (checked as at construction): any of
        ``exit_points``, ``anchor_points``, ``t_min``, ``t_max``, ``ES``, ``l_extra``, ``mass``,
        ``com``, ``inertia``, ``gravity``, ``home_pose``, ``winch``, ``pulley_radius``,
        ``pulley_axis``, ``frame_stiffness``, ``name``.

        Parameters
        ----------
        **changes
            The new values, by field name, as :meth:`from_arrays` takes them (``ES`` for the axial
            stiffness). The motion pattern, cable names, description and source are kept.

        Returns
        -------
        Robot
            The new robot; this one is unchanged.

        Raises
        ------
        ValueError
            For an unknown field name.
        RobotFileError
            If a new value fails the robot file's checks (the message names the field).

        Examples
        --------
        >>> import cdpr
        >>> rowc = cdpr.load_robot("rowc")
        >>> float(rowc.replace(t_max=300.0).t_max[0])
        300.0
        """
        fields = {"exit_points": self.exit_points, "anchor_points": self.anchor_points, "t_min": self.t_min,
                  "t_max": self.t_max, "ES": self.ES, "l_extra": self.l_extra, "mass": self.mass, "com": self.com,
                  "inertia": self.inertia, "gravity": self.gravity, "home_pose": self.home_pose, "winch": self.winch,
                  "pulley_radius": self.pulley_radius, "pulley_axis": self.pulley_axis if self.has_pulleys else None,
                  "frame_stiffness": self.frame_stiffness,
                  "name": self.name}
        unknown = sorted(set(changes) - set(fields))
        if unknown:
            raise ValueError(f"replace: unknown field(s) {', '.join(unknown)} (allowed: {', '.join(fields)})")
        fields.update(changes)
        # from_arrays's checks and warnings, named for this call and warned at its caller
        origin, here = "Robot.from_arrays: ", f"{self.name}.replace: "
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", RobotWarning)
            try:
                new = Robot.from_arrays(fields.pop("exit_points"), fields.pop("anchor_points"),
                                        motion_pattern=self.motion_pattern, cable_names=self.cable_names, **fields)
            except RobotFileError as e:
                raise RobotFileError(str(e).replace(origin, here, 1)) from None
        for w in caught:
            warnings.warn(str(w.message).replace(origin, here, 1), w.category, stacklevel=2)
        spec = replace(new._spec, description=self.description, source=self.source)
        return Robot.__new__(Robot)._init_from(new._model, spec)

    def _init_from(self, model: Any, spec: RobotSpec) -> "Robot":
        object.__setattr__(self, "_model", model)
        object.__setattr__(self, "_spec", spec)
        return self

    # --- description --------------------------------------------------------------------------
    @property
    def name(self) -> str:
        return self._spec.name

    @property
    def description(self) -> str:
        return self._spec.description

    @property
    def source(self) -> str:
        return self._spec.source

    @property
    def motion_pattern(self) -> str:
        return self._spec.motion_pattern

    @property
    def pattern(self) -> MotionPattern:
        """The motion pattern's facts (dof, rows, coordinate names, the wrench rule) as one object."""
        return MotionPattern.named(self._spec.motion_pattern)

    @property
    def n_cables(self) -> int:
        return self._model.n_cables

    @property
    def dof(self) -> int:
        return self._model.dof

    @property
    def redundancy(self) -> int:
        return self.n_cables - self.dof

    @property
    def home_pose(self) -> np.ndarray:
        return _readonly(self._spec.home_pose)

    @property
    def exit_points(self) -> np.ndarray:
        return _readonly(self._spec.exit_points)

    @property
    def anchor_points(self) -> np.ndarray:
        return _readonly(self._spec.anchor_points)

    @property
    def t_min(self) -> np.ndarray:
        return _readonly(self._spec.t_min)

    @property
    def t_max(self) -> np.ndarray:
        return _readonly(self._spec.t_max)

    @property
    def ES(self) -> np.ndarray:
        return _readonly(self._spec.ES)

    @property
    def l_extra(self) -> np.ndarray:
        return _readonly(self._spec.l_extra)

    @property
    def pulley_radius(self) -> np.ndarray:
        """Each exit point's pulley radius r_p (m), 0 for a point exit."""
        return _readonly(self._model.pulley_radius)

    @property
    def pulley_axis(self) -> np.ndarray:
        """Each pulley's unit swivel axis in F_b, shape (m, 3) (zero for a point exit)."""
        return _readonly(self._model.pulley_axis)

    @property
    def frame_stiffness(self) -> np.ndarray:
        """The frame's stiffness at each exit point along the cable (N/m, in series with the
        cable); ``inf`` for a rigid frame."""
        return _readonly(self._model.frame_stiffness)

    @property
    def has_pulleys(self) -> bool:
        """Whether any cable runs over a swivelling pulley (a radius > 0)."""
        return self._model.has_pulleys

    @property
    def mass(self) -> float:
        return self._spec.mass

    @property
    def com(self) -> np.ndarray:
        return _readonly(self._spec.com)

    @property
    def inertia(self) -> np.ndarray:
        return _readonly(self._spec.inertia)

    @property
    def gravity(self) -> np.ndarray:
        return _readonly(self._spec.gravity)

    @property
    def winch(self) -> WinchParameters:
        """Every cable's winch and motor (its ``max_tension`` is what a motor can hold, N)."""
        return self._spec.winch

    @property
    def cable_names(self) -> tuple[str, ...]:
        return self._spec.cable_names or tuple(str(i + 1) for i in range(self.n_cables))

    @property
    def core(self) -> Any:
        """The C++ model (cdpr._core.Robot), for the other bindings."""
        return self._model

    def __repr__(self) -> str:
        t_lo, t_hi = self._spec.t_min, self._spec.t_max
        limits = (f"{t_lo[0]:g} to {t_hi[0]:g} N" if np.ptp(t_lo) == 0 and np.ptp(t_hi) == 0
                  else f"{t_lo.min():g}..{t_lo.max():g} to {t_hi.min():g}..{t_hi.max():g} N (per cable)")
        es = self._spec.ES
        es_text = f"{es[0]:g} N" if np.ptp(es) == 0 else f"{es.min():g}..{es.max():g} N"
        lines = [
            f"Robot '{self.name}': {self.n_cables} cables, motion pattern {self.motion_pattern} "
            f"(n = {self.dof}, redundancy {self.redundancy})",
            f"  platform: mass {self.mass:g} kg, centre of mass {np.array2string(self._spec.com, precision=4)} m in F_p",
            f"  tensions: {limits}; E S: {es_text}",
            f"  home pose: {np.array2string(self._spec.home_pose, precision=4)}",
        ]
        if self.description:
            lines.append("  " + self.description.splitlines()[0])
        return "\n".join(lines)

    # --- geometry at a pose -------------------------------------------------------------------
    def _poses(self, pose: ArrayLike) -> tuple[np.ndarray, bool]:
        q = np.asarray(pose, dtype=float)
        batched = q.ndim == 2
        if q.ndim not in (1, 2) or q.shape[-1] != self.dof:
            raise ValueError(
                f"pose: motion pattern {self.motion_pattern} takes {self.dof} coordinates per pose "
                f"(shape ({self.dof},) or (N, {self.dof})), got shape {q.shape}")
        return np.ascontiguousarray(q.reshape(-1, self.dof)), batched

    def _per_pose(self, fn: Any, pose: ArrayLike) -> np.ndarray:
        q, batched = self._poses(pose)
        out = fn(self._model, q)
        return out if batched else out[0]

    def cable_lengths(self, pose: ArrayLike) -> np.ndarray:
        """Cable lengths l_i = |a_i - p - R b_i^p| (m): shape (m,), or (N, m) for N poses.

        Over a pulley, l_i = r_p beta_i + |T_i B_i|, measured from the exit point (the wrapped arc
        plus the free segment; :meth:`pulley_angles`).

        Parameters
        ----------
        pose : array_like, shape (n,) or (N, n)
            One pose or N poses in the motion pattern's coordinates (m, rad).

        Returns
        -------
        ndarray, shape (m,) or (N, m)
            The lengths, m.

        Raises
        ------
        ValueError
            If the pose does not have n coordinates (shape (n,) or (N, n)).

        Examples
        --------
        >>> import cdpr
        >>> r = cdpr.load_robot("rowc")
        >>> r.cable_lengths(r.home_pose).round(4)
        array([1.7633, 1.7633, 1.5916, 1.5916, 1.5916, 1.5916, 1.7633, 1.7633])
        """
        return self._per_pose(_core.cable_lengths, pose)

    def cable_vectors(self, pose: ArrayLike) -> np.ndarray:
        """Cable vectors L_i = a_i - p - b_i in F_b: shape (m, 3), or (N, m, 3).

        Over a pulley, the free segment L_i = T_i - p - b_i (:meth:`tangent_points`).

        Parameters
        ----------
        pose : array_like, shape (n,) or (N, n)
            One pose or N poses in the motion pattern's coordinates (m, rad).

        Returns
        -------
        ndarray, shape (m, 3) or (N, m, 3)
            L_i, from the anchor point B_i to the exit point A_i, m.

        Raises
        ------
        ValueError
            If the pose does not have n coordinates (shape (n,) or (N, n)).

        Examples
        --------
        >>> import cdpr
        >>> r = cdpr.load_robot("rowc")
        >>> r.cable_vectors(r.home_pose)[0].round(4).tolist()
        [1.4, -0.16, 1.06]
        >>> r.cable_vectors([r.home_pose, r.home_pose]).shape
        (2, 8, 3)
        """
        return self._per_pose(_core.cable_vectors, pose)

    def unit_vectors(self, pose: ArrayLike) -> np.ndarray:
        """Unit vectors u_i = L_i / |L_i| (from the anchor towards the exit point, or towards the
        pulley's tangent point): (m, 3) or (N, m, 3).

        Parameters
        ----------
        pose : array_like, shape (n,) or (N, n)
            One pose or N poses in the motion pattern's coordinates (m, rad).

        Returns
        -------
        ndarray, shape (m, 3) or (N, m, 3)
            The unit vectors in F_b.

        Raises
        ------
        ValueError
            If the pose does not have n coordinates (shape (n,) or (N, n)).

        Examples
        --------
        >>> import numpy as np, cdpr
        >>> r = cdpr.load_robot("rowc")
        >>> u = r.unit_vectors(r.home_pose)
        >>> u.shape, bool(np.allclose(np.linalg.norm(u, axis=1), 1.0))
        ((8, 3), True)
        """
        return self._per_pose(_core.unit_vectors, pose)

    def tangent_points(self, pose: ArrayLike) -> np.ndarray:
        """Where each cable leaves its pulley, T_i in F_b (the exit point a_i for a point exit):
        (m, 3) or (N, m, 3).

        Parameters
        ----------
        pose : array_like, shape (n,) or (N, n)
            One pose or N poses in the motion pattern's coordinates (m, rad).

        Returns
        -------
        ndarray, shape (m, 3) or (N, m, 3)
            T_i, m; the free segment runs from T_i to the anchor point B_i.

        Raises
        ------
        ValueError
            If the pose does not have n coordinates, or a pulley's route does not exist there
            (the anchor point on its swivel axis, or inside its pulley circle).

        Examples
        --------
        >>> import numpy as np, cdpr
        >>> r = cdpr.load_robot("rowc_pulleys")
        >>> T = r.tangent_points(r.home_pose)
        >>> bool(np.all(np.linalg.norm(T - r.exit_points, axis=1) < 2 * r.pulley_radius))
        True
        """
        return self._per_pose(_core.tangent_points, pose)

    def cable_paths(self, pose: ArrayLike, arc_points: int = 12) -> np.ndarray:
        """Each cable's path from its exit point to its anchor point, as points: the exit point
        A_i, the wrapped arc over its pulley (``arc_points`` points from A_i to the tangent point
        T_i, all at A_i for a point exit) and the anchor point B_i.

        Parameters
        ----------
        pose : array_like, shape (n,) or (N, n)
            One pose or N poses in the motion pattern's coordinates (m, rad).
        arc_points : int, default 12
            Points along each wrapped arc, its ends included (>= 2).

        Returns
        -------
        ndarray, shape (m, arc_points + 1, 3) or (N, m, arc_points + 1, 3)
            The polyline of each cable in F_b, m: for drawing it.

        Raises
        ------
        ValueError
            If the pose does not have n coordinates, a pulley's route does not exist there, or
            ``arc_points`` < 2.

        Examples
        --------
        >>> import numpy as np, cdpr
        >>> r = cdpr.load_robot("rowc_pulleys")
        >>> path = r.cable_paths(r.home_pose)
        >>> path.shape
        (8, 13, 3)
        >>> bool(np.allclose(np.linalg.norm(np.diff(path, axis=1), axis=2).sum(axis=1), r.cable_lengths(r.home_pose), atol=1e-3))
        True
        """
        if not (isinstance(arc_points, (int, np.integer)) and arc_points >= 2):
            raise ValueError(f"arc_points: expected an integer >= 2, got {arc_points!r}")
        q, batched = self._poses(pose)
        T = _core.tangent_points(self._model, q)
        B = T - _core.cable_vectors(self._model, q)
        wrap = _core.pulley_angles(self._model, q)[:, 1, :]
        a, e, r = self._spec.exit_points, self.pulley_axis, self.pulley_radius
        n = _core.swivel_directions(self._model, q)  # in the pulley plane, from the axis towards B
        phi = wrap[..., None] * np.linspace(0.0, 1.0, arc_points)  # (N, m, k)
        arc = (a[None, :, None, :] + r[None, :, None, None] * (
            (1.0 - np.cos(phi))[..., None] * n[:, :, None, :] + np.sin(phi)[..., None] * e[None, :, None, :]))
        paths = np.concatenate([arc, B[:, :, None, :]], axis=2)
        return paths if batched else paths[0]

    def swivel_directions(self, pose: ArrayLike) -> np.ndarray:
        """Each pulley's n_i: the unit vector in its plane, perpendicular to its swivel axis, from
        the axis towards the anchor point (the centre is A_i + r_p n_i); zero for a point exit.

        Parameters
        ----------
        pose : array_like, shape (n,) or (N, n)
            One pose or N poses in the motion pattern's coordinates (m, rad).

        Returns
        -------
        ndarray, shape (m, 3) or (N, m, 3)

        Raises
        ------
        ValueError
            If the pose does not have n coordinates, or a pulley's route does not exist there.

        Examples
        --------
        >>> import cdpr
        >>> r = cdpr.load_robot("rowc_pulleys")
        >>> r.swivel_directions(r.home_pose)[0].round(3).tolist()
        [-0.994, 0.114, 0.0]
        """
        return self._per_pose(_core.swivel_directions, pose)

    def pulley_angles(self, pose: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Each pulley's swivel angle gamma_i and wrap angle beta_i (rad), zero for a point exit.

        gamma_i turns the pulley plane about its swivel axis e_i from a reference direction (the
        base x axis projected onto the plane perpendicular to e_i; the y axis when |e_x| > 0.9);
        beta_i is the arc the cable wraps from the exit point to its tangent point
        (docs/theory.md, "Swivelling pulleys").

        Parameters
        ----------
        pose : array_like, shape (n,) or (N, n)
            One pose or N poses in the motion pattern's coordinates (m, rad).

        Returns
        -------
        swivel, wrap : ndarray, shape (m,) or (N, m)
            gamma_i in (-pi, pi] and beta_i in (0, 2 pi), rad.

        Raises
        ------
        ValueError
            If the pose does not have n coordinates, or a pulley's route does not exist there.

        Examples
        --------
        >>> import numpy as np, cdpr
        >>> r = cdpr.load_robot("rowc_pulleys")
        >>> swivel, wrap = r.pulley_angles(r.home_pose)
        >>> np.degrees(wrap).round(1)
        array([128. , 128. ,  62.7,  62.7,  62.7,  62.7, 128. , 128. ])
        """
        angles = self._per_pose(_core.pulley_angles, pose)
        return angles[..., 0, :], angles[..., 1, :]

    def cable_stiffness(self, pose: ArrayLike) -> np.ndarray:
        """Cable stiffness k_i = E S / (l_i + l_extra,i) (N/m): (m,) or (N, m).

        Parameters
        ----------
        pose : array_like, shape (n,) or (N, n)
            One pose or N poses in the motion pattern's coordinates (m, rad).

        Returns
        -------
        ndarray, shape (m,) or (N, m)
            The axial stiffness of each cable, N/m.

        Raises
        ------
        ValueError
            If the pose does not have n coordinates (shape (n,) or (N, n)).

        Examples
        --------
        >>> import cdpr
        >>> r = cdpr.load_robot("rowc")
        >>> r.cable_stiffness(r.home_pose)[:3].round().astype(int).tolist()
        [34027, 34027, 37698]
        """
        return self._per_pose(_core.cable_stiffness, pose)

    def wrench_matrix(self, pose: ArrayLike) -> np.ndarray:
        """Wrench matrix W, column i = [u_i; b_i x u_i] (pattern rows): (n, m) or (N, n, m).

        Parameters
        ----------
        pose : array_like, shape (n,) or (N, n)
            One pose or N poses in the motion pattern's coordinates (m, rad).

        Returns
        -------
        ndarray, shape (n, m) or (N, n, m)
            W, with W t the wrench the cable tensions t exert on the platform.

        Raises
        ------
        ValueError
            If the pose does not have n coordinates (shape (n,) or (N, n)).

        Examples
        --------
        >>> import cdpr
        >>> point5 = cdpr.load_robot("point5")
        >>> W = point5.wrench_matrix(point5.home_pose)
        >>> W.shape, W[:, 4].round(6).tolist()
        ((3, 5), [0.0, 0.0, -1.0])
        """
        return self._per_pose(_core.wrench_matrix, pose)

    def gravity_wrench(self, pose: ArrayLike) -> np.ndarray:
        """Gravity wrench w_g = [m g; c x m g], c = R c^p (pattern rows): (n,) or (N, n).

        Parameters
        ----------
        pose : array_like, shape (n,) or (N, n)
            One pose or N poses in the motion pattern's coordinates (m, rad).

        Returns
        -------
        ndarray, shape (n,) or (N, n)
            The wrench of gravity on the platform at P (N, N m).

        Raises
        ------
        ValueError
            If the pose does not have n coordinates (shape (n,) or (N, n)).

        Examples
        --------
        >>> import cdpr
        >>> r = cdpr.load_robot("rowc")
        >>> r.mass, round(float(r.gravity_wrench(r.home_pose)[2]), 2)
        (3.0, -29.43)
        """
        return self._per_pose(_core.gravity_wrench, pose)

    def stiffness(self, pose: ArrayLike, tensions: ArrayLike, *, parts: bool = False) -> Any:
        """Stiffness K = dw_e/dX = K_p + K_a + K_g (conventions.md), not symmetric in general.

        Parameters
        ----------
        pose : array_like, shape (n,) or (N, n)
        tensions : array_like, shape (m,) or (N, m)
            Cable tensions (N, >= 0: cables only pull); one set is used for every pose of a batch.
        parts : bool
            If True, return the tuple (K_p, K_a, K_g) instead of their sum.

        Returns
        -------
        ndarray, shape (n, n) or (N, n, n), or a tuple of three of them.

        Raises
        ------
        ValueError
            For shapes, a non-finite value or a negative tension.

        Examples
        --------
        >>> import numpy as np, cdpr
        >>> r = cdpr.load_robot("rowc")
        >>> K = r.stiffness(r.home_pose, np.full(8, 100.0))
        >>> K.shape, bool(K[0, 0] > K[1, 1])
        ((6, 6), True)
        """
        q, batched = self._poses(pose)
        t = np.asarray(tensions, dtype=float)
        if t.ndim == 1:
            t = np.broadcast_to(t, (q.shape[0], t.shape[0]))
        if t.ndim != 2 or t.shape != (q.shape[0], self.n_cables):
            raise ValueError(f"tensions: expected shape ({self.n_cables},) or ({q.shape[0]}, {self.n_cables}), "
                             f"got {np.shape(tensions)}")
        if np.all(np.isfinite(t)) and np.any(t < 0):  # (a non-finite tension: the core names its pose)
            i = np.unravel_index(np.argmin(t), t.shape)[-1]
            raise ValueError(f"tensions: cables only pull; cable {i + 1} has {float(t.min()):g} N")
        t = np.ascontiguousarray(t)
        names = ("passive", "active", "gravity") if parts else ("total",)
        out = [_core.stiffness(self._model, q, t, name) for name in names]
        out = out if batched else [k[0] for k in out]
        return tuple(out) if parts else out[0]

    def forward_geometry(self, lengths: ArrayLike, guess: ArrayLike | None = None, *,
                         max_iterations: int = 100, tolerance: float = 1e-13) -> ForwardGeometryResult:
        """The pose whose cable lengths are ``lengths`` (Levenberg-Marquardt from ``guess``).

        Parameters
        ----------
        lengths : array_like, shape (m,)
        guess : array_like, shape (n,), optional
            Initial pose (default: the home pose). The solution found is the one near the guess.

        Returns
        -------
        ForwardGeometryResult
            ``status`` is "ok" when the lengths are reproduced to 1e-9 m, else "not_converged".

        Examples
        --------
        >>> import numpy as np, cdpr
        >>> r = cdpr.load_robot("rowc")
        >>> x = np.array([1.4, 0.3, 0.7, 0.05, -0.02, 0.1])
        >>> res = r.forward_geometry(r.cable_lengths(x))
        >>> res.status, bool(np.abs(res.pose - x).max() < 1e-9)
        ('ok', True)
        """
        l = np.asarray(lengths, dtype=float)
        if l.shape != (self.n_cables,):
            raise ValueError(f"lengths: expected {self.n_cables} values, got shape {l.shape}")
        g = self._spec.home_pose if guess is None else vector(guess, "guess", self.dof)
        status, pose, iterations, residual, message = _core.forward_geometry(self._model, l, g, int(max_iterations),
                                                                             float(tolerance))
        if status == "invalid_input":
            raise ValueError(f"forward geometry: {message}")
        return ForwardGeometryResult(np.asarray(pose), status, iterations, residual, message)


def _unpickle_robot(spec: RobotSpec) -> Robot:
    """A robot rebuilt from its description, without the load-time warnings (given once already)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RobotWarning)
        return Robot(spec)


def checked_robot(value: Any, name: str = "robot") -> "Robot":
    """``value`` if it is a Robot, else a ValueError naming the argument (a robot's name, say,
    where a Robot is needed).

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.model.robot import checked_robot
    >>> checked_robot("rowc")
    Traceback (most recent call last):
    ...
    ValueError: robot: expected a cdpr.Robot, got the string 'rowc' (a shipped model or robot file: cdpr.load_robot('rowc'))
    """
    if isinstance(value, Robot):
        return value
    if isinstance(value, str):
        raise ValueError(f"{name}: expected a cdpr.Robot, got the string {value!r} (a shipped model or robot file: "
                         f"cdpr.load_robot({value!r}))")
    raise ValueError(f"{name}: expected a cdpr.Robot, got {type(value).__name__}")


def load_robot(name_or_path: str | os.PathLike) -> Robot:
    """Loads a shipped model by name (``"rowc"``, ``"cogiro"``, ...) or a robot YAML file by path.

    Parameters
    ----------
    name_or_path : str or os.PathLike
        A shipped model's name (:func:`shipped_models`; tried when the path has no suffix and
        is not a file) or the path of a robot file (docs/robot-files.md).

    Returns
    -------
    Robot

    Raises
    ------
    RobotFileError
        If the name is unknown or the file is invalid (the message names the field).

    Examples
    --------
    >>> import cdpr
    >>> cdpr.load_robot("rowc").n_cables
    8
    """
    text = os.fspath(name_or_path)
    path = Path(text)
    if not path.suffix and not _exists(path):
        path = MODELS_DIR / f"{text}.yaml"
        if not _exists(path):
            raise RobotFileError(f"unknown robot {shown(text)}: not a file, and not one of the shipped models "
                                 f"({', '.join(shipped_models())})")
    return Robot(read_robot_file(path))


def _exists(path: Path) -> bool:
    """Path.exists that answers False for a name the system cannot look up (too long, a NUL)."""
    try:
        return path.exists()
    except (OSError, ValueError):
        return False
