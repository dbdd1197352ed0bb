"""Closed-loop simulation of a CDPR (the seed's Fig. 3): PD + dynamic feedforward, the tension
distribution in the loop, torque-controlled winches, elastic cables, a rigid platform. The loop
and the integrator run in C++ (cpp/include/cdpr/sim/); this module sets them up.

>>> import numpy as np, cdpr
>>> robot = cdpr.load_robot("rowc")
>>> traj = cdpr.trajectory.hold(robot.home_pose, 0.2)
>>> res = cdpr.simulate(robot, traj, external_wrench=cdpr.ExternalWrench.water_jet())
>>> res.time.shape, bool(res.events["tda_infeasible"] == 0)
((200,), True)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np
from numpy.typing import ArrayLike

from cdpr import _core, mujoco_plant
from cdpr.robot import Robot
from cdpr.sim_result import SimulationResult
from cdpr.solve import TensionDistribution
from cdpr.trajectory import Trajectory

__all__ = ["ExternalWrench", "WinchParameters", "default_gains", "controller_options", "simulate", "settle", "ROWC_WINCH"]


@dataclass(frozen=True)
class WinchParameters:
    """Winch and motor of every cable (ROWC's by default: 45 mm drum, gearbox 5, 2.6 N m
    nominal motor torque, 2100 rpm). Inertias in kg m^2 (rotor at the motor, drum at the drum),
    friction at the drum (viscous N m s/rad, Coulomb N m), limits at the motor. The inertias are
    ASSUMED typical values (a ~0.75 kW servo rotor, a 0.5 kg drum): the prototype's are not
    published. With encoder feedback a much lighter winch destabilises the loop (the D term sees
    cable-stretch changes as fast motion)."""

    drum_radius: float = 0.045
    gear_ratio: float = 5.0
    rotor_inertia: float = 1.5e-4
    drum_inertia: float = 5.0e-4
    viscous_friction: float = 0.0
    coulomb_friction: float = 0.0
    torque_limit: float = 2.6
    speed_limit: float = 2100.0 * 2 * np.pi / 60

    @property
    def max_tension(self) -> float:
        """The cable tension at which the motor saturates: G torque_limit / r (N)."""
        return self.gear_ratio * self.torque_limit / self.drum_radius


ROWC_WINCH = WinchParameters()


@dataclass(frozen=True)
class ExternalWrench:
    """The external wrench on the platform (6-D at P, in F_b; pattern rows for reduced
    patterns are taken from it). Build one with the class methods."""

    kind: str = "none"
    spec: dict = field(default_factory=dict)

    @classmethod
    def constant(cls, wrench: ArrayLike) -> "ExternalWrench":
        return cls("constant", {"wrench": _six(wrench, "wrench")})

    @classmethod
    def step(cls, wrench: ArrayLike, at: float) -> "ExternalWrench":
        """Zero before time ``at``, ``wrench`` from then on."""
        return cls("step", {"wrench": _six(wrench, "wrench"), "step_time": float(at)})

    @classmethod
    def water_jet(cls, magnitude: float = 12.5, axis: ArrayLike = (0.0, 1.0, 0.0),
                  point: ArrayLike = (0.0, 0.0, 0.0)) -> "ExternalWrench":
        """A force of ``magnitude`` N along a nozzle ``axis`` fixed to the platform (F_p),
        applied at ``point`` (F_p): it turns with the platform."""
        a = np.asarray(axis, float)
        if a.shape != (3,) or not np.linalg.norm(a) > 0:
            raise ValueError("axis: expected a non-zero 3-vector")
        return cls("water_jet", {"magnitude": float(magnitude), "axis": a / np.linalg.norm(a),
                                 "point": np.asarray(point, float)})

    @classmethod
    def function(cls, fn: Callable[[float, np.ndarray], ArrayLike]) -> "ExternalWrench":
        """``fn(time, state) -> 6-vector``, called once per control tick (held over the tick).
        The state is the plant's [p, q (w, x, y, z), v, w, theta, theta_dot]."""
        return cls("function", {"function": lambda t, x: _six(fn(t, np.asarray(x)), "function value")})

    def nominal(self) -> np.ndarray:
        """The wrench at t = 0 in the home orientation (what SOTDA's dw_e defaults to)."""
        if self.kind in ("constant", "step"):
            return self.spec["wrench"]
        if self.kind == "water_jet":
            f = self.spec["magnitude"] * self.spec["axis"]
            return np.r_[f, np.cross(self.spec["point"], f)]
        return np.zeros(6)


def _six(w: ArrayLike, name: str) -> np.ndarray:
    a = np.asarray(w, float)
    if a.shape != (6,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: expected 6 finite numbers [fx, fy, fz, mx, my, mz], got shape {a.shape}")
    return a


ROWS = {"3R3T": [0, 1, 2, 3, 4, 5], "1R2T": [0, 2, 4], "3T": [0, 1, 2], "2T": [0, 2]}


def default_gains(robot: Robot, bandwidth: float = 25.0, damping: float = 1.0,
                  rotation_bandwidth: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Diagonal PD gains placing each axis at a bandwidth omega (rad/s) with damping ratio
    ``damping`` on the rigid platform: kp = I omega^2, kd = 2 zeta I omega, with I the mass
    (translations, omega = ``bandwidth``) or the principal inertia (rotations, omega =
    ``rotation_bandwidth``, default 3 x ``bandwidth``: a small platform inertia would otherwise
    give rotational gains too weak against the moments that cable tension errors make).

    Examples
    --------
    >>> import cdpr
    >>> kp, kd = cdpr.default_gains(cdpr.load_robot("rowc"))
    >>> float(kp[1]), float(kd[1])
    (1875.0, 150.0)
    """
    w_rot = 3.0 * bandwidth if rotation_bandwidth is None else rotation_bandwidth
    inertia = np.r_[np.full(3, robot.mass), np.maximum(np.diag(robot.inertia), 1e-6)]
    omega = np.r_[np.full(3, bandwidth), np.full(3, w_rot)]
    rows = ROWS[robot.motion_pattern]
    return (inertia * omega**2)[rows], (2 * damping * inertia * omega)[rows]


def controller_options(robot: Robot, *, method: str, kp: ArrayLike | None, kd: ArrayLike | None, feedback: str,
                       control_rate: float, winch: WinchParameters, friction_compensation: bool,
                       nominal_wrench: np.ndarray, **tda_options: Any) -> tuple[dict, Any]:
    """The controller's options and TDA settings as the C++ core takes them (checked): default
    gains, and for SOTDA dw_e defaulting to the nominal external wrench (or 1 N along
    ``direction``)."""
    n = robot.dof
    if feedback not in ("encoders", "true_pose"):
        raise ValueError(f"feedback: expected 'encoders' or 'true_pose', got {feedback!r}")
    if not control_rate > 0:
        raise ValueError("control_rate must be > 0")
    gp, gd = default_gains(robot)
    kp = gp if kp is None else np.asarray(kp, float)
    kd = gd if kd is None else np.asarray(kd, float)
    if kp.shape != (n,) or kd.shape != (n,):
        raise ValueError(f"kp, kd: expected {n} gains each")
    if method == "sotda" and "dwe" not in tda_options:
        nominal = np.asarray(nominal_wrench, float)[ROWS[robot.motion_pattern]]
        if np.linalg.norm(nominal) > 0:
            tda_options["dwe"] = nominal
        else:
            d = np.asarray(tda_options.get("direction", (0.0, 1.0, 0.0)), float)
            tda_options["dwe"] = np.r_[d, 0, 0, 0][ROWS[robot.motion_pattern]]
    settings = TensionDistribution(robot)._settings(method, tda_options)
    options = {"control_rate": float(control_rate), "kp": kp, "kd": kd, "feedback": feedback,
               "friction_compensation": bool(friction_compensation), "method": method,
               "winch": {k: float(getattr(winch, k)) for k in ("drum_radius", "gear_ratio", "rotor_inertia",
                                                             "drum_inertia", "viscous_friction", "coulomb_friction",
                                                             "torque_limit", "speed_limit")}}
    return options, settings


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


def simulate(robot: Robot, trajectory: Trajectory, *, external_wrench: ExternalWrench | ArrayLike | None = None,
             method: str = "sotda", nu: float = 0.0, feedback: str = "encoders", control_rate: float = 1000.0,
             dt: float = 2.5e-4, plant: str = "builtin", kp: ArrayLike | None = None, kd: ArrayLike | None = None,
             winch: WinchParameters = ROWC_WINCH, damping_ratio: float = 0.05, winches_locked: bool = False,
             integrator: str = "rk4", friction_compensation: bool = False,
             progress: Callable[[float], None] | None = None, **tda_options: Any) -> SimulationResult:
    """Simulates the closed loop along ``trajectory``.

    Parameters
    ----------
    robot : Robot
    trajectory : cdpr.trajectory.Trajectory
        Desired poses in the pattern's coordinates (``hold``, ``line``, ``waypoints``).
    external_wrench : ExternalWrench, array_like (6,) (constant) or None
    method : str
        The TDA in the loop (any of ``cdpr.METHODS``); SOTDA uses ``nu``, and its ``dwe``
        defaults to the external wrench's nominal value (or 1 N along ``direction``).
    feedback : {"encoders", "true_pose"}
        Encoders: the pose from forward geometry of the winch lengths (stretch unseen).
    control_rate, dt : float
        Control rate (Hz) and integration step (s); 1 / (control_rate dt) must be a whole number.
    kp, kd : array_like (n,), optional
        Diagonal PD gains (default: :func:`default_gains`).
    plant : {"builtin", "mujoco"}
        The C++ plant, or MuJoCo (3R3T robots; the mujoco package is needed) driven by the same
        C++ controller one tick at a time (:mod:`cdpr.mujoco_plant` says how it differs).
    winch : WinchParameters
    damping_ratio : float
        Cable damping ratio zeta (c_i = 2 zeta sqrt(k_i m)), default 0.05. With no damping at all,
        the torque-driven winch and the stiff cable form an undamped resonance (~100 rad/s for
        ROWC) that the PD loop can excite.
    integrator : {"rk4", "semi_implicit_euler"}
    progress : callable, optional
        Called with the fraction done (0..1) every 500 control ticks and at the end.
    **tda_options
        Options of the method (``mode``, ``direction``, ``dwe``, ...; see :func:`cdpr.solve`).

    Returns
    -------
    SimulationResult
        Logs at the control ticks; ``events`` counts TDA infeasible ticks, TDA failures, ticks
        with a slack cable and forward-geometry failures.

    Raises
    ------
    ValueError
        For a bad argument (named), or when the simulation cannot start or diverges.
    """
    if plant not in ("builtin", "mujoco"):
        raise ValueError(f"plant: expected 'builtin' or 'mujoco', got {plant!r}")
    if plant == "mujoco" and robot.motion_pattern != "3R3T":
        raise ValueError(f"plant='mujoco': only 3R3T robots, got {robot.motion_pattern}")
    if not (dt > 0 and control_rate > 0):
        raise ValueError("dt and control_rate must be > 0")
    steps = 1.0 / (control_rate * dt)
    if abs(steps - round(steps)) > 1e-9 * steps or round(steps) < 1:
        raise ValueError(f"dt: 1 / (control_rate dt) = {steps:g} must be a whole number of steps per tick")
    if external_wrench is None:
        ext = ExternalWrench()
    elif isinstance(external_wrench, ExternalWrench):
        ext = external_wrench
    else:
        ext = ExternalWrench.constant(external_wrench)
    n = robot.dof
    if method == "sotda":
        tda_options.setdefault("nu", nu)
    options, settings = controller_options(robot, method=method, kp=kp, kd=kd, feedback=feedback,
                                           control_rate=control_rate, winch=winch,
                                           friction_compensation=friction_compensation,
                                           nominal_wrench=ext.nominal(), **tda_options)
    ticks = int(round(trajectory.duration * control_rate))
    times = np.arange(ticks) / control_rate
    X, Xd, Xdd = trajectory.sample(times)
    if X.shape[1] != n:
        raise ValueError(f"trajectory: {X.shape[1]} coordinates, robot {robot.name} has {n}")
    twist, twist_rate = _twists(robot.motion_pattern, X, Xd, Xdd)
    options.update({"dt": float(dt), "integrator": integrator, "damping_ratio": float(damping_ratio),
                    "winches_locked": bool(winches_locked), "external": {"kind": ext.kind, **ext.spec},
                    "progress": progress})
    if plant == "mujoco":
        out = mujoco_plant.run(robot, X, twist, twist_rate, options, settings, winch)
    else:
        out = _core.simulate(robot.core, np.ascontiguousarray(X), np.ascontiguousarray(twist),
                             np.ascontiguousarray(twist_rate), options, settings)
    for key in ("time", "pose", "pose_desired", "pose_measured", "tensions", "tensions_cmd", "l0", "motor_torque"):
        out[key] = _read_only(out[key])  # owned here: SimulationResult keeps them without a copy
    if out["status"] != "ok":
        raise ValueError(f"simulation: status {out['status']} (initial tensions not found, or the integration diverged)")
    events = {"tda_infeasible": out["tda_infeasible"], "tda_failed": out["tda_failed"],
              "slack_ticks": out["slack_ticks"], "fk_failed": out["fk_failed"]}
    meta = {"robot": robot.name, "motion_pattern": robot.motion_pattern, "method": method, "nu": float(tda_options.get("nu", nu)), "dt": float(dt),
            "control_rate": float(control_rate), "feedback": feedback, "plant": plant, "cable_names": list(robot.cable_names),
            "t_min": robot.t_min.tolist(), "t_max": robot.t_max.tolist(), "max_motor_tension": out["max_motor_tension"]}
    return SimulationResult(time=out["time"], pose=out["pose"], pose_desired=out["pose_desired"],
                            pose_measured=out["pose_measured"], tensions=out["tensions"], tensions_cmd=out["tensions_cmd"],
                            l0=out["l0"], motor_torque=out["motor_torque"], slack=out["slack"].astype(bool),
                            tda_status=_read_only(_status_names(out)), events=events, meta=meta)


def _read_only(a: np.ndarray) -> np.ndarray:
    a = np.asarray(a)
    a.setflags(write=False)
    return a


def _status_names(out: dict) -> np.ndarray:
    """The per-tick TDA statuses as names (the C++ loop returns codes and the names)."""
    if "status_names" in out:
        return np.asarray(out["status_names"])[np.asarray(out["tda_status"])]
    return np.asarray(out["tda_status"])


def settle(robot: Robot, pose: ArrayLike, tensions: ArrayLike, external_wrench: ArrayLike, *, duration: float = 5.0,
           dt: float = 2.5e-4, damping_ratio: float = 0.5) -> np.ndarray:
    """The pose where the platform comes to rest with the winches locked at the unstrained
    lengths that give ``tensions`` at ``pose``, under a constant ``external_wrench`` (pattern
    coordinates), after ``duration`` s of damped motion (cable damping ratio ``damping_ratio``: it
    changes how fast the platform comes to rest, not where).

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> robot = cdpr.load_robot("rowc")
    >>> t = cdpr.solve(robot, robot.home_pose, np.zeros(6), "barycenter").tensions
    >>> x = cdpr.settle(robot, robot.home_pose, t, [0, 30, 0, 0, 0, 0], duration=2.0)
    >>> bool(0.005 < x[1] - robot.home_pose[1] < 0.03)
    True
    """
    q = np.asarray(pose, float)
    t = np.asarray(tensions, float)
    w = np.asarray(external_wrench, float)
    if q.shape != (robot.dof,) or w.shape != (robot.dof,) or t.shape != (robot.n_cables,):
        raise ValueError(f"pose, external_wrench: {robot.dof} values each; tensions: {robot.n_cables}")
    status, settled = _core.settle(robot.core, q, t, w, float(duration), float(dt), float(damping_ratio))
    if status != "ok":
        raise ValueError(f"settle: status {status}")
    return np.asarray(settled)
