"""Closed-loop simulation of a CDPR (the seed's Fig. 3): PD + dynamic feedforward, the tension
distribution in the loop, torque-controlled winches, elastic cables, a rigid platform. The loop
and the integrator run in C++ (cpp/include/cdpr/sim/); this module sets them up.

>>> import numpy as np, cdpr
>>> robot = cdpr.load_robot("rowc")
>>> traj = cdpr.trajectory.hold(robot.home_pose, 0.2)
>>> res = cdpr.simulate(robot, traj, wrench=cdpr.ExternalWrench.water_jet(12.5))
>>> res.time.shape, bool(res.events["tda_infeasible"] == 0)
((200,), True)
"""

from __future__ import annotations

import math
import warnings
from typing import Any, Sequence

import numpy as np
from numpy.typing import ArrayLike

from cdpr import _core
from cdpr._checks import vector
from cdpr.model.robot import Robot, checked_robot
from cdpr.sim import mujoco_plant
from cdpr.sim.external import ExternalWrench
from cdpr.sim.path_check import PATH_CHECK_PERIOD, PathCheck
from cdpr.sim.result import ABOVE_T_MAX, SimulationResult, event_log
from cdpr.sim.settings import SimulationSettings, core_settings, with_keywords
from cdpr.sim.trajectory import Trajectory

__all__ = ["SimulationWarning", "InfeasiblePathError", "simulate", "settle", "PLANTS"]


class SimulationWarning(UserWarning):
    """A run that does not do what was asked: an infeasible stretch of path, motors that cannot
    give the commanded tensions, TDA failures."""


class InfeasiblePathError(ValueError):
    """A trajectory the robot cannot follow (``simulate(on_infeasible_path="raise")``);
    ``reasons`` lists why (the stretches outside the workspace, beyond the winches).

    Parameters
    ----------
    message : str
        The error's message.
    reasons : sequence of str
        The path check's reasons (:attr:`PathCheck.reasons`), kept as the tuple ``reasons``.
    """

    def __init__(self, message: str, reasons: Sequence[str]):
        super().__init__(message)
        self.reasons = tuple(reasons)


def _twists(pattern: str, X: np.ndarray, Xd: np.ndarray, Xdd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Twist [v; w] and its rate [a; alpha] (pattern rows) from pose-coordinate derivatives.

    For R = Rz(psi) Ry(theta) Rx(phi), w = E(rpy) rpy_dot with E's columns
    e_phi = [c_psi c_theta, s_psi c_theta, -s_theta], e_theta = [-s_psi, c_psi, 0], e_psi = z, and
    alpha = E rpy_ddot + E_dot rpy_dot; written out per component (no (N, 3, 3) arrays).
    """
    if pattern != "3R3T":
        return Xd, Xdd  # translations and the planar rotation angle are their own screw coordinates
    if not (Xd[:, 3:].any() or Xdd[:, 3:].any()):
        return Xd, Xdd  # the angles at rest: w = E rpy_dot = 0 and alpha = 0, whatever the angles
    th, ps = X[:, 4], X[:, 5]
    fd, thd, psd = Xd[:, 3], Xd[:, 4], Xd[:, 5]
    fdd, thdd, psdd = Xdd[:, 3], Xdd[:, 4], Xdd[:, 5]
    ct, st, cp, sp = np.cos(th), np.sin(th), np.cos(ps), np.sin(ps)
    twist = np.empty_like(Xd)
    rate = np.empty_like(Xdd)
    twist[:, :3] = Xd[:, :3]
    rate[:, :3] = Xdd[:, :3]
    twist[:, 3] = cp * ct * fd - sp * thd
    twist[:, 4] = sp * ct * fd + cp * thd
    twist[:, 5] = -st * fd + psd
    # d/dt of e_phi = [-s_psi c_theta psi_dot - c_psi s_theta theta_dot,
    #                  c_psi c_theta psi_dot - s_psi s_theta theta_dot, -c_theta theta_dot],
    # d/dt of e_theta = [-c_psi psi_dot, -s_psi psi_dot, 0]
    rate[:, 3] = cp * ct * fdd - sp * thdd + (-sp * ct * psd - cp * st * thd) * fd - cp * psd * thd
    rate[:, 4] = sp * ct * fdd + cp * thdd + (cp * ct * psd - sp * st * thd) * fd - sp * psd * thd
    rate[:, 5] = -st * fdd + psdd - ct * thd * fd
    return twist, rate


PLANTS = ("builtin", "mujoco")


def simulate(robot: Robot, trajectory: Trajectory, settings: SimulationSettings | None = None, *,
             wrench: ExternalWrench | ArrayLike | None = None, method: str | None = None, nu: float | None = None,
             plant: str = "builtin") -> SimulationResult:
    """Simulates the closed loop along ``trajectory``.

    Parameters
    ----------
    robot : Robot
        Its winches (``robot.winch``) are the plant's and the controller's.
    trajectory : cdpr.trajectory.Trajectory
        Desired poses in the pattern's coordinates (``hold``, ``line``, ``waypoints``).
    settings : SimulationSettings, optional
        Everything else about the run: step, control rate, integrator, cable damping, locked
        winches, gains, feedback, the TDA's options, faults, what to do with a path the robot
        cannot follow, progress (default: ``SimulationSettings()``).
    wrench : ExternalWrench, array_like (constant), or None
        The external wrench w_e. A wrench by the rule of :mod:`cdpr.patterns`: n values in the
        pattern's coordinates, or 6 in F_b with zeros where the pattern cannot take them.
    method : str, optional
        The TDA in the loop (any of ``cdpr.METHODS``), in place of ``settings.method``.
    nu : float, optional
        SOTDA's blend coefficient, in place of ``settings.tda["nu"]`` (default 0); an error for
        another method. SOTDA's ``small_wrench`` defaults to the external wrench's nominal value
        (or 1 N along ``direction``, by default the pattern's lateral axis).
    plant : {"builtin", "mujoco"}
        The C++ plant, or MuJoCo (the mujoco package is needed) driven by the same C++ controller
        (:mod:`cdpr.sim.mujoco_plant` says how it differs).

    Returns
    -------
    SimulationResult
        Logs at the control ticks; ``events`` counts, ``event_log`` lists each event (kind, cable,
        start and end times), ``summary()`` says what happened. A run whose motors saturate or
        whose TDA fails also gives a :class:`SimulationWarning`.

    Raises
    ------
    InfeasiblePathError
        A trajectory the robot cannot follow (:func:`check_path`), with
        ``settings.on_infeasible_path="raise"`` (a ValueError).
    ValueError
        For a bad argument or setting (named), a trajectory shorter than half a control tick, D
        gains that would shake the winch drums with encoder feedback (:func:`cdpr.drum_loop_ratio`
        above 1.5, unless ``on_infeasible_path="warn"``), an integration step ``dt`` that is
        unstable for the robot's stiffest mode along the trajectory (checked at rest at its first,
        middle and last poses; the message gives the largest stable step), or when the simulation
        cannot start or diverges.

    Examples
    --------
    >>> import cdpr
    >>> robot = cdpr.load_robot("rowc")
    >>> traj = cdpr.trajectory.line(robot.home_pose, robot.home_pose + [0.1, 0, 0, 0, 0, 0], 0.2)
    >>> res = cdpr.simulate(robot, traj, wrench=[0, 12.5, 0, 0, 0, 0])
    >>> res.time.shape, res.tensions.shape, res.problems()
    ((200,), (200, 8), [])
    >>> bool(res.position_error_norm[-1] < 0.02)
    True
    >>> slow = cdpr.SimulationSettings(control_rate=500.0, dt=5e-4, plant=cdpr.PlantParameters(damping_ratio=0.1))
    >>> cdpr.simulate(robot, traj, slow, method="qp").time.shape
    (100,)
    """
    robot = checked_robot(robot)
    if plant not in PLANTS:
        raise ValueError(f"plant: expected 'builtin' or 'mujoco', got {plant!r}")
    settings = with_keywords(settings, method, nu)
    if plant == "mujoco" and settings.faults:
        raise ValueError("faults: the MuJoCo plant does not inject faults; use plant='builtin'")
    ext = wrench if isinstance(wrench, ExternalWrench) else \
        ExternalWrench() if wrench is None else ExternalWrench.constant(wrench)
    external = ext.resolve(robot.motion_pattern)
    core = core_settings(robot, settings, ext.nominal(robot.motion_pattern))
    times, X, twist, twist_rate = _sampled(trajectory, settings.control_rate, robot.motion_pattern, robot.dof)
    checked = _core.check_path(robot.core, times, X, twist, twist_rate, external, PATH_CHECK_PERIOD)
    path = PathCheck.from_core(checked, X, robot.t_min, robot.t_max)
    if not path.ok:
        _refuse(settings, f"trajectory: robot {robot.name} cannot follow it: " + "; ".join(path.reasons), path.reasons)
    if settings.controller.feedback == "encoders":
        ratio = _core.drum_loop_ratio(robot.core, core.controller.kd, settings.control_rate, X[0])
        if ratio > _core.DRUM_LOOP_UNSTABLE:
            _refuse(settings, f"kd: the D gains work robot {robot.name}'s winch drums too hard for the control rate "
                              f"(drum_loop_ratio {ratio:.3g} at the first pose; the encoder loop may shake above "
                              f"{_core.DRUM_LOOP_UNSTABLE:g}, cdpr.default_gains keeps it at "
                              f"{_core.DRUM_LOOP_LIMIT:g}): lower kd, the rotations' first, or raise control_rate")
    if plant == "mujoco":
        log = mujoco_plant.run(robot, X, twist, twist_rate, core, external)
    else:
        log = _core.simulate(robot.core, X, twist, twist_rate, core, external)
    _raise_if_failed(log, robot.name, settings)
    res = _result(log, robot, settings, plant, path)
    problems = res.problems()
    if problems:
        warnings.warn(f"simulation of {robot.name}: " + "; ".join(problems), SimulationWarning, stacklevel=2)
    return res


def _sampled(trajectory: Trajectory, control_rate: float, pattern: str,
             n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The tick times and the desired poses, twists and twist rates at them, (ticks, n) each."""
    ticks = int(round(trajectory.duration * control_rate))
    if ticks < 1:
        raise ValueError(f"trajectory: its duration {trajectory.duration:g} s is shorter than half a control tick "
                         f"(1 / control_rate = {1 / control_rate:g} s)")
    times = np.arange(ticks) / control_rate
    X, Xd, Xdd = trajectory.sample(times)
    if X.shape[1] != n:
        raise ValueError(f"trajectory: {X.shape[1]} coordinates, the robot's pattern {pattern} has {n}")
    twist, twist_rate = _twists(pattern, X, Xd, Xdd)
    return times, *(np.ascontiguousarray(a) for a in (X, twist, twist_rate))


def _refuse(settings: SimulationSettings, text: str, reasons: Sequence[str] | None = None) -> None:
    """Raises (an InfeasiblePathError with the path check's reasons) or warns, by
    ``settings.on_infeasible_path``."""
    if settings.on_infeasible_path == "warn":
        warnings.warn(text, SimulationWarning, stacklevel=3)
        return
    text += " (on_infeasible_path='warn' runs it anyway)"
    raise InfeasiblePathError(text, reasons) if reasons is not None else ValueError(text)


def _raise_if_failed(log: Any, robot_name: str, settings: SimulationSettings) -> None:
    """A ValueError for a run that did not end ok: an unstable step (with one that divides the
    control period and is stable), or the log's message."""
    if log.largest_stable_dt > 0.0:
        raise ValueError(f"simulation: dt = {settings.dt:g} s is unstable for robot {robot_name}'s stiffest mode along "
                         f"the trajectory (stiff cables on a light platform, or their damping on a small inertia): the "
                         f"largest stable step is {log.largest_stable_dt:.3g} s; give dt = "
                         f"{_stable_divisor(log.largest_stable_dt, settings.control_rate):.12g}")
    if log.status != "ok":
        raise ValueError(f"simulation: {log.message}")


def _result(log: Any, robot: Robot, settings: SimulationSettings, plant: str, path: PathCheck) -> SimulationResult:
    """The run's SimulationResult: the log's arrays (read-only views of the core's storage, kept
    without a copy), its events and the run's description."""
    tda_status = np.asarray(_core.STATUSES)[log.tda_status]
    tda_status.setflags(write=False)
    faults = settings.faults
    events = {"tda_infeasible": log.tda_infeasible, "tda_failed": log.tda_failed, "slack_ticks": log.slack_ticks,
              "fk_failed": log.fk_failed, "saturated_ticks": log.saturated_ticks,
              "speed_limited_ticks": int(np.any(log.speed_limited, axis=1).sum()),
              "above_t_max_ticks": int(np.any(log.tensions > robot.t_max * (1.0 + ABOVE_T_MAX), axis=1).sum()),
              "path_infeasible_samples": int(path.infeasible.sum()),
              "path_beyond_winches_samples": int(path.beyond_winches.sum())}
    meta = {"robot": robot.name, "motion_pattern": robot.motion_pattern, "method": settings.method,
            "nu": settings.nu, "dt": settings.dt, "control_rate": settings.control_rate,
            "feedback": settings.controller.feedback, "plant": plant, "cable_names": list(robot.cable_names),
            "t_min": robot.t_min.tolist(), "t_max": robot.t_max.tolist(), "max_motor_tension": robot.winch.max_tension,
            "path_check": path.reasons}
    log_of_events = event_log(log.time, slack=log.slack, saturated=log.saturated, speed_limited=log.speed_limited,
                              tensions=log.tensions, t_max=robot.t_max, tda_status=tda_status,
                              fk_failed=log.fk_failed_at, faults=faults)
    return SimulationResult(time=log.time, pose=log.pose, pose_desired=log.pose_desired,
                            pose_measured=log.pose_measured, tensions=log.tensions, tensions_cmd=log.tensions_cmd,
                            l0=log.l0, l0_measured=log.l0_measured, motor_torque=log.motor_torque,
                            slack=log.slack.astype(bool), tda_status=tda_status, events=events, meta=meta,
                            event_log=log_of_events)


def _stable_divisor(largest: float, control_rate: float) -> float:
    """The largest step below 80 % of ``largest`` that divides the control period."""
    return 1.0 / (control_rate * math.ceil(1.0 / (control_rate * 0.8 * largest)))


def settle(robot: Robot, pose: ArrayLike, tensions: ArrayLike, wrench: ArrayLike, *, duration: float = 5.0,
           dt: float | None = None, damping_ratio: float = 0.5) -> np.ndarray:
    """The pose where the platform comes to rest with the winches locked at the unstrained
    lengths that give ``tensions`` at ``pose``, under a constant external ``wrench`` (pattern
    coordinates), after ``duration`` s of damped motion (cable damping ratio ``damping_ratio``: it
    changes how fast the platform comes to rest, not where).

    The RK4 step is checked against the robot's stiffest mode at the start (the spectral radius of
    the linearised step): stiff cables on a light platform, or the cable damping on a small
    inertia, can need a step well below 2.5e-4 s, with which the motion would otherwise settle
    somewhere else.

    Parameters
    ----------
    robot : Robot
    pose : array_like, shape (n,)
        The pose (pattern coordinates, m, rad) where the cables have ``tensions``.
    tensions : array_like, shape (m,)
        The cable tensions (N) that fix the locked unstrained lengths.
    wrench : array_like, shape (n,) or (6,)
        The constant external wrench (N, N m), by the rule of :mod:`cdpr.patterns`.
    duration : float, default 5.0
        Simulated time, s (> 0).
    dt : float, optional
        Integration step, s (> 0). Default: 2.5e-4 s, or half the largest stable step where that
        one is not stable.
    damping_ratio : float, default 0.5
        Cable damping ratio zeta (>= 0).

    Returns
    -------
    ndarray, shape (n,)
        The pose at the end of ``duration``.

    Raises
    ------
    ValueError
        For a pose, tensions or wrench of the wrong size or not finite, a ``duration``, ``dt`` or
        ``damping_ratio`` out of range, a ``dt`` that is unstable (the message gives the largest
        stable one), a cable of zero length at the pose, or a motion that does not stay finite.

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> robot = cdpr.load_robot("rowc")
    >>> t = cdpr.solve(robot, robot.home_pose, np.zeros(6), "barycenter").tensions
    >>> x = cdpr.settle(robot, robot.home_pose, t, [0, 30, 0, 0, 0, 0], duration=2.0)
    >>> bool(0.005 < x[1] - robot.home_pose[1] < 0.03)
    True
    """
    robot = checked_robot(robot)
    q = vector(pose, "pose", robot.dof)
    t = vector(tensions, "tensions", robot.n_cables)
    w = robot.pattern.pattern_wrench(wrench, "wrench")
    if dt is not None and not dt > 0:  # (the core takes 0 for "choose one")
        raise ValueError(f"dt: expected a finite number > 0, got {dt}")
    settings = _core.SettleSettings()
    settings.duration, settings.dt, settings.damping_ratio = float(duration), float(dt or 0.0), float(damping_ratio)
    result = _core.settle(robot.core, q, t, w, settings)
    if result.status == "ok":
        return np.asarray(result.pose)
    if result.largest_stable_dt > 0.0:
        raise ValueError(f"settle: dt = {dt:g} s is unstable for this robot's stiffest mode at the start (the motion "
                         f"would grow or settle elsewhere); the largest stable step is "
                         f"{result.largest_stable_dt:.3g} s")
    raise ValueError(f"settle: {result.message}")
