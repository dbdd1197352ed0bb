"""The controller of the seed's Fig. 3: its settings (default gains, the TDA in the loop) for
the built-in simulation loop, and the control tick from Python for plants other than the built-in
simulator (a MuJoCo model, hardware in the loop): the C++ ``cdpr::Controller`` one tick per call
(encoder forward geometry or the true pose, PD plus dynamic feedforward, the TDA, motor torques;
``docs/simulation.md``)."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from cdpr import _core
from cdpr._checks import vector
from cdpr.model.patterns import default_direction, pattern_wrench, rows
from cdpr.model.robot import Robot, checked_robot
from cdpr.tension.solve import tda_settings

__all__ = ["Controller", "ControllerOutput", "default_gains", "drum_loop_ratio", "simulation_settings", "DRUM_LOOP_LIMIT",
           "DRUM_LOOP_UNSTABLE"]


# The damping the PD's D term puts on a winch drum, over the drum's inertia, per control period
# (drum_loop_ratio): default_gains keeps it at most DRUM_LOOP_LIMIT (ROWC's nominal gains give
# 0.97), simulate refuses a run above DRUM_LOOP_UNSTABLE. (A velocity loop on an inertia,
# u = -c v held over a period T, is unstable beyond c T / J = 2; holding their home pose, IPAnema
# shakes from 1.7 and ROWC from 2.4, where the encoder's view of the cables' stretch adds to it.)
DRUM_LOOP_LIMIT = 1.0
DRUM_LOOP_UNSTABLE = 1.5


def drum_loop_ratio(robot: Robot, kd: ArrayLike, control_rate: float = 1000.0, pose: ArrayLike | None = None) -> float:
    """How hard the controller's D term works on a winch drum with encoder feedback: T
    lambda_max(D_drum) / J, T the control period, J the drum-side winch inertia and D_drum =
    r^2 (W W^T)^-1 W)^T kd (W W^T)^-1 W the drum-space damping of pose-space gains kd (a drum
    turn is read as a pose change through forward geometry, and the D term's wrench becomes
    tensions through W's pseudo-inverse). Above about 2 the discrete loop on the drum's inertia
    is unstable whatever the platform does: small platforms (their moment arms) and light winches
    raise it (see DRUM_LOOP_LIMIT and DRUM_LOOP_UNSTABLE).

    Parameters
    ----------
    robot : Robot
    kd : array_like, shape (n,)
        The D gains of the pattern's coordinates (N s/m, N m s/rad).
    control_rate : float, default 1000.0
        Hz.
    pose : array_like, shape (n,), optional
        Where (default: the home pose).

    Returns
    -------
    float
        The ratio (inf for a winch without inertia).

    Examples
    --------
    >>> import cdpr
    >>> robot = cdpr.load_robot("rowc")
    >>> round(cdpr.drum_loop_ratio(robot, cdpr.default_gains(robot)[1]), 2)
    0.97
    """
    robot = checked_robot(robot)
    W = robot.wrench_matrix(robot.home_pose if pose is None else vector(pose, "pose", robot.dof))
    d = vector(kd, "kd", robot.dof)
    w = robot.winch
    J = w.drum_inertia + w.gear_ratio**2 * w.rotor_inertia
    if not J > 0:
        return math.inf
    A = np.linalg.solve(W @ W.T, W)  # (W W^T)^-1 W: a drum length change as a pose change
    D = w.drum_radius**2 * A.T @ (d[:, None] * A)
    return float(np.linalg.eigvalsh(D).max() / (J * control_rate))


def default_gains(robot: Robot, bandwidth: float = 25.0, damping: float = 1.0,
                  rotation_bandwidth: float | None = None, control_rate: float = 1000.0) -> tuple[np.ndarray, np.ndarray]:
    """Diagonal PD gains placing each axis at a bandwidth omega (rad/s) with damping ratio
    ``damping`` on the rigid platform: kp = I omega^2, kd = 2 zeta I omega, with I the mass
    (translations, omega = ``bandwidth``) or the principal inertia (rotations, omega =
    ``rotation_bandwidth``, default 3 x ``bandwidth``: a small platform inertia would otherwise
    give rotational gains too weak against the moments that cable tension errors make).

    With the default rotation bandwidth, the bandwidths are lowered (the rotations' first, down
    to ``bandwidth``, then both) until the D term's work on the winch drums, `drum_loop_ratio` at
    the home pose, is at most DRUM_LOOP_LIMIT = 1 at ``control_rate``: a small platform read
    through forward geometry from the encoders would otherwise drive its drums unstable (IPAnema's
    0.12 m platform at 75 rad/s gives 6).

    Parameters
    ----------
    robot : Robot
        Its mass, the diagonal of its inertia (at least 1e-6 kg m^2), its winch and its wrench
        matrix at home are used.
    bandwidth : float, default 25.0
        omega of the translations, rad/s.
    damping : float, default 1.0
        The damping ratio zeta of every axis.
    rotation_bandwidth : float, optional
        omega of the rotations, rad/s (default: 3 x ``bandwidth``, lowered as above). Given, the
        bandwidths are taken as they are.
    control_rate : float, default 1000.0
        The controller's rate, Hz.

    Returns
    -------
    kp, kd : ndarray, shape (n,)
        The gains of the pattern's coordinates: kp in N/m (N m/rad), kd in N s/m (N m s/rad).

    Examples
    --------
    >>> import cdpr
    >>> kp, kd = cdpr.default_gains(cdpr.load_robot("rowc"))
    >>> float(kp[1]), float(kd[1])
    (1875.0, 150.0)
    """
    robot = checked_robot(robot)
    inertia = np.r_[np.full(3, robot.mass), np.maximum(np.diag(robot.inertia), 1e-6)]
    keep = rows(robot.motion_pattern)

    def gains(w_trans: float, w_rot: float) -> tuple[np.ndarray, np.ndarray]:
        omega = np.r_[np.full(3, w_trans), np.full(3, w_rot)]
        return (inertia * omega**2)[keep], (2 * damping * inertia * omega)[keep]

    if rotation_bandwidth is not None:
        return gains(bandwidth, rotation_bandwidth)

    def ratio(w_trans: float, w_rot: float) -> float:
        return drum_loop_ratio(robot, gains(w_trans, w_rot)[1], control_rate)

    w_rot = 3.0 * bandwidth
    if ratio(bandwidth, w_rot) > DRUM_LOOP_LIMIT:
        if ratio(bandwidth, bandwidth) > DRUM_LOOP_LIMIT:
            # kd, and so the ratio, is linear in a common scale of both bandwidths
            scale = DRUM_LOOP_LIMIT / ratio(bandwidth, bandwidth)
            return gains(scale * bandwidth, scale * bandwidth)
        lo, hi = bandwidth, w_rot  # the ratio grows with the rotations' bandwidth
        while hi - lo > 1e-3 * bandwidth:
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if ratio(bandwidth, mid) <= DRUM_LOOP_LIMIT else (lo, mid)
        w_rot = lo
    return gains(bandwidth, w_rot)


def simulation_settings(robot: Robot, *, method: str, kp: ArrayLike | None, kd: ArrayLike | None, feedback: str,
                        control_rate: float, friction_compensation: bool, nominal_wrench: np.ndarray,
                        **tda_options: Any) -> Any:
    """The C++ core's ``SimulationSettings`` with the controller's part set and checked (its
    gains, feedback, control rate, method and TDA settings): default gains, and for SOTDA dw_e
    defaulting to the nominal external wrench (when that is zero, the core takes 1 N along
    ``direction``, default the pattern's lateral axis, :mod:`cdpr.patterns`). The plant's part
    (dt, integrator, damping, faults) is the caller's."""
    n = robot.dof
    if feedback not in ("encoders", "true_pose"):
        raise ValueError(f"feedback: expected 'encoders' or 'true_pose', got {feedback!r}")
    if not (control_rate > 0 and math.isfinite(control_rate)):
        raise ValueError(f"control_rate: expected a finite number > 0 (Hz), got {control_rate}")
    gp, gd = default_gains(robot, control_rate=control_rate)
    kp = gp if kp is None else vector(kp, "kp")
    kd = gd if kd is None else vector(kd, "kd")
    if kp.shape != (n,) or kd.shape != (n,):
        raise ValueError(f"kp, kd: expected {n} gains each (one per coordinate of {robot.motion_pattern})")
    for name, gains in (("kp", kp), ("kd", kd)):
        if np.any(gains < 0):
            raise ValueError(f"{name}: gains must be >= 0 (a negative gain pushes the platform away from its "
                             f"reference), got {float(gains.min()):g} for coordinate {int(np.argmin(gains)) + 1}")
    tda_options = dict(tda_options)
    if method == "sotda" and tda_options.get("small_wrench") is None:
        # the nominal external wrench, not the loop's wrench demand of each tick; none: the core's
        # 1 N along d (cpp/include/cdpr/tda/sotda.hpp)
        tda_options["small_wrench"] = np.asarray(nominal_wrench, float)[rows(robot.motion_pattern)]
    settings = _core.SimulationSettings()
    settings.tda = tda_settings(robot, method, **tda_options)
    settings.method = method
    settings.control_rate = float(control_rate)
    settings.controller.kp, settings.controller.kd = kp, kd
    settings.controller.feedback = feedback
    settings.controller.friction_compensation = bool(friction_compensation)
    return settings



@dataclass(frozen=True)
class ControllerOutput:
    """One tick's result: motor torques (N m at the motor, before saturation), the commanded
    tensions, the measured pose (pattern coordinates) and twist (screw coordinates [v; w]; with
    encoders, the time derivative of forward geometry's fit), the TDA's status ``tda_status`` ("infeasible":
    the least-violating tensions; any other failure keeps the previous command) and whether
    encoder forward geometry failed."""

    tau: np.ndarray
    tensions: np.ndarray
    pose_measured: np.ndarray
    tda_status: str  # (C++ ControllerOutput::tda_status)
    fk_failed: bool
    twist_measured: np.ndarray
    message: str = ""  # why the status is not "ok"

    @property
    def status(self) -> str:
        """Deprecated (removed in 0.3): ``tda_status``."""
        warnings.warn("ControllerOutput.status is deprecated (removed in 0.3): use .tda_status", DeprecationWarning,
                      stacklevel=2)
        return self.tda_status


class Controller:
    """The controller, one control tick per :meth:`update`.

    Parameters
    ----------
    robot : Robot
        Its winches (``robot.winch``: drum radius and gear ratio) turn tensions into motor torques.
    method : str
        The TDA (any of ``cdpr.METHODS``).
    kp, kd : array_like (n,), optional
        Diagonal PD gains (default: :func:`cdpr.default_gains`).
    feedback : {"encoders", "true_pose"}
        Encoders: the pose from forward geometry of the unstrained lengths.
    control_rate : float
        Ticks per second (the measured twist predicts the next forward-geometry guess).
    friction_compensation : bool
    **tda_options
        Options of the method (``nu``, ``small_wrench``, ``direction``, ...; see :func:`cdpr.solve`).

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> robot = cdpr.load_robot("rowc")
    >>> ctrl = cdpr.Controller(robot, method="sotda", nu=0.9)
    >>> ctrl.reset(robot.home_pose, np.full(8, 50.0))
    >>> l0 = robot.cable_lengths(robot.home_pose)  # encoders of an unstretched robot at home
    >>> out = ctrl.update(l0, np.zeros(8), robot.home_pose)
    >>> out.tda_status, bool(np.allclose(out.pose_measured, robot.home_pose, atol=1e-9))
    ('ok', True)
    """

    def __init__(self, robot: Robot, *, method: str = "sotda", kp: ArrayLike | None = None,
                 kd: ArrayLike | None = None, feedback: str = "encoders", control_rate: float = 1000.0,
                 friction_compensation: bool = False, **tda_options: Any):
        robot = checked_robot(robot)
        self.robot = robot
        self.feedback = feedback
        settings = simulation_settings(robot, method=method, kp=kp, kd=kd, feedback=feedback, control_rate=control_rate,
                                       friction_compensation=friction_compensation, nominal_wrench=np.zeros(6),
                                       **tda_options)
        self._core = _core.Controller(robot.core, settings)
        self.reset(robot.home_pose, np.zeros(robot.n_cables))

    def reset(self, pose: ArrayLike, tensions: ArrayLike) -> None:
        """Starts from a known pose and command: the next encoder tick iterates forward geometry
        from ``pose`` to convergence."""
        self._core.reset(self._vector(pose, self.robot.dof, "pose"), self._vector(tensions, self.robot.n_cables, "tensions"))

    def update(self, l0: ArrayLike, theta_dot: ArrayLike, pose_d: ArrayLike, twist_d: ArrayLike | None = None,
               twist_rate_d: ArrayLike | None = None, *, pose: ArrayLike | None = None,
               twist: ArrayLike | None = None) -> ControllerOutput:
        """One control tick.

        Parameters
        ----------
        l0, theta_dot : array_like (m,)
            Encoder readings: unstrained cable lengths (m) and drum rates (rad/s).
        pose_d, twist_d, twist_rate_d : array_like (n,)
            The reference (pattern coordinates; twists in screw form), zero twists by default.
        pose, twist : array_like (n,), optional
            The true pose and twist, read with ``feedback="true_pose"`` only.

        Returns
        -------
        ControllerOutput

        Raises
        ------
        ValueError
            For a wrong size or a non-finite reading.
        """
        n, m = self.robot.dof, self.robot.n_cables
        if self.feedback == "true_pose" and (pose is None or twist is None):
            raise ValueError("Controller.update: feedback='true_pose' needs pose and twist")
        zeros = np.zeros(n)
        r = self._core.update(self._vector(l0, m, "l0"), self._vector(theta_dot, m, "theta_dot"),
                              zeros if pose is None else self._vector(pose, n, "pose"),
                              zeros if twist is None else self._vector(twist, n, "twist"),
                              self._vector(pose_d, n, "pose_d"),
                              zeros if twist_d is None else self._vector(twist_d, n, "twist_d"),
                              zeros if twist_rate_d is None else self._vector(twist_rate_d, n, "twist_rate_d"))
        if r["status"] == "invalid_input":
            raise ValueError(f"Controller.update: {r['message']}")
        return ControllerOutput(tau=np.asarray(r["tau"]), tensions=np.asarray(r["tensions"]),
                                pose_measured=np.asarray(r["pose_measured"]),
                                twist_measured=np.asarray(r["twist_measured"]), tda_status=r["status"],
                                fk_failed=bool(r["fk_failed"]), message="" if r["status"] == "ok" else r["message"])

    @staticmethod
    def _vector(v: ArrayLike, size: int, name: str) -> np.ndarray:
        a = np.asarray(v, float)
        if a.shape != (size,):
            raise ValueError(f"{name}: expected {size} values, got shape {a.shape}")
        return a
