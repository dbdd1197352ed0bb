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
from typing import Any, Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike

from cdpr import _core
from cdpr._checks import vector
from cdpr.model.patterns import pattern_wrench
from cdpr.model.robot import Robot, checked_robot
from cdpr.sim import mujoco_plant
from cdpr.sim.controller import DRUM_LOOP_LIMIT, DRUM_LOOP_UNSTABLE, drum_loop_ratio, simulation_settings
from cdpr.sim.external import ExternalWrench
from cdpr.sim.faults import Fault, _faults_spec
from cdpr.sim.path_check import check_path
from cdpr.sim.result import ABOVE_T_MAX, SimulationResult, event_log
from cdpr.sim.trajectory import Trajectory

__all__ = ["SimulationWarning", "InfeasiblePathError", "simulate", "settle"]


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


def simulate(robot: Robot, trajectory: Trajectory, *, wrench: ExternalWrench | ArrayLike | None = None,
             method: str = "sotda", nu: float | None = None, feedback: str = "encoders", control_rate: float = 1000.0,
             dt: float = 2.5e-4, plant: str = "builtin", kp: ArrayLike | None = None, kd: ArrayLike | None = None,
             damping_ratio: float = 0.05, winches_locked: bool = False, integrator: str = "rk4",
             friction_compensation: bool = False, faults: Sequence[Fault] = (), on_infeasible_path: str = "raise",
             progress: Callable[[float], None] | None = None, **tda_options: Any) -> SimulationResult:
    """Simulates the closed loop along ``trajectory``.

    Parameters
    ----------
    robot : Robot
        Its winches (``robot.winch``) are the plant's and the controller's.
    trajectory : cdpr.trajectory.Trajectory
        Desired poses in the pattern's coordinates (``hold``, ``line``, ``waypoints``).
    wrench : ExternalWrench, array_like (constant), or None
        The external wrench w_e (``external_wrench`` before 0.2: deprecated, removed in 0.3).
        A wrench by the rule of :mod:`cdpr.patterns`: n values in the pattern's coordinates, or 6
        in F_b with zeros where the pattern cannot take them.
    method : str
        The TDA in the loop (any of ``cdpr.METHODS``).
    nu : float, optional
        SOTDA's blend coefficient (default 0); an error for another method. SOTDA's ``small_wrench``
        defaults to the external wrench's nominal value (or 1 N along ``direction``, by default
        the pattern's lateral axis).
    feedback : {"encoders", "true_pose"}
        Encoders: the pose from forward geometry of the winch lengths (stretch unseen).
    control_rate, dt : float
        Control rate (Hz) and integration step (s); 1 / (control_rate dt) must be a whole number.
    kp, kd : array_like (n,), optional
        Diagonal PD gains (default: :func:`default_gains`).
    plant : {"builtin", "mujoco"}
        The C++ plant, or MuJoCo (3R3T robots; the mujoco package is needed) driven by the same
        C++ controller one tick at a time (:mod:`cdpr.sim.mujoco_plant` says how it differs).
    damping_ratio : float
        Cable damping ratio zeta (c_i = 2 zeta sqrt(k_i m)), default 0.05. With no damping at all,
        the torque-driven winch and the stiff cable form an undamped resonance (~100 rad/s for
        ROWC) that the PD loop can excite.
    integrator : {"rk4", "semi_implicit_euler"}
    faults : sequence of Fault
        Faults to inject (built-in plant): a cable snapping, an encoder freezing.
    on_infeasible_path : {"raise", "warn"}
        Before running, the trajectory is checked at every tick (:func:`check_path`), and with
        encoder feedback the D gains against the control rate (:func:`cdpr.drum_loop_ratio` above
        1.5: a drum loop that may shake): where no tensions within the limits (or within what the winches
        give) hold the platform on it, or the gains would shake the drums, "raise" (default)
        raises ValueError, "warn" runs anyway with a :class:`SimulationWarning`.
    progress : callable, optional
        Called with the fraction done (0..1) every 500 control ticks and at the end.
    **tda_options
        Options of the method (``mode``, ``direction``, ``small_wrench``, ...; see :func:`cdpr.solve`).

    Returns
    -------
    SimulationResult
        Logs at the control ticks; ``events`` counts, ``event_log`` lists each event (kind, cable,
        start and end times), ``summary()`` says what happened. A run whose motors saturate or
        whose TDA fails also gives a :class:`SimulationWarning`.

    Raises
    ------
    InfeasiblePathError
        A trajectory the robot cannot follow, with ``on_infeasible_path="raise"`` (a ValueError).
    ValueError
        For a bad argument (named), a trajectory shorter than half a control tick, an integration
        step ``dt`` that is unstable for the robot's stiffest mode along the trajectory (checked
        at rest at its first, middle and last poses; the message gives the largest stable step),
        or when the simulation cannot start or diverges.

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
    """
    robot = checked_robot(robot)
    if plant not in ("builtin", "mujoco"):
        raise ValueError(f"plant: expected 'builtin' or 'mujoco', got {plant!r}")
    if plant == "mujoco" and faults:
        raise ValueError("faults: the MuJoCo plant does not inject faults; use plant='builtin'")
    if on_infeasible_path not in ("raise", "warn"):
        raise ValueError(f"on_infeasible_path: expected 'raise' or 'warn', got {on_infeasible_path!r}")
    if integrator not in ("rk4", "semi_implicit_euler"):
        raise ValueError(f"integrator: expected 'rk4' or 'semi_implicit_euler', got {integrator!r}")
    if not (dt > 0 and math.isfinite(dt) and control_rate > 0 and math.isfinite(control_rate)):
        raise ValueError(f"dt and control_rate: expected finite numbers > 0, got {dt}, {control_rate}")
    if not (damping_ratio >= 0 and math.isfinite(damping_ratio)):
        raise ValueError(f"damping_ratio: expected a finite number >= 0, got {damping_ratio}")
    steps = 1.0 / (control_rate * dt)
    if abs(steps - round(steps)) > 1e-9 * steps or round(steps) < 1:
        raise ValueError(f"dt: 1 / (control_rate dt) = {steps:g} must be a whole number of steps per tick")
    if "external_wrench" in tda_options:
        warnings.warn("simulate(external_wrench=...) is deprecated (removed in 0.3): use wrench=", DeprecationWarning,
                      stacklevel=2)
        if wrench is not None:
            raise ValueError("wrench: given twice (as wrench and as the deprecated external_wrench)")
        wrench = tda_options.pop("external_wrench")
    if wrench is None:
        ext = ExternalWrench()
    elif isinstance(wrench, ExternalWrench):
        ext = wrench
    else:
        ext = ExternalWrench.constant(wrench)
    external = ext.resolve(robot.motion_pattern)
    fault_spec = _faults_spec(robot, faults)
    n = robot.dof
    if nu is not None:
        tda_options["nu"] = nu  # an error below for a method without nu
    settings = simulation_settings(robot, method=method, kp=kp, kd=kd, feedback=feedback, control_rate=control_rate,
                                   friction_compensation=friction_compensation,
                                   nominal_wrench=ext.nominal(robot.motion_pattern), **tda_options)
    ticks = int(round(trajectory.duration * control_rate))
    if ticks < 1:
        raise ValueError(f"trajectory: its duration {trajectory.duration:g} s is shorter than half a control tick "
                         f"(1 / control_rate = {1 / control_rate:g} s)")
    times = np.arange(ticks) / control_rate
    X, Xd, Xdd = trajectory.sample(times)
    if X.shape[1] != n:
        raise ValueError(f"trajectory: {X.shape[1]} coordinates, robot {robot.name} ({robot.motion_pattern}) has {n}")
    twist, twist_rate = _twists(robot.motion_pattern, X, Xd, Xdd)
    path = check_path(robot, X, twist, twist_rate, times, ext)
    if not path.ok:
        text = f"trajectory: robot {robot.name} cannot follow it: " + "; ".join(path.reasons)
        if on_infeasible_path == "raise":
            raise InfeasiblePathError(text + " (on_infeasible_path='warn' runs it anyway)", path.reasons)
        warnings.warn(text, SimulationWarning, stacklevel=2)
    if feedback == "encoders":
        ratio = drum_loop_ratio(robot, settings.controller.kd, control_rate, X[0])
        if ratio > DRUM_LOOP_UNSTABLE:
            text = (f"kd: the D gains work robot {robot.name}'s winch drums too hard for the control rate "
                    f"(drum_loop_ratio {ratio:.3g} at the first pose; the encoder loop may shake above "
                    f"{DRUM_LOOP_UNSTABLE:g}, cdpr.default_gains keeps it at {DRUM_LOOP_LIMIT:g}): lower kd, the "
                    f"rotations' first, or raise control_rate")
            if on_infeasible_path == "raise":
                raise ValueError(text + " (on_infeasible_path='warn' runs it anyway)")
            warnings.warn(text, SimulationWarning, stacklevel=2)
    settings.dt, settings.integrator = float(dt), integrator
    settings.plant.damping_ratio, settings.plant.winches_locked = float(damping_ratio), bool(winches_locked)
    settings.faults = fault_spec
    if plant == "mujoco":
        out = mujoco_plant.run(robot, X, twist, twist_rate, settings, external, progress)
    else:
        if progress is not None:
            settings.progress = progress
        out = _core.simulate(robot.core, np.ascontiguousarray(X), np.ascontiguousarray(twist),
                             np.ascontiguousarray(twist_rate), settings, external)
    if out.get("largest_stable_dt", 0.0) > 0.0:
        raise ValueError(f"simulation: dt = {dt:g} s is unstable for robot {robot.name}'s stiffest mode along the "
                         f"trajectory (stiff cables on a light platform, or their damping on a small inertia): the "
                         f"largest stable step is {out['largest_stable_dt']:.3g} s; give dt = "
                         f"{_stable_divisor(out['largest_stable_dt'], control_rate):.12g}")
    if out["status"] != "ok":
        raise ValueError(f"simulation: {out['message']}")
    for key in ("time", "pose", "pose_desired", "pose_measured", "tensions", "tensions_cmd", "l0", "l0_measured",
                "motor_torque"):
        out[key] = _read_only(out[key])  # owned here: SimulationResult keeps them without a copy
    tda_status = _read_only(_status_names(out))
    log = event_log(out["time"], slack=out["slack"], saturated=out["saturated"], speed_limited=out["speed_limited"],
                    tensions=out["tensions"], t_max=robot.t_max,
                    tda_status=tda_status, fk_failed=out["fk_failed_at"], faults=faults)
    events = {"tda_infeasible": out["tda_infeasible"], "tda_failed": out["tda_failed"],
              "slack_ticks": out["slack_ticks"], "fk_failed": out["fk_failed"], "saturated_ticks": out["saturated_ticks"],
              "speed_limited_ticks": int(np.any(out["speed_limited"], axis=1).sum()),
              "above_t_max_ticks": int(np.any(out["tensions"] > robot.t_max * (1.0 + ABOVE_T_MAX), axis=1).sum()),
              "path_infeasible_samples": int(path.infeasible.sum()),
              "path_beyond_winches_samples": int(path.beyond_winches.sum())}
    meta = {"robot": robot.name, "motion_pattern": robot.motion_pattern, "method": method,
            "nu": float(tda_options.get("nu") or 0.0), "dt": float(dt), "control_rate": float(control_rate),
            "feedback": feedback, "plant": plant, "cable_names": list(robot.cable_names), "t_min": robot.t_min.tolist(),
            "t_max": robot.t_max.tolist(), "max_motor_tension": robot.winch.max_tension, "path_check": path.reasons}
    res = SimulationResult(time=out["time"], pose=out["pose"], pose_desired=out["pose_desired"],
                           pose_measured=out["pose_measured"], tensions=out["tensions"], tensions_cmd=out["tensions_cmd"],
                           l0=out["l0"], l0_measured=out["l0_measured"], motor_torque=out["motor_torque"],
                           slack=out["slack"].astype(bool),
                           tda_status=tda_status, events=events, meta=meta, event_log=log)
    problems = res.problems()
    if problems:
        warnings.warn(f"simulation of {robot.name}: " + "; ".join(problems), SimulationWarning, stacklevel=2)
    return res


def _stable_divisor(largest: float, control_rate: float) -> float:
    """The largest step below 80 % of ``largest`` that divides the control period."""
    return 1.0 / (control_rate * math.ceil(1.0 / (control_rate * 0.8 * largest)))


def _read_only(a: np.ndarray) -> np.ndarray:
    a = np.asarray(a)
    a.setflags(write=False)
    return a


def _status_names(out: dict) -> np.ndarray:
    """The per-tick TDA statuses as names (the C++ loop returns codes and the names)."""
    if "status_names" in out:
        return np.asarray(out["status_names"])[np.asarray(out["tda_status"])]
    return np.asarray(out["tda_status"])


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
    w = pattern_wrench(robot.motion_pattern, wrench, "wrench")
    for name, value in (("duration", duration), ("dt", 1.0 if dt is None else dt), ("damping_ratio", damping_ratio)):
        if not (math.isfinite(value) and (value >= 0 if name == "damping_ratio" else value > 0)):
            raise ValueError(f"{name}: expected a finite number {'>= 0' if name == 'damping_ratio' else '> 0'}, "
                             f"got {value}")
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
