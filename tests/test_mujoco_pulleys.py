"""The MuJoCo model over swivelling pulleys (issue 26) against the core's geometry and the
built-in plant: each pulley a body on a hinge about its swivel axis carrying a wrapping cylinder
(cdpr.sim.mujoco_plant), on rowc_pulleys (20 mm pulleys, axes +z). MuJoCo's lengths and the
directions the cables pull must be the core's route (T_i, l_i = r_p beta_i + |T_i B_i|), the
platform must settle where the built-in plant settles, and the hinges must follow the anchors."""

from pathlib import Path

import numpy as np
import pytest

import cdpr
from cdpr import _core
from cdpr.model.pose import rotation_matrix
from cdpr.mujoco import to_mjcf
from cdpr.sim import mujoco_plant, trajectory
from cdpr.sim.mujoco_plant import carriage_offset, mjcf, pulley_lead, swivel_springs

mujoco = pytest.importorskip("mujoco")  # a test dependency (pip install .[test]): never skipped in CI

DATA = Path(__file__).parent / "data" / "mjcf"
DT = 2.5e-4


@pytest.fixture(scope="module")
def robot():
    return cdpr.load_robot("rowc_pulleys")


def _angle(a):
    """Angles wrapped to (-pi, pi]: MuJoCo's hinge angle runs on past half a turn, the core's not."""
    return np.angle(np.exp(1j * np.asarray(a)))


def _tendon_jacobian(model, data):
    """d ten_length / d qvel, dense (ntendon, nv)."""
    J = np.zeros((model.ntendon, model.nv))
    if data.ten_J.size == J.size:
        return data.ten_J.reshape(J.shape).copy()
    structure = data if hasattr(data, "ten_J_rownnz") else model  # in mjData before MuJoCo 4, then in mjModel
    mujoco.mju_sparse2dense(J, data.ten_J, structure.ten_J_rownnz, structure.ten_J_rowadr, structure.ten_J_colind)
    return J


def _set_pose(model, data, robot, X, swivel):
    """The platform (a free joint, locked winches: qpos [p, quat, hinges]) at X, the hinges at
    ``swivel``; mj_forward."""
    data.qpos[:3] = X[:3]
    data.qpos[3:7] = _core.quaternion_from_rotation(rotation_matrix(X))
    data.qpos[7:] = swivel
    mujoco.mj_forward(model, data)


@pytest.mark.parametrize(("name", "winches"), [("rowc", False), ("rowc", True), ("planar5", False)])
def test_robots_without_pulleys_get_the_mjcf_they_had(name, winches):
    # Byte for byte the text of the model before pulleys (tests/data/README.md): no site, body or
    # tendon element moved, no number written differently.
    expected = (DATA / f"{name}{'_winches' if winches else ''}.xml").read_text()
    assert to_mjcf(cdpr.load_robot(name), winches=winches, damping_ratio=0.5) == expected


@pytest.mark.parametrize("winches", [False, True], ids=["locked winches", "free winches"])
def test_the_pulley_model_loads_and_holds_its_pose(robot, winches):
    x0 = robot.home_pose
    mujoco.MjModel.from_xml_string(to_mjcf(robot, winches=winches))  # the defaults load
    model = mujoco.MjModel.from_xml_string(to_mjcf(robot, winches=winches, damping_ratio=1.0))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    m = robot.n_cables
    assert model.ntendon == m and model.nu == m
    assert model.njnt == 1 + m + (m if winches else 0)  # the platform, a hinge per pulley, the carriages
    hinges = data.qpos[-m:]
    # The hinges start at the core's swivel angles, each plane holding its anchor.
    np.testing.assert_allclose(hinges, robot.pulley_angles(x0)[0], rtol=0, atol=1e-14)
    np.testing.assert_array_equal(swivel_springs(model, robot), hinges)
    # The tendons carry the barycenter's tensions: the wrapped length is in the spring length.
    t = cdpr.solve(robot, x0, np.zeros(6), "barycenter").tensions
    force = model.tendon_stiffness * (data.ten_length - model.tendon_lengthspring[:, 1])
    np.testing.assert_allclose(force, t, rtol=1e-9, atol=1e-9 * robot.t_max.max())
    nq_w = m if winches else 0
    if winches:
        data.ctrl[:] = t  # the motors hold the carriages against the tensions
    start = data.qpos[:nq_w + 7].copy()
    mujoco.mj_step(model, data, nstep=2000)
    assert np.abs(data.qpos[:nq_w + 7] - start).max() < 1e-8  # the platform and the carriages stay
    assert np.abs(data.qpos[-m:] - hinges).max() < 1e-10  # and so do the pulleys


def test_mujoco_tendon_lengths_and_pulls_are_the_cores_route(robot):
    # At poses around home (up to 0.3 m and 0.3 rad off), the hinges at the core's swivel angles:
    # MuJoCo's wrapping is exact geometry (the tangent from the site on the axis touches the circle
    # at A_i, then the arc, then the tangent to B_i), so its lengths are the core's to rounding
    # (seen: 7e-16 m), and the tendon Jacobian's platform columns are -W's (the pull along
    # T_i - B_i; the moment's row in the body frame, MuJoCo's free joint's angular velocity).
    x0 = robot.home_pose
    model = mujoco.MjModel.from_xml_string(mjcf(robot, x0, robot.cable_lengths(x0), dt=DT, winch=None))
    data = mujoco.MjData(model)
    point = robot.replace(pulley_radius=0.0)  # the same robot with point exits
    rng = np.random.default_rng(26)
    poses = x0 + rng.uniform(-1.0, 1.0, (12, 6)) * [0.3, 0.08, 0.2, 0.3, 0.3, 0.3]
    worst_length = worst_pull = 0.0
    for X in poses:
        swivel, wrap = robot.pulley_angles(X)
        _set_pose(model, data, robot, X, swivel)
        lengths = data.ten_length - pulley_lead(robot)
        worst_length = max(worst_length, np.abs(lengths - robot.cable_lengths(X)).max())
        # The test can fail: the point exits' lengths are mm away.
        assert np.abs(point.cable_lengths(X) - robot.cable_lengths(X)).min() > 1e-4
        J = _tendon_jacobian(model, data)
        W = robot.wrench_matrix(X)
        R = rotation_matrix(X)
        pulls = -np.vstack([J[:, :3].T, R @ J[:, 3:6].T])
        worst_pull = max(worst_pull, np.abs(pulls - W).max())
        # The anchor's plane is where the length is stationary in the swivel: no hinge column.
        assert np.abs(J[:, 6:]).max() < 1e-12
    print(f"MuJoCo vs the core over 12 poses: |dl| {worst_length:.1e} m, |dW| {worst_pull:.1e}")
    assert worst_length < 1e-12 and worst_pull < 1e-12


def test_free_winches_measure_the_same_lengths_from_the_carriages(robot):
    # The carriages behind A_i on the swivel axes: at s = 0 each tendon is the carriage's offset
    # longer than the core's cable.
    x0 = robot.home_pose
    X = x0 + np.array([0.2, -0.05, 0.1, 0.1, -0.1, 0.2])
    model = mujoco.MjModel.from_xml_string(mjcf(robot, x0, robot.cable_lengths(x0), dt=DT, winch=robot.winch))
    data = mujoco.MjData(model)
    m = robot.n_cables
    data.qpos[m:m + 3] = X[:3]
    data.qpos[m + 3:m + 7] = _core.quaternion_from_rotation(rotation_matrix(X))
    data.qpos[-m:] = robot.pulley_angles(X)[0]
    mujoco.mj_forward(model, data)
    np.testing.assert_allclose(data.ten_length - carriage_offset(robot), robot.cable_lengths(X), rtol=0, atol=1e-12)
    data.qpos[:m] = 0.01  # each carriage 1 cm further back: 1 cm more tendon
    mujoco.mj_forward(model, data)
    np.testing.assert_allclose(data.ten_length - carriage_offset(robot), robot.cable_lengths(X) + 0.01, rtol=0,
                               atol=1e-12)


@pytest.mark.parametrize("winches", [False, True], ids=["locked winches", "free winches"])
def test_a_robot_with_some_point_exits(robot, winches):
    # Pulleys of 10 to 30 mm on cables 0, 2, 4, 6 and point exits on the others: a point exit's
    # tendon starts as far before A_i as the pulleys' (pulley_lead) with locked winches, so that
    # every tendon has the same length before A_i; the lengths are the core's, and the closed loop
    # along a line, pushed along y by a force growing to 30 N, matches the built-in plant's to
    # test_mujoco_oracle's tolerance (per-tick stiffness refresh, the damper's smooth saturation
    # and here the hinges' lag; seen: 5e-7 m locked, 1.6e-6 m free; a step push, which swings
    # the pulleys faster, gives 7e-6 m: docs/simulation.md).
    mixed = robot.replace(pulley_radius=[0.02, 0.0, 0.03, 0.0, 0.02, 0.0, 0.01, 0.0])
    x0 = mixed.home_pose
    X = x0 + np.array([0.2, -0.05, 0.1, 0.1, -0.1, 0.2])
    winch = mixed.winch if winches else None
    model = mujoco.MjModel.from_xml_string(mjcf(mixed, x0, mixed.cable_lengths(x0), dt=DT, winch=winch))
    data = mujoco.MjData(model)
    nq_w = mixed.n_cables if winches else 0
    data.qpos[nq_w:nq_w + 3] = X[:3]
    data.qpos[nq_w + 3:nq_w + 7] = _core.quaternion_from_rotation(rotation_matrix(X))
    data.qpos[nq_w + 7:] = mixed.pulley_angles(X)[0][mixed.pulley_radius > 0]
    assert model.nq == nq_w + 7 + 4
    mujoco.mj_forward(model, data)
    lead = carriage_offset(mixed) if winches else pulley_lead(mixed)
    np.testing.assert_allclose(data.ten_length - lead, mixed.cable_lengths(X), rtol=0, atol=1e-12)
    path = trajectory.line(x0, x0 + np.array([0.1, 0.0, 0.05, 0.0, 0.0, 0.05]), 0.5)
    settings = cdpr.SimulationSettings(plant=cdpr.PlantParameters(winches_locked=not winches))
    push = cdpr.ExternalWrench.function(lambda t, state: [0.0, 60.0 * t, 0.0, 0.0, 0.0, 0.0])
    a = cdpr.simulate(mixed, path, settings, wrench=push)
    b = cdpr.simulate(mixed, path, settings, wrench=push, plant="mujoco")
    assert np.abs(a.pose - a.pose[0]).max() > 2e-3  # it moved (locked winches: the push alone)
    assert np.abs(a.pose - b.pose).max() < 1e-5 and np.abs(a.tensions - b.tensions).max() < 0.1


def test_a_free_pulley_is_pushed_out_of_the_anchors_plane_in_mujoco(robot):
    # Why the hinges are springs set by the loop (mujoco_plant.PULLEY_SPRING): MuJoCo's cylinder
    # lets the cable slide along it, so turning the pulley by gamma lets the cable take a helix,
    # l(gamma) = sqrt(L2(h cos gamma)^2 + (h sin gamma)^2) with L2 the length in the plane, whose
    # curvature h^2 / L - h sin beta (L the tendon's length, dL2 / dh = sin beta) is negative here.
    x0 = robot.home_pose
    model = mujoco.MjModel.from_xml_string(mjcf(robot, x0, robot.cable_lengths(x0), dt=DT, winch=None))
    data = mujoco.MjData(model)
    swivel, wrap = robot.pulley_angles(x0)
    _set_pose(model, data, robot, x0, swivel)
    L = data.ten_length.copy()
    anchors = x0[:3] + robot.anchor_points @ rotation_matrix(x0).T
    d = anchors - robot.exit_points
    e = robot.pulley_axis
    h = np.linalg.norm(d - np.sum(d * e, axis=1)[:, None] * e, axis=1)
    step = 1e-4
    curvature = np.zeros(robot.n_cables)
    for i in range(robot.n_cables):
        for sign in (1.0, -1.0):
            turned = swivel.copy()
            turned[i] += sign * step
            _set_pose(model, data, robot, x0, turned)
            curvature[i] += data.ten_length[i] - L[i]
    curvature /= step**2
    # Central differences of lengths ~2 m: rounding ~1e-16 * 2 / 1e-8, some 2e-8 m/rad.
    np.testing.assert_allclose(curvature, h**2 / L - h * np.sin(wrap), rtol=0, atol=1e-7)
    assert curvature.max() < -0.01


def _captured_run(monkeypatch, robot, path, settings, wrench=None):
    """cdpr.simulate(plant="mujoco") and the MuJoCo data it ran on, as the run left it."""
    kept = {}
    build = mujoco_plant._model_and_data

    def capture(*args):
        kept["model"], kept["data"], start = build(*args)
        return kept["model"], kept["data"], start

    monkeypatch.setattr(mujoco_plant, "_model_and_data", capture)
    result = cdpr.simulate(robot, path, settings, wrench=wrench, plant="mujoco")
    return result, kept["model"], kept["data"]


def _hinges_and_core(robot, result, model, data):
    """The hinge angles as the run left them, the core's swivel angles at MuJoCo's platform pose
    then, and how far apart they may be: the loop set the springs at the last tick's start
    (result.pose[-1]), and a critically damped hinge follows a target moving at rate v with a lag
    of 2 v / PULLEY_FREQUENCY plus half a tick for the steps of its staircase: 2 + 0.5 ticks
    (1 ms each) at v = the swivel's change over the last tick, that change itself once more, 4
    such changes with margin; 1e-12 rad for rounding."""
    m = robot.n_cables
    X = cdpr.pose_from_rotation(data.qpos[-m - 7:-m - 4], data.xmat[model.body("platform").id].reshape(3, 3))
    core = robot.pulley_angles(X)[0]
    tick = np.abs(_angle(robot.pulley_angles(result.pose[-1])[0] - core)).max()
    return data.qpos[-m:].copy(), core, 4.0 * tick + 1e-12


def _gravity(robot):
    return np.r_[robot.mass * np.asarray(robot.gravity), np.zeros(3)]  # com at P (rowc_pulleys)


@pytest.mark.parametrize("locked", [True, False], ids=["locked winches", "free winches"])
def test_the_platform_settles_where_the_builtin_plant_settles(robot, monkeypatch, locked):
    # Held at a pose off home, pushed at t = 0.05 s by a wrench, from the same start (at rest,
    # the TDA's tensions): locked winches (the cables' springs alone, damping ratio 1) and the
    # closed loop (free winches, the default controller and damping). After 3 s the locked run
    # is at rest (the built-in pose moves by < 1e-12 m over its last 0.5 s; seen 9e-14) and the
    # closed loop's controller is still converging (< 1e-6 m; seen 7e-8), too slowly for the
    # plants' differences to show: they scale with the motion (the stiffness refreshed per tick
    # is the same function of l0, the dampers carry what the speed gives them, each hinge lags its
    # spring angle by what the pulley swivels in a few ticks) and vanish at rest, where each hinge
    # sits at its spring angle (the plane holds B_i, the cable exerts no moment on it), the core's
    # swivel angle. So the two settled poses differ by the rounding of the equilibrium (forces
    # ~1e-11 N over a stiffness >= 1e3 N/m: 1e-14 m) and what is left of the transients, the same
    # in both plants: 1e-10 m bounds both (seen: 2e-15 locked, 3e-13 in closed loop). A pulley
    # held at its starting angle instead moves the settled pose by 1.5e-5 m.
    x1 = robot.home_pose + np.array([0.3, 0.05, 0.1, 0.0, 0.0, 0.1])
    push = np.array([15.0, 25.0, -10.0, 0.5, -0.3, 1.0])
    wrench = cdpr.ExternalWrench.function(lambda t, state: push * (t >= 0.05))
    plant = cdpr.PlantParameters(winches_locked=True, damping_ratio=1.0) if locked else cdpr.PlantParameters()
    settings = cdpr.SimulationSettings(plant=plant)
    hold = trajectory.hold(x1, 3.0)
    a = cdpr.simulate(robot, hold, settings, wrench=wrench)
    b, model, data = _captured_run(monkeypatch, robot, hold, settings, wrench)
    moved = np.abs(a.pose[-1] - x1).max()
    rest = np.abs(a.pose[-1] - a.pose[-500]).max()
    dp = np.abs(a.pose[-1] - b.pose[-1]).max()
    print(f"locked={locked}: pushed {moved * 1e3:.2f} mm, last 0.5 s {rest:.1e} m, builtin vs MuJoCo {dp:.1e} m")
    assert moved > 5e-3 and (rest < 1e-12 if locked else rest < 1e-6)
    assert dp < 1e-10
    # The core's statics at MuJoCo's settled pose: with locked winches its tensions balance
    # gravity and the push (forces rounded to ~1e-11 N, the decay's remainder below that).
    if locked:
        residual = robot.wrench_matrix(b.pose[-1]) @ b.tensions[-1] + _gravity(robot) + push
        assert np.abs(residual).max() < 1e-9
    # The pulleys swivelled with their anchors, to the core's angles at MuJoCo's pose.
    hinges, core, bound = _hinges_and_core(robot, b, model, data)
    assert np.abs(_angle(hinges - core)).max() < bound
    assert np.abs(_angle(hinges - robot.pulley_angles(x1)[0])).max() > 1e-3


def test_the_hinges_follow_a_lateral_move_past_half_a_turn(robot, monkeypatch):
    # ROWC over pulleys with cable 0's exit point moved in y to 5 mm below its anchor at home: its
    # swivel angle is then 179.8 deg, and a move of the platform by -2 cm in y takes it past half
    # a turn (-178.9 deg, where the core's angle wraps). The loop sets each hinge's spring to the
    # swivel angle within half a turn of the hinge, which keeps turning the same way (to
    # 181.1 deg). After the move and a hold the hinges are at the core's angles for MuJoCo's pose,
    # to their lag behind the platform (_hinges_and_core).
    exits = robot.exit_points.copy()
    x0 = robot.home_pose
    exits[0, 1] = (x0[:3] + robot.anchor_points[0])[1] - 0.005
    bent = robot.replace(exit_points=exits)
    x2 = x0 + np.array([0.1, -0.02, 0.05, 0.0, 0.0, 0.0])
    start, end = np.degrees(bent.pulley_angles(x0)[0][0]), np.degrees(bent.pulley_angles(x2)[0][0])
    assert start > 179.0 and end < -178.0
    path = trajectory.waypoints([x0, x2, x2], [0.6, 1.0])
    res, model, data = _captured_run(monkeypatch, bent, path, cdpr.SimulationSettings())
    hinges, core, bound = _hinges_and_core(bent, res, model, data)
    print(f"hinge vs core {np.abs(_angle(hinges - core)).max():.1e} rad (allowed {bound:.1e}); "
          f"cable 0 at {np.degrees(hinges[0]):.2f} deg, the core's {np.degrees(core[0]):.2f}")
    assert np.abs(np.degrees(hinges[0]) - (end + 360.0)) < 0.5  # past 180 deg, not turned back
    assert np.abs(_angle(hinges - core)).max() < bound
    assert np.abs(_angle(hinges - bent.pulley_angles(x0)[0])).max() > 0.01  # they did swivel


def test_the_loop_refuses_swivel_springs_that_are_not_the_pulleys(robot):
    from cdpr.sim.mujoco_plant import library, tendon_lead
    from cdpr.sim.settings import core_settings

    settings = core_settings(robot, cdpr.SimulationSettings(method="barycenter",
                                                            plant=cdpr.PlantParameters(winches_locked=True)))
    external = cdpr.ExternalWrench().resolve("3R3T")
    model, data, start = mujoco_plant._model_and_data(robot, robot.home_pose, settings, external)
    X = np.tile(robot.home_pose, (3, 1))
    args = dict(robot=robot.core, pose_d=X, twist_d=np.zeros_like(X), twist_rate_d=np.zeros_like(X),
                settings=settings, external=external, library=library(mujoco), version=mujoco.mj_version(),
                model=model._address, data=data._address, qpos=data.qpos, qvel=data.qvel, xpos=data.xpos[1],
                xmat=data.xmat[1], ten_length=data.ten_length, ten_velocity=data.ten_velocity,
                tendon_stiffness=model.tendon_stiffness, tendon_damping=model.tendon_damping,
                xfrc_applied=data.xfrc_applied[1], ctrl=np.zeros(0), l0_ref=start.l0_ref,
                tensions0=start.tensions, winches_locked=True, carriage_offset=tendon_lead(robot, None),
                swivel_spring=swivel_springs(model, robot))
    assert _core.simulate_mujoco(**args).status == "ok"
    short = _core.simulate_mujoco(**{**args, "swivel_spring": swivel_springs(model, robot)[:7]})
    assert short.status == "invalid_input" and "swivel_spring one per pulley" in short.message
