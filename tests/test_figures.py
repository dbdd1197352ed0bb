"""Every figure cdpr ships, rendered and checked for what a reader would call broken
(tests/figure_checks.py): a text off the canvas, data clipped by its axes or outside 3-D limits, a
colour bar far from its plot. The plots module's functions on ROWC and other robots, and the
command line's figures as it writes them; the reproduction's figures are checked in
test_reproduce.py and the examples' in test_docs.py, with the same checks."""

from __future__ import annotations

import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.figure import Figure

import cdpr
from cdpr import plots
from cdpr.cli import main
from figure_checks import checked_saves, figure_problems

NU_DEFAULT_CLI = [round(0.1 * k, 1) for k in range(10)]  # what `cdpr polygon --plot` draws without --nu


def _load(name: str) -> cdpr.Robot:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cdpr.RobotWarning)
        return cdpr.load_robot(name)


def _whole(fig: Figure) -> None:
    problems = figure_problems(fig)
    plt.close(fig)
    assert problems == []


@pytest.fixture
def saved_figures():
    """Every Figure.savefig checks its figure first: {file name: problems}."""
    with checked_saves() as found:
        yield found


POLYGON_CASES = {"rowc": [0, 50, 0, 0, 0, 0], "planar5": [5, 0, 0], "cogiro": [0, 0, 0, 0, 0, 0]}


def test_the_checks_find_what_is_broken():
    """Each defect the checks look for, made on purpose, is found; the same figure without it
    passes (so that a check that stopped seeing anything would fail here)."""
    def clean() -> tuple[Figure, object]:
        fig, ax = plt.subplots(figsize=(5, 4), layout="constrained")
        ax.plot([0, 1, 2], [0, 1, 0], "o-")
        ax.set_xlim(-0.5, 2.5)
        ax.set_ylim(-0.5, 1.5)
        ax.set_title("a title")
        return fig, ax

    fig, _ = clean()
    assert figure_problems(fig) == []
    plt.close(fig)
    cases = {
        "leaves the canvas": lambda fig, ax: fig.text(0.98, 0.5, "a long text past the right edge"),
        "marker clipped": lambda fig, ax: ax.set_xlim(0, 2),  # the end markers half outside
        "overlap": lambda fig, ax: ax.set_xticks(np.linspace(-0.5, 2.5, 40)),
        # an axes' legend below the plot, wider than it, beside a colour bar: a gap left blank
        "blank gap": lambda fig, ax: (fig.colorbar(ax.scatter([1], [0.5], c=[1]), ax=ax),
                                      [ax.plot([], [], "o", label="x" * 20) for _ in range(3)],
                                      ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=3)),
    }
    for what, spoil in cases.items():
        fig, ax = clean()
        spoil(fig, ax)
        problems = figure_problems(fig)
        plt.close(fig)
        assert any(what in p for p in problems), (what, problems)
    fig = plt.figure()
    ax = fig.add_subplot(projection="3d")
    ax.plot([0, 1], [0, 1], [0, 2])
    ax.set_zlim(0, 1)
    assert any("outside the axes' limits" in p for p in figure_problems(fig))
    plt.close(fig)


@pytest.mark.parametrize("name", ["rowc", "planar5", "cogiro"])
@pytest.mark.parametrize("nu", [(0.5,), NU_DEFAULT_CLI], ids=["one nu", "ten nu"])
def test_the_polygon_figure_is_whole(name, nu):
    robot = _load(name)
    _whole(plots.plot_polygon(robot, robot.home_pose, POLYGON_CASES[name], nu=nu, grid=40))


@pytest.mark.parametrize("nu", [[2.0], [-0.1], [0.5, 1.5], [float("nan")]])
def test_the_polygon_figure_refuses_nu_outside_0_1(rowc, nu):
    """An IS point lies on the segment from the barycenter (nu = 0) to the SO point (nu = 1)."""
    with pytest.raises(ValueError, match=r"nu: .*\[0, 1\]"):
        plots.plot_polygon(rowc, rowc.home_pose, [0, 50, 0, 0, 0, 0], nu=nu, grid=20)


def test_the_polygon_figure_of_an_infeasible_wrench_says_so(rowc):
    """No polygon: the figure shows the least-violating tensions against every cable's limits
    (the bars' heights are the feasible set's tensions) and says why there is no polygon."""
    w = [0, 500, 0, 0, 0, 0]
    fs = cdpr.feasible_set(rowc, rowc.home_pose, w)
    assert fs.is_empty
    robot = rowc.replace(t_max=[180] + [200] * 7)  # per-cable limits, drawn per cable
    fs = cdpr.feasible_set(robot, robot.home_pose, w)
    fig = plots.plot_polygon(robot, robot.home_pose, w, grid=20)
    ax = fig.axes[0]
    assert "no feasible polygon" in ax.get_title()
    bars = [p for p in ax.patches if isinstance(p, matplotlib.patches.Rectangle)]
    np.testing.assert_allclose([b.get_height() for b in bars], fs.barycenter_tensions, rtol=1e-12)  # from 0 to t
    limits = {ln.get_label(): ln for ln in ax.get_lines()}
    np.testing.assert_allclose(limits["t_max"].get_ydata()[::3], robot.t_max)  # a segment a cable (x, x, gap)
    np.testing.assert_allclose(limits["t_min"].get_ydata()[::3], robot.t_min)
    _whole(fig)


@pytest.mark.parametrize("name", ["rowc", "cogiro", "caroca", "ipanema", "planar5", "point5", "spatial7", "spatial9", "rowc_pulleys"])
def test_the_robot_figure_holds_everything_it_draws(name):
    """The frame, the platform and the cables inside the 3-D limits (cogiro's and caroca's
    platforms hang below their exit points), on every shipped robot, with and without a path."""
    robot = _load(name)
    t = cdpr.solve(robot, robot.home_pose, np.zeros(robot.dof), "barycenter").tensions
    _whole(plots.robot_3d(robot, robot.home_pose, t))
    far = robot.home_pose.copy()
    far[0] += 0.2 * float(np.ptp(np.asarray(robot.exit_points)[:, 0]))
    _whole(plots.robot_3d(robot, far, path=np.array([robot.home_pose, far])))


def test_workspace_figures_are_whole(rowc):
    ws = cdpr.workspace(rowc, cdpr.Grid.over_frame(rowc, (11, 3, 6)), wrenches=[0, 12.5, 0, 0, 0, 0],
                        quantities=["so_gain"])
    for quantity in ("margin", "so_gain"):
        _whole(plots.workspace_slices(ws, quantity))
    _whole(plots.workspace_cloud(ws, "so_gain"))
    planar = _load("planar5")
    ws = cdpr.workspace(planar, cdpr.Grid.over_frame(planar, (15, 15)), wrenches=[3, 0, 0], quantities=["so_gain"])
    for quantity in ("margin", "so_gain"):
        _whole(plots.workspace_slices(ws, quantity))


@pytest.mark.parametrize("name", ["rowc", "planar5"])
def test_simulation_figures_are_whole(name):
    robot = _load(name)
    res = cdpr.simulate(robot, cdpr.trajectory.hold(robot.home_pose, 0.2), method="barycenter")
    for kind in ("tensions", "pose_error", "displacement"):
        _whole(res.plot(kind))


def test_the_command_lines_figures_are_whole(tmp_path, saved_figures, capsys):
    assert main(["view", "rowc", "--force", "0,12.5,0", "--out", str(tmp_path / "rowc.png")]) == 0
    assert main(["view", "cogiro", "--out", str(tmp_path / "cogiro.png")]) == 0
    assert main(["polygon", "rowc", "--wrench", "0,50,0,0,0,0", "--plot", str(tmp_path / "poly_rowc.png")]) == 0
    assert main(["polygon", "planar5", "--force", "5,0,0", "--plot", str(tmp_path / "poly_planar5.png")]) == 0
    assert main(["workspace", "planar5", "--grid", "9,9", "--out", str(tmp_path / "ws")]) == 0
    assert main(["simulate", "planar5", "--duration", "0.2", "--out", str(tmp_path / "sim")]) == 0
    capsys.readouterr()
    assert len(saved_figures) >= 8
    assert {name: p for name, p in saved_figures.items() if p} == {}
