"""The check of a desired trajectory against the robot's wrench-feasible workspace and its
winches, before a run."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from cdpr import _core
from cdpr._checks import vector
from cdpr.model.robot import Robot, checked_robot
from cdpr.sim.external import ExternalWrench

__all__ = ["PathCheck", "check_path", "PATH_CHECK_PERIOD"]

# The path check samples the desired trajectory every PATH_CHECK_PERIOD seconds (and at its last
# tick): every tick for control rates up to 200 Hz, every 5th at 1 kHz. A stretch shorter than that
# is a transient, which the run's own events report.
PATH_CHECK_PERIOD = 5e-3


@dataclass(frozen=True, eq=False)
class PathCheck:
    """Where a desired trajectory leaves what the robot can do, before a run: at each sample
    (``time``) the tensions that hold the platform on the path (the dynamics M a + b of the
    desired motion, the external wrench and gravity) must exist within [t_min, t_max]
    (``infeasible``, a boolean per sample), and within what the winches can give,
    G torque_limit / r (``beyond_winches``). ``reasons`` says where, in words.

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> check = cdpr.PathCheck(np.array([0.0, 0.005]), np.zeros(2, bool), np.array([False, True]), ["a reason"])
    >>> check.ok, check == cdpr.PathCheck([0.0, 0.005], [False, False], [False, True], ["a reason"])
    (False, True)
    >>> check
    PathCheck(2 samples over 0.005 s, 0 infeasible, 1 beyond the winches: a reason)
    """

    time: np.ndarray
    infeasible: np.ndarray
    beyond_winches: np.ndarray
    reasons: list[str]

    def __post_init__(self) -> None:
        for name, dtype in (("time", float), ("infeasible", bool), ("beyond_winches", bool)):
            a = np.array(getattr(self, name), dtype=dtype)
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        object.__setattr__(self, "reasons", list(self.reasons))

    @property
    def ok(self) -> bool:
        return not (self.infeasible.any() or self.beyond_winches.any())

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, PathCheck):
            return NotImplemented
        return (np.array_equal(self.time, other.time) and np.array_equal(self.infeasible, other.infeasible)
                and np.array_equal(self.beyond_winches, other.beyond_winches) and self.reasons == other.reasons)

    __hash__ = None  # type: ignore[assignment]  # (arrays: not hashable)

    def __repr__(self) -> str:
        span = float(self.time[-1] - self.time[0]) if self.time.size else 0.0
        words = f": {'; '.join(self.reasons)}" if self.reasons else ""
        return (f"PathCheck({self.time.size} samples over {span:.3g} s, {int(self.infeasible.sum())} infeasible, "
                f"{int(self.beyond_winches.sum())} beyond the winches{words})")

    @classmethod
    def from_core(cls, checked: Any, poses: np.ndarray, t_min: np.ndarray, t_max: np.ndarray) -> "PathCheck":
        """The core's check (``_core.check_path``) with its reasons in words.

        Parameters
        ----------
        checked : cdpr._core.PathCheck
            The core's result, for the trajectory's ticks.
        poses : ndarray, shape (k, n)
            The trajectory's poses at its ticks (the first infeasible one is named).
        t_min, t_max : ndarray, shape (m,)
            The robot's tension limits (N).

        Raises
        ------
        ValueError
            With the core's message, when it refused the input (shapes, non-finite values).
        """
        if checked.status != "ok":
            raise ValueError(f"check_path: {checked.message}")
        time, infeasible = np.asarray(checked.time), np.asarray(checked.infeasible, bool)
        beyond = np.asarray(checked.beyond_winches, bool)
        reasons = []
        if infeasible.any():
            first = checked.first_infeasible
            reasons.append(f"{int(infeasible.sum())} of {len(time)} samples (every {checked.stride} ticks) are outside "
                           f"the robot's wrench-feasible workspace ({_stretches(time, infeasible)}; first at "
                           f"t = {time[first]:.3f} s, pose {np.array2string(poses[checked.ticks[first]], precision=3)}: "
                           f"{checked.first_message})")
        cap = checked.winch_tension
        if beyond.any() and t_min.max() > cap:
            reasons.append(f"t_min reaches {t_min.max():g} N but the winches give at most {cap:.4g} N "
                           "(G torque_limit / r)")
        elif beyond.any():
            reasons.append(f"at {int(beyond.sum())} samples ({_stretches(time, beyond)}) the path needs more cable "
                           f"tension than the winches give ({cap:.4g} N = G torque_limit / r, below t_max "
                           f"{t_max.max():g} N)")
        return cls(time, infeasible, beyond, reasons)


def _stretches(time: np.ndarray, flags: np.ndarray) -> str:
    k = np.flatnonzero(flags)
    starts = k[np.r_[True, np.diff(k) > 1]]
    ends = k[np.r_[np.diff(k) > 1, True]]
    parts = [f"{time[a]:.3f}-{time[b]:.3f} s" if b > a else f"{time[a]:.3f} s" for a, b in zip(starts, ends)]
    return ", ".join(parts[:4]) + (f" and {len(parts) - 4} more" if len(parts) > 4 else "")


def check_path(robot: Robot, X: ArrayLike, twist: ArrayLike, twist_rate: ArrayLike, time: ArrayLike,
               external: ExternalWrench, period: float = PATH_CHECK_PERIOD) -> PathCheck:
    """Checks a sampled trajectory (ticks ``time``, poses ``X``, twists and twist rates in screw
    form) against the robot's wrench-feasible workspace (see :class:`PathCheck`) with an exact
    feasibility test (the minimum-norm QP; the barycenter for r = 0) every ``period`` seconds and
    at the last tick (``cdpr::check_path``, ``cpp/include/cdpr/sim/path_check.hpp``).

    Parameters
    ----------
    robot : Robot
    X : array_like, shape (k, n)
        The desired poses at the ticks, in the pattern's coordinates (m, rad).
    twist, twist_rate : array_like, shape (k, n)
        The desired twists [v; w] and their rates [a; alpha] (the pattern's rows), m/s and
        rad/s, m/s^2 and rad/s^2.
    time : array_like, shape (k,)
        The tick times, s, evenly spaced.
    external : ExternalWrench
        The external wrench during the run (evaluated at every sample when it is a step or a
        function).
    period : float, default PATH_CHECK_PERIOD
        The sampling period of the check, s (rounded to a whole number of ticks, at least one).

    Returns
    -------
    PathCheck
        The samples' times and flags, and the reasons in words (``ok`` when none is flagged).

    Raises
    ------
    ValueError
        If the external wrench cannot act on the robot's pattern, or the poses, twists or
        wrenches have the wrong shape or non-finite values.

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> robot = cdpr.load_robot("rowc")
    >>> time = np.arange(50) / 1000.0
    >>> X, still = np.tile(robot.home_pose, (50, 1)), np.zeros((50, 6))
    >>> check = cdpr.check_path(robot, X, still, still, time, cdpr.ExternalWrench.water_jet(12.5))
    >>> check.ok, check.time.shape
    (True, (11,))
    >>> check = cdpr.check_path(robot, X, still, still, time, cdpr.ExternalWrench.constant([0, 2000, 0, 0, 0, 0]))
    >>> check.ok, int(check.infeasible.sum()), len(check.reasons)
    (False, 11, 1)
    """
    robot = checked_robot(robot)
    spec = external.resolve(robot.motion_pattern)
    X, twist, twist_rate = (_rows(a, name, robot.dof) for a, name in ((X, "X"), (twist, "twist"),
                                                                     (twist_rate, "twist_rate")))
    checked = _core.check_path(robot.core, vector(time, "time", len(X)), X, twist, twist_rate, spec, float(period))
    return PathCheck.from_core(checked, X, robot.t_min, robot.t_max)


def _rows(value: ArrayLike, name: str, n: int) -> np.ndarray:
    """``value`` as a C-ordered (k, n) float array, or a ValueError naming it."""
    a = np.ascontiguousarray(np.asarray(value, dtype=float))
    if a.ndim != 2 or a.shape[1] != n:
        raise ValueError(f"{name}: expected shape (k, {n}), got {a.shape}")
    return a
