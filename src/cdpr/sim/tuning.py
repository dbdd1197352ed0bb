"""PD gains by the Ziegler-Nichols ultimate-gain rule, found on the simulated plant.

For one axis, the derivative gain is set to zero and the proportional gain raised until a small
disturbance gives a sustained oscillation: that gain is the ultimate gain K_u and its period T_u.
The Ziegler-Nichols PD rule then gives kp = 0.8 K_u and kd = kp T_u / 8. The other axes keep
their default gains during the experiment.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from cdpr.model.robot import Robot
from cdpr.sim.external import ExternalWrench
from cdpr.sim.controller import default_gains
from cdpr.sim.settings import SimulationSettings
from cdpr.sim.simulate import SimulationWarning, simulate
from cdpr.sim.result import FieldsEqual
from cdpr.sim.trajectory import hold

__all__ = ["ZieglerNichols", "ziegler_nichols"]


@dataclass(frozen=True, eq=False)
class ZieglerNichols(FieldsEqual):
    """What the experiment found: the ultimate gain and period of ``axis``, the resulting
    gains, and the full kp, kd vectors (the other axes at their defaults)."""

    axis: int
    ultimate_gain: float
    ultimate_period: float
    kp: np.ndarray
    kd: np.ndarray
    trials: int

    def __str__(self) -> str:
        return (f"Ziegler-Nichols on axis {self.axis}: ultimate gain {self.ultimate_gain:.4g}, period "
                f"{self.ultimate_period * 1e3:.1f} ms -> kp {self.kp[self.axis]:.4g}, kd {self.kd[self.axis]:.4g} "
                f"({self.trials} simulations)")


def _growth(robot: Robot, axis: int, kp: np.ndarray, kd: np.ndarray, duration: float, push: float,
            settings: SimulationSettings | None = None, plant: str = "builtin") -> tuple[float, float]:
    """Ratio of the late to the early oscillation amplitude of ``axis`` after a short push, and
    the oscillation period (from zero crossings)."""
    pulse = np.zeros(6)
    pulse[robot.pattern.rows[axis]] = push  # the pattern coordinate's row of the 6-D wrench

    def wrench(t: float, state: np.ndarray) -> np.ndarray:
        return pulse if 0.05 <= t < 0.07 else np.zeros(6)

    settings = SimulationSettings() if settings is None else settings
    gains = settings.controller.replace(kp=kp, kd=kd)

    with warnings.catch_warnings():  # the experiment drives the loop to instability on purpose
        warnings.simplefilter("ignore", SimulationWarning)
        res = simulate(robot, hold(robot.home_pose, duration), settings.replace(controller=gains),
                       wrench=ExternalWrench.function(wrench), method="qp", plant=plant)
    y = res.pose[:, axis] - robot.home_pose[axis]
    t = res.time
    after = t > 0.1
    y, t = y[after] - np.mean(y[after]), t[after]
    half = len(y) // 2
    early, late = np.abs(y[:half]).max(), np.abs(y[half:]).max()
    crossings = t[1:][np.diff(np.sign(y)) != 0]
    period = 2 * np.mean(np.diff(crossings)) if len(crossings) > 2 else float("nan")
    return (late / early if early > 0 else 0.0), period


def ziegler_nichols(robot: Robot, axis: int = 1, *, low: float | None = None, high: float | None = None,
                    duration: float = 1.5, push: float = 5.0, iterations: int = 14,
                    settings: SimulationSettings | None = None, plant: str = "builtin") -> ZieglerNichols:
    """Finds the ultimate gain of ``axis`` (pattern coordinate index) by bisection between a
    gain that decays (``low``) and one that grows (``high``), on the full simulated closed loop
    (encoder feedback, winches, cables), and returns the Ziegler-Nichols PD gains.

    Each trial holds the home pose for ``duration`` s with kd = 0 on ``axis`` and a push from
    0.05 to 0.07 s, and compares the late to the early oscillation amplitude after 0.1 s; a run
    takes ``iterations`` + 2 or 3 simulations.

    Parameters
    ----------
    robot : Robot
    axis : int, default 1
        The pattern coordinate to tune (0-based; 1 is y for 3R3T).
    low, high : float, optional
        Proportional gains that bracket the ultimate gain (N/m, or N m/rad for a rotation);
        default: the axis' :func:`default_gains` gain and 50 times it.
    duration : float, default 1.5
        Simulated time of each trial, s (the oscillation must show in the window after 0.1 s).
    push : float, default 5.0
        The push along the axis' row of the wrench (N, or N m for a rotation).
    iterations : int, default 14
        Bisection steps (on a log scale) between ``low`` and ``high``.
    settings : SimulationSettings, optional
        The trials' settings (:func:`cdpr.simulate`; its gains are the experiment's, its
        method "qp"). Default: ``SimulationSettings()``.
    plant : {"builtin", "mujoco"}, default "builtin"

    Returns
    -------
    ZieglerNichols
        K_u (the geometric mean of the final bracket), T_u (s), kp = 0.8 K_u and
        kd = kp T_u / 8 on ``axis`` (the others at their defaults), and the number of trials.

    Raises
    ------
    ValueError
        If ``low`` does not decay or ``high`` does not grow (no ultimate gain between them); a
        trial whose simulation fails counts as growing.

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.sim.tuning import ziegler_nichols
    >>> robot = cdpr.load_robot("rowc")
    >>> ziegler_nichols(robot, axis=1, low=1e5, duration=0.2)
    Traceback (most recent call last):
    ...
    ValueError: low: gain 100000 on axis 1 does not decay; give a smaller one
    """
    settings = SimulationSettings() if settings is None else settings
    kp, kd = default_gains(robot)
    lo = kp[axis] if low is None else float(low)
    hi = 50.0 * kp[axis] if high is None else float(high)
    kd_axis = kd.copy()
    kd_axis[axis] = 0.0
    trials = 0

    def growth(gain: float) -> tuple[float, float]:
        nonlocal trials
        trials += 1
        k = kp.copy()
        k[axis] = gain
        try:
            return _growth(robot, axis, k, kd_axis, duration, push, settings, plant)
        except ValueError:  # diverged: certainly growing
            return np.inf, float("nan")

    if growth(lo)[0] >= 1.0:
        raise ValueError(f"low: gain {lo:g} on axis {axis} does not decay; give a smaller one")
    if growth(hi)[0] < 1.0:
        raise ValueError(f"high: gain {hi:g} on axis {axis} does not grow; give a larger one")
    period = float("nan")
    for _ in range(iterations):
        mid = np.sqrt(lo * hi)
        g, p = growth(mid)
        if g < 1.0:
            lo = mid
        else:
            hi, period = mid, p if np.isfinite(p) else period
    ku = np.sqrt(lo * hi)
    if not np.isfinite(period):
        period = growth(hi)[1]
    kp_out, kd_out = kp.copy(), kd.copy()
    kp_out[axis] = 0.8 * ku
    kd_out[axis] = kp_out[axis] * period / 8.0
    return ZieglerNichols(axis, float(ku), float(period), kp_out, kd_out, trials)
