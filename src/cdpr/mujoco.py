"""The robot as a MuJoCo model (MJCF): to simulate it in MuJoCo, or to check a tension set there.

:func:`to_mjcf` writes the robot at a pose with its cables carrying given tensions: the frame's
exit points as world sites, the platform as a body with the robot's mass, centre of mass and
inertia (free for 3R3T, on slides and a hinge that follow the other patterns), one spatial
tendon per cable (a dead-band spring, so that it cannot push) whose stiffness
k_i = E S / (l0_i + l_extra,i) and spring length l0_i make it carry t_i at the pose
(k_i (l_i - l0_i) = t_i; the core's cable law), and one actuator per cable. Over swivelling
pulleys each pulley is a hinged body about its swivel axis with a wrapping cylinder, the tendon
wrapping it as the core's route does (l_i the wrapped length), the hinge held at the pose's
swivel angle by a spring (``cdpr.sim.mujoco_plant`` says why). ``cdpr convert robot.yaml robot.xml``
writes the same model from the command line. (``cdpr.simulate(plant="mujoco")`` drives such a
model with the C++ controller; ``cdpr.sim.mujoco_plant`` says how it differs from the built-in
plant.) Writing the model needs no mujoco package; loading it does.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from cdpr import _core
from cdpr._checks import vector
from cdpr.model.robot import Robot, checked_robot
from cdpr.sim.mujoco_plant import check_time_step, mjcf
from cdpr.tension.solve import solve

__all__ = ["to_mjcf"]


def to_mjcf(robot: Robot, pose: ArrayLike | None = None, tensions: ArrayLike | None = None, *,
            winches: bool = False, damping_ratio: float = 0.0, dt: float = 2.5e-4, integrator: str = "RK4") -> str:
    """The robot at ``pose`` with its cables carrying ``tensions``, as an MJCF model.

    Parameters
    ----------
    robot : Robot
        Any motion pattern (a 3R3T platform is a free body, the others' a body on one joint per
        coordinate: slides along the base frame's axes, a hinge about y).
    pose : array_like (n,), optional
        The platform's pose in the pattern's coordinates (default: the home pose).
    tensions : array_like (m,), optional
        The cable tensions at that pose (N; default: the barycenter's, which hold the platform
        there under gravity). Each tendon's spring length is set so that it carries its tension.
    winches : bool
        False: the cables run from the exit points (winches locked), each with a motor along the
        tendon that adds tension (``data.ctrl`` in N). True: each cable starts at a carriage on a
        slide joint behind its exit point (the winch seen at the cable: mass J / r^2, viscous
        damping b / r^2), driven by a motor (``data.ctrl``: the force G tau / r on the carriage,
        N); with the carriages at rest the motors must hold the tensions.
    damping_ratio : float
        Each tendon's damping c_i = 2 zeta sqrt(k_i m) (m the platform's mass).
    dt : float
        MuJoCo's time step (s).
    integrator : {"RK4", "Euler", "implicit", "implicitfast"}
        MuJoCo's integrator.

    Returns
    -------
    str
        The MJCF text (``mujoco.MjModel.from_xml_string``).

    Raises
    ------
    ValueError
        For a singular pose, tensions of the wrong size, not finite or negative, a negative
        damping ratio or time step, or (where the mujoco package is installed) a time
        step that is unstable for the model's stiffest mode (the message gives the largest stable
        one).

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.mujoco import to_mjcf
    >>> robot = cdpr.load_robot("rowc")
    >>> xml = to_mjcf(robot)                  # at home, holding the barycenter's tensions
    >>> xml.count("<spatial "), xml.count("<motor ")
    (8, 8)
    """
    robot = checked_robot(robot)
    q = robot.home_pose if pose is None else vector(pose, "pose", robot.dof)
    if tensions is None:
        sol = solve(robot, q, np.zeros(robot.dof), "barycenter")
        if sol.status != "ok":
            raise ValueError(f"tensions: no default at this pose ({sol.message}); give the tensions")
        t = sol.tensions
    else:
        t = vector(tensions, "tensions", robot.n_cables)
        if np.any(t < 0):
            raise ValueError(f"tensions: cables only pull; cable {int(np.argmin(t)) + 1} has {float(t.min()):g} N")
    if not (damping_ratio >= 0 and np.isfinite(damping_ratio)):
        raise ValueError(f"damping_ratio: expected a finite number >= 0, got {damping_ratio}")
    if not (dt > 0 and np.isfinite(dt)):
        raise ValueError(f"dt: expected a finite time step > 0 (s), got {dt}")
    l0 = _core.cable_rest_lengths(robot.core, robot.cable_lengths(q), t)  # the plant's cable law
    k = _core.cable_stiffness(robot.core, l0)
    xml = mjcf(robot, q, l0, dt=dt, winch=robot.winch if winches else None, integrator=integrator, stiffness=k,
               damping=_core.cable_damping(robot.core, damping_ratio, k))
    try:
        import mujoco
    except ImportError:  # checked where MuJoCo runs the model (plant="mujoco")
        return xml
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    check_time_step(model, data, " (integrator='implicitfast' treats the cables' damping implicitly)")
    return xml
