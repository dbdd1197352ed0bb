import json
import subprocess
import sys

import numpy as np
import pytest

from cdpr.cli import main


def test_show_json_matches_the_library(capsys, rowc):
    assert main(["show", "rowc", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(out["cable_lengths"], rowc.cable_lengths(rowc.home_pose))
    K = rowc.stiffness(rowc.home_pose, np.full(8, 100.0))
    # The CLI sums K_p + K_a + K_g from the parts, the library in one pass: rounding differs, and
    # entries that are zero in exact arithmetic are rounding noise of the size of the matrix.
    np.testing.assert_allclose(out["stiffness"], K, rtol=1e-12, atol=1e-14 * np.abs(K).max())


def test_show_text_and_errors(capsys):
    assert main(["show", "rowc", "--pose", "1.4,0.35,0.6,0,0,0.1", "--tension", "50"]) == 0
    text = capsys.readouterr().out
    assert "Wrench matrix W (6 x 8)" in text and "Stiffness K" in text
    assert main(["show", "rowc", "--pose", "1,2"]) == 2
    assert "takes 6 coordinates" in capsys.readouterr().err
    assert main(["show", "nope"]) == 2
    assert "unknown robot 'nope'" in capsys.readouterr().err


def test_console_script_runs():
    out = subprocess.run([sys.executable, "-m", "cdpr", "models"], capture_output=True, text=True, check=True).stdout
    assert "rowc" in out and "cogiro" in out


def test_solve_table_and_json(capsys, rowc):
    assert main(["solve", "rowc", "--wrench", "0,50,0,0,0,0", "--nu", "0.9"]) == 0
    text = capsys.readouterr().out
    assert "t_IS (nu=0.9)" in text and "status ok" in text
    assert main(["solve", "rowc", "--wrench", "0,50,0,0,0,0", "--method", "qp", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    import cdpr

    expected = cdpr.solve(rowc, rowc.home_pose, [0, 50, 0, 0, 0, 0], "qp").tensions
    np.testing.assert_allclose(out["tensions"], expected)
    assert main(["solve", "rowc", "--wrench", "0,3000,0,0,0,0"]) == 1  # infeasible: non-zero exit
    assert "status infeasible" in capsys.readouterr().out
    assert main(["solve", "rowc", "--method", "qp", "--nu", "0.5"]) == 2
    assert "SOTDA options" in capsys.readouterr().err


def test_polygon_json_and_plots(capsys, tmp_path, rowc):
    assert main(["polygon", "rowc", "--wrench", "0,50,0,0,0,0", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["shape"] == "polygon" and len(out["vertices"]) == 6
    for ext in ("png", "svg"):
        path = tmp_path / f"polygon.{ext}"
        assert main(["polygon", "rowc", "--wrench", "0,50,0,0,0,0", "--plot", str(path), "--nu", "0,0.5,0.9"]) == 0
        assert path.stat().st_size > 5000
    capsys.readouterr()


def test_displacement_map_matches_direct_computation(rowc):
    import cdpr
    from cdpr.plots import displacement_map

    we = np.array([0, 50, 0, 0, 0, 0.0])
    fp = rowc.feasible_polygon(rowc.home_pose, we)
    L1, L2, v = displacement_map(rowc, rowc.home_pose, fp, we, (0, 1, 0), grid=30)
    k = np.flatnonzero(np.isfinite(v.ravel()))[100]
    lam = np.array([L1.ravel()[k], L2.ravel()[k]])
    t = fp.tensions_at(lam)
    assert np.all(t >= rowc.t_min - 1e-9) and np.all(t <= rowc.t_max + 1e-9)
    expected = np.linalg.solve(rowc.stiffness(rowc.home_pose, t), we)[1]
    assert v.ravel()[k] == pytest.approx(expected, rel=1e-12)
    # the map's minimum is not below the "optimal" SOTDA value
    opt = cdpr.solve(rowc, rowc.home_pose, we, "sotda", mode="optimal")
    assert np.nanmin(v) >= opt.dpd_so - 1e-15


def test_simulate_writes_logs_and_figures(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["simulate", "rowc", "--path", "1.4,0.35,0.59,0,0,0", "1.6,0.35,0.59,0,0,0", "--duration", "0.3",
                 "--force", "0,30,0", "--method", "sotda", "--nu", "0.9", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["events"]["tda_infeasible"] == 0
    for name in ("result.csv", "result.npz", "tensions.png", "pose_error.png", "displacement.png"):
        assert (out / name).stat().st_size > 1000
    import cdpr

    res = cdpr.SimulationResult.from_npz(out / "result.npz")
    assert res.time.shape == (300,)
    capsys.readouterr()


def test_simulate_with_the_mujoco_plant(tmp_path, capsys):
    import numpy as np

    import cdpr

    runs = {}
    for plant in ("builtin", "mujoco"):
        out = tmp_path / plant
        assert main(["simulate", "rowc", "--path", "1.4,0.35,0.59,0,0,0", "1.5,0.35,0.59,0,0,0", "--duration", "0.3",
                     "--force", "0,30,0", "--plant", plant, "--out", str(out)]) == 0
        runs[plant] = cdpr.SimulationResult.from_npz(out / "result.npz")
    assert runs["mujoco"].meta["plant"] == "mujoco"
    # The same run from either plant (seen: 1.2e-6 m apart, with 10 mm of start-up yield).
    assert np.abs(runs["builtin"].pose - runs["builtin"].pose_desired).max() > 5e-3
    assert np.abs(runs["builtin"].pose - runs["mujoco"].pose).max() < 1e-5
    capsys.readouterr()
