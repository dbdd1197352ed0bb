"""The check of a desired trajectory against the robot's wrench-feasible workspace and its
winches, before a run."""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from cdpr import _core
from cdpr.model.patterns import rows
from cdpr.model.robot import Robot, RobotWarning, checked_robot
from cdpr.sim.external import ExternalWrench
from cdpr.tension.solve import TensionDistribution

__all__ = ["PathCheck", "check_path", "PATH_CHECK_PERIOD"]



# The path check samples the desired trajectory every PATH_CHECK_PERIOD seconds (and at its last
# tick): every tick for control rates up to 200 Hz, every 5th at 1 kHz. A stretch shorter than that
# is a transient, which the run's own events report.
PATH_CHECK_PERIOD = 5e-3


@dataclass(frozen=True)
class PathCheck:
    """Where a desired trajectory leaves what the robot can do, before a run: at each sample
    (``time``) the tensions that hold the platform on the path (the dynamics M a + b of the
    desired motion, the external wrench and gravity) must exist within [t_min, t_max]
    (``infeasible``, a boolean per sample), and within what the winches can give,
    G torque_limit / r (``beyond_winches``). ``reasons`` says where, in words."""

    time: np.ndarray
    infeasible: np.ndarray
    beyond_winches: np.ndarray
    reasons: list[str]

    @property
    def ok(self) -> bool:
        return not (self.infeasible.any() or self.beyond_winches.any())


def _stretches(time: np.ndarray, flags: np.ndarray) -> str:
    k = np.flatnonzero(flags)
    starts = k[np.r_[True, np.diff(k) > 1]]
    ends = k[np.r_[np.diff(k) > 1, True]]
    parts = [f"{time[a]:.3f}-{time[b]:.3f} s" if b > a else f"{time[a]:.3f} s" for a, b in zip(starts, ends)]
    return ", ".join(parts[:4]) + (f" and {len(parts) - 4} more" if len(parts) > 4 else "")


def check_path(robot: Robot, X: np.ndarray, twist: np.ndarray, twist_rate: np.ndarray, time: np.ndarray,
               external: ExternalWrench, period: float = PATH_CHECK_PERIOD) -> PathCheck:
    """Checks a sampled trajectory (ticks ``time``, poses ``X``, twists and twist rates in screw
    form) against the robot's wrench-feasible workspace (see :class:`PathCheck`) with an exact
    feasibility test (the minimum-norm QP; the barycenter for r = 0) every ``period`` seconds and
    at the last tick.

    Parameters
    ----------
    robot : Robot
    X : ndarray, shape (k, n)
        The desired poses at the ticks, in the pattern's coordinates (m, rad).
    twist, twist_rate : ndarray, shape (k, n)
        The desired twists [v; w] and their rates [a; alpha] (the pattern's rows), m/s and
        rad/s, m/s^2 and rad/s^2.
    time : ndarray, shape (k,)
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
    pattern = robot.motion_pattern
    spec = external.resolve(pattern)
    time = np.asarray(time, float)
    stride = max(1, int(round(period / (time[1] - time[0])))) if len(time) > 1 else 1
    pick = np.unique(np.r_[np.arange(0, len(time), stride), len(time) - 1])
    X, twist, twist_rate, time = (np.ascontiguousarray(np.asarray(a)[pick]) for a in (X, twist, twist_rate, time))
    needed = _core.platform_wrench(robot.core, X, twist, twist_rate)
    if external.kind in ("none", "constant"):
        w_ext = np.broadcast_to(_core.external_wrench_at(spec, 0.0, _core.plant_states(robot.core, X[:1], twist[:1])[0]),
                                (len(X), 6))
    else:
        states = _core.plant_states(robot.core, X, twist)
        w_ext = np.array([_core.external_wrench_at(spec, float(t), x) for t, x in zip(time, states)])
    # W t + w_e + w_g = M a + b: the TDA's problem with M a + b - w_e standing for -w_e.
    w_tda = w_ext[:, rows(pattern)] - needed
    method = "qp" if robot.redundancy >= 1 else "barycenter"
    out = TensionDistribution(robot).solve_path(X, w_tda, method)
    infeasible = out.status != "ok"
    reasons = []
    if infeasible.any():
        first = int(np.flatnonzero(infeasible)[0])
        reasons.append(f"{int(infeasible.sum())} of {len(X)} samples (every {stride} ticks) are outside the robot's "
                       f"wrench-feasible workspace ({_stretches(time, infeasible)}; first at t = {time[first]:.3f} s, "
                       f"pose {np.array2string(X[first], precision=3)}: {out.message[first]})")
    cap = robot.winch.max_tension
    beyond = np.zeros(len(X), dtype=bool)
    if robot.t_max.max() > cap:
        if robot.t_min.max() > cap:
            beyond[:] = True
            reasons.append(f"t_min reaches {robot.t_min.max():g} N but the winches give at most {cap:.4g} N "
                           "(G torque_limit / r)")
        else:
            with warnings.catch_warnings():  # the capped robot is this one, already warned about
                warnings.simplefilter("ignore", RobotWarning)
                capped = robot.replace(t_max=np.minimum(robot.t_max, cap))
            limited = TensionDistribution(capped).solve_path(X, w_tda, method).status != "ok"
            beyond = limited & ~infeasible
            if beyond.any():
                reasons.append(f"at {int(beyond.sum())} samples ({_stretches(time, beyond)}) the path needs more cable "
                               f"tension than the winches give ({cap:.4g} N = G torque_limit / r, below t_max "
                               f"{robot.t_max.max():g} N)")
    return PathCheck(time, infeasible, beyond, reasons)

