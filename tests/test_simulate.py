"""The simulator against independent physics: locked-winch statics (the conventions' K and a
static Newton solve written here), the closed loop's compliance split, motor saturation, step
halving."""

import contextlib
import warnings

import numpy as np
import pytest
from scipy.optimize import least_squares

import cdpr
from cdpr.sim import trajectory
WE = np.array([0.0, 30.0, 0.0, 0.0, 0.0, 0.0])
WARN = cdpr.SimulationSettings(on_infeasible_path="warn")  # runs a path the robot cannot follow, warning


def static_equilibrium(robot, pose, tensions, w_e):
    """The pose where W(X) t(X) + w_e + w_g = 0 with the cable law of the plant,
    t_i = E S (l_i - l0_i) / (l0_i + l_extra,i), l0 fixed so that t(pose) = tensions."""
    l = robot.cable_lengths(pose)
    ES, le = robot.ES, robot.l_extra
    l0 = (ES * l - tensions * le) / (ES + tensions)

    def residual(q):
        t = np.maximum(0.0, ES * (robot.cable_lengths(q) - l0) / (l0 + le))
        return robot.wrench_matrix(q) @ t + w_e + robot.gravity_wrench(q)

    return least_squares(residual, pose, xtol=1e-15, ftol=1e-15, gtol=1e-15).x


@pytest.fixture(scope="module")
def rowc_tensions():
    robot = cdpr.load_robot("rowc")
    sol = cdpr.solve(robot, robot.home_pose, WE, "sotda", nu=1.0)
    return robot, sol.sotda.tensions_bary, sol.sotda.tensions_so


def test_locked_winches_match_the_stiffness_model(rowc_tensions):
    """Winches locked at the l0 that give the tensions at X0 with no external force; then 30 N
    along y: the settled displacement agrees with K^-1 dw_e (conventions' K at those tensions)
    within 2 %, and with the static Newton solve to 1e-6 m; the SO tensions move less."""
    robot, t_bary, t_so = rowc_tensions
    x0 = robot.home_pose
    dy = {}
    for name, t in (("barycenter", t_bary), ("so", t_so)):
        # the tensions that hold the platform without the external force, in the same lam
        fs = cdpr.feasible_set(robot, x0, np.zeros(6))
        t_rest = fs.t0 + fs.N @ (fs.N.T @ (t - fs.t0))
        settled = cdpr.settle(robot, x0, t_rest, WE, duration=4.0)
        model = np.linalg.solve(robot.stiffness(x0, t_rest), WE)
        newton = static_equilibrium(robot, x0, t_rest, WE)
        assert np.abs(settled - newton).max() < 1e-6
        assert (settled - x0)[1] == pytest.approx(model[1], rel=0.02)
        dy[name] = (settled - x0)[1]
    assert abs(dy["so"]) < abs(dy["barycenter"])


def test_closed_loop_compliance_split_shrinks_with_gain():
    """Encoder feedback, 30 N step along y: the settled displacement is a cable part (the
    stretch the encoders cannot see) plus a controller
    part (what the encoders see: the winches yielding until the PD balances the force); the
    controller part falls as the PD gains grow and the total approaches the locked-winch value."""
    robot = cdpr.load_robot("rowc")
    x0 = robot.home_pose
    hold = trajectory.hold(x0, 2.0)
    parts = []
    for bandwidth in (15.0, 25.0, 40.0):
        # rotations at 3x, as given (at 40 rad/s drum_loop_ratio is 1.56, which ROWC holds: up to 1.95)
        kp, kd = cdpr.default_gains(robot, bandwidth=bandwidth, rotation_bandwidth=3 * bandwidth)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", cdpr.SimulationWarning)
            settings = cdpr.SimulationSettings(controller=cdpr.ControllerSettings(kp=kp, kd=kd),
                                               plant=cdpr.PlantParameters(damping_ratio=0.05), on_infeasible_path="warn")
            res = cdpr.simulate(robot, hold, settings, wrench=cdpr.ExternalWrench.step(WE, at=0.2), method="barycenter")
        assert res.events["tda_infeasible"] == 0 and res.events["slack_ticks"] == 0
        total = res.pose[-1, 1] - x0[1]
        controller = res.pose_measured[-1, 1] - res.pose_measured[100, 1]
        cable = total - controller
        # The PD balances the force: controller part ~ F / kp. Not exactly: the TDA balances the
        # wrench with W at the encoder pose while the cables act with W at the true pose, and the
        # large internal tensions turn that ~0.6 % geometry difference into a few newtons.
        assert 0.7 < controller / (WE[1] / kp[1]) < 1.1
        parts.append((bandwidth, total, cable, controller))
    locked = np.linalg.solve(robot.stiffness(x0, res.tensions[100]), WE)[1]
    controllers = [p[3] for p in parts]
    assert controllers[0] > controllers[1] > controllers[2] > 0
    gaps = [abs(p[1] - locked) for p in parts]
    assert gaps[0] > gaps[1] > gaps[2]
    cable_gaps = [abs(p[2] - locked) for p in parts]  # the cable part tends to the locked value
    assert cable_gaps[0] > cable_gaps[1] > cable_gaps[2] and cable_gaps[2] < 0.01 * locked
    for bandwidth, total, cable, controller in parts:
        print(f"bandwidth {bandwidth:4.0f} rad/s: total {total * 1e3:.2f} mm = cable {cable * 1e3:.2f} mm "
              f"+ controller {controller * 1e3:.2f} mm (locked winches {locked * 1e3:.2f} mm)")


def test_motor_torques_respect_saturation_along_a_path():
    winch = cdpr.WinchParameters(torque_limit=0.9)  # 100 N at the cable: SOTDA asks for more
    robot = cdpr.load_robot("rowc").replace(winch=winch)
    line = trajectory.line([1.3, 0.35, 0.59, 0, 0, 0], [1.7, 0.35, 0.59, 0, 0, 0], 1.0)
    with pytest.warns(cdpr.SimulationWarning, match="motor at its torque limit"):
        res = cdpr.simulate(robot, line, WARN, wrench=WE, method="sotda", nu=0.9)
    assert res.tensions_cmd.max() > winch.max_tension  # the TDA asked for more than the motors give
    # Saturation is an event, with its cables and times, where the command exceeded the limit.
    saturated = [e for e in res.event_log if e.kind == "motor_saturated"]
    assert saturated and res.events["saturated_ticks"] > 0
    tau_cmd = res.tensions_cmd * winch.drum_radius / winch.gear_ratio
    for e in saturated:
        ticks = (res.time >= e.start) & (res.time <= e.end)
        assert np.all(tau_cmd[ticks, e.cable] > winch.torque_limit)
    assert "motor at its torque limit" in res.summary()
    # The tension each winch applies to its cable, G tau / r, reaches the saturation and never
    # exceeds it. (The cable's own tension can overshoot it for a moment: the winch's inertia
    # carries it when a slack cable snaps taut.)
    winch_tension = winch.gear_ratio * np.abs(res.motor_torque) / winch.drum_radius
    assert winch_tension.max() <= winch.max_tension * (1 + 1e-12)
    assert winch_tension.max() == pytest.approx(winch.max_tension)


def test_halving_the_step_changes_little():
    robot = cdpr.load_robot("rowc")
    hold = trajectory.hold(robot.home_pose, 0.5)
    runs = [cdpr.simulate(robot, hold, cdpr.SimulationSettings(dt=dt), wrench=cdpr.ExternalWrench.step(WE, at=0.1),
                          method="qp") for dt in (2.5e-4, 1.25e-4)]
    diff = np.abs(runs[0].pose - runs[1].pose).max()
    assert diff < 1e-6, diff  # m: RK4 at 0.25 ms is converged to well below a micrometre


def test_tracking_a_line_with_sotda_in_the_loop():
    base = cdpr.load_robot("rowc")
    robot = cdpr.Robot.from_arrays(base.exit_points, base.anchor_points, t_min=10.0, t_max=150.0, ES=base.ES,
                                   mass=base.mass, inertia=base.inertia, home_pose=base.home_pose, name="rowc150")
    line = trajectory.line([0.9, 0.35, 0.59, 0, 0, 0], [2.1, 0.35, 0.59, 0, 0, 0], 10.0)
    res = cdpr.simulate(robot, line, wrench=WE, method="sotda", nu=0.9)
    assert res.events["tda_infeasible"] == 0 and res.events["tda_failed"] == 0
    assert np.all(res.tensions_cmd <= 150.0 + 1e-9) and np.all(res.tensions_cmd >= 10.0 - 1e-9)
    err = np.abs(res.pose_desired - res.pose)[:, :3].max()
    assert err < 0.03  # m: the cable and controller compliance under 30 N, plus tracking lag


def test_bad_arguments():
    robot = cdpr.load_robot("rowc")
    hold = trajectory.hold(robot.home_pose, 0.1)
    with pytest.raises(ValueError, match=r"^dt: 1 / \(control_rate dt\) must be a whole number"):
        cdpr.simulate(robot, hold, cdpr.SimulationSettings(dt=3e-4))
    with pytest.raises(ValueError, match=r"^feedback: expected one of 'encoders', 'true_pose', got 'camera'"):
        cdpr.simulate(robot, hold, cdpr.SimulationSettings(controller=cdpr.ControllerSettings(feedback="camera")))
    with pytest.raises(ValueError, match=r"^integrator: expected one of 'rk4', 'semi_implicit_euler', got 'euler'"):
        cdpr.simulate(robot, hold, cdpr.SimulationSettings(integrator="euler"))
    with pytest.raises(ValueError, match=r"^plant.damping_ratio must be a finite number >= 0"):
        cdpr.simulate(robot, hold, cdpr.SimulationSettings(plant=cdpr.PlantParameters(damping_ratio=-0.1)))
    with pytest.raises(ValueError, match=r"^control_rate: expected a finite number > 0 \(Hz\), got -1"):
        cdpr.simulate(robot, hold, cdpr.SimulationSettings(control_rate=-1.0))
    with pytest.raises(ValueError, match=r"^controller.kd: expected 6 gains \(one per coordinate of 3R3T\), got 3"):
        cdpr.simulate(robot, hold, cdpr.SimulationSettings(controller=cdpr.ControllerSettings(kd=[1, 2, 3])))
    with pytest.raises(ValueError, match=r"^on_infeasible_path: expected 'raise' or 'warn', got 'ignore'"):
        cdpr.SimulationSettings(on_infeasible_path="ignore")
    with pytest.raises(ValueError, match="plant"):
        cdpr.simulate(robot, hold, plant="gazebo")
    with pytest.raises(ValueError, match=r"external wrench: a 3R3T robot takes 6 values \[fx, fy, fz, mx, my, mz\], got 2"):
        cdpr.simulate(robot, hold, wrench=[0, 1])
    with pytest.raises(ValueError, match="qp: unknown option"):
        cdpr.simulate(robot, hold, method="qp", nu=0.5)  # solve rejects it too
    with pytest.raises(ValueError, match="external wrench: value 2 of 6 is not a finite number"):
        cdpr.simulate(robot, hold, wrench=[0, np.nan, 0, 0, 0, 0])
    with pytest.raises(ValueError, match=r"trajectory: its duration 0.0004 s is shorter than half a control tick"):
        cdpr.simulate(robot, trajectory.hold(robot.home_pose, 0.0004))  # rounds to zero ticks at 1 kHz


def test_empty_feasible_set_is_survived_counted_and_logged():
    """An 80 N push is more than the 10..200 N cables can balance at X0: the path check says so
    before the run (an error unless asked to run anyway); the controller then keeps running with
    the least-violating tensions, and the result says so."""
    robot = cdpr.load_robot("rowc")
    push = cdpr.ExternalWrench.step([0, 80, 0, 0, 0, 0], at=0.2)
    with pytest.raises(cdpr.InfeasiblePathError, match=r"161 of 201 samples \(every 5 ticks\) are outside .*\(0.200-0.999 s; "
                                                      r"first at t = 0.200 s") as raised:
        cdpr.simulate(robot, trajectory.hold(robot.home_pose, 1.0), wrench=push, method="sotda", nu=0.5)
    assert isinstance(raised.value, ValueError) and len(raised.value.reasons) == 1
    with pytest.warns(cdpr.SimulationWarning) as caught:
        res = cdpr.simulate(robot, trajectory.hold(robot.home_pose, 1.0), WARN, wrench=push, method="sotda", nu=0.5)
    assert any("cannot follow it" in str(w.message) for w in caught)
    assert any("tension distribution infeasible" in str(w.message) for w in caught)
    infeasible = res.tda_status == "infeasible"
    assert res.events["tda_infeasible"] == infeasible.sum() > 0
    assert res.events["path_infeasible_samples"] == 161  # 0.200 s to 0.995 s every 5 ms, and the last tick
    assert not infeasible[:200].any()  # before the push every tick was feasible
    logged = [e for e in res.event_log if e.kind == "tda_infeasible"]
    assert sum(e.ticks for e in logged) == infeasible.sum() and logged[0].start >= 0.2
    assert np.all(np.isfinite(res.pose)) and np.all(res.tensions_cmd >= 0.0)
    assert res.events["slack_ticks"] == res.slack.any(axis=1).sum()


def test_progress_is_reported():
    robot = cdpr.load_robot("rowc")
    seen = []
    cdpr.simulate(robot, trajectory.hold(robot.home_pose, 1.2), cdpr.SimulationSettings(progress=seen.append))
    assert seen == [500 / 1200, 1000 / 1200, 1.0]
    seen.clear()
    cdpr.simulate(robot, trajectory.hold(robot.home_pose, 1.0), cdpr.SimulationSettings(progress=seen.append))
    assert seen == [0.5, 1.0]  # 1.0 once


def test_controller_tick_from_python():
    # Feedforward only (the reference is the measured pose, at rest): the tick asks the TDA for
    # the gravity-only equilibrium, so its tensions are cdpr.solve's, and tau = r t / G.
    robot = cdpr.load_robot("rowc")
    q = robot.home_pose + np.array([0.1, 0.0, 0.02, 0.0, 0.05, 0.0])
    ctrl = cdpr.Controller(robot, cdpr.SimulationSettings(controller=cdpr.ControllerSettings(feedback="true_pose")),
                           method="qp")
    out = ctrl.update(robot.cable_lengths(q), np.zeros(8), q, pose=q, twist=np.zeros(6))
    expected = cdpr.solve(robot, q, np.zeros(6), "qp").tensions
    assert out.tda_status == "ok"
    twist = np.array([0.1, -0.2, 0.05, 0.3, 0.0, -0.1])  # with the true pose, the twist given is used
    assert np.array_equal(ctrl.update(robot.cable_lengths(q), np.zeros(8), q, pose=q, twist=twist).twist_measured, twist)
    out = ctrl.update(robot.cable_lengths(q), np.zeros(8), q, pose=q, twist=np.zeros(6))
    np.testing.assert_allclose(out.tensions, expected, atol=1e-9)
    np.testing.assert_allclose(out.tau, expected * 0.045 / 5.0, atol=1e-12)
    with pytest.raises(ValueError, match="true_pose"):
        ctrl.update(robot.cable_lengths(q), np.zeros(8), q)
    enc = cdpr.Controller(robot, method="sotda", nu=0.5)
    # Encoders with stretch-free lengths: the fit is exact (r = 0), so its time derivative is the
    # least-squares twist -(W W^T)^-1 W dl0/dt, dl0/dt = -r_drum theta_dot.
    theta_dot = np.sin(np.arange(8) + 0.5)
    W = robot.wrench_matrix(q)
    expected = -np.linalg.solve(W @ W.T, W @ (-0.045 * theta_dot))
    out = enc.update(robot.cable_lengths(q), theta_dot, q)
    np.testing.assert_allclose(out.pose_measured, q, atol=1e-9)
    np.testing.assert_allclose(out.twist_measured, expected, rtol=1e-6, atol=1e-9)
    with pytest.raises(ValueError, match="l0"):
        enc.update(np.zeros(7), np.zeros(8), q)
    with pytest.raises(ValueError, match="not finite"):
        enc.update(np.full(8, np.nan), np.zeros(8), q)


def test_reference_twists_match_finite_differences_of_the_rotation():
    """The reference twist and its rate (fed to the controller) against central differences of
    R(t) = Rz Ry Rx from the trajectory's poses: w from log(R(t+h) R(t-h)^T) / 2h, alpha from w."""
    from scipy.spatial.transform import Rotation

    from cdpr.sim.simulate import _twists

    traj = cdpr.trajectory.line([1.0, 0.3, 0.6, 0.1, -0.2, 0.3], [1.4, 0.4, 0.5, -0.3, 0.25, -0.4], 2.0)
    t = np.linspace(0.1, 1.9, 13)
    h = 1e-5

    def rotation(times):
        return Rotation.from_euler("ZYX", traj.sample(times)[0][:, [5, 4, 3]]).as_matrix()

    def w_fd(times):
        dR = rotation(times + h) @ np.transpose(rotation(times - h), (0, 2, 1))
        return Rotation.from_matrix(dR).as_rotvec() / (2 * h)

    X, Xd, Xdd = traj.sample(t)
    twist, rate = _twists("3R3T", X, Xd, Xdd)
    np.testing.assert_allclose(twist[:, :3], Xd[:, :3])
    np.testing.assert_allclose(twist[:, 3:], w_fd(t), atol=1e-8)
    alpha_fd = (_twists("3R3T", *traj.sample(t + h))[0][:, 3:] - _twists("3R3T", *traj.sample(t - h))[0][:, 3:]) / (2 * h)
    np.testing.assert_allclose(rate[:, 3:], alpha_fd, atol=1e-7)
    assert np.abs(twist[:, 3:]).max() > 0.1 and np.abs(rate[:, 3:]).max() > 0.1  # a case that moves


# ---- the integration step against the stiffest mode --------------------------------------------
def stiff_light_robot() -> cdpr.Robot:
    """ROWC with a small platform inertia (0.0083 kg m^2) and stiff cables (E S 8.9e5 N): the
    cable damping c_i = 2 zeta sqrt(k_i m) on that inertia needs an RK4 step near 7e-5 s."""
    return cdpr.load_robot("rowc").replace(inertia=np.diag([0.0083] * 3), ES=8.9e5)


def test_settle_takes_a_stable_step_or_says_which_one_is():
    """Started at an exact equilibrium (the tensions the barycenter gives there, which hold the
    platform by construction), the platform must stay put whatever the damping ratio. With the
    default step, settle takes a stable one (it moved 0.34 mm with 2.5e-4 s); a step given that
    is unstable is refused with the largest stable one, which then holds the equilibrium (to the
    round-off of the cable law), and a step 5 % above it is refused."""
    robot = stiff_light_robot()
    x0 = robot.home_pose
    t = cdpr.solve(robot, x0, np.zeros(6), "barycenter").tensions
    assert np.abs(cdpr.settle(robot, x0, t, np.zeros(6), duration=1.0) - x0).max() < 1e-12
    with pytest.raises(ValueError, match=r"dt = 0.00025 s is unstable .* the largest stable step is ([0-9.e-]+) s") as info:
        cdpr.settle(robot, x0, t, np.zeros(6), dt=2.5e-4)
    largest = float(str(info.value).rsplit(" ", 2)[-2])
    assert 5e-5 < largest < 1e-4
    assert np.abs(cdpr.settle(robot, x0, t, np.zeros(6), duration=1.0, dt=0.99 * largest) - x0).max() < 1e-12
    with pytest.raises(ValueError, match="unstable"):
        cdpr.settle(robot, x0, t, np.zeros(6), dt=1.05 * largest)


def test_simulate_refuses_an_unstable_step_and_runs_with_the_one_it_names():
    robot = stiff_light_robot()
    hold = trajectory.line(robot.home_pose, robot.home_pose, 0.3)
    damped = cdpr.SimulationSettings(plant=cdpr.PlantParameters(damping_ratio=0.5))
    with pytest.raises(ValueError, match=r"dt = 0.00025 s is unstable .* give dt = ([0-9.e-]+)") as info:
        cdpr.simulate(robot, hold, damped)
    dt = float(str(info.value).rsplit(" ", 1)[-1])
    assert 1.0 / (1000.0 * dt) == pytest.approx(round(1.0 / (1000.0 * dt)), abs=1e-6)  # whole steps per tick
    res = cdpr.simulate(robot, hold, damped.replace(dt=dt))
    assert np.abs(res.pose - robot.home_pose).max() < 1e-4


@pytest.mark.parametrize("name", cdpr.shipped_models())
def test_every_shipped_robot_holds_its_home_pose_with_the_defaults(name):
    """2 s at the home pose, every default (gains, SOTDA, encoder feedback): no event, and the
    platform at rest within a few times the deflection its own weight gives the cables, |K^-1 w_g|
    (the encoders do not see the cables' stretch, so the loop leaves about that much), still
    after 1.5 s. IPAnema is the hard case: with the rotational gains of WireX's placeholder
    inertia it falls 0.5 m, and gains too high for a physical inertia shake its drums
    (drum_loop_ratio 6)."""
    robot = cdpr.load_robot(name)
    res = cdpr.simulate(robot, trajectory.line(robot.home_pose, robot.home_pose, 2.0))
    assert not res.event_log, res.summary()
    tensions = res.tensions[0]
    sag = np.abs(np.linalg.solve(robot.stiffness(robot.home_pose, tensions), robot.gravity_wrench(robot.home_pose)))
    error = np.abs(res.pose - robot.home_pose)
    assert np.all(error[-1] <= 10.0 * sag.max() + 1e-6), (error[-1], sag)
    assert np.abs(res.pose[-1] - res.pose[-500]).max() <= 0.01 * error[-1].max() + 1e-9


def test_default_gains_keep_the_drums_steady_and_the_run_refuses_gains_that_shake_them():
    """drum_loop_ratio is the D term's drum damping over the drum inertia per control period. The
    default gains keep it at 1 (lowering IPAnema's bandwidths from 25 and 75 rad/s, leaving
    ROWC's); holding IPAnema's home pose, rotational gains scaled to a ratio of 1.5 still hold it
    to 0.1 mm (1.45 here), 1.9 shakes it by millimetres with an infeasible TDA at most ticks, and simulate
    refuses such gains unless told to run anyway."""
    for name in cdpr.shipped_models():
        robot = cdpr.load_robot(name)
        assert cdpr.drum_loop_ratio(robot, cdpr.default_gains(robot)[1]) <= 1.0 + 1e-9, name
    rowc = cdpr.load_robot("rowc")
    kp, kd = cdpr.default_gains(rowc)
    np.testing.assert_allclose(kd, 2 * np.r_[np.full(3, rowc.mass) * 25.0, np.diag(rowc.inertia) * 75.0])
    ipanema = cdpr.load_robot("ipanema")
    kp, kd = cdpr.default_gains(ipanema)
    assert kd[0] < 2 * ipanema.mass * 25.0 and kd[3] < 2 * ipanema.inertia[0, 0] * 75.0  # both lowered
    hold = trajectory.line(ipanema.home_pose, ipanema.home_pose, 2.0)
    for factor, holds in ((1.45, True), (1.9, False)):
        scale = np.r_[1, 1, 1, factor, factor, factor]
        with pytest.warns(cdpr.SimulationWarning) if factor > 1.5 else _no_warning():
            gains = cdpr.ControllerSettings(kp=kp * scale**2, kd=kd * scale)
            res = cdpr.simulate(ipanema, hold, WARN.replace(controller=gains))
        error = np.abs(res.pose - ipanema.home_pose).max()
        assert (error < 1e-4) if holds else (error > 1e-3 and res.events["tda_infeasible"] > 1000), (factor, error)
    with pytest.raises(ValueError, match="drum_loop_ratio 1.9"):
        gains = cdpr.ControllerSettings(kp=kp * np.r_[1, 1, 1, 3.61, 3.61, 3.61], kd=kd * np.r_[1, 1, 1, 1.9, 1.9, 1.9])
        cdpr.simulate(ipanema, hold, cdpr.SimulationSettings(controller=gains))


@contextlib.contextmanager
def _no_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error", cdpr.SimulationWarning)
        yield


def test_the_largest_stable_step_is_rk4s_limit_on_the_linearised_robot():
    """The step check differentiates the plant's integrator numerically; here the limit comes from
    the model instead: with the winches locked, small motions about rest obey
    M ddX + C dX + K X = 0 (K the stiffness of docs/conventions.md, C = sum c_i w_i w_i^T with
    c_i = 2 zeta sqrt(k_i m), M the platform's mass and inertia), and RK4 is stable for a step h
    while |R(h lambda)| <= 1, R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24, for every eigenvalue lambda
    of [[0, I], [-M^-1 K, -M^-1 C]]. Both agree within the bisections' 1 %."""
    robot = stiff_light_robot()
    x0 = robot.home_pose
    t = cdpr.solve(robot, x0, np.zeros(6), "barycenter").tensions
    with pytest.raises(ValueError, match="the largest stable step is") as info:
        cdpr.settle(robot, x0, t, np.zeros(6), dt=2.5e-4, damping_ratio=0.5)
    reported = float(str(info.value).rsplit(" ", 2)[-2])
    K = robot.stiffness(x0, t)
    W = robot.wrench_matrix(x0)
    k = robot.cable_stiffness(x0)
    C = W @ np.diag(2 * 0.5 * np.sqrt(k * robot.mass)) @ W.T
    M = np.block([[robot.mass * np.eye(3), np.zeros((3, 3))], [np.zeros((3, 3)), robot.inertia]])
    A = np.block([[np.zeros((6, 6)), np.eye(6)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam = np.linalg.eigvals(A)

    def stable(h):
        z = h * lam
        return np.abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24).max() <= 1 + 1e-9

    lo, hi = 1e-7, 2.5e-4
    while hi - lo > 1e-4 * lo:
        lo, hi = ((lo + hi) / 2, hi) if stable((lo + hi) / 2) else (lo, (lo + hi) / 2)
    assert reported == pytest.approx(lo, rel=0.02)


def test_a_tension_above_t_max_in_the_plant_is_an_event():
    """The ROWC line with t_max = 150 N and SOTDA at nu = 0.9: the commands stay within the limit,
    but the plant's tensions, following them through the cables' and winches' dynamics, pass it
    by more than 0.1 % (up to 151.7 N) in the first 0.1 s. Each such cable-tick is in the event
    log, the summary says so, and the run warns; a run at t_max = 200 N has none."""
    robot = cdpr.load_robot("rowc").replace(t_max=150.0)
    line = trajectory.line([1.2, 0.35, 0.59, 0, 0, 0], [1.8, 0.35, 0.59, 0, 0, 0], 2.0)
    with pytest.warns(cdpr.SimulationWarning, match="tension above t_max"):
        res = cdpr.simulate(robot, line, wrench=[0, 30, 0, 0, 0, 0], method="sotda", nu=0.9)
    above = res.tensions > 150.0 * 1.001
    assert above.sum() > 0 and np.all(res.tensions_cmd <= 150.0 + 1e-9)
    logged = [e for e in res.event_log if e.kind == "above_t_max"]
    assert sum(e.ticks for e in logged) == above.sum()
    assert {e.cable for e in logged} == set(np.flatnonzero(above.any(axis=0)))
    assert res.events["above_t_max_ticks"] == int(above.any(axis=1).sum())
    assert "tension above t_max" in res.summary()
    with _no_warning():
        clean = cdpr.simulate(cdpr.load_robot("rowc"), line, wrench=[0, 30, 0, 0, 0, 0], method="sotda", nu=0.9)
    assert not [e for e in clean.event_log if e.kind == "above_t_max"]
