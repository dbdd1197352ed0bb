"""MuJoCo as a second plant: the same robot, integrated by MuJoCo, driven by the same C++
controller, the loop in C++ calling MuJoCo's C API (cpp/include/cdpr/sim/mujoco_loop.hpp).
``simulate(plant="mujoco")`` runs it; `mjcf` alone exports the robot as an MJCF model.

The model:

- the platform is a free body (mass, centre of mass, full inertia of the robot file) for 3R3T,
  and for the other patterns a body on one joint per coordinate (slides along the base frame's x
  and z, y for 3T, a hinge about y for 1R2T), so that it moves as the pattern allows;
- each cable is a spatial tendon with a dead-band spring (no force below its unstrained length,
  so it cannot push) and a damper;
- each winch is a carriage on a slide joint behind the cable's exit point. The tendon runs
  carriage -> exit point -> platform anchor, so moving the carriage by s away from the exit point
  shortens the unstrained length by s, exactly as a drum turned by theta = s / r does
  (l0 = l0_ref - r theta). The carriage's mass is the winch inertia seen at the cable, J / r^2;
  its motor force is G tau / r and its viscous damping b / r^2;
- over a swivelling pulley (``robot.has_pulleys``) the pulley is a body on a world-fixed hinge
  about its swivel axis e_i through the exit point A_i, carrying a wrapping cylinder of radius
  r_p,i centred at A_i + r_p,i n_i with the pulley plane's normal as its axis, and a side site
  that makes the tendon wrap the side the core's route takes. The tendon runs from a site on the
  axis before A_i (the carriage, behind A_i on the axis, or with locked winches `pulley_lead`
  before it) over the cylinder to the anchor: MuJoCo's wrapping is the core's route (the tangent
  from the axis touches the circle at A_i, the arc, the free segment to B_i), so its length is
  the core's l_i = r_p beta_i + |T_i B_i| to rounding (7e-16 m on rowc_pulleys) whenever the
  hinge holds the anchor in the pulley plane, and the spring lengths use that wrapped length.
  MuJoCo's cylinder has no groove (the cable may slide along it), so a cable pushes its pulley
  out of the anchor's plane instead of holding it there: each hinge is a stiff torsional spring
  whose angle the loop sets once per control tick to the core's swivel angle at the platform's
  pose (``PULLEY_SPRING``); the exported model alone holds its pulleys at the reference pose's
  angles (set ``model.qpos_spring`` through `swivel_springs` to move them).

Where it differs from the built-in plant (``docs/simulation.md``): MuJoCo's tendon stiffness and
damping are constants of the model, so the core's cable law (k_i = E S / (l0_i + l_extra,i) and
c_i = 2 zeta sqrt(k_i m), ``cpp/include/cdpr/sim/cable_law.hpp``) is applied once per control
tick; the motor's speed limit is applied once per tick; Coulomb
friction is MuJoCo's dry friction (``frictionloss``) instead of the tanh law; the cable damper:
the built-in plant's tension is max(0, k e + c de/dt), while MuJoCo 3.14 and later treat a
dead-band tendon as a cable and saturate its damper smoothly, k e + c de/dt x / sqrt(1 + x^2)
with x = k e / (c |de/dt|) (never negative; the same to within c |de/dt| / (2 x^2)), and older
MuJoCo applies c de/dt on both sides (a cable whose k e + c de/dt is negative pushes; the logged
tensions are clamped either way); MuJoCo's "Euler" integrator, used for
``integrator="semi_implicit_euler"``, is MuJoCo's own semi-implicit scheme, not the built-in one;
and the pulleys swivel with their springs' lag (the angle set per tick, a mode at
``PULLEY_FREQUENCY``) where the core's massless pulleys keep the anchor in their plane at every
instant: at rest the two agree (tests/test_mujoco_pulleys.py: settled poses to 2e-15 m with
locked winches, 3e-13 m in closed loop), in motion the lag parts them more than point exits do
(1e-5 m under a 30 N step push on rowc_pulleys, against 3e-8 m; docs/simulation.md).
"""

from __future__ import annotations

import glob
import os
import re
from typing import Any

import numpy as np

from cdpr import _core
from cdpr.model.pose import rotation_matrix
from cdpr.model.robot import Robot

__all__ = ["mjcf", "carriage_offset", "pulley_lead", "tendon_lead", "swivel_springs", "set_cable_stiffness",
           "step_spectral_radius", "check_time_step"]

# The pulleys' hinges (mjcf, _pulley_bodies). MuJoCo wraps a tendon over a cylinder as over a
# smooth one, free to slide along its axis: turned out of the anchor's plane, the pulley lets the
# cable take a helix that is shorter (d^2 l / d gamma^2 = h^2 / L - h sin beta < 0 for rowc_pulleys,
# -0.015 to -0.023 m/rad at home), so the cable pushes its pulley away from the plane instead of
# holding it there as a real pulley's groove does. The hinge is therefore a torsional spring towards
# the pulley's swivel angle at the platform's pose (the C++ loop sets its angle each control tick,
# as it refreshes the tendons' stiffness), of stiffness PULLEY_SPRING t_max,i h_i (h_i the anchor's
# distance from the axis at the reference pose: t |d^2 l / d gamma^2| <= t h), its mode at
# PULLEY_FREQUENCY with critical damping (the body's inertia sized for that; its mass sits on the
# axis, where gravity turns it not).
PULLEY_SPRING = 2.0
PULLEY_FREQUENCY = 1000.0  # rad/s: settled within a few ms, and omega dt = 0.25 at dt = 2.5e-4 s
PULLEY_MASS = 0.025  # kg


def carriage_offset(robot: Robot) -> float:
    """Distance (m) from a winch's carriage to its exit point at s = 0: more than any cable can
    pay out (twice the frame's diameter plus 1 m), so that a carriage never reaches its exit
    point."""
    a = robot.exit_points
    return float(2.0 * np.max(np.linalg.norm(a[:, None, :] - a[None, :, :], axis=2)) + 1.0)


def _mujoco() -> Any:
    try:
        import mujoco
    except ImportError as error:  # an optional dependency
        raise ImportError("plant='mujoco' needs the mujoco package: pip install mujoco") from error
    return mujoco


def _vec(v: Any) -> str:
    return " ".join(f"{x:.17g}" for x in np.ravel(v))


def mjcf(robot: Robot, pose: np.ndarray, l0_ref: np.ndarray, *, dt: float, winch: Any | None,
         integrator: str = "RK4", stiffness: np.ndarray | None = None, damping: np.ndarray | None = None) -> str:
    """The robot as an MJCF model.

    Parameters
    ----------
    robot : Robot
        Any motion pattern.
    pose : array_like (n,)
        The platform's pose in the model (its reference configuration, pattern coordinates).
    l0_ref : array_like (m,)
        Unstrained cable lengths with every carriage at s = 0.
    dt : float
        MuJoCo's time step.
    winch : cdpr.WinchParameters or None
        The winches (``robot.winch``), or None to lock them: the tendons then run from the exit
        points, with no carriage.
    integrator : str
        MuJoCo's integrator ("RK4" or "Euler").
    stiffness, damping : array_like (m,), optional
        Each tendon's stiffness (N/m) and damping (N s/m); 1 and 0 by default, for a caller that
        sets them after loading (`set_cable_stiffness`, once per control tick).

    Returns
    -------
    str
        The MJCF text: one actuator per cable (the carriage's motor, or with locked winches a
        motor along the tendon that adds tension). Over pulleys, one body ``pulley{i}`` per
        cable with a pulley, after the platform, on the hinge ``swivel{i}`` (its qpos the swivel
        angle gamma_i of ``robot.pulley_angles``, starting at ``pose``'s) with the wrapping
        cylinder ``pulley{i}`` and the side site ``side{i}``; each tendon's spring length is
        l0_ref_i plus its length before A_i (`tendon_lead`). A robot without pulleys gets the
        model it always had, byte for byte.

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> from cdpr.sim.mujoco_plant import mjcf
    >>> robot = cdpr.load_robot("rowc")
    >>> xml = mjcf(robot, robot.home_pose, robot.cable_lengths(robot.home_pose), dt=2.5e-4, winch=None)
    >>> xml.count("<spatial ")
    8
    """
    pose = np.asarray(pose, float)
    l0_ref = np.asarray(l0_ref, float)
    u = robot.unit_vectors(pose)  # (m, 3), from B_i towards A_i
    position, R = _position_and_rotation(robot, pose)
    q = _core.quaternion_from_rotation(R)
    m = robot.n_cables
    k = np.ones(m) if stiffness is None else np.asarray(stiffness, float)
    c = np.zeros(m) if damping is None else np.asarray(damping, float)
    offset = carriage_offset(robot) if winch is not None else 0.0
    over = robot.pulley_radius > 0  # the cables that run over a pulley
    lead = pulley_lead(robot)
    parts = [f'<mujoco model="{robot.name}">',
             f'<option timestep="{dt:.17g}" integrator="{integrator}" gravity="{_vec(robot.gravity)}"/>',
             "<worldbody>"]
    for i in range(m):
        a = robot.exit_points[i]
        if over[i]:  # on the swivel axis, before A_i: MuJoCo wraps from a point outside the cylinder
            parts.append(f'<site name="exit{i}" pos="{_vec(a - lead * robot.pulley_axis[i])}"/>')
        else:
            parts.append(f'<site name="exit{i}" pos="{_vec(a)}"/>')
            if winch is None and lead > 0:  # the same length before A_i as over the pulleys
                parts.append(f'<site name="lead{i}" pos="{_vec(a + lead * u[i])}"/>')
        if winch is not None:
            # Over a pulley the carriage is behind A_i on the swivel axis, the way the cable arrives;
            # a point exit's is on the line from A_i through the anchor at the reference pose.
            d = -robot.pulley_axis[i] if over[i] else -u[i]
            J = winch.drum_inertia + winch.gear_ratio**2 * winch.rotor_inertia
            r = winch.drum_radius
            parts.append(
                f'<body name="carriage{i}" pos="{_vec(a + offset * d)}" gravcomp="1">'
                f'<joint name="winch{i}" type="slide" axis="{_vec(d)}" damping="{winch.viscous_friction / r**2:.17g}" '
                f'frictionloss="{winch.coulomb_friction / r:.17g}"/>'
                f'<inertial pos="0 0 0" mass="{J / r**2:.17g}" diaginertia="1e-6 1e-6 1e-6"/>'
                f'<site name="carriage_site{i}" pos="0 0 0"/></body>')
    parts.append(f'<body name="platform" pos="{_vec(position)}" quat="{_vec(q)}">{_platform_joints(robot, R)}'
                 f'<inertial pos="{_vec(robot.com)}" mass="{robot.mass:.17g}" {_inertia(robot)}/>')
    for i in range(m):
        parts.append(f'<site name="anchor{i}" pos="{_vec(robot.anchor_points[i])}"/>')
    parts.append("</body>")
    if robot.has_pulleys:
        parts.append(_pulley_bodies(robot, pose, position + robot.anchor_points @ R.T))
    parts.append("</worldbody><tendon>")
    pre = offset if winch is not None else lead  # the tendon's length before A_i
    for i in range(m):
        start = (f'<site site="carriage_site{i}"/>' if winch is not None else
                 f'<site site="lead{i}"/>' if lead > 0 and not over[i] else "")
        wrap = f'<geom geom="pulley{i}" sidesite="side{i}"/>' if over[i] else ""
        parts.append(f'<spatial name="cable{i}" springlength="0 {l0_ref[i] + pre:.17g}" stiffness="{k[i]:.17g}" '
                     f'damping="{c[i]:.17g}">{start}<site site="exit{i}"/>{wrap}<site site="anchor{i}"/></spatial>')
    parts.append("</tendon><actuator>")
    for i in range(m):  # a tendon motor's positive force lengthens the tendon: gear -1 pulls
        parts.append(f'<motor name="winch{i}" joint="winch{i}" gear="1"/>' if winch is not None else
                     f'<motor name="cable{i}" tendon="cable{i}" gear="-1"/>')
    parts.append("</actuator>")
    parts.append("</mujoco>")
    return "".join(parts)


def pulley_lead(robot: Robot) -> float:
    """The length (m) of each tendon before its exit point A_i when the winches are locked: 0
    without pulleys (the tendon starts at A_i); with them the largest pulley radius, the distance
    along the swivel axis from the tendon's first site to A_i (MuJoCo wraps a tendon over a
    cylinder only from a point outside it, and A_i lies on the circle). The point exits of such a
    robot start as far behind A_i, on the line from the anchor at the reference pose."""
    return float(np.max(robot.pulley_radius)) if robot.has_pulleys else 0.0


def tendon_lead(robot: Robot, winch: Any | None) -> float:
    """Each tendon's length (m) before its exit point A_i at s = 0 in the model `mjcf` writes:
    the carriage's offset with free winches, else `pulley_lead`; its spring length is l0_ref_i
    plus this."""
    return carriage_offset(robot) if winch is not None else pulley_lead(robot)


def _pulley_bodies(robot: Robot, pose: np.ndarray, anchors: np.ndarray) -> str:
    """One body per pulley (its cable's radius > 0) on a world-fixed hinge about the swivel axis
    e_i through A_i, at the reference pose's swivel angle gamma_i (the hinge's ref, so that its
    qpos is gamma_i as ``robot.pulley_angles`` gives it; its spring angle too): the pulley plane
    holds the axis and the anchor B_i (``anchors``, in F_b). The body carries the wrapping
    cylinder of radius r_p,i centred at C_i = A_i + r_p,i n_i, its axis the plane's normal
    q_i = e_i x n_i, and the side site outside it at the middle of the wrapped arc (beta_i at the
    reference pose), which makes MuJoCo wrap the side the core's route takes (the arc from A_i
    towards +e_i). The hinge's spring, damping and the body's inertia: PULLEY_SPRING."""
    swivel, wrap = robot.pulley_angles(pose)
    parts = []
    for i in np.flatnonzero(robot.pulley_radius > 0):
        a, e, rp = robot.exit_points[i], robot.pulley_axis[i], robot.pulley_radius[i]
        radial = (anchors[i] - a) - np.dot(anchors[i] - a, e) * e
        h = np.linalg.norm(radial)
        n = radial / h
        centre = rp * n  # in the body's frame: A_i at its origin, the base frame's axes at the reference pose
        side = centre + 2.0 * rp * (np.sin(wrap[i] / 2) * e - np.cos(wrap[i] / 2) * n)
        spring = PULLEY_SPRING * robot.t_max[i] * h
        inertia = spring / PULLEY_FREQUENCY**2
        gamma = np.degrees(swivel[i])  # MJCF's angles are in degrees
        parts.append(
            f'<body name="pulley{i}" pos="{_vec(a)}">'
            f'<joint name="swivel{i}" type="hinge" axis="{_vec(e)}" ref="{gamma:.17g}" springref="{gamma:.17g}" '
            f'stiffness="{spring:.17g}" damping="{2.0 * spring / PULLEY_FREQUENCY:.17g}"/>'
            f'<inertial pos="0 0 0" mass="{PULLEY_MASS:.17g}" diaginertia="{_vec([inertia] * 3)}"/>'
            f'<geom name="pulley{i}" type="cylinder" size="{rp:.17g} {rp / 4:.17g}" pos="{_vec(centre)}" '
            f'zaxis="{_vec(np.cross(e, n))}" mass="0" contype="0" conaffinity="0"/>'
            f'<site name="side{i}" pos="{_vec(side)}"/></body>')
    return "".join(parts)


def swivel_springs(model: Any, robot: Robot) -> np.ndarray:
    """The pulleys' hinge spring angles in ``model`` (a view of ``model.qpos_spring``, one per
    cable over a pulley in cable order; empty without pulleys): set them to the swivel angles of
    the platform's pose (``robot.pulley_angles``) to hold the pulleys in the anchors' planes."""
    pulleys = int(np.count_nonzero(robot.pulley_radius > 0))
    start = model.nq - pulleys  # the hinges come last in qpos
    return model.qpos_spring[start:model.nq]


def _position_and_rotation(robot: Robot, pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """P and R of a pose in the pattern's coordinates."""
    screw = np.zeros(6)
    screw[list(robot.pattern.rows)] = pose
    return screw[:3], rotation_matrix(screw)


def _platform_joints(robot: Robot, R: np.ndarray) -> str:
    """The platform's joints: a free joint for 3R3T, else one per coordinate of the pattern, in
    its order (slides along the base frame's axes, a hinge about y), whose velocities are then the
    pattern's twist. (A joint's axis is written in the body's frame, turned by R at the pose.)"""
    if robot.pattern.dof == 6:
        return "<freejoint/>"
    parts = []
    for k in robot.pattern.rows:
        axis = R.T @ np.eye(3)[k % 3]
        kind = "slide" if k < 3 else "hinge"
        parts.append(f'<joint name="platform_{"xyz"[k % 3]}{"" if k < 3 else "_turn"}" type="{kind}" '
                     f'axis="{_vec(axis)}" limited="false"/>')
    return "".join(parts)


def _inertia(robot: Robot) -> str:
    """The platform's inertia attribute. For a pattern that does not turn it about every axis, the
    moments it does not use are written equal to one it does (MuJoCo wants a rigid body's, and
    they move nothing); a point mass gets a sphere of 1 cm radius."""
    I = robot.inertia
    if robot.pattern.dof == 6:
        return (f'fullinertia="{I[0, 0]:.17g} {I[1, 1]:.17g} {I[2, 2]:.17g} {I[0, 1]:.17g} {I[0, 2]:.17g} '
                f'{I[1, 2]:.17g}"')
    moment = I[1, 1] if not robot.pattern.point_mass else 0.4 * robot.mass * 0.01**2
    return f'diaginertia="{moment:.17g} {moment:.17g} {moment:.17g}"'


def set_cable_stiffness(model: Any, data: Any, robot: Robot, l0_ref: np.ndarray, winch: Any | None,
                        damping_ratio: float) -> np.ndarray:
    """Sets each tendon's k_i and c_i (the core's cable law, ``cpp/include/cdpr/sim/cable_law.hpp``)
    at the current carriage positions (l0_i = l0_ref_i - s_i) and returns l0."""
    s = data.qpos[:robot.n_cables] if winch is not None else np.zeros(robot.n_cables)
    l0 = l0_ref - s
    k = _core.cable_stiffness(robot.core, l0)
    model.tendon_stiffness[:] = k
    model.tendon_damping[:] = _core.cable_damping(robot.core, damping_ratio, k)
    return l0


def step_spectral_radius(model: Any, data: Any) -> float:
    """The spectral radius of MuJoCo's step map at ``data``'s state: the Jacobian of one
    ``mj_step`` with respect to the state (positions in the tangent space, velocities), by central
    differences. The state is restored."""
    mujoco = _mujoco()
    nv = model.nv
    qpos, qvel, act, time = data.qpos.copy(), data.qvel.copy(), data.act.copy(), data.time

    def step_from(delta: np.ndarray) -> np.ndarray:
        data.qpos[:] = qpos
        mujoco.mj_integratePos(model, data.qpos, delta[:nv], 1.0)
        data.qvel[:] = qvel + delta[nv:]
        data.act[:] = act
        mujoco.mj_step(model, data)
        out = np.empty(2 * nv)
        mujoco.mj_differentiatePos(model, out[:nv], 1.0, qpos, data.qpos)
        out[nv:] = data.qvel
        return out

    jacobian = np.empty((2 * nv, 2 * nv))
    h = 1e-6  # m, rad, m/s, rad/s: central differences err by ~1e-12, far below the 1e-6 margin
    for j in range(2 * nv):
        e = np.zeros(2 * nv)
        e[j] = h
        jacobian[:, j] = (step_from(e) - step_from(-e)) / (2 * h)
    data.qpos[:], data.qvel[:], data.act[:], data.time = qpos, qvel, act, time
    mujoco.mj_forward(model, data)
    return float(np.abs(np.linalg.eigvals(jacobian)).max()) if np.isfinite(jacobian).all() else float("inf")


def _step_is_stable(model: Any, data: Any, growth: float) -> bool:
    """No mode of the step grows faster than the model's own fastest mode (growth, 1/s): the
    built-in plant's rule (cpp/include/cdpr/sim/step_stability.hpp)."""
    return step_spectral_radius(model, data) <= np.exp(model.opt.timestep * growth) + 1e-6


def check_time_step(model: Any, data: Any, hint: str = "") -> None:
    """Raises ValueError when MuJoCo's time step is unstable at ``data``'s state, with the
    largest stable one (bisection to 1 %) and ``hint`` after it. The model's own growth rate (free winches holding a
    constant force can be unstable by themselves) is read off a step 1e-4 as long."""
    dt = float(model.opt.timestep)
    try:
        model.opt.timestep = 1e-4 * dt
        growth = max(0.0, float(np.log(step_spectral_radius(model, data))) / model.opt.timestep)
        model.opt.timestep = dt
        if _step_is_stable(model, data, growth):
            return
        lo, hi = dt * 1e-6, dt
        while hi > 1.01 * lo:
            model.opt.timestep = float(np.sqrt(lo * hi))
            if _step_is_stable(model, data, growth):
                lo = model.opt.timestep
            else:
                hi = model.opt.timestep
    finally:
        model.opt.timestep = dt
    raise ValueError(f"dt = {dt:g} s is unstable in MuJoCo for this robot's stiffest mode (stiff cables on a light "
                     f"platform, or their damping on a small inertia): the largest stable step is {lo:.3g} s with "
                     f"this integrator{hint}")


def library(mujoco: Any) -> str:
    """The path of the MuJoCo library the mujoco package loaded (its C API runs the loop): the one
    mapped into this process (Linux), else the one in the package's folders."""
    try:
        with open("/proc/self/maps") as maps:
            loaded = sorted({line.split(None, 5)[5].strip() for line in maps
                             if re.search(r"/libmujoco\.so[.0-9]*$", line.strip())})
    except OSError:  # not Linux
        loaded = []
    if loaded:
        return loaded[0]
    folders = list(getattr(mujoco, "__path__", [os.path.dirname(mujoco.__file__)]))
    names = sorted(name for folder in folders for name in glob.glob(os.path.join(folder, "libmujoco*"))
                   if re.search(r"libmujoco(\.[0-9.]+)?\.(so|dylib)", name))
    if not names:
        raise ImportError(f"plant='mujoco': no MuJoCo library (libmujoco) loaded or in {folders}")
    return names[0]


def _model_and_data(robot: Robot, pose: np.ndarray, settings: Any, external: Any) -> tuple[Any, Any, Any]:
    """`run`'s MuJoCo model and data at the built-in simulator's start (at rest at ``pose``,
    holding the TDA's tensions for the wrench at t = 0), and that start; the time step checked."""
    mujoco = _mujoco()
    locked = settings.plant.winches_locked
    start = _core.rest_start(robot.core, settings, external, pose)
    if start.status != "ok":
        raise ValueError(f"simulation: {start.message}")
    model = mujoco.MjModel.from_xml_string(mjcf(robot, pose, start.l0_ref, dt=settings.dt,
                                                winch=None if locked else robot.winch,
                                                integrator="RK4" if settings.integrator == "rk4" else "Euler"))
    data = mujoco.MjData(model)
    set_cable_stiffness(model, data, robot, start.l0_ref, None if locked else robot.winch, settings.plant.damping_ratio)
    mujoco.mj_forward(model, data)
    check_time_step(model, data)
    return model, data, start


def run(robot: Robot, X: np.ndarray, twist: np.ndarray, twist_rate: np.ndarray, settings: Any, external: Any) -> Any:
    """The closed loop with MuJoCo as the plant (called by ``cdpr.simulate(plant="mujoco")``, which
    checks the arguments): the model built here, the loop in C++ (``cdpr::run_mujoco_loop``,
    cpp/include/cdpr/sim/mujoco_loop.hpp) calling MuJoCo's mj_step and mj_forward on it.

    Parameters
    ----------
    robot : Robot
    X, twist, twist_rate : ndarray, shape (ticks, n)
        The desired poses, twists and twist rates at the ticks (C-ordered).
    settings : cdpr._core.SimulationSettings
        The core's settings (:func:`cdpr.sim.settings.core_settings`).
    external : cdpr._core.ExternalWrench

    Returns
    -------
    cdpr._core.SimulationLog
        As the built-in loop's (``_core.simulate``).
    """
    mujoco = _mujoco()
    locked = settings.plant.winches_locked
    model, data, start = _model_and_data(robot, X[0], settings, external)
    platform = model.body("platform").id
    return _core.simulate_mujoco(
        robot.core, X, twist, twist_rate, settings, external, library(mujoco), mujoco.mj_version(), model._address,
        data._address, data.qpos, data.qvel, data.xpos[platform], data.xmat[platform], data.ten_length,
        data.ten_velocity, model.tendon_stiffness, model.tendon_damping, data.xfrc_applied[platform],
        data.ctrl if not locked else np.zeros(0), start.l0_ref, start.tensions, bool(locked),
        tendon_lead(robot, None if locked else robot.winch), swivel_springs(model, robot))
