"""The controller of the seed's Fig. 3: its default gains, the D term's work on the winch drums,
and the control tick from Python for plants other than the built-in simulator (a MuJoCo model,
hardware in the loop): the C++ ``cdpr::Controller`` one tick per call (encoder forward geometry or
the true pose, PD plus dynamic feedforward, the TDA, motor torques; ``docs/simulation.md``)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from cdpr import _core
from cdpr._checks import vector
from cdpr.model.robot import Robot, checked_robot
from cdpr.sim.settings import SimulationSettings, core_settings, with_keywords

__all__ = ["Controller", "ControllerOutput", "default_gains", "drum_loop_ratio", "DRUM_LOOP_LIMIT",
           "DRUM_LOOP_UNSTABLE"]

# The damping the PD's D term puts on a winch drum, over the drum's inertia, per control period
# (drum_loop_ratio): default_gains keeps it at most DRUM_LOOP_LIMIT (ROWC's nominal gains give
# 0.97), simulate refuses a run above DRUM_LOOP_UNSTABLE (cpp/include/cdpr/sim/controller.hpp).
DRUM_LOOP_LIMIT = _core.DRUM_LOOP_LIMIT
DRUM_LOOP_UNSTABLE = _core.DRUM_LOOP_UNSTABLE

# One control tick's result, read-only (cdpr::ControllerOutput): tau, tensions, pose_measured,
# twist_measured, tda_status, message, fk_failed.
ControllerOutput = _core.ControllerOutput

_RULE = _core.GainRule()  # default_gains' defaults, the core's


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
    q = robot.home_pose if pose is None else vector(pose, "pose", robot.dof)
    return _core.drum_loop_ratio(robot.core, vector(kd, "kd", robot.dof), float(control_rate), q)


def default_gains(robot: Robot, bandwidth: float = _RULE.bandwidth, damping: float = _RULE.damping,
                  rotation_bandwidth: float | None = None,
                  control_rate: float = _RULE.control_rate) -> tuple[np.ndarray, np.ndarray]:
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
    rule = _core.GainRule()
    rule.bandwidth, rule.damping, rule.control_rate = float(bandwidth), float(damping), float(control_rate)
    rule.rotation_bandwidth = 0.0 if rotation_bandwidth is None else float(rotation_bandwidth)
    gains = _core.default_gains(robot.core, rule)
    return np.asarray(gains.kp), np.asarray(gains.kd)


class Controller:
    """The controller, one control tick per :meth:`update`.

    Parameters
    ----------
    robot : Robot
        Its winches (``robot.winch``: drum radius and gear ratio) turn tensions into motor torques.
    settings : SimulationSettings, optional
        Its ``controller`` (gains, feedback, friction compensation), ``control_rate`` (the measured
        twist predicts the next forward-geometry guess), ``method`` and ``tda`` options; the rest
        is the plant's. Default: ``SimulationSettings()``.
    method : str, optional
        The TDA (any of ``cdpr.METHODS``), in place of ``settings.method``.
    nu : float, optional
        SOTDA's blend coefficient, in place of ``settings.tda["nu"]``.

    Raises
    ------
    ValueError
        For a bad setting, named (as :func:`cdpr.simulate`).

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

    def __init__(self, robot: Robot, settings: SimulationSettings | None = None, *, method: str | None = None,
                 nu: float | None = None):
        robot = checked_robot(robot)
        self.robot = robot
        self.settings = with_keywords(settings, method, nu)
        self._core = _core.Controller(robot.core, core_settings(robot, self.settings))
        self._zeros = np.zeros(robot.dof)
        self.reset(robot.home_pose, np.zeros(robot.n_cables))

    def __repr__(self) -> str:
        return f"Controller({self.robot.name}, {self.settings!r})"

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
            Read-only: ``tau``, ``tensions``, ``pose_measured``, ``twist_measured``, ``tda_status``
            ("infeasible": the least-violating tensions; any other failure keeps the previous
            command), ``message`` and ``fk_failed``.

        Raises
        ------
        ValueError
            For a wrong size or a non-finite reading.
        """
        n, m = self.robot.dof, self.robot.n_cables
        if self.settings.controller.feedback == "true_pose" and (pose is None or twist is None):
            raise ValueError("Controller.update: feedback='true_pose' needs pose and twist")
        zeros = self._zeros
        out = self._core.update(self._vector(l0, m, "l0"), self._vector(theta_dot, m, "theta_dot"),
                                zeros if pose is None else self._vector(pose, n, "pose"),
                                zeros if twist is None else self._vector(twist, n, "twist"),
                                self._vector(pose_d, n, "pose_d"),
                                zeros if twist_d is None else self._vector(twist_d, n, "twist_d"),
                                zeros if twist_rate_d is None else self._vector(twist_rate_d, n, "twist_rate_d"))
        if out.tda_status == "invalid_input":
            raise ValueError(f"Controller.update: {out.message}")
        return out

    @staticmethod
    def _vector(v: ArrayLike, size: int, name: str) -> np.ndarray:
        a = np.asarray(v, float)
        if a.shape != (size,):
            raise ValueError(f"{name}: expected {size} values, got shape {a.shape}")
        return a
