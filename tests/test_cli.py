import json
import os
import re
import signal
import subprocess
import sys

import numpy as np
import pytest
from pathlib import Path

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


def test_console_script_lists_every_shipped_model_as_its_file_says():
    """`python -m cdpr models`: one line per file in the models' folder, with the cable count and
    motion pattern that file gives (read here with PyYAML, not cdpr's loader)."""
    import yaml

    import cdpr
    out = subprocess.run([sys.executable, "-m", "cdpr", "models"], capture_output=True, text=True, check=True).stdout
    listed = {}
    for line in out.splitlines():
        if m := re.match(r"^(\S+)\s+(\d+) cables, (\S+)\s", line):
            listed[m.group(1)] = (int(m.group(2)), m.group(3))
    folder = Path(cdpr.__file__).parent / "model" / "models"
    files = {}
    for path in folder.glob("*.yaml"):
        data = yaml.safe_load(path.read_text())
        files[path.stem] = (len(data["cables"]), data["motion_pattern"])
    assert len(files) >= 8 and listed == files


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
    assert "--nu: not an option of method qp (its options: max_iterations, tolerance)" in capsys.readouterr().err


def test_solve_says_which_small_wrench_sotda_assumed(capsys, rowc):
    # No external wrench and no small_wrench: the core takes 1 N along d, and the CLI says so; a
    # wrench given is dw_e itself, and nothing is said.
    import cdpr

    assert main(["solve", "rowc", "--nu", "1"]) == 0
    assert "1 N along d was assumed ([0. 1. 0. 0. 0. 0.])" in capsys.readouterr().out
    assert main(["solve", "rowc", "--nu", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    expected = cdpr.solve(rowc, rowc.home_pose, np.zeros(6), "sotda", nu=1.0)
    assert out["small_wrench_assumed"] is True and out["small_wrench"] == expected.sotda.small_wrench.tolist()
    np.testing.assert_array_equal(out["tensions"], expected.tensions)
    assert main(["solve", "rowc", "--nu", "1", "--wrench", "0,20,0,0,0,0"]) == 0
    assert "assumed" not in capsys.readouterr().out


def test_polygon_json_and_plots(capsys, tmp_path, rowc):
    assert main(["polygon", "rowc", "--wrench", "0,50,0,0,0,0", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["shape"] == "polygon" and len(out["vertices"]) == 6
    for ext in ("png", "svg"):
        path = tmp_path / f"polygon.{ext}"
        assert main(["polygon", "rowc", "--wrench", "0,50,0,0,0,0", "--plot", str(path), "--nu", "0,0.5,0.9"]) == 0
        assert path.stat().st_size > 5000
    capsys.readouterr()
    # an infeasible wrench: exit 1, and the figure of the least-violating tensions is still written
    path = tmp_path / "empty.png"
    assert main(["polygon", "rowc", "--wrench", "0,3000,0,0,0,0", "--plot", str(path)]) == 1
    assert path.stat().st_size > 5000 and f"saved {path}" in capsys.readouterr().out


def test_displacement_map_matches_direct_computation(rowc):
    import cdpr
    from cdpr.plots import displacement_map

    we = np.array([0, 50, 0, 0, 0, 0.0])
    fp = cdpr.feasible_polygon(rowc, rowc.home_pose, we)
    L1, L2, v = displacement_map(rowc, rowc.home_pose, we, direction=(0, 1, 0), grid=30)
    inside = np.isfinite(v.ravel())
    assert 300 < inside.sum() < 900  # the polygon fills part of its bounding box
    # every node inside, against K(t)^-1 dw_e from the (finite-difference-tested) stiffness; the
    # map's K(lam) is the same sum assembled in another order: agreement to rounding
    for k in np.flatnonzero(inside)[::7]:
        t = fp.tensions_at([L1.ravel()[k], L2.ravel()[k]])
        assert np.all(t >= rowc.t_min - 1e-9) and np.all(t <= rowc.t_max + 1e-9)
        expected = np.linalg.solve(rowc.stiffness(rowc.home_pose, t), we)[1]
        assert v.ravel()[k] == pytest.approx(expected, rel=1e-11)
    # the map's minimum is not below the "optimal" SOTDA value
    opt = cdpr.solve(rowc, rowc.home_pose, we, "sotda", mode="optimal")
    assert np.nanmin(v) >= opt.sotda.directional_displacement_so - 1e-15


def test_simulate_writes_logs_and_figures(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["simulate", "rowc", "--path", "1.4,0.35,0.59,0,0,0", "1.6,0.35,0.59,0,0,0", "--duration", "0.3",
                 "--force", "0,30,0", "--method", "sotda", "--nu", "0.7", "--out", str(out)]) == 0  # (0.9: above t_max)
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


def _err(capsys, argv, code=2):
    assert main(argv) == code, argv
    return capsys.readouterr().err.strip()


def test_one_option_table_for_python_and_the_cli(capsys):
    import cdpr

    # The same table (the fields of the method's C++ settings) decides in Python and on the
    # command line: every option of every method is accepted by both, anything else by neither.
    assert cdpr.method_options("gradient") == ("p", "max_iterations", "tolerance")
    assert cdpr.method_options("barycenter") == ()
    rowc = cdpr.load_robot("rowc")
    for method in cdpr.METHODS:
        for other in ("nu", "p", "t_ref", "use_improved_closed_form"):
            if other not in cdpr.method_options(method):
                with pytest.raises(ValueError, match=f"{method}: unknown option"):
                    cdpr.solve(rowc, rowc.home_pose, np.zeros(6), method, **{other: 1})
                assert f"not an option of method {method}" in _err(capsys, ["solve", "rowc", "--method", method,
                                                                           "--option", f"{other}=1"])
    assert _err(capsys, ["simulate", "rowc", "--method", "qp", "--nu", "0.5", "--duration", "0.1", "--out", "x"]) == \
        "cdpr: error: --nu: not an option of method qp (its options: max_iterations, tolerance)"
    assert "gradient: invalid input" in _err(capsys, ["solve", "rowc", "--method", "gradient", "--option", "p=0.5"])
    with pytest.raises(ValueError, match="gradient: invalid input"):
        cdpr.solve(cdpr.load_robot("rowc"), cdpr.load_robot("rowc").home_pose, np.zeros(6), "gradient", p=0.5)
    assert main(["solve", "rowc", "--method", "qp", "--option", "max_iterations=500", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["status"] == "ok"
    assert "--option colour: not an option of method qp" in _err(capsys, ["solve", "rowc", "--method", "qp",
                                                                          "--option", "colour=red"])


def test_wrench_and_force_messages(capsys):
    # --force takes [fx, fy, fz]; --wrench the pattern's coordinates or 6 values, by one rule.
    assert _err(capsys, ["solve", "rowc", "--force", "0,nan,0"]) == \
        "cdpr: error: --force: value 2 of 3 is not a finite number (nan)"
    assert _err(capsys, ["solve", "rowc", "--force", "0,1,2,3"]) == \
        "cdpr: error: --force: expected 3 values [fx, fy, fz] in F_b, got 4"
    err = _err(capsys, ["solve", "planar5", "--force", "0,5,0"])
    assert "--force: fy = 5 cannot act on a 1R2T robot (it moves in the x-z plane and turns about y)" in err
    err = _err(capsys, ["simulate", "planar5", "--water-jet", "5", "--jet-axis", "0,1,0", "--duration", "0.1",
                        "--out", "unused"])
    assert "water jet axis: fy = 1 cannot act on a 1R2T robot" in err
    err = _err(capsys, ["solve", "planar5", "--wrench", "1,2,3,4"])
    assert "--wrench: a 1R2T robot takes 3 values [fx, fz, my] or a 6-D wrench [fx, fy, fz, mx, my, mz], got 4" in err
    # The same force by either flag, and in Python.
    assert main(["solve", "planar5", "--force", "2,0,-1", "--json"]) == 0
    by_force = json.loads(capsys.readouterr().out)
    assert main(["solve", "planar5", "--wrench", "2,-1,0", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["tensions"] == by_force["tensions"]


def test_planar_robot_polygon_and_default_direction(capsys, tmp_path):
    import cdpr

    planar = cdpr.load_robot("planar5")
    # SOTDA on a planar robot with no direction: d is the external force's (y_b has no component
    # in the x-z plane a planar robot moves in).
    sol = cdpr.solve(planar, planar.home_pose, [3.0, -4.0, 0.0], "sotda", nu=0.5)
    assert sol.status == "ok" and np.allclose(sol.sotda.direction, [0.6, 0.0, -0.8])
    assert cdpr.solve(planar, planar.home_pose, np.zeros(3), "sotda").sotda.direction.tolist() == [1.0, 0.0, 0.0]
    path = tmp_path / "planar.png"
    assert main(["polygon", "planar5", "--force", "3,0,-4", "--plot", str(path)]) == 0
    assert path.stat().st_size > 5000
    capsys.readouterr()
    # The SO point of the plot is inside the polygon (lam = 0 is outside it here).
    from matplotlib.path import Path as MplPath

    fp = cdpr.feasible_polygon(planar, planar.home_pose, [3.0, -4.0, 0.0])
    so = cdpr.solve(planar, planar.home_pose, [3.0, -4.0, 0.0], "sotda", nu=1.0)
    assert MplPath(fp.vertices).contains_point(so.sotda.point_so, radius=1e-6)
    # Any redundancy: a 7-cable robot's feasible set is a segment, which the command prints.
    assert main(["polygon", "point5", "--json"]) == 0
    capsys.readouterr()


def test_file_system_errors_are_one_line_and_early(capsys, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    cases = [
        (["polygon", "rowc", "--plot", str(tmp_path / "missing" / "p.png")], "folder"),
        (["polygon", "rowc", "--plot", str(blocker / "p.png")], "is a file, not a folder"),
        (["simulate", "rowc", "--duration", "0.1", "--out", str(blocker / "run")], "--out"),
        (["simulate", "rowc", "--duration", "0.1", "--out", str(blocker)], "a file is in the way"),
        (["reproduce", "--quick", "--out", str(blocker)], "a file is in the way"),
    ]
    for argv, fragment in cases:
        err = _err(capsys, argv)
        assert err.startswith("cdpr: error: ") and fragment in err and "\n" not in err, (argv, err)
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        if not os.access(locked, os.W_OK):  # (root can write anywhere)
            err = _err(capsys, ["simulate", "rowc", "--duration", "30", "--out", str(locked / "run")])
            assert "cannot write there" in err
    finally:
        locked.chmod(0o700)


def test_broken_pipe_is_quiet():
    # `cdpr show rowc | head -1`: the reader leaves; no traceback.
    proc = subprocess.Popen([sys.executable, "-m", "cdpr", "show", "rowc"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    proc.stdout.readline()
    proc.stdout.close()
    err = proc.stderr.read().decode()
    proc.wait(timeout=60)
    assert "Traceback" not in err and "BrokenPipe" not in err, err


def test_version_models_and_singular_poses(capsys):
    import cdpr

    with pytest.raises(SystemExit):
        main(["--version"])
    assert capsys.readouterr().out.strip() == f"cdpr {cdpr.__version__}"
    assert main(["models"]) == 0
    for line in capsys.readouterr().out.splitlines():
        description = line.split("  ", 1)[1].strip()
        assert description.endswith(("...", ".", ")")) or len(description) < 60, line  # cut at a word, marked
    # A singular pose: solve and polygon say the same thing, and exit 1.
    rowc = cdpr.load_robot("rowc")
    pose = np.r_[rowc.exit_points[0] - rowc.anchor_points[0], 0, 0, 0]  # B_1 on A_1: a zero-length cable
    argv = ["--pose", ",".join(f"{v:.17g}" for v in pose)]
    err_solve = _err(capsys, ["solve", "rowc", *argv], 1)
    err_polygon = _err(capsys, ["polygon", "rowc", *argv], 1)
    assert "singular: a cable has zero length" in err_solve and err_solve == err_polygon


def test_simulate_says_what_happened_and_exits_1(capsys, tmp_path):
    out = tmp_path / "run"
    far = ["--path", "1.5,0.35,0.59,0,0,0", "10,0.35,0.59,0,0,0", "--duration", "1"]
    err = _err(capsys, ["simulate", "rowc", *far, "--out", str(out)])
    # names the flag that gave the path and the flag that runs it anyway (not the Python parameter)
    assert err.startswith("cdpr: error: --path: robot rowc cannot follow it") and "--run-anyway runs it" in err
    assert "on_infeasible_path" not in err
    code = main(["simulate", "rowc", "--path", "1.5,0.35,0.59,0,0,0", "1.9,0.35,0.59,0,0,0", "--duration", "0.3",
                 "--winch", "torque_limit=0.9", "--force", "0,30,0", "--nu", "0.9", "--run-anyway", "--out", str(out)])
    captured = capsys.readouterr()
    assert code == 1 and "motor at its torque limit" in captured.err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["problems"] and any(e["kind"] == "motor_saturated" for e in summary["event_log"])
    assert "motor at its torque limit" in captured.out  # the summary printed


def _subcommands():
    from cdpr.cli import build_parser

    parser = build_parser()
    return parser, parser._subparsers._group_actions[0].choices


def test_every_vector_option_takes_values_with_a_minus_sign():
    # argparse alone takes "-1.5,0,-2e-3" for a flag ("expected one argument")
    from cdpr._cli_base import _floats

    parser, subs = _subcommands()
    checked = 0
    for name, sub in subs.items():
        base = [name] + ["x" for a in sub._actions if not a.option_strings]
        base += [word for a in sub._actions if a.required and a.option_strings for word in (a.option_strings[0], "o")]
        for action in sub._actions:
            if action.type is _floats:
                n = action.nargs if isinstance(action.nargs, int) else 1
                args = parser.parse_args(base + [action.option_strings[0], *["-1.5,0,-2e-3"] * n])
                value = getattr(args, action.dest)
                assert (value if n > 1 else [value]) == [[-1.5, 0.0, -0.002]] * n, (name, action.dest)
                checked += 1
    assert checked >= 15


def test_negative_values_reach_the_solver(capsys, rowc):
    import cdpr

    assert main(["solve", "rowc", "--force", "-30,0,0", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["wrench"] == [-30.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    np.testing.assert_array_equal(out["tensions"], cdpr.solve(rowc, rowc.home_pose, [-30, 0, 0, 0, 0, 0]).tensions)
    assert main(["solve", "rowc", "--wrench", "-5,0,0,0,0,0", "--method", "qp", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["wrench"][0] == -5.0


@pytest.mark.parametrize("argv, fragment", [
    (["solve"], "the following arguments are required: robot"),
    (["solve", "rowc", "--colour", "red"], "unrecognized arguments: --colour red"),
    (["solve", "rowc", "--force"], "argument --force: expected one argument"),
    (["solve", "rowc", "--method", "fast"], "argument --method: invalid choice: 'fast'"),
    (["workspace", "rowc", "--grid", "1.5,3,3", "--out", "w"], "argument --grid: expected whole numbers >= 1"),
    (["workspace", "rowc", "--grid", "-1,3,3", "--out", "w"], "got '-1,3,3'"),
    (["study", "x.yaml", "--threads", "0", "--out", "w"], "argument --threads: expected a whole number >= 1, got '0'"),
    ([], "the following arguments are required: command"),
])
def test_usage_errors_are_one_line(capsys, argv, fragment):
    with pytest.raises(SystemExit) as e:
        main(argv)
    err = capsys.readouterr().err
    assert e.value.code == 2 and err.startswith("cdpr: error: ") and err.count("\n") == 1 and fragment in err, err


def test_messages_print_numbers_plainly(capsys, tmp_path):
    err = _err(capsys, ["solve", "rowc", "--method", "gradient", "--option", "max_iterations=-1"])
    assert "got -1" in err and "-1.0" not in err
    err = _err(capsys, ["workspace", "rowc", "--lower", "5,5.14,5", "--out", str(tmp_path / "ws")])
    assert "np." not in err and "(3.0, 0.56, 1.5)" in err  # the frame's corner, numpy numbers
    err = _err(capsys, ["workspace", "rowc", "--inset", "-1", "--out", str(tmp_path / "ws")])
    assert err == ("cdpr: error: --inset: expected 0 to 0.21 m (half the frame's extent along y, 0.42 m), got -1.0"), err
    err = _err(capsys, ["simulate", "rowc", "--winch", "drum_radius=-1", "--out", str(tmp_path / "run")])
    assert err == "cdpr: error: --winch drum_radius: must be a finite number > 0 (m)", err
    err = _err(capsys, ["simulate", "rowc", "--duration", "-1", "--out", str(tmp_path / "run")])
    assert err == "cdpr: error: --duration: expected a finite number of seconds > 0, got -1"


def test_no_progress_bar_on_a_stderr_that_is_not_a_terminal(capsys, tmp_path):
    assert main(["simulate", "rowc", "--duration", "2", "--out", str(tmp_path / "run")]) == 0
    assert main(["workspace", "planar5", "--grid", "5,5", "--out", str(tmp_path / "ws")]) == 0
    err = capsys.readouterr().err
    assert "[#" not in err and "\r" not in err, err


def test_sizes_beyond_memory_are_refused_before_the_work(capsys, tmp_path):
    err = _err(capsys, ["simulate", "rowc", "--duration", "1e9", "--out", str(tmp_path / "run")])
    assert err.startswith("cdpr: error: --duration: a 1e+09 s run (1e+12 control ticks) needs about ") and \
        "of memory" in err
    err = _err(capsys, ["workspace", "rowc", "--grid", "100000,100000,100000", "--out", str(tmp_path / "ws")])
    assert err.startswith("cdpr: error: --grid: a grid of 1e+15 positions needs about ")
    config = tmp_path / "big.yaml"
    config.write_text("robot: rowc\npositions: {frame: {points: [100000, 100000, 100000]}}\n")
    err = _err(capsys, ["study", str(config), "--out", str(tmp_path / "st")])
    assert "a study of 1e+15 cases needs about" in err
    assert not (tmp_path / "run").exists() and not (tmp_path / "ws").exists() and not (tmp_path / "st").exists()
    # a run that fits is not refused: an hour of simulated time is 3.6e6 ticks of a few hundred bytes
    from cdpr._cli_base import check_memory

    check_memory(3.6e6 * 400, "--duration", "an hour")


def _interrupted(argv, ready, tmp_path):
    """``cdpr argv`` in a process of its own, sent SIGINT once ``ready()`` says so."""
    proc = subprocess.Popen([sys.executable, "-m", "cdpr", *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, cwd=tmp_path)
    import time

    deadline = time.monotonic() + 120
    while proc.poll() is None and not ready() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert proc.poll() is None, "it finished before it could be interrupted"
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    return proc.returncode, out, err


def test_ctrl_c_prints_one_line_says_what_was_kept_and_exits_130(tmp_path):
    import xarray as xr

    config = tmp_path / "s.yaml"
    config.write_text("robot: rowc\npositions: {frame: {points: [24, 4, 16], inset: 0.05}}\n"
                      "axes: {t_max: [150, 200, 250, 300]}\nwrenches: [0, 12.5, 0, 0, 0, 0]\n"
                      "quantities: [rule_gap]\nchunk_cases: 64\n")
    store = tmp_path / "out" / "study.zarr"

    def chunks_done():
        try:
            return int(xr.open_zarr(store, consolidated=False).chunk_done.values.sum()) >= 2
        except Exception:  # noqa: BLE001 - not there yet
            return False

    code, out, err = _interrupted(["study", str(config), "--out", "out", "--threads", "1"], chunks_done, tmp_path)
    lines = [line for line in err.splitlines() if line.strip() and not line.startswith(("Running cmake", "ninja",
                                                                                        "-- "))]
    assert code == 130 and "Traceback" not in err, err
    assert lines == [f"cdpr: interrupted: the chunks finished so far are kept in out/study.zarr; the same command "
                     "resumes from them"], err
    resumed = subprocess.run([sys.executable, "-m", "cdpr", "study", str(config), "--out", "out", "--json"],
                             capture_output=True, text=True, cwd=tmp_path, check=True)
    assert json.loads(resumed.stdout[resumed.stdout.index("{"):])["skipped"] >= 2

    # the run is long; SIGINT once it has printed that it started
    proc = subprocess.Popen([sys.executable, "-m", "cdpr", "simulate", "rowc", "--duration", "300", "--out", "run"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    for line in proc.stdout:
        if line.startswith("simulating"):
            break
    import time

    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130 and "Traceback" not in err, err
    assert err.strip().splitlines()[-1] == "cdpr: interrupted: nothing was written to run (a run writes its files " \
                                           "when it ends)"


def test_ctrl_c_during_reproduce(capsys, tmp_path, monkeypatch):
    import cdpr.reproduce

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(cdpr.reproduce, "run", interrupted)
    assert main(["reproduce", "--quick", "--out", str(tmp_path / "r")]) == 130
    assert capsys.readouterr().err.strip() == f"cdpr: interrupted: the figures and tables written so far are kept " \
                                              f"in {tmp_path / 'r'}"


def test_explore_binds_before_it_prints_its_url(tmp_path):
    pytest.importorskip("uvicorn", reason="the explore extra is not installed")
    import socket
    import urllib.request

    proc = subprocess.Popen([sys.executable, "-m", "cdpr", "explore", "planar5", "--port", "0"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        line = next(line for line in proc.stdout if line.startswith("cdpr explore:"))
        port = int(line.split("http://127.0.0.1:")[1].split("/")[0])
        assert port > 0  # the port the system gave, not 0
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/robot", timeout=30) as response:
            assert json.loads(response.read())["name"] == "planar5"
    finally:
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    assert proc.returncode == 0 and "Traceback" not in err, err
    with socket.create_server(("127.0.0.1", 0)) as busy:
        port = busy.getsockname()[1]
        run = subprocess.run([sys.executable, "-m", "cdpr", "explore", "--port", str(port)], capture_output=True,
                             text=True, timeout=60)
    assert run.returncode == 2 and "http://" not in run.stdout, run.stdout
    assert run.stderr.strip().splitlines()[-1] == (f"cdpr: error: --host 127.0.0.1 --port {port}: cannot serve there "
                                                   "(Address already in use)")


def test_option_ranges_are_checked_by_the_method_tables(capsys, rowc, tmp_path):
    import cdpr

    with pytest.raises(ValueError) as python:
        cdpr.solve(rowc, rowc.home_pose, np.zeros(6), "sotda", nu=5.0)
    err = _err(capsys, ["workspace", "rowc", "--grid", "3,3,3", "--nu", "5", "--quantity", "directional_displacement_is",
                        "--force", "0,10,0", "--out", str(tmp_path / "ws")])
    assert err == f"cdpr: error: --nu: {python.value}"
    assert _err(capsys, ["polygon", "rowc", "--nu", "0.5,2"]) == f"cdpr: error: --nu 2: {python.value}".replace("5", "2")
    assert main(["polygon", "rowc", "--nu", "0,1", "--json"]) == 0  # the ends of the range are in it
    capsys.readouterr()


def test_view_names_the_file_it_writes_and_says_singular_as_solve_does(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    err = _err(capsys, ["view", "rowc", "--out", "noext"])
    assert err == "cdpr: error: --out noext: give a file name ending in .png, .svg, .pdf (the figure's format)"
    assert not list(tmp_path.iterdir())
    assert main(["view", "rowc", "--out", "r.svg"]) == 0
    assert "wrote r.svg" in capsys.readouterr().out and (tmp_path / "r.svg").stat().st_size > 1000
    rowc = __import__("cdpr").load_robot("rowc")
    pose = ",".join(f"{v:.17g}" for v in np.r_[rowc.exit_points[0] - rowc.anchor_points[0], 0, 0, 0])
    err_solve = _err(capsys, ["solve", "rowc", "--pose", pose], 1)
    for extra in ([], ["--no-tensions"]):
        err_view = _err(capsys, ["view", "rowc", "--pose", pose, "--out", "s.png", *extra], 1)
        assert err_view.count("\n") == 0 and err_view.endswith("(no figure written)")
        assert "singular" in err_view or "zero length" in err_view
    assert err_view.startswith(err_solve.split(": singular")[0])
    assert _err(capsys, ["view", "rowc", "--pose", pose, "--out", "s.png"], 1) == err_solve + " (no figure written)"
    assert not (tmp_path / "s.png").exists()


def test_angles_above_two_pi_are_warned_about_and_every_help_line_gives_units(capsys):
    assert main(["solve", "rowc", "--pose", "1.5,0.35,0.59,0,0,90", "--json"]) == 1
    err = capsys.readouterr().err
    assert "cdpr: warning: --pose: psi = 90 rad is more than 2 pi (angles are in radians; 90 degrees would be " \
           "1.5708)" in err
    assert main(["solve", "rowc", "--pose", "1.5,0.35,0.59,0,0,0.05", "--json"]) == 0
    assert "warning" not in capsys.readouterr().err
    assert main(["show", "planar5", "--pose", "0.5,0.5,-7", "--json"]) == 0
    assert "--pose: theta = -7 rad" in capsys.readouterr().err
    # every option that takes numbers says their unit (or that they have none)
    from cdpr._cli_base import _floats

    parser, subs = _subcommands()
    unit = re.compile(r"\b(N|N m|m|rad|s)\b|no unit|SI units")
    for name, sub in subs.items():
        for action in sub._actions:
            if action.type in (float, _floats) and action.dest not in ("port",):
                assert unit.search(action.help or ""), (name, action.dest, action.help)


def test_convert_keeps_the_input_asks_before_replacing_and_takes_tensions(capsys, tmp_path, rowc):
    import cdpr
    from cdpr.mujoco import to_mjcf

    mine = tmp_path / "mine.yaml"
    mine.write_text("# my comments\n" + (Path(cdpr.__file__).parent / "model" / "models" / "rowc.yaml").read_text())
    before = mine.read_text()
    assert _err(capsys, ["convert", str(mine), str(mine)]) == f"cdpr: error: OUT {mine}: is IN itself; write the " \
                                                              "conversion to another file"
    assert mine.read_text() == before
    out = tmp_path / "out.yaml"
    out.write_text("keep me")
    assert _err(capsys, ["convert", str(mine), str(out)]) == f"cdpr: error: OUT {out}: exists (--force replaces it)"
    assert out.read_text() == "keep me"
    assert main(["convert", str(mine), str(out), "--force"]) == 0
    assert cdpr.load_robot(out).n_cables == 8
    for flags in (["--pose", "1.5,0.35,0.59,0,0,0"], ["--winches"], ["--tensions", "1"], ["--method", "qp"]):
        err = _err(capsys, ["convert", "rowc", str(tmp_path / "r.yaml"), *flags])
        assert err == f"cdpr: error: {flags[0]}: only for a MuJoCo model (OUT ending in .xml, or --to mjcf)"
    pose = np.array([1.4, 0.35, 0.6, 0, 0, 0.05])
    tensions = cdpr.solve(rowc, pose, np.zeros(6), "qp").tensions
    pose_text = ",".join(f"{v:.17g}" for v in pose)
    assert main(["convert", "rowc", str(tmp_path / "qp.xml"), "--pose", pose_text, "--method", "qp"]) == 0
    assert (tmp_path / "qp.xml").read_text() == to_mjcf(rowc, pose, tensions) + "\n"
    given = ",".join(f"{v:.17g}" for v in tensions + 5.0)
    assert main(["convert", "rowc", str(tmp_path / "t.xml"), "--pose", pose_text, "--tensions", given]) == 0
    assert (tmp_path / "t.xml").read_text() == to_mjcf(rowc, pose, tensions + 5.0) + "\n"
    assert "expected 8 values (one per cable), got 2" in _err(capsys, ["convert", "rowc", str(tmp_path / "u.xml"),
                                                                      "--tensions", "1,2"])
    capsys.readouterr()


def test_tensions_given_on_the_command_line_are_finite_pulls(capsys, tmp_path):
    assert _err(capsys, ["show", "rowc", "--tension", "-5"]) == \
        "cdpr: error: --tension: cable 1's tension -5 N is not a finite number >= 0 (a cable only pulls)"
    assert "cable 3's tension nan N" in _err(capsys, ["show", "rowc", "--tensions", "1,1,nan,1,1,1,1,1"])
    assert "cable 2's tension -1 N" in _err(capsys, ["convert", "rowc", str(tmp_path / "r.xml"),
                                                     "--tensions", "1,-1,1,1,1,1,1,1"])
    assert main(["show", "rowc", "--tension", "0", "--json"]) == 0  # slack cables: K_a = 0, still a stiffness
    assert json.loads(capsys.readouterr().out)["tensions"] == [0.0] * 8
