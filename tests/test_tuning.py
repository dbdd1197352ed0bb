"""Ziegler-Nichols on the simulated ROWC: the ultimate gain brackets stability, the period is
that of the controller in series with the cable stiffness, and the tuned PD loop settles."""

import numpy as np
import pytest

import cdpr
from cdpr.sim.tuning import _growth, ziegler_nichols


@pytest.fixture(scope="module")
def zn():
    return ziegler_nichols(cdpr.load_robot("rowc"), axis=1)


def test_ultimate_gain_brackets_stability(zn):
    robot = cdpr.load_robot("rowc")
    kp, kd = cdpr.default_gains(robot)
    kd[1] = 0.0
    for factor, grows in ((0.8, False), (1.25, True)):
        k = kp.copy()
        k[1] = factor * zn.ultimate_gain
        ratio, _ = _growth(robot, 1, k, kd, 1.5, 5.0)
        assert (ratio >= 1.0) == grows, (factor, ratio)


def test_period_matches_the_series_stiffness(zn):
    robot = cdpr.load_robot("rowc")
    t = cdpr.solve(robot, robot.home_pose, np.zeros(6), "qp").tensions
    k_cable = robot.stiffness(robot.home_pose, t)[1, 1]
    k_series = 1 / (1 / zn.ultimate_gain + 1 / k_cable)
    period = 2 * np.pi / np.sqrt(k_series / robot.mass)
    assert zn.ultimate_period == pytest.approx(period, rel=0.25)


def test_tuned_gains_settle(zn):
    robot = cdpr.load_robot("rowc")
    assert zn.kp[1] == pytest.approx(0.8 * zn.ultimate_gain) and zn.kd[1] == pytest.approx(zn.kp[1] * zn.ultimate_period / 8)
    ratio, _ = _growth(robot, 1, zn.kp, zn.kd, 1.5, 5.0)
    assert ratio < 0.5
    assert "ultimate gain" in str(zn)
