"""The built-in plant against MuJoCo's physics (cdpr.mujoco_plant builds the same robot:
platform as a free body, cables as dead-band spring tendons, winches as carriages on slide
joints). Both integrate with RK4 at 0.25 ms; the same inputs must give the same motion, and the
same controller in closed loop the same run."""

import re

import numpy as np
import pytest

import cdpr
from cdpr.sim import trajectory
from cdpr.sim.mujoco_plant import mjcf, set_cable_stiffness

mujoco = pytest.importorskip("mujoco")  # a test dependency (pip install .[test]): never skipped in CI

DT = 2.5e-4
# The step wrenches below overshoot a cable past t_max for a while (the plant's own dynamics, not
# the TDA's choice): simulate reports it as an event, which these comparisons do not test.
ABOVE_T_MAX = pytest.mark.filterwarnings("ignore:.*tension above t_max:cdpr.SimulationWarning")


def _robot(com=(0.01, -0.005, 0.02)) -> cdpr.Robot:
    """ROWC with an offset centre of mass, a full inertia and extra cable lengths, so that the
    moment transport, the products of inertia and k_i = E S / (l0_i + l_extra,i) all matter."""
    base = cdpr.load_robot("rowc")
    inertia = np.diag(base.inertia)
    inertia = np.array([[inertia[0], 0.002, -0.001], [0.002, inertia[1], 0.0015], [-0.001, 0.0015, inertia[2]]])
    return cdpr.Robot.from_arrays(base.exit_points, base.anchor_points, t_min=10.0, t_max=150.0, ES=base.ES,
                                  mass=base.mass, com=com, inertia=inertia,
                                  home_pose=base.home_pose, l_extra=np.linspace(0.0, 0.7, 8), name="rowc_offset")


def _replay(robot, res, wrench_at, winch, damping_ratio, edit=None, dt=DT):
    """Runs MuJoCo from the built-in run's initial state with its motor torques (held over each
    tick, as in the built-in loop) and its external wrench, with time step ``dt``; returns poses
    and l0 at the ticks. ``edit`` changes the MJCF text first."""
    ticks = len(res.time)
    l0_ref = res.l0[0]
    xml = mjcf(robot, res.pose[0], l0_ref, dt=dt, winch=winch)
    model = mujoco.MjModel.from_xml_string(edit(xml) if edit else xml)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    platform = model.body("platform").id
    m = robot.n_cables
    nq_w = m if winch is not None else 0
    poses, l0s = np.zeros((ticks, 6)), np.zeros((ticks, m))
    for k in range(ticks):
        mujoco.mj_forward(model, data)  # xmat and tendon quantities at the state mj_step reached
        l0s[k] = set_cable_stiffness(model, data, robot, l0_ref, winch, damping_ratio)
        p = data.qpos[nq_w:nq_w + 3]
        R = data.xmat[platform].reshape(3, 3)
        poses[k] = cdpr.pose_from_rotation(p, R)
        if winch is not None:
            data.ctrl[:] = winch.gear_ratio * res.motor_torque[k] / winch.drum_radius  # G tau / r on the carriage
        w = np.asarray(wrench_at(res.time[k]), float)
        c = R @ robot.com  # MuJoCo applies xfrc_applied at the centre of mass: move the moment there
        data.xfrc_applied[platform, :3] = w[:3]
        data.xfrc_applied[platform, 3:] = w[3:] - np.cross(c, w[:3])
        for _ in range(round(1e-3 / dt)):  # the steps of a 1 ms control tick
            mujoco.mj_step(model, data)
    return poses, l0s


def _compare(res, poses):
    dp = np.abs(res.pose[:, :3] - poses[:, :3]).max()
    da = np.abs(res.pose[:, 3:] - poses[:, 3:]).max()
    motion = np.abs(res.pose[:, :3] - res.pose[0, :3]).max()
    turn = np.abs(res.pose[:, 3:] - res.pose[0, 3:]).max()
    return dp, da, motion, turn


# The external wrench is held over each 1 ms tick: the built-in loop holds it at P, MuJoCo's
# xfrc_applied at the centre of mass. With an offset centre of mass the two holds differ by the
# rotation within a tick, unless the external force is zero (a pure moment is the same about
# every point). So: offset centre of mass with a moment step, centred one with a full wrench.
CASES = [((0.01, -0.005, 0.02), [0.0, 0.0, 0.0, 0.5, -0.3, 1.0]), ((0.0, 0.0, 0.0), [5.0, 30.0, -3.0, 0.5, -0.3, 1.0])]
DURATION, STEP_AT = 0.6, 0.05


def _two_sided_springs(xml: str) -> str:
    """The model with two-sided cable springs (springlength "L" instead of the dead band "0 L").
    MuJoCo >= 3.14 treats a dead-band tendon as a cable and saturates its damper smoothly so that
    it cannot push (t = k e + c de/dt x / sqrt(1 + x^2), x = k e / (c |de/dt|)), where the
    built-in plant applies c de/dt itself; for a two-sided spring MuJoCo applies c de/dt too. While
    every cable stays taut the two-sided model is the same robot, so it isolates the rest of the
    physics."""
    return re.sub(r'springlength="0 ([^"]+)"', r'springlength="\1"', xml)


def _locked_run(com, wrench, zeta, two_sided=False, dt=DT):
    robot = _robot(com)
    wrench = np.asarray(wrench)
    ext = cdpr.ExternalWrench.step(wrench, at=STEP_AT)
    settings = cdpr.SimulationSettings(dt=dt, plant=cdpr.PlantParameters(damping_ratio=zeta, winches_locked=True))
    res = cdpr.simulate(robot, trajectory.hold(robot.home_pose, DURATION), settings, wrench=ext, method="barycenter")
    poses, _ = _replay(robot, res, lambda t: wrench if t >= STEP_AT else np.zeros(6), None, zeta,
                       edit=_two_sided_springs if two_sided else None, dt=dt)
    return res, poses


def _bounds(com, wrench, zeta, two_sided) -> tuple[tuple, tuple[float, float]]:
    """The comparison at the test's step, and how far apart the two integrations may be.

    Both engines integrate the same ODE with RK4 at step h, but need not round, or turn the
    quaternion, the same way (MuJoCo 3.2 differs from the built-in plant by ~2e-10 rad here, 4.1
    by rounding): each is within its own truncation error e of the exact motion, so the two differ
    by at most e_builtin + e_mujoco, plus rounding. RK4's global error goes as h^4, so
    e(h) = 16/15 |x(h) - x(h/2)| (Richardson), measured here for each engine at h and h/2 and
    doubled for safety. Rounding: a step rounds each state entry by a few eps times its size
    (16 eps allows for the four stages) and, the motion being stable over the window, adds up at
    most linearly over the steps: steps * 16 eps * max|p| (~1e-11 m) and steps * 16 eps
    (~9e-12 rad). The bounds come out at ~1e-10 m (damped) to ~1e-7 rad (undamped, whose phase
    error grows): a wrong term shows far above them (an inertia product or the centre-of-mass
    transport at ~1e-4, E S over the wrong length at ~1e-5, a damper off by a per cent at ~1e-7 m).
    """
    res, poses = _locked_run(com, wrench, zeta, two_sided)
    fine_res, fine_poses = _locked_run(com, wrench, zeta, two_sided, dt=DT / 2)
    eps = np.finfo(float).eps
    steps = round(DURATION / DT)
    truncation = []
    for part in (slice(0, 3), slice(3, 6)):
        e_builtin = np.abs(res.pose[:, part] - fine_res.pose[:, part]).max()
        e_mujoco = np.abs(poses[:, part] - fine_poses[:, part]).max()
        truncation.append(2.0 * 16.0 / 15.0 * (e_builtin + e_mujoco))
    bound_p = steps * 16 * eps * float(np.abs(res.pose[:, :3]).max()) + truncation[0]
    bound_a = steps * 16 * eps + truncation[1]
    return (*_compare(res, poses), res), (bound_p, bound_a)


@pytest.mark.parametrize("com, wrench", CASES)
@ABOVE_T_MAX
def test_locked_winches_match_mujoco(com, wrench):
    # The plant's own MJCF (dead-band springs), undamped: the same ODE in both engines.
    (dp, da, motion, turn, res), (bound_p, bound_a) = _bounds(com, wrench, 0.0, False)
    print(f"locked winches, undamped, com {com}: |dp| {dp:.2e} m (bound {bound_p:.1e}, motion {motion * 1e3:.2f} mm), "
          f"|da| {da:.2e} rad (bound {bound_a:.1e}, rotation {turn * 1e3:.2f} mrad)")
    assert motion > 1e-4 and turn > 5e-3  # it moved and turned: the comparison can fail
    assert dp < bound_p and da < bound_a


@pytest.mark.parametrize("com, wrench", CASES)
@ABOVE_T_MAX
def test_locked_winches_with_cable_damping_match_mujoco(com, wrench):
    # Cable damping c_i = 2 zeta sqrt(k_i m) with two-sided springs (_two_sided_springs): taut
    # cables throughout, so the same ODE again, and the same bounds.
    zeta = 0.02
    (dp, da, motion, turn, res), (bound_p, bound_a) = _bounds(com, wrench, zeta, True)
    print(f"locked winches, zeta {zeta}, com {com}: |dp| {dp:.2e} m (bound {bound_p:.1e}), |da| {da:.2e} rad "
          f"(bound {bound_a:.1e}); least tension {res.tensions.min():.1f} N")
    assert res.tensions.min() > 1.0  # taut throughout: the two-sided springs are the same cables
    assert motion > 1e-4 and turn > 5e-3
    assert dp < bound_p and da < bound_a


@ABOVE_T_MAX
def test_free_winches_closed_loop_replay_matches_mujoco():
    # The built-in closed loop (encoders, SOTDA, PD) drives the winches; MuJoCo replays its motor
    # torques open loop. Torque-driven winches hold no pose by themselves, so without the PD the
    # two runs drift apart exponentially from round-off (x30 per 0.1 s): the window is 0.15 s,
    # with the platform accelerating along a line and under a 30 N step.
    robot = _robot(com=(0.0, 0.0, 0.0))
    wrench = np.array([0.0, 30.0, 0.0, 0.0, 0.0, 0.0])
    ext = cdpr.ExternalWrench.step(wrench, at=0.01)
    start = robot.home_pose
    end = start + np.array([0.01, 0.0, 0.005, 0.0, 0.0, 0.01])
    res = cdpr.simulate(robot, trajectory.line(start, end, 0.15), wrench=ext, method="sotda", nu=0.9)
    poses, l0s = _replay(robot, res, lambda t: wrench if t >= 0.01 else np.zeros(6), cdpr.WinchParameters(), 0.05)
    dp, da, motion, turn = _compare(res, poses)
    winding = np.abs(res.l0 - res.l0[0]).max()
    dl0 = np.abs(res.l0 - l0s).max()
    print(f"free winches, 0.15 s replay: |dp| {dp:.2e} m (motion {motion * 1e3:.2f} mm), |da| {da:.2e} rad "
          f"(rotation {turn * 1e3:.2f} mrad), |dl0| {dl0:.2e} m (winding {winding * 1e3:.2f} mm)")
    assert motion > 1e-3 and winding > 1e-3  # the platform moved and the winches turned
    # Seen: 5e-8 m, 1.2e-6 rad, 1.3e-7 m, limited by the drift above.
    assert dp < 5e-7 and da < 1e-5 and dl0 < 1e-6


def test_simulate_with_the_mujoco_plant_matches_the_builtin_one():
    # The closed loop (encoder feedback, SOTDA nu = 0.9, a water jet fixed to the platform)
    # with each plant: MuJoCo's differences (stiffness and speed limit refreshed per tick) are
    # far below the motion.
    robot = _robot(com=(0.0, 0.0, 0.0))
    path = trajectory.line(robot.home_pose, robot.home_pose + np.array([0.3, 0.0, 0.1, 0.0, 0.0, 0.05]), 2.0)
    jet = cdpr.ExternalWrench.water_jet(20.0, axis=(0.0, 1.0, 0.2), point=(0.0, 0.05, 0.0))
    a = cdpr.simulate(robot, path, wrench=jet, method="sotda", nu=0.9)
    b = cdpr.simulate(robot, path, wrench=jet, method="sotda", nu=0.9, plant="mujoco")
    dp = np.abs(a.pose - b.pose).max()
    dt = np.abs(a.tensions - b.tensions).max()
    print(f"closed loop, builtin vs MuJoCo over 2 s: |dpose| {dp:.2e}, |dt| {dt:.2e} N, "
          f"displacement {np.abs(a.pose - a.pose_desired).max() * 1e3:.1f} mm")
    assert a.events == b.events
    assert np.abs(a.pose - a.pose_desired).max() > 5e-3  # the jet displaces the platform
    assert dp < 1e-5 and dt < 0.1
    assert b.meta["plant"] == "mujoco"


@pytest.mark.parametrize("locked", [False, True], ids=["free winches", "locked winches"])
def test_mujoco_plant_with_an_offset_centre_of_mass_and_a_callable_wrench(locked):
    # The loop in C++ against MuJoCo's C API: an offset centre of mass (the moment moved to it), a
    # wrench from a Python callable of the state (called from the C++ loop, GIL retaken), locked
    # and free winches, the progress callback; the built-in plant is the oracle.
    robot = _robot()
    path = trajectory.line(robot.home_pose, robot.home_pose + np.array([0.1, 0.0, 0.05, 0.0, 0.0, 0.02]), 0.5)
    wrench = cdpr.ExternalWrench.function(lambda t, state: [0.0, 15.0 + 20.0 * t, 0.0, 0.0, 0.0, 0.5 * state[1]])
    runs, calls = {}, {}
    for plant in ("builtin", "mujoco"):
        calls[plant] = []
        settings = cdpr.SimulationSettings(plant=cdpr.PlantParameters(winches_locked=locked),
                                           progress=calls[plant].append)
        runs[plant] = cdpr.simulate(robot, path, settings, wrench=wrench, method="sotda", nu=0.5, plant=plant)
    a, b = runs["builtin"], runs["mujoco"]
    dp, dt = np.abs(a.pose - b.pose).max(), np.abs(a.tensions - b.tensions).max()
    print(f"locked={locked}: |dpose| {dp:.2e}, |dt| {dt:.2e} N, motion {np.abs(a.pose - a.pose[0]).max():.3f}")
    assert np.abs(a.pose - a.pose_desired).max() > 1e-3  # the wrench displaces the platform
    # The plants differ by the stiffness refreshed per tick and the damper's smooth saturation
    # (mujoco_plant's docstring): far below the motion, as over 2 s in the test above.
    assert dp < 1e-5 and dt < 0.1
    assert a.events == b.events and calls["mujoco"] == calls["builtin"] and calls["mujoco"][-1] == 1.0
    assert np.array_equal(b.l0, np.broadcast_to(b.l0[0], b.l0.shape)) == locked


@pytest.mark.parametrize("name", ["spatial7", "spatial9"])
def test_mujoco_plant_matches_the_builtin_one_on_7_and_9_cables(name):
    # The C++ MuJoCo loop sized by the robot (r = 1 and 3): the built-in plant is the oracle, with
    # the tolerance of the ROWC test above (per-tick stiffness refresh, smooth damper saturation).
    robot = cdpr.load_robot(name)
    path = trajectory.line(robot.home_pose, robot.home_pose + np.array([0.05, 0.02, 0.03, 0.0, 0.0, 0.02]), 0.5)
    jet = cdpr.ExternalWrench.water_jet(5.0, axis=(0.0, 1.0, 0.2))
    a = cdpr.simulate(robot, path, wrench=jet, method="sotda", nu=0.5)
    b = cdpr.simulate(robot, path, wrench=jet, method="sotda", nu=0.5, plant="mujoco")
    assert np.abs(a.pose - a.pose_desired).max() > 5e-3  # the path and the jet move the platform
    assert np.abs(a.pose - b.pose).max() < 1e-5 and np.abs(a.tensions - b.tensions).max() < 0.1
    assert a.events == b.events and b.tensions.shape == (500, robot.n_cables)


def _loop_arguments(robot):
    """_core.simulate_mujoco's arguments for 3 ticks at home (barycenter), and the model and data
    they point into (kept alive by the caller)."""
    from cdpr import _core
    from cdpr.sim.mujoco_plant import carriage_offset, library
    from cdpr.sim.settings import core_settings

    settings = core_settings(robot, cdpr.SimulationSettings(dt=DT, method="barycenter"))
    start = _core.rest_start(robot.core, settings, cdpr.ExternalWrench().resolve("3R3T"), robot.home_pose)
    model = mujoco.MjModel.from_xml_string(mjcf(robot, robot.home_pose, start.l0_ref, dt=DT, winch=robot.winch))
    data = mujoco.MjData(model)
    X = np.tile(robot.home_pose, (3, 1))
    args = dict(robot=robot.core, pose_d=X, twist_d=np.zeros_like(X), twist_rate_d=np.zeros_like(X),
                settings=settings, external=cdpr.ExternalWrench().resolve("3R3T"), library=library(mujoco),
                version=mujoco.mj_version(), model=model._address, data=data._address, qpos=data.qpos,
                qvel=data.qvel, xpos=data.xpos[1], xmat=data.xmat[1], ten_length=data.ten_length, ten_velocity=data.ten_velocity,
                tendon_stiffness=model.tendon_stiffness, tendon_damping=model.tendon_damping,
                xfrc_applied=data.xfrc_applied[1], ctrl=data.ctrl, l0_ref=start.l0_ref, tensions0=start.tensions,
                winches_locked=False, carriage_offset=carriage_offset(robot), swivel_spring=np.zeros(0))
    return args, model, data


def test_mujoco_loop_refuses_arrays_that_are_not_the_models():
    from cdpr import _core

    robot = cdpr.load_robot("rowc")
    args, model, data = _loop_arguments(robot)
    assert _core.simulate_mujoco(**args).status == "ok"
    short = _core.simulate_mujoco(**{**args, "ten_length": data.ten_length[:7]})
    assert short.status == "invalid_input" and "one entry per cable" in short.message
    with pytest.raises(TypeError):  # a copy (float32 converted) would not be the model's memory
        _core.simulate_mujoco(**{**args, "tendon_stiffness": model.tendon_stiffness.astype(np.float32)})
    with pytest.raises(ValueError, match="cannot load MuJoCo's library"):
        _core.simulate_mujoco(**{**args, "library": "/nonexistent/libmujoco.so"})
    with pytest.raises(ValueError, match=f"is MuJoCo {mujoco.mj_version()}, not the expected {mujoco.mj_version() + 1}"):
        _core.simulate_mujoco(**{**args, "version": mujoco.mj_version() + 1})
    bad = _core.simulate_mujoco(**{**args, "tensions0": np.full(8, np.nan)})
    assert bad.status == "invalid_input" and "tensions0" in bad.message


def test_an_error_inside_mujoco_ends_the_run_not_the_process():
    # MuJoCo's default error handler exits the process; the loop catches an error (here a
    # control callback of the mujoco package that raises, which MuJoCo turns into mju_error) and
    # the callback's exception reaches the caller, after which MuJoCo and the loop work as before.
    from cdpr import _core

    robot = cdpr.load_robot("rowc")
    args, model, data = _loop_arguments(robot)
    calls = []

    def failing_control(m, d):
        calls.append(d.time)
        raise RuntimeError("planted control failure")

    mujoco.set_mjcb_control(failing_control)
    try:
        with pytest.raises(RuntimeError, match="planted control failure"):
            _core.simulate_mujoco(**args)
    finally:
        mujoco.set_mjcb_control(None)
    assert len(calls) == 1  # the run stopped at the first error
    assert _core.simulate_mujoco(**args).status == "ok"
    path = trajectory.hold(robot.home_pose, 0.05)
    assert cdpr.simulate(robot, path, method="barycenter", plant="mujoco").time.shape == (50,)


def _planar_point_robot() -> cdpr.Robot:
    """A 2T point mass on four cables in the x-z plane (r = 2)."""
    exits = np.array([[-1.0, 0.0, 2.0], [1.0, 0.0, 2.0], [1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    return cdpr.Robot.from_arrays(exits, None, t_min=5.0, t_max=200.0, ES=8e4, mass=2.0, motion_pattern="2T",
                                  home_pose=[0.1, 1.1], name="point4_planar")


@pytest.mark.parametrize("name", ["planar5", "point5", "point4_planar"])
def test_mujoco_plant_matches_the_builtin_one_on_every_pattern(name):
    # 1R2T (slides along x and z, a hinge about y), 3T (three slides), 2T (two slides): the
    # platform's joints give the pattern's coordinates, and the built-in plant is the oracle, with
    # the tolerance of the spatial tests above (per-tick stiffness refresh, smooth damper saturation).
    robot = _planar_point_robot() if name == "point4_planar" else cdpr.load_robot(name)
    step = np.zeros(robot.dof)
    step[0], step[-1] = 0.05, 0.02
    path = trajectory.line(robot.home_pose, robot.home_pose + step, 0.5)
    wrench = np.zeros(robot.dof)
    wrench[0] = 3.0
    a = cdpr.simulate(robot, path, wrench=wrench, method="sotda", nu=0.5)
    b = cdpr.simulate(robot, path, wrench=wrench, method="sotda", nu=0.5, plant="mujoco")
    dp, dt = np.abs(a.pose - b.pose).max(), np.abs(a.tensions - b.tensions).max()
    print(f"{name} ({robot.motion_pattern}): |dpose| {dp:.2e}, |dt| {dt:.2e} N, "
          f"error {np.abs(a.pose - a.pose_desired).max() * 1e3:.2f} mm")
    assert np.abs(a.pose - a.pose_desired).max() > 1e-4  # the wrench and the path's accelerations displace it
    assert dp < 1e-5 and dt < 0.1
    assert a.events == b.events and b.pose.shape == (500, robot.dof)


def test_mujoco_plant_names_an_unknown_plant():
    planar = cdpr.load_robot("planar5")
    with pytest.raises(ValueError, match="plant"):
        cdpr.simulate(planar, trajectory.hold(planar.home_pose, 0.1), plant="gazebo")
