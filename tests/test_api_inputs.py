"""What a new user types at the Python API, and the errors it must give (issue 24): a robot's name
where a Robot is needed, the README's cdpr.plots and cdpr.mujoco after a plain `import cdpr`,
negative gains and tensions, and the messages and warnings of robot.replace."""

import subprocess
import sys
import warnings

import numpy as np
import pytest

import cdpr


@pytest.mark.parametrize("call", [
    lambda r: cdpr.solve(r, np.zeros(6), np.zeros(6)),
    lambda r: cdpr.feasible_set(r, np.zeros(6), np.zeros(6)),
    lambda r: cdpr.TensionDistribution(r),
    lambda r: cdpr.simulate(r, cdpr.trajectory.hold(np.zeros(6), 0.1)),
    lambda r: cdpr.settle(r, np.zeros(6), np.zeros(8), np.zeros(6)),
    lambda r: cdpr.workspace(r, [[0.0, 0.0, 0.0]]),
    lambda r: cdpr.workspace_boundary(r, [0.0, 0.0, 0.0]),
    lambda r: cdpr.default_gains(r),
    lambda r: cdpr.Controller(r),
    lambda r: cdpr.mujoco.to_mjcf(r),
], ids=["solve", "feasible_set", "TensionDistribution", "simulate", "settle", "workspace", "workspace_boundary",
        "default_gains", "Controller", "to_mjcf"])
def test_a_robot_name_where_a_robot_is_needed_is_a_named_value_error(call):
    with pytest.raises(ValueError, match=r"robot: expected a cdpr.Robot, got the string 'rowc' \(a shipped model or "
                                         r"robot file: cdpr.load_robot\('rowc'\)\)"):
        call("rowc")
    with pytest.raises(ValueError, match="robot: expected a cdpr.Robot, got dict"):
        call({})


def test_the_readmes_submodules_load_on_first_use_and_import_cdpr_stays_light():
    code = ("import sys, cdpr\n"
            "light = not any(m in sys.modules for m in ('matplotlib', 'mujoco', 'cdpr.plots', 'cdpr.mujoco'))\n"
            "robot = cdpr.load_robot('rowc')\n"
            "xml = cdpr.mujoco.to_mjcf(robot)\n"
            "fig = cdpr.plots.robot_3d(robot, robot.home_pose)\n"
            "print(light, xml.count('<spatial '), type(fig).__name__)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={"MPLBACKEND": "Agg", **__import__("os").environ})
    assert out.stdout.splitlines()[-1].split() == ["True", "8", "Figure"]  # (an editable install prints its build first)
    with pytest.raises(AttributeError, match="module 'cdpr' has no attribute 'plot'"):
        cdpr.plot  # noqa: B018


def test_negative_gains_and_tensions_are_refused():
    robot = cdpr.load_robot("rowc")
    t = np.r_[np.full(7, 100.0), -5.0]
    with pytest.raises(ValueError, match="tensions: cables only pull; cable 8 has -5 N"):
        robot.stiffness(robot.home_pose, t)
    with pytest.raises(ValueError, match="tensions: cables only pull; cable 8 has -5 N"):
        cdpr.mujoco.to_mjcf(robot, tensions=t)
    kp, kd = cdpr.default_gains(robot)
    hold = cdpr.trajectory.hold(robot.home_pose, 0.1)
    with pytest.raises(ValueError, match="kp: gains must be >= 0 .* got -1 for coordinate 2"):
        cdpr.simulate(robot, hold, cdpr.SimulationSettings(controller=cdpr.ControllerSettings(kp=kp * np.r_[1, -1 / kp[1], 1, 1, 1, 1])))
    with pytest.raises(ValueError, match="kd: gains must be >= 0"):
        cdpr.Controller(robot, cdpr.SimulationSettings(controller=cdpr.ControllerSettings(kd=-kd)))
    K = robot.stiffness(robot.home_pose, np.zeros(8))  # zero tensions are a stiffness (the passive part)
    assert np.all(np.isfinite(K))


def test_replace_names_itself_and_warns_at_its_caller():
    robot = cdpr.load_robot("rowc")
    with pytest.raises(cdpr.RobotFileError, match=r"^rowc.replace: platform.inertia: the largest principal moment"):
        robot.replace(inertia=[0.01, 0.01, 0.5])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot.replace(t_max=1000.0)
    (w,) = [w for w in caught if issubclass(w.category, cdpr.RobotWarning)]
    assert str(w.message).startswith("rowc.replace: t_max reaches 1000 N") and w.filename == __file__
