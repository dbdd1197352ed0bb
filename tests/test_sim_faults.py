"""The simulator under faults and misuse: it keeps running, logs every event with its time and
cable, keeps a finite state, and its summary says what happened."""

import numpy as np
import pytest

import cdpr
from cdpr.sim import trajectory
WE = np.array([0.0, 30.0, 0.0, 0.0, 0.0, 0.0])


def faults(injected):
    return cdpr.SimulationSettings(faults=injected)


def _run(robot, duration, faults=(), on_infeasible_path="raise", **kw):
    settings = cdpr.SimulationSettings(faults=faults, on_infeasible_path=on_infeasible_path)
    with pytest.warns(cdpr.SimulationWarning) as caught:
        res = cdpr.simulate(robot, trajectory.hold(robot.home_pose, duration), settings, **kw)
    return res, " ".join(str(w.message) for w in caught)


def test_a_cable_snapping_mid_run():
    robot = cdpr.load_robot("rowc")
    res, warned = _run(robot, 1.0, [cdpr.Fault.cable_snap(3, at=0.4)], wrench=WE, method="qp")
    assert np.all(np.isfinite(res.pose)) and np.all(np.isfinite(res.tensions))
    # Its tension is gone from the snap on (the plant's own tension log), and not before.
    snapped = res.time >= 0.4
    assert np.all(res.tensions[snapped, 3] == 0.0) and np.all(res.tensions[~snapped, 3] > 0.0)
    # The platform drops towards the seven-cable equilibrium: it moves, then stays bounded.
    moved = np.abs(res.pose[:, :3] - robot.home_pose[:3]).max()
    assert 1e-3 < moved < 1.0
    (event,) = [e for e in res.event_log if e.kind == "cable_snapped"]
    assert event.cable == 3 and event.start == pytest.approx(0.4) and event.end == pytest.approx(res.time[-1])
    assert "cable 4: cable snapped (fault), 0.400" in res.summary()
    assert "cable snapped" in warned


def test_an_encoder_freezing():
    robot = cdpr.load_robot("rowc")
    line = trajectory.line(robot.home_pose, robot.home_pose + np.r_[0.2, 0, 0, 0, 0, 0], 1.0)
    with pytest.warns(cdpr.SimulationWarning, match="encoder frozen"):
        res = cdpr.simulate(robot, line, faults([cdpr.Fault.encoder_freeze(0, at=0.3, until=0.6)]), method="qp")
    clean = cdpr.simulate(robot, line, method="qp")
    assert np.all(np.isfinite(res.pose))
    # Before the freeze both runs are the same; during it the measured pose departs from the truth.
    before = res.time < 0.3
    np.testing.assert_array_equal(res.pose[before], clean.pose[before])
    during = (res.time >= 0.31) & (res.time < 0.6)
    gap = np.abs(res.pose_measured[during] - res.pose[during])[:, :3].max()
    assert gap > 10 * np.abs(clean.pose_measured[during] - clean.pose[during])[:, :3].max()
    (event,) = [e for e in res.event_log if e.kind == "encoder_frozen"]
    assert (event.cable, event.ticks) == (0, 300) and event.start == pytest.approx(0.3)
    # l0 is the plant's unstrained length, which moves on (the winch keeps turning: cable 1 pays out
    # along the line); l0_measured is what the encoder read, held at its last reading.
    frozen = (res.time >= 0.3) & (res.time < 0.6)
    assert np.all(res.l0_measured[frozen, 0] == res.l0_measured[np.flatnonzero(frozen)[0] - 1, 0])
    assert np.ptp(res.l0[frozen, 0]) > 0.01
    np.testing.assert_array_equal(res.l0_measured[~frozen], res.l0[~frozen])
    np.testing.assert_array_equal(res.l0[:, 1:], res.l0_measured[:, 1:])
    assert "cable 1: encoder frozen (fault), 0.300-0.599 s (300 ticks)" in res.summary()


def test_slack_and_saturation_are_logged_with_time_and_cable():
    # ROWC made a 1000 N robot on ROWC's winches (289 N at the cable; it warns at load). The
    # barycenter asks ~620 N of the top cables: the motors saturate, and the run says on which
    # cables and when: exactly the cables and ticks whose commanded torque is beyond the limit.
    with pytest.warns(cdpr.RobotWarning, match="winches give at most 288.9 N"):
        robot = cdpr.load_robot("rowc").replace(t_min=50.0, t_max=1000.0, mass=60.0)
    res, warned = _run(robot, 0.5, method="barycenter")
    assert "motor at its torque limit" in warned
    saturated = {e.cable for e in res.event_log if e.kind == "motor_saturated"}
    tau_cmd = res.tensions_cmd * robot.winch.drum_radius / robot.winch.gear_ratio
    assert saturated == set(np.flatnonzero((tau_cmd > robot.winch.torque_limit).any(axis=0)))
    for e in res.event_log:
        if e.kind == "motor_saturated":
            ticks = (res.time >= e.start) & (res.time <= e.end)
            assert ticks.sum() == e.ticks and np.all(tau_cmd[ticks, e.cable] > robot.winch.torque_limit)
    assert np.all(np.isfinite(res.pose))
    # Heavier still (100 kg): even the least tensions need more than the winches give, and the
    # path check says so before the run.
    with pytest.warns(cdpr.RobotWarning):
        heavy = robot.replace(mass=100.0)
    with pytest.raises(ValueError, match=r"needs more cable tension than the winches give \(288.9 N"):
        cdpr.simulate(heavy, trajectory.hold(heavy.home_pose, 0.5), method="qp")
    # A slack cable: with a zero lower limit, a hard push lets the far cables go slack.
    loose = cdpr.load_robot("rowc").replace(t_min=0.0)
    push = cdpr.ExternalWrench.step([0, 120, 0, 0, 0, 0], at=0.1)
    res, warned = _run(loose, 0.4, wrench=push, method="qp", on_infeasible_path="warn")
    slack = [e for e in res.event_log if e.kind == "slack"]
    assert slack and "slack" in warned
    for e in slack:
        ticks = (res.time >= e.start) & (res.time <= e.end)
        assert ticks.sum() == e.ticks and np.all(res.slack[ticks, e.cable])


def test_an_infeasible_stretch_of_path():
    # A line out of the 3 m frame to x = 10 m: an error before the run, naming the stretch; run
    # anyway, it runs to the end, logs the TDA failures, and stays finite (or, if the platform
    # leaves the cables' reach, stops with a message saying so).
    robot = cdpr.load_robot("rowc")
    far = trajectory.line(robot.home_pose, np.r_[10.0, robot.home_pose[1:]], 1.0)
    with pytest.raises(ValueError, match=r"trajectory: robot rowc cannot follow it: \d+ of 201 samples \(every 5 ticks\) are outside .*"
                                         r"first at t = \d\.\d+ s"):
        cdpr.simulate(robot, far, method="qp")
    with pytest.warns(cdpr.SimulationWarning, match="cannot follow it"):
        res = cdpr.simulate(robot, far, cdpr.SimulationSettings(on_infeasible_path="warn"), method="qp")
    assert np.all(np.isfinite(res.pose)) and np.all(np.isfinite(res.tensions))
    assert res.events["path_infeasible_samples"] > 0
    assert any(e.kind in ("tda_infeasible", "tda_failed") for e in res.event_log)
    assert "path check:" in res.summary()


def test_faults_are_checked():
    robot = cdpr.load_robot("rowc")
    hold = trajectory.hold(robot.home_pose, 0.1)
    with pytest.raises(ValueError, match=r"faults\[0\]: cable 8 does not exist"):
        cdpr.simulate(robot, hold, faults([cdpr.Fault.cable_snap(8, at=0.1)]))
    with pytest.raises(ValueError, match=r"faults\[0\]: expected 0 <= at < until"):
        cdpr.simulate(robot, hold, faults([cdpr.Fault.encoder_freeze(1, at=0.5, until=0.2)]))
    with pytest.raises(ValueError, match="MuJoCo plant does not inject faults"):
        cdpr.simulate(robot, hold, faults([cdpr.Fault.cable_snap(1, at=0.05)]), plant="mujoco")
