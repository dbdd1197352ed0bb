"""The cdpr plant rebuilt in MuJoCo, as an independent oracle for the built-in one.

Each cable is a MuJoCo spatial tendon: a spring with a dead band (no force below its unstrained
length, so it cannot push) and a damper. A winch is a carriage on a slide joint behind the
cable's exit point: the tendon runs carriage -> exit point -> platform anchor, so moving the
carriage by s away from the exit point shortens the unstrained length by s, exactly as a drum
turned by theta = s / r does (l0 = l0_ref - r theta). The carriage's mass is the winch inertia
seen at the cable, J / r^2, and its motor force is G tau / r. MuJoCo's spring stiffness is a
constant of the model, so `set_cable_stiffness` sets k_i = E S / (l0_i + l_extra,i) and the damping
2 zeta sqrt(k_i m) from the carriage positions; the caller refreshes them once per control tick.
"""

import numpy as np

import cdpr

CARRIAGE_OFFSET = 0.5  # m, carriage to exit point at s = 0


def _vec(v) -> str:
    return " ".join(f"{x:.17g}" for x in np.ravel(v))


def mjcf(robot: cdpr.Robot, pose: np.ndarray, l0_ref: np.ndarray, *, dt: float, winch: cdpr.WinchParameters | None) -> str:
    """MJCF of `robot` with the platform at `pose` (3R3T coordinates) and unstrained lengths
    l0_ref; winch None locks the winches (no carriages). Stiffness and damping are set after
    loading (set_cable_stiffness)."""
    u = robot.unit_vectors(pose)  # (m, 3), from B_i towards A_i
    q = _quaternion(cdpr.rotation_matrix(pose))
    I = robot.inertia
    parts = [f'<mujoco model="{robot.name}">',
             f'<option timestep="{dt:.17g}" integrator="RK4" gravity="{_vec(robot.gravity)}"/>',
             "<worldbody>"]
    m = robot.n_cables
    for i in range(m):
        a = robot.exit_points[i]
        parts.append(f'<site name="exit{i}" pos="{_vec(a)}"/>')
        if winch is not None:
            d = -u[i]  # from the exit point away from the platform
            J = winch.drum_inertia + winch.gear_ratio**2 * winch.rotor_inertia
            r = winch.drum_radius
            parts.append(
                f'<body name="carriage{i}" pos="{_vec(a + CARRIAGE_OFFSET * d)}" gravcomp="1">'
                f'<joint name="winch{i}" type="slide" axis="{_vec(d)}" damping="{winch.viscous_friction / r**2:.17g}"/>'
                f'<inertial pos="0 0 0" mass="{J / r**2:.17g}" diaginertia="1e-6 1e-6 1e-6"/>'
                f'<site name="carriage_site{i}" pos="0 0 0"/></body>')
    parts.append(f'<body name="platform" pos="{_vec(pose[:3])}" quat="{_vec(q)}"><freejoint/>'
                 f'<inertial pos="{_vec(robot.com)}" mass="{robot.mass:.17g}" '
                 f'fullinertia="{I[0, 0]:.17g} {I[1, 1]:.17g} {I[2, 2]:.17g} {I[0, 1]:.17g} {I[0, 2]:.17g} {I[1, 2]:.17g}"/>')
    for i in range(m):
        parts.append(f'<site name="anchor{i}" pos="{_vec(robot.anchor_points[i])}"/>')
    parts.append("</body></worldbody><tendon>")
    for i in range(m):
        offset = CARRIAGE_OFFSET if winch is not None else 0.0
        start = f'<site site="carriage_site{i}"/>' if winch is not None else ""
        parts.append(f'<spatial name="cable{i}" springlength="0 {l0_ref[i] + offset:.17g}" stiffness="1" damping="0">'
                     f'{start}<site site="exit{i}"/><site site="anchor{i}"/></spatial>')
    parts.append("</tendon>")
    if winch is not None:
        parts.append("<actuator>")
        for i in range(m):
            parts.append(f'<motor joint="winch{i}" gear="1"/>')
        parts.append("</actuator>")
    parts.append("</mujoco>")
    return "".join(parts)


def _quaternion(R: np.ndarray) -> np.ndarray:
    """(w, x, y, z) of a rotation matrix (w >= 0)."""
    w = np.sqrt(max(0.0, 1.0 + np.trace(R))) / 2.0
    if w > 1e-6:
        q = np.array([w, (R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w), (R[1, 0] - R[0, 1]) / (4 * w)])
    else:  # a half turn: the largest diagonal element picks the axis
        k = int(np.argmax(np.diag(R)))
        axis = np.zeros(3)
        axis[k] = np.sqrt(max(0.0, (1 + 2 * R[k, k] - np.trace(R)))) / 2
        for j in range(3):
            if j != k:
                axis[j] = (R[j, k] + R[k, j]) / (4 * axis[k])
        q = np.r_[0.0, axis]
    return q / np.linalg.norm(q)


def set_cable_stiffness(model, data, robot: cdpr.Robot, l0_ref: np.ndarray, winch, damping_ratio: float) -> np.ndarray:
    """k_i = E S / (l0_i + l_extra,i) and c_i = 2 zeta sqrt(k_i m) at the current carriage
    positions (l0_i = l0_ref_i - s_i); returns l0."""
    s = data.qpos[:robot.n_cables] if winch is not None else np.zeros(robot.n_cables)
    l0 = l0_ref - s
    k = robot.ES / (l0 + robot.l_extra)
    model.tendon_stiffness[:] = k
    model.tendon_damping[:] = 2.0 * damping_ratio * np.sqrt(k * robot.mass)
    return l0
