"""The settings of a closed-loop run, mirroring the C++ core's (``cdpr::SimulationSettings`` and
the structs in it, ``cpp/include/cdpr/sim/simulation.hpp``): the same fields, by the same names,
as frozen dataclasses. They hold values only; the core checks them against the robot when a run
or a controller starts (its messages name the field: ``dt``, ``plant.damping_ratio``,
``controller.kp``, ...).

>>> import cdpr
>>> settings = cdpr.SimulationSettings(dt=1.25e-4, plant=cdpr.PlantParameters(damping_ratio=0.2))
>>> settings.plant.damping_ratio, settings.controller.feedback, settings.method
(0.2, 'encoders', 'sotda')
>>> settings.replace(method="qp").method
'qp'
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Callable, Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike

from cdpr import _core
from cdpr._checks import vector
from cdpr.model.robot import Robot
from cdpr.sim.faults import Fault
from cdpr.tension.solve import tda_settings

__all__ = ["ControllerSettings", "PlantParameters", "SimulationSettings", "ON_INFEASIBLE_PATH", "core_settings",
           "with_keywords"]

# What simulate does with a trajectory the path check (or the drum loop check) refuses.
ON_INFEASIBLE_PATH = ("raise", "warn")


def _gains(value: ArrayLike | None, name: str) -> tuple[float, ...] | None:
    return None if value is None else tuple(vector(value, name).tolist())


def _option(value: Any) -> Any:
    """A TDA option as a value that compares and hashes: a vector as a tuple of floats."""
    if isinstance(value, (str, bool, int, float)) or value is None:
        return value
    return tuple(np.asarray(value, dtype=float).ravel().tolist()) if np.ndim(value) else float(value)


class _Replace:
    def replace(self, **changes: Any) -> Any:
        """A copy with ``changes`` (field names as keywords)."""
        return dataclasses.replace(self, **changes)


@dataclass(frozen=True)
class ControllerSettings(_Replace):
    """The controller's settings (``cdpr::ControllerSettings``).

    Parameters
    ----------
    kp, kd : array_like (n,), optional
        Diagonal PD gains of the pattern's coordinates (N/m, N m/rad; N s/m, N m s/rad), each
        >= 0. Default: :func:`cdpr.default_gains` at the run's control rate.
    feedback : {"encoders", "true_pose"}, default "encoders"
        Encoders: the pose from forward geometry of the unstrained lengths the winches hold (the
        cables' stretch unseen, as on the prototype); true_pose: the plant's pose and twist.
    friction_compensation : bool, default False
        Adds the winches' viscous and Coulomb friction to the motor torques.

    Examples
    --------
    >>> import cdpr
    >>> cdpr.ControllerSettings(kp=[1000.0] * 6, kd=[60.0] * 6).kd[:2]
    (60.0, 60.0)
    """

    kp: tuple[float, ...] | None = None
    kd: tuple[float, ...] | None = None
    feedback: str = "encoders"
    friction_compensation: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "kp", _gains(self.kp, "controller.kp"))
        object.__setattr__(self, "kd", _gains(self.kd, "controller.kd"))
        object.__setattr__(self, "friction_compensation", bool(self.friction_compensation))


@dataclass(frozen=True)
class PlantParameters(_Replace):
    """The built-in plant's parameters (``cdpr::PlantParameters``; the winches are the robot's).

    Parameters
    ----------
    damping_ratio : float, default 0.05
        Every cable's damping ratio zeta, c_i = 2 zeta sqrt(k_i m) (>= 0). (The core's default is
        0: with no damping at all, the torque-driven winch and the stiff cable form an undamped
        resonance, ~100 rad/s for ROWC, that the PD loop can excite.)
    winches_locked : bool, default False
        Locked winches: the drums do not turn, the cables keep their unstrained lengths.

    Examples
    --------
    >>> import cdpr
    >>> cdpr.PlantParameters(winches_locked=True)
    PlantParameters(damping_ratio=0.05, winches_locked=True)
    """

    damping_ratio: float = 0.05
    winches_locked: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "damping_ratio", float(self.damping_ratio))
        object.__setattr__(self, "winches_locked", bool(self.winches_locked))


@dataclass(frozen=True)
class SimulationSettings(_Replace):
    """The settings of a run (``cdpr::SimulationSettings``), for :func:`cdpr.simulate` and
    :class:`cdpr.Controller`.

    Parameters
    ----------
    dt : float, default 2.5e-4
        The integration step, s: 1 / (control_rate dt) must be a whole number of steps per tick.
        It is checked before a run against the robot's stiffest mode (``docs/simulation.md``).
    control_rate : float, default 1000.0
        The controller's rate, Hz.
    integrator : {"rk4", "semi_implicit_euler"}, default "rk4"
    plant : PlantParameters
    controller : ControllerSettings
    method : str, default "sotda"
        The TDA in the loop (any of ``cdpr.METHODS``).
    tda : mapping, optional
        The method's options by name, as :func:`cdpr.solve` takes them (``nu``, ``mode``,
        ``direction``, ``small_wrench``, ...). SOTDA's ``small_wrench`` defaults to the external
        wrench's nominal value in a run.
    faults : sequence of Fault
        Faults to inject (built-in plant): a cable snapping, an encoder freezing.
    on_infeasible_path : {"raise", "warn"}, default "raise"
        What :func:`cdpr.simulate` does with a trajectory the robot cannot follow (the path check)
        or D gains that would shake its drums: raise ValueError, or run anyway with a
        :class:`cdpr.SimulationWarning`.
    progress : callable, optional
        Called with the fraction of ticks done (0..1) every ``progress_every`` ticks and at the end.
    progress_every : int, default 500

    Examples
    --------
    >>> import cdpr
    >>> s = cdpr.SimulationSettings(method="qp", tda={"max_iterations": 50})
    >>> s.tda["max_iterations"], s == cdpr.SimulationSettings(method="qp", tda={"max_iterations": 50})
    (50, True)
    """

    dt: float = 2.5e-4
    control_rate: float = 1000.0
    integrator: str = "rk4"
    plant: PlantParameters = field(default_factory=PlantParameters)
    controller: ControllerSettings = field(default_factory=ControllerSettings)
    method: str = "sotda"
    tda: Mapping[str, Any] = field(default_factory=dict)
    faults: tuple[Fault, ...] = ()
    on_infeasible_path: str = "raise"
    progress: Callable[[float], None] | None = field(default=None, compare=False)
    progress_every: int = 500

    def __post_init__(self) -> None:
        for name, kind in (("plant", PlantParameters), ("controller", ControllerSettings)):
            if not isinstance(getattr(self, name), kind):
                raise ValueError(f"{name}: expected a cdpr.{kind.__name__}, got {type(getattr(self, name)).__name__}")
        if not isinstance(self.tda, Mapping):
            raise ValueError(f"tda: expected a mapping of option names to values, got {type(self.tda).__name__}")
        if self.on_infeasible_path not in ON_INFEASIBLE_PATH:
            raise ValueError(f"on_infeasible_path: expected 'raise' or 'warn', got {self.on_infeasible_path!r}")
        object.__setattr__(self, "dt", float(self.dt))
        object.__setattr__(self, "control_rate", float(self.control_rate))
        object.__setattr__(self, "tda", MappingProxyType({key: _option(v) for key, v in self.tda.items()}))
        object.__setattr__(self, "faults", tuple(self.faults))

    def __hash__(self) -> int:
        return hash((self.dt, self.control_rate, self.integrator, self.plant, self.controller, self.method,
                     tuple(sorted(self.tda.items())), self.faults, self.on_infeasible_path, self.progress_every))

    @property
    def nu(self) -> float:
        """SOTDA's blend coefficient nu (``tda["nu"]``, 0 when not given)."""
        return float(self.tda.get("nu") or 0.0)


def with_keywords(settings: SimulationSettings | None, method: str | None = None,
                  nu: float | None = None) -> SimulationSettings:
    """``settings`` (``SimulationSettings()`` when None) with ``method`` and SOTDA's ``nu``, where
    given, in place of its own: the keywords :func:`cdpr.simulate` and :class:`cdpr.Controller`
    keep beside their settings.

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.sim.settings import with_keywords
    >>> s = with_keywords(cdpr.SimulationSettings(tda={"mode": "optimal"}), nu=0.5)
    >>> s.method, dict(s.tda)
    ('sotda', {'mode': 'optimal', 'nu': 0.5})
    """
    if settings is None:
        settings = SimulationSettings()
    elif not isinstance(settings, SimulationSettings):
        raise ValueError(f"settings: expected a cdpr.SimulationSettings, got {type(settings).__name__}")
    if method is not None:
        settings = settings.replace(method=method)
    if nu is not None:
        settings = settings.replace(tda={**settings.tda, "nu": nu})
    return settings


def _faults(faults: Sequence[Fault], m: int, robot_name: str) -> Any:
    """The faults as the core's ``SimulationFaults`` (per cable: snap time, encoder freeze start
    and end; +inf: never), each checked against the robot's m cables."""
    snap, start, end = np.full(m, np.inf), np.full(m, np.inf), np.full(m, np.inf)
    for k, f in enumerate(faults):
        if not isinstance(f, Fault):
            raise ValueError(f"faults[{k}]: expected a cdpr.Fault, got {type(f).__name__}")
        if not 0 <= f.cable < m:
            raise ValueError(f"faults[{k}]: cable {f.cable} does not exist (robot {robot_name} has cables 0..{m - 1})")
        if not (math.isfinite(f.at) and f.at >= 0 and f.until > f.at):
            raise ValueError(f"faults[{k}]: expected 0 <= at < until, got at = {f.at}, until = {f.until}")
        if f.kind == "cable_snap":
            snap[f.cable] = min(snap[f.cable], f.at)
        elif f.kind == "encoder_freeze":
            if np.isfinite(start[f.cable]):
                raise ValueError(f"faults[{k}]: cable {f.cable} already has an encoder freeze")
            start[f.cable], end[f.cable] = f.at, f.until
        else:
            raise ValueError(f"faults[{k}]: unknown fault kind {f.kind!r}")
    out = _core.SimulationFaults()
    out.snap_time, out.freeze_start, out.freeze_end = snap, start, end
    return out


def core_settings(robot: Robot, settings: SimulationSettings, nominal_wrench: ArrayLike | None = None) -> Any:
    """The core's ``SimulationSettings`` for ``robot``, checked by the core: default gains where
    none are given, the TDA's options (SOTDA's ``small_wrench`` defaulting to ``nominal_wrench``,
    the external wrench's 6-D value at t = 0: when that is zero, the core takes 1 N along
    ``direction``, by default the pattern's lateral axis), the faults per cable.

    Parameters
    ----------
    robot : Robot
    settings : SimulationSettings
    nominal_wrench : array_like (6,), optional
        The external wrench at t = 0 (default: none).

    Returns
    -------
    cdpr._core.SimulationSettings

    Raises
    ------
    ValueError
        Naming the field the core or the TDA refuses (an unknown integrator, feedback or method,
        dt not dividing the control period, negative gains, an option out of range, ...).

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.sim.settings import core_settings
    >>> core = core_settings(cdpr.load_robot("rowc"), cdpr.SimulationSettings(tda={"nu": 0.5}))
    >>> core.tda.sotda.nu, float(core.controller.kp[1])
    (0.5, 1875.0)
    >>> core_settings(cdpr.load_robot("rowc"), cdpr.SimulationSettings(dt=3e-4))
    Traceback (most recent call last):
    ...
    ValueError: dt: 1 / (control_rate dt) must be a whole number of integration steps per control tick, with dt and control_rate finite and > 0
    """
    core = _core.SimulationSettings()
    core.dt, core.control_rate, core.integrator = settings.dt, settings.control_rate, settings.integrator
    core.plant.damping_ratio = settings.plant.damping_ratio
    core.plant.winches_locked = settings.plant.winches_locked
    core.controller.feedback = settings.controller.feedback
    core.controller.friction_compensation = settings.controller.friction_compensation
    core.method = settings.method
    kp, kd = settings.controller.kp, settings.controller.kd
    if kp is None or kd is None:  # (default_gains names a bad control rate)
        rule = _core.GainRule()
        rule.control_rate = settings.control_rate
        defaults = _core.default_gains(robot.core, rule)
        kp = defaults.kp if kp is None else kp
        kd = defaults.kd if kd is None else kd
    core.controller.kp, core.controller.kd = np.asarray(kp, float), np.asarray(kd, float)
    options = dict(settings.tda)
    if settings.method == "sotda" and options.get("small_wrench") is None:
        # the nominal external wrench, not the loop's wrench demand of each tick
        nominal = np.zeros(6) if nominal_wrench is None else np.asarray(nominal_wrench, float)
        options["small_wrench"] = nominal[list(robot.pattern.rows)]
    core.tda = tda_settings(robot, settings.method, **options)
    core.faults = _faults(settings.faults, robot.n_cables, robot.name)
    if settings.progress is not None:
        core.progress = settings.progress
    core.progress_every = int(settings.progress_every)
    _core.check_settings(robot.core, core)
    return core
