"""cdpr.mujoco.to_mjcf against MuJoCo's physics: the exported model holds the platform still at
its pose with the given tensions, and under a static push it settles where the stiffness model
says (issue 15: ROWC at X0, 30 N along y, barycenter and SO tensions)."""

import numpy as np
import pytest

import cdpr
from cdpr.mujoco import to_mjcf

mujoco = pytest.importorskip("mujoco", reason="the MuJoCo export check needs the mujoco package")

F = np.array([0.0, 30.0, 0.0, 0.0, 0.0, 0.0])


def _settle(xml: str, pose: np.ndarray, force: np.ndarray, seconds: float) -> tuple[np.ndarray, np.ndarray]:
    """The platform's displacement from ``pose`` after ``seconds`` at rest, then after
    ``seconds`` under ``force`` (applied at the centre of mass, here P)."""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    steps = int(round(seconds / model.opt.timestep))
    mujoco.mj_step(model, data, nstep=steps)
    rest = data.qpos[:3] - pose[:3]
    data.xfrc_applied[model.body("platform").id, :3] = force[:3]
    mujoco.mj_step(model, data, nstep=steps)
    return rest, data.qpos[:3] - pose[:3]


@pytest.fixture(scope="module")
def rowc():
    return cdpr.load_robot("rowc")


def test_the_model_holds_its_pose_and_settles_as_k_inverse_says(rowc):
    x0 = rowc.home_pose
    assert np.all(rowc.com == 0)  # xfrc_applied acts at the centre of mass: P for ROWC
    td = cdpr.TensionDistribution(rowc)
    moved = {}
    for nu, name in ((0.0, "barycenter"), (1.0, "SO")):
        t = td.solve(x0, np.zeros(6), "sotda", nu=nu, small_wrench=F).tensions
        rest, dp = _settle(to_mjcf(rowc, x0, t, damping_ratio=1.0), x0, F, seconds=2.0)
        # The spring lengths make the tendons carry t at x0, which holds the platform under
        # gravity: it does not move (a wrong l0 of 1 um would move it by about that much).
        assert np.abs(rest).max() < 1e-9, (name, rest)
        # Under 30 N it settles at K(t)^-1 dw_e to first order: the 2 % bound covers the
        # second-order terms (dp is ~1 % of the cable lengths) and the slowest mode's remainder.
        model = np.linalg.solve(rowc.stiffness(x0, t), F)[:3]
        assert dp[1] == pytest.approx(model[1], rel=0.02), name
        moved[name] = dp[1]
    assert moved["SO"] < moved["barycenter"]  # the stiffness-oriented set moves less, as the model says


def test_export_options_and_errors(rowc):
    xml = to_mjcf(rowc, winches=True, damping_ratio=0.5)
    model = mujoco.MjModel.from_xml_string(xml)
    assert model.nu == rowc.n_cables and model.ntendon == rowc.n_cables and model.njnt == rowc.n_cables + 1
    with pytest.raises(ValueError, match="tensions: expected 8 values"):
        to_mjcf(rowc, rowc.home_pose, [1.0, 2.0])
    with pytest.raises(ValueError, match="damping_ratio"):
        to_mjcf(rowc, damping_ratio=-1.0)


def test_cdpr_convert_writes_the_same_model(rowc, tmp_path, capsys):
    from cdpr.cli import main

    out = tmp_path / "rowc.xml"
    assert main(["convert", "rowc", str(out)]) == 0
    assert out.read_text().strip() == to_mjcf(rowc)
    assert main(["convert", "planar5", str(tmp_path / "p.xml")]) == 0
    assert (tmp_path / "p.xml").read_text().strip() == to_mjcf(cdpr.load_robot("planar5"))
    assert main(["convert", "rowc", str(tmp_path / "x.txt")]) == 2
    assert "--to: cannot tell the format" in capsys.readouterr().err


def _point4_planar() -> cdpr.Robot:
    """A 2T point mass on four cables in the x-z plane."""
    exits = np.array([[-1.0, 0.0, 2.0], [1.0, 0.0, 2.0], [1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    return cdpr.Robot.from_arrays(exits, None, t_min=5.0, t_max=200.0, ES=8e4, mass=2.0, motion_pattern="2T",
                                  home_pose=[0.1, 1.1], name="point4_planar")


@pytest.mark.parametrize("name", ["spatial7", "spatial9", "cogiro", "planar5", "point5", "point4_planar"])
def test_default_export_holds_other_robots_at_home(name):
    """The defaults (home pose, the barycenter's tensions) on robots of redundancy 1 to 3, a
    large frame, and the 1R2T, 3T and 2T patterns (a body on slides and a hinge): the exported
    model stays at home under gravity, its tendons carrying the barycenter's tensions (MuJoCo's
    own tendon forces, k_i (L_i - l0_i)), its body where the pose puts it."""
    robot = _point4_planar() if name == "point4_planar" else cdpr.load_robot(name)
    xml = to_mjcf(robot, damping_ratio=1.0)
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    platform = model.body("platform").id
    t = cdpr.solve(robot, robot.home_pose, np.zeros(robot.dof), "barycenter").tensions
    force = model.tendon_stiffness * (data.ten_length - model.tendon_lengthspring[:, 1])
    np.testing.assert_allclose(force, t, rtol=1e-9, atol=1e-9 * robot.t_max.max())  # rounding of l0 and L
    # The anchor sites where the robot's geometry puts them: B_i = a_i - L_i (the pattern's
    # coordinates turned into the body's position and orientation).
    anchors = np.array([data.site(f"anchor{i}").xpos for i in range(robot.n_cables)])
    np.testing.assert_allclose(anchors, robot.exit_points - robot.cable_vectors(robot.home_pose), atol=1e-12)
    start = data.xpos[platform].copy()
    mujoco.mj_step(model, data, nstep=2000)
    assert np.abs(data.xpos[platform] - start).max() < 1e-8


def test_an_unstable_time_step_is_refused_with_the_largest_stable_one():
    """ROWC with a small inertia (0.0083 kg m^2) and stiff cables (E S 8.9e5 N), cable damping
    ratio 0.5: MuJoCo's RK4 at 2.5e-4 s multiplies some mode by ~250 a step. The export refuses it
    naming the largest stable step, which agrees with the built-in plant's (cdpr.settle, RK4 on
    the same cables, integrated by cdpr's own stepper) within their bisections' 1 % each; below
    it the exported model holds its pose, above it drifts; implicitfast, which integrates the
    damping implicitly, is stable at 2.5e-4 s; the MuJoCo plant of cdpr.simulate refuses it too."""
    robot = cdpr.load_robot("rowc").replace(inertia=np.diag([0.0083] * 3), ES=8.9e5)
    with pytest.raises(ValueError, match=r"largest stable step is ([0-9.e-]+) s") as info:
        to_mjcf(robot, damping_ratio=0.5)
    mujoco_dt = float(str(info.value).split("largest stable step is ")[1].split(" ")[0])
    t = cdpr.solve(robot, robot.home_pose, np.zeros(6), "barycenter").tensions
    with pytest.raises(ValueError, match=r"the largest stable step is ([0-9.e-]+) s") as info:
        cdpr.settle(robot, robot.home_pose, t, np.zeros(6), dt=2.5e-4)
    builtin_dt = float(str(info.value).rsplit(" ", 2)[-2])
    assert mujoco_dt == pytest.approx(builtin_dt, rel=0.03)
    for dt, still in ((0.97 * mujoco_dt, True), (1.2 * mujoco_dt, False)):
        model = mujoco.MjModel.from_xml_string(to_mjcf(robot, damping_ratio=0.5, dt=0.97 * mujoco_dt))
        model.opt.timestep = dt
        data = mujoco.MjData(model)
        q0 = data.qpos.copy()
        mujoco.mj_step(model, data, nstep=4000)
        assert (np.abs(data.qpos - q0).max() < 1e-12) == still, dt
    to_mjcf(robot, damping_ratio=0.5, integrator="implicitfast")
    with pytest.raises(ValueError, match="unstable in MuJoCo"):
        cdpr.simulate(robot, cdpr.trajectory.line(robot.home_pose, robot.home_pose, 0.2),
                      cdpr.SimulationSettings(plant=cdpr.PlantParameters(damping_ratio=0.5)), plant="mujoco")
