"""The ``cdpr`` command line.

    cdpr models                              list the shipped robot models
    cdpr show ROBOT [--pose ...] [--tension T | --tensions ...] [--json]
                                             cable lengths, wrench matrix, stiffness and winches at a pose
    cdpr solve ROBOT [--pose ...] [--wrench W | --force F] [--method M] [--nu NU] [--mode MODE]
                     [--direction D] [--option KEY=VALUE ...] [--json]
                                             cable tensions by a tension distribution method
    cdpr polygon ROBOT [--pose ...] [--wrench W | --force F] [--plot FILE.png|.svg] [--json]
                                             the feasible set (polygon: vertices, barycenter, SO point)
    cdpr view ROBOT [--pose ...] [--wrench W | --force F] [--method M] [--no-tensions] [--out FIG]
                                             the robot in 3-D, cables coloured by tension
    cdpr bench [--quick] [--json FILE] [--markdown FILE]
                                             every solver timed beside generic QP/LP solvers
    cdpr explore [ROBOT] [--host H] [--port N] [--open]
                                             a local web page: the robot, polygon and tensions, live
    cdpr simulate ROBOT [--path START END | --hold POSE] --duration T [--wrench W | --force F | --water-jet N]
                  [--method M] [--nu NU] [--option KEY=VALUE ...] [--winch KEY=VALUE,...] [--run-anyway] --out DIR
                                             closed-loop simulation, logs and figures
    cdpr reproduce [--out DIR] [--study S] [--quick]
    cdpr convert IN OUT [--from F] [--to F] [--cables XML] [--force]
                 [--pose ...] [--tensions ... | --method M] [--winches]
                                             a robot between robot files, CASPR, WireX and MuJoCo (MJCF)
    cdpr workspace ROBOT [--points N | --grid NX,NY,NZ] [--wrench W | --force F | --box LO HI]
                   [--quantity Q ...] [--scheduler S] [--table FILE.csv|.parquet] --out DIR
                                             the wrench-feasible workspace and maps of its quantities
    cdpr study CONFIG.yaml [--scheduler S] [--threads N] [--table FILE.csv|.parquet] --out DIR
                                             a study: a product of axes, on every core or a Dask cluster

Wrenches follow one rule (cdpr.patterns): ``--wrench`` takes the pattern's n coordinates or 6
values [fx, fy, fz, mx, my, mz] with zeros where the pattern cannot take them; ``--force`` takes
[fx, fy, fz] in F_b. Values may start with a minus sign; poses are in m and rad. Exit status: 0
when everything was ok, 1 when the result is not (an infeasible or singular pose, a simulation
with events), 2 for a usage error (one line), 130 when interrupted (Ctrl-C).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import textwrap
import warnings
from dataclasses import asdict
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from cdpr import _core
from cdpr.model.robot import Robot, load_robot, shipped_models
from cdpr.model.robot_file import RobotFileError
from cdpr.tension.feasible import feasible_set
from cdpr.tension.solve import METHODS, SOTDA_MODES, TensionDistribution, method_options
from cdpr.model.winch import WinchParameters
from cdpr.sim.simulate import PLANTS
from cdpr._cli_base import (CliError, CliParser, _floats, _output_folder, _warn_angles, _wrench, _writable_file,
                            check_memory)


def _assignments(text: str) -> list[tuple[str, str]]:
    """KEY=VALUE pairs separated by commas ("torque_limit=10,drum_radius=0.05")."""
    pairs = []
    for part in text.split(","):
        key, sep, value = part.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise argparse.ArgumentTypeError(f"expected KEY=VALUE[,KEY=VALUE...], got {text!r}")
        pairs.append((key.strip(), value.strip()))
    return pairs


def _option(text: str) -> tuple[str, str]:
    key, sep, value = text.partition("=")
    if not sep or not key.strip() or not value.strip():
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    return key.strip(), value.strip()


def _option_value(value: str) -> Any:
    """A --option value: true/false, a number, a list of numbers, else the text (a mode name)."""
    if value.lower() in ("true", "false"):
        return value.lower() == "true"
    try:
        return int(value)  # an integer option's value stays an integer (and its messages print it so)
    except ValueError:
        pass
    try:
        numbers = _floats(value)
    except argparse.ArgumentTypeError:
        return value
    return numbers[0] if len(numbers) == 1 else numbers


def _matrix(a: np.ndarray, fmt: str = "{:12.5g}") -> str:
    return "\n".join("  " + " ".join(fmt.format(v) for v in row) for row in np.atleast_2d(a))


def _checked_pose(robot: Robot, values: Sequence[float], flag: str) -> np.ndarray:
    """A pose of the robot's pattern from a flag's values: its size, finite, and not so far away
    that its cable lengths overflow."""
    q = np.asarray(values, dtype=float)
    names = robot.pattern.coordinate_names
    if q.shape != (robot.dof,):
        raise CliError(f"{flag}: motion pattern {robot.motion_pattern} takes {robot.dof} coordinates "
                       f"[{', '.join(names)}], got {q.size}")
    bad = np.flatnonzero(~np.isfinite(q))
    if bad.size:
        raise CliError(f"{flag}: {names[bad[0]]} is not a finite number ({q[bad[0]]})")
    _warn_angles(robot.motion_pattern, q, flag)
    try:
        robot.cable_lengths(q)
    except ValueError as e:  # overflowing lengths are a bad pose; a zero-length cable is a singular one
        if "overflow" in str(e):
            raise CliError(f"{flag}: {e}") from None
    return q


def _pose(robot: Robot, args: argparse.Namespace) -> np.ndarray:
    return np.array(robot.home_pose) if args.pose is None else _checked_pose(robot, args.pose, "--pose")


# The flags whose numbers reach a solve, as an error that comes from them names them.
_INPUT_FLAGS = (("pose", "--pose"), ("hold", "--hold"), ("path", "--path"), ("wrench", "--wrench"),
                ("force", "--force"), ("water_jet", "--water-jet"), ("direction", "--direction"))


def _inputs(args: argparse.Namespace) -> str:
    """The input flags given (\"--pose / --force\"), or the robot's home pose when none was."""
    given = [flag for key, flag in _INPUT_FLAGS if getattr(args, key, None) is not None]
    return " / ".join(given) or f"robot {args.robot} at its home pose"


def _solved(args: argparse.Namespace, solve: Any, *call: Any, **options: Any) -> Any:
    """``solve(*call, **options)`` with an error from the numbers (a wrench that overflows)
    naming the flags that gave them."""
    try:
        return solve(*call, **options)
    except ValueError as e:
        raise CliError(f"{_inputs(args)}: {e}") from None


def _tda_options(robot: Robot, args: argparse.Namespace) -> dict[str, Any]:
    """The method's options from --nu, --mode, --direction and --option, each checked against the
    method's option table (cdpr.method_options), the same as in Python."""
    options: dict[str, Any] = {}
    for key in ("nu", "mode", "direction"):
        value = getattr(args, key, None)
        if value is not None:
            options[key] = value
    for key, value in getattr(args, "option", None) or []:
        if key in options:
            raise CliError(f"--option {key}: given twice")
        options[key] = _option_value(value)
    allowed = method_options(args.method)
    unknown = [key for key in options if key not in allowed]
    if unknown:
        flag = {"nu": "--nu", "mode": "--mode", "direction": "--direction"}
        names = ", ".join(flag.get(k, f"--option {k}") for k in unknown)
        raise CliError(f"{names}: not an option of method {args.method} (its options: {', '.join(allowed) or 'none'})")
    return options


def _strict(value: Any) -> Any:
    """JSON has no NaN or infinity: a number that is not finite (a barycenter that does not exist
    at a singular pose) is written as null."""
    if isinstance(value, float):
        return value if np.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _strict(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_strict(v) for v in value]
    return value


def _dump(out: dict) -> None:
    json.dump(_strict(out), sys.stdout, indent=1, allow_nan=False)
    print()


def cmd_show(args: argparse.Namespace) -> int:
    robot = load_robot(args.robot)
    pose = _pose(robot, args)
    if args.tensions is not None:
        t = _cable_values(robot, args.tensions, "--tensions")
    else:
        t = _cable_values(robot, [args.tension] * robot.n_cables, "--tension")
    lengths = robot.cable_lengths(pose)
    W = robot.wrench_matrix(pose)
    K_p, K_a, K_g = robot.stiffness(pose, t, parts=True)
    K = K_p + K_a + K_g
    if args.json:
        _dump({"robot": robot.name, "pose": pose.tolist(), "tensions": t.tolist(), "cable_lengths": lengths.tolist(),
               "wrench_matrix": W.tolist(), "gravity_wrench": robot.gravity_wrench(pose).tolist(),
               "stiffness": K.tolist(), "stiffness_passive": K_p.tolist(), "stiffness_active": K_a.tolist(),
               "stiffness_gravity": K_g.tolist(), "winch": robot.winch.as_dict(),
               "winch_max_tension": robot.winch.max_tension})
        return 0
    print(robot)
    print(f"\nPose: {np.array2string(pose, precision=4)}")
    print("\nCable lengths l_i (m):")
    print(_matrix(lengths))
    print(f"\nWrench matrix W ({W.shape[0]} x {W.shape[1]}):")
    print(_matrix(W, "{:9.4f}"))
    print(f"\nGravity wrench w_g: {np.array2string(robot.gravity_wrench(pose), precision=4)}")
    tension_text = f"all {t[0]:g} N" if np.all(t == t[0]) else np.array2string(t, precision=4) + " N"
    print(f"\nStiffness K = K_p + K_a + K_g at tensions {tension_text} (SI units):")
    print(_matrix(K))
    print(f"\n|K_p| = {_norm(K_p):.6g}, |K_a| = {_norm(K_a):.6g}, |K_g| = {_norm(K_g):.6g} (Frobenius norms)")
    w = robot.winch
    print(f"\nWinches: drum radius {w.drum_radius:g} m, gear ratio {w.gear_ratio:g}, torque limit {w.torque_limit:g} N m, "
          f"speed limit {w.speed_limit:g} rad/s: at most {w.max_tension:.4g} N per cable")
    return 0


def _norm(a: np.ndarray) -> float:
    """The Frobenius norm, scaled first so that squaring large entries does not overflow."""
    scale = float(np.abs(a).max())
    return scale * float(np.linalg.norm(a / scale)) if scale > 0 else 0.0


def _close(fig: Any) -> None:
    import matplotlib.pyplot as plt

    plt.close(fig)


def _table(header: Sequence[str], rows: list[Sequence[Any]]) -> str:
    cells = [[str(h) for h in header]] + [[f"{v:.4f}" if isinstance(v, float) else str(v) for v in r] for r in rows]
    widths = [max(len(row[c]) for row in cells) for c in range(len(header))]
    lines = ["  ".join(cell.rjust(w) for cell, w in zip(row, widths)) for row in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def _not_ok(robot: Robot, pose: np.ndarray, status: str, message: str) -> None:
    """The one line every command prints for a result that is not ok (singular, infeasible, ...)."""
    print(f"cdpr: {robot.name} at pose {np.array2string(pose, precision=4)}: {message or status}", file=sys.stderr)


def cmd_solve(args: argparse.Namespace) -> int:
    robot = load_robot(args.robot)
    pose, wrench = _pose(robot, args), _wrench(robot, args)
    options = _tda_options(robot, args)
    tda = TensionDistribution(robot)
    tda.checked_settings(args.method, options)  # an option's error names the option
    sol = _solved(args, tda.solve, pose, wrench, args.method, **options)
    code = 0 if sol.status == "ok" else 1
    if args.json:
        out = {"robot": robot.name, "method": sol.method, "status": sol.status, "message": sol.message,
               "pose": pose.tolist(), "wrench": wrench.tolist(), "tensions": sol.tensions.tolist(),
               "residual": sol.residual, "bound_violation": sol.bound_violation, "iterations": sol.iterations}
        if sol.sotda is not None:
            out.update(nu=options.get("nu", 0.0), mode=options.get("mode", "vertices"),
                       direction=sol.sotda.direction.tolist(), tensions_so=sol.sotda.tensions_so.tolist(),
                       tensions_bary=sol.sotda.tensions_bary.tolist(), displacement=sol.sotda.displacement_is.tolist(),
                       displacement_so=sol.sotda.displacement_so.tolist(), displacement_bary=sol.sotda.displacement_bary.tolist(),
                       directional_displacement=sol.sotda.directional_displacement_is,
                       directional_displacement_so=sol.sotda.directional_displacement_so,
                       directional_displacement_bary=sol.sotda.directional_displacement_bary,
                       small_wrench=sol.sotda.small_wrench.tolist(), small_wrench_assumed=sol.sotda.small_wrench_assumed)
        if sol.margin is not None:
            out["margin"] = sol.margin
        _dump(out)
        return code
    if sol.status == "singular":
        _not_ok(robot, pose, sol.status, sol.message)
        return code
    print(f"{robot.name}: method {sol.method}, status {sol.status}, |W t - f| = {sol.residual:.2e}, "
          f"bound violation {sol.bound_violation:.2e} N, {sol.iterations} iterations")
    if sol.message:
        print(f"  {sol.message}")
    if sol.sotda is None:
        rows = [[name, t, lo, hi] for name, t, lo, hi in zip(robot.cable_names, sol.tensions, robot.t_min, robot.t_max)]
        print(_table(["cable", "tension (N)", "t_min", "t_max"], rows))
    else:
        nu = options.get("nu", 0.0)
        rows = [[name, ti, so, ba, lo, hi] for name, ti, so, ba, lo, hi in
                zip(robot.cable_names, sol.tensions, sol.sotda.tensions_so, sol.sotda.tensions_bary, robot.t_min, robot.t_max)]
        print(_table(["cable", f"t_IS (nu={nu:g})", "t_SO", "t_bary", "t_min", "t_max"], rows))
        d = np.array2string(sol.sotda.direction, precision=3)
        print(f"d^T dp along d = {d}: IS {sol.sotda.directional_displacement_is * 1e3:.4f} mm, SO {sol.sotda.directional_displacement_so * 1e3:.4f} mm, barycenter "
              f"{sol.sotda.directional_displacement_bary * 1e3:.4f} mm (mode {options.get('mode', 'vertices')}"
              f"{', fallback to all vertices' if sol.sotda.fallback_used else ''})")
        if sol.sotda.small_wrench_assumed:
            print(f"dw_e: no external wrench and no --option small_wrench=..., so 1 N along d was assumed "
                  f"({np.array2string(sol.sotda.small_wrench, precision=3)})")
    if sol.margin is not None:
        print(f"margin to the nearest limit: {sol.margin:.4f} N")
    return code


# The figure formats the commands write (matplotlib's, by the file's suffix).
_FIGURE_SUFFIXES = (".png", ".svg", ".pdf")


def _figure_file(path: str, flag: str) -> Path:
    """A figure's file: writable, and named for a format it is written in (matplotlib would add
    .png to a name without one, and write a file the command did not name)."""
    p = _writable_file(path, flag)
    if p.suffix.lower() not in _FIGURE_SUFFIXES:
        raise CliError(f"{flag} {path}: give a file name ending in {', '.join(_FIGURE_SUFFIXES)} (the figure's format)")
    return p


def cmd_polygon(args: argparse.Namespace) -> int:
    robot = load_robot(args.robot)
    pose, wrench = _pose(robot, args), _wrench(robot, args)
    plot = _figure_file(args.plot, "--plot") if args.plot else None
    nu = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9] if args.nu is None else args.nu
    tda = TensionDistribution(robot)
    for value in nu:  # each IS point's nu, checked by SOTDA's option table as a solve checks it
        try:
            tda.checked_settings("sotda", {"nu": value})
        except ValueError as e:
            raise CliError(f"--nu {value:g}: {e}") from None
    if plot is not None and robot.redundancy != 2:
        raise CliError(f"--plot: the figure is of a feasible polygon (redundancy 2); robot {robot.name} has "
                       f"{robot.n_cables} cables for {robot.dof} degrees of freedom (redundancy {robot.redundancy})")
    fs = _solved(args, feasible_set, robot, pose, wrench)
    if args.json:
        out = {"robot": robot.name, "status": fs.status, "message": fs.message, "redundancy": robot.redundancy,
               "vertices": fs.vertices.tolist(), "tensions": fs.tensions.tolist(),
               "barycenter": fs.barycenter.tolist(), "barycenter_tensions": fs.barycenter_tensions.tolist(),
               "t0": fs.t0.tolist(), "N": fs.N.tolist()}
        if fs.shape:
            out.update(shape=fs.shape, area=fs.area, active_cables=(fs.active + 1).tolist(), bounds=fs.bounds.tolist())
        _dump(out)
    elif fs.status == "singular":
        _not_ok(robot, pose, fs.status, fs.message)
        return 1
    else:
        what = {1: "segment", 2: f"{fs.shape}"}.get(robot.redundancy, f"{robot.redundancy}-D polytope")
        area = f", area {fs.area:.6g} N^2" if fs.shape else ""
        print(f"{robot.name}: feasible set (redundancy {robot.redundancy}) is "
              f"{'empty' if fs.is_empty else 'a ' + what}, {len(fs.vertices)} vertices{area}")
        if fs.message:
            print(f"  {fs.message}")
        lam = [f"lam_{j + 1}" for j in range(robot.redundancy)]
        if fs.shape:
            rows = [[k + 1, *v, f"{a[0] + 1} {b[0]} / {a[1] + 1} {b[1]}"]
                    for k, (v, a, b) in enumerate(zip(fs.vertices, fs.active, fs.bounds))]
            header = ["vertex", *lam, "cables at bounds"]
        else:
            rows = [[k + 1, *v] for k, v in enumerate(fs.vertices)]
            header = ["vertex", *lam]
        if rows:
            print(_table(header, rows))
            print(f"barycenter lam = {np.array2string(fs.barycenter, precision=4)}, tensions "
                  f"{np.array2string(fs.barycenter_tensions, precision=3)} N")
    if plot is not None:  # an empty polygon: the least-violating tensions against the limits
        from cdpr.plots import plot_polygon

        fig = plot_polygon(robot, pose, wrench, nu=nu, direction=args.direction)
        fig.savefig(plot, dpi=150)
        _close(fig)
        print(f"saved {plot}", file=sys.stderr if args.json else sys.stdout)
    return 0 if fs.status == "ok" else 1


def _winch(robot: Robot, pairs: list[tuple[str, str]] | None) -> Robot:
    if not pairs:
        return robot
    fields = robot.winch.as_dict()
    for key, value in pairs:
        if key not in fields:
            raise CliError(f"--winch {key}: not a winch parameter (expected one of {', '.join(fields)})")
        try:
            fields[key] = float(value)
        except ValueError:
            raise CliError(f"--winch {key}: expected a number, got {value!r}") from None
    try:
        return robot.replace(winch=WinchParameters(**fields))
    except ValueError as e:  # "rowc.replace: winch.drum_radius: ..." -> named as the option was given
        raise CliError(str(e).split(": ", 1)[-1].replace("winch.", "--winch ", 1)) from None


def _check_log_size(robot: Robot, duration: float) -> None:
    """--duration: a usage error when the run's log (every control tick: time, poses, tensions,
    torques, ...) would not fit in memory."""
    ticks = duration * _core.SimulationSettings().control_rate  # the control loop's rate, Hz (the core's default)
    # per tick: time, 3 poses of n, 4 cable vectors of m (tensions, commands, l0, torques), the
    # slack flags and the status; the trajectory's pose, twist and acceleration beside it
    per_tick = 8 * (1 + 6 * robot.dof + 4 * robot.n_cables) + robot.n_cables + 8
    check_memory(ticks * per_tick, "--duration", f"a {duration:g} s run ({ticks:.3g} control ticks)")


def cmd_simulate(args: argparse.Namespace) -> int:
    from cdpr.sim import trajectory
    from cdpr.sim.external import ExternalWrench
    from cdpr.sim.settings import ControllerSettings, SimulationSettings
    from cdpr.sim.simulate import InfeasiblePathError, SimulationWarning, simulate

    robot = _winch(load_robot(args.robot), args.winch)
    if not (args.duration > 0 and np.isfinite(args.duration)):
        raise CliError(f"--duration: expected a finite number of seconds > 0, got {args.duration:g}")
    _check_log_size(robot, args.duration)
    out = _output_folder(args.out, "--out")  # before the run: a bad folder fails now, not after it
    if args.path:
        start, end = (_checked_pose(robot, p, f"--path {which}") for p, which in zip(args.path, ("START", "END")))
        try:
            traj = trajectory.line(start, end, args.duration, law=args.law)
        except ValueError as e:
            raise CliError(f"--path / --duration: {e}") from None
        path_flag = "--path"
    else:
        hold = robot.home_pose if args.hold is None else _checked_pose(robot, args.hold, "--hold")
        traj = trajectory.hold(hold, args.duration)
        path_flag = "--hold" if args.hold is not None else f"robot {robot.name}'s home pose"
    if args.jet_axis is not None and args.water_jet is None:
        raise CliError("--jet-axis: goes with --water-jet")
    if args.water_jet is not None:
        if not (np.isfinite(args.water_jet) and args.water_jet >= 0):
            raise CliError(f"--water-jet: expected a finite number of newtons >= 0, got {args.water_jet}")
        try:
            wrench = ExternalWrench.water_jet(args.water_jet, axis=args.jet_axis)
        except ValueError as e:
            raise CliError(f"--jet-axis: {e}") from None
    elif args.force is not None or args.wrench is not None:
        wrench = ExternalWrench.constant(_wrench(robot, args))
    else:
        wrench = None
    options = _tda_options(robot, args)
    TensionDistribution(robot).checked_settings(args.method, options)  # an option's error names the option
    print(f"simulating {args.duration:g} s of {robot.name} ({args.method}, {args.feedback} feedback) ...", flush=True)

    def bar(fraction: float) -> None:  # a text progress bar on stderr
        done = int(40 * fraction)
        print(f"\r  [{'#' * done}{'.' * (40 - done)}] {100 * fraction:5.1f} %", end="" if fraction < 1 else "\n",
              file=sys.stderr, flush=True)

    show_bar = args.duration >= 2.0 and sys.stderr.isatty()  # (a bar is for a person at a terminal, not a log)
    args.kept = f"nothing was written to {out} (a run writes its files when it ends)"

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", SimulationWarning)
        try:
            settings = SimulationSettings(method=args.method, tda=options,
                                          controller=ControllerSettings(feedback=args.feedback),
                                          on_infeasible_path="warn" if args.run_anyway else "raise",
                                          progress=bar if show_bar else None)
            res = simulate(robot, traj, settings, wrench=wrench, plant=args.plant)
        except InfeasiblePathError as e:
            load = [flag for key, flag in _INPUT_FLAGS[3:6] if getattr(args, key, None) is not None]
            raise CliError(f"{path_flag}{' with ' + ' / '.join(load) if load else ''}: robot {robot.name} cannot "
                           f"follow it: {'; '.join(e.reasons)} (--run-anyway runs it anyway)") from None
        except ValueError as e:
            if str(e).startswith("trajectory: its duration"):
                raise CliError(f"--duration: {e}") from None
            raise CliError(f"{_inputs(args)}: {e}") from None
    res.to_csv(out / "result.csv")
    res.to_npz(out / "result.npz")
    for kind in ("tensions", "pose_error", "displacement"):
        fig = res.plot(kind)
        fig.savefig(out / f"{kind}.png", dpi=120)
        _close(fig)
    problems = [str(w.message) for w in caught if issubclass(w.category, SimulationWarning)]
    summary = {"robot": robot.name, "method": args.method, "duration": args.duration, "events": res.events,
               "event_log": [asdict(e) for e in res.event_log], "problems": problems,
               "max_position_error_mm": float(res.position_error_norm.max() * 1e3),
               "max_tension_N": float(res.tensions.max()), "min_tension_N": float(res.tensions.min())}
    (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(res.summary())
    for line in problems:
        print(f"cdpr: warning: {line}", file=sys.stderr)
    print(f"wrote {out}/result.csv, result.npz, summary.json and 3 figures")
    return 1 if problems else 0


def cmd_reproduce(args: argparse.Namespace) -> int:
    import time

    from cdpr.reproduce import STUDIES, run

    unknown = [s for s in args.study or [] if s not in STUDIES]
    if unknown:  # (checked here, not by argparse: building the parser must not import the studies)
        raise CliError(f"--study: unknown {', '.join(map(repr, unknown))} (expected one of {', '.join(STUDIES)})")
    _output_folder(args.out, "--out")
    args.kept = f"the figures and tables written so far are kept in {args.out}"
    start = time.perf_counter()
    studies = args.study or None
    print(f"reproducing the seed study ({', '.join(studies) if studies else 'all studies'}"
          f"{', quick' if args.quick else ''}) into {args.out} ...", flush=True)
    results = run(args.out, studies, quick=args.quick)
    print(f"done in {time.perf_counter() - start:.1f} s: {args.out}/report.md, report.html, results.json")
    if "map" in results:
        m = results["map"]
        print(f"  map: dp_y {m['dpy_min_mm']:.3f} to {m['dpy_max_mm']:.3f} mm (range {m['range_mm']:.3f} mm)")
    if "static" in results:
        s = results["static"]
        print(f"  static 30 N: model {s['model_mm'][0]:.2f} -> {s['model_mm'][-1]:.2f} mm "
              f"(-{s['reduction_pct'][-1]:.1f} %), closed loop {s['closed_loop_mm'][0]:.2f} -> {s['closed_loop_mm'][-1]:.2f} mm")
    return 0


# Formats by file name: what `cdpr convert` reads and writes (--from / --to override).
_READ_BY_SUFFIX = {".yaml": "yaml", ".yml": "yaml", ".wcrfx": "wirex", ".xml": "caspr"}
_WRITE_BY_SUFFIX = {".yaml": "yaml", ".yml": "yaml", ".xml": "mjcf"}


def _format(path: str, given: str | None, table: dict[str, str], flag: str) -> str:
    if given is not None:
        return given
    suffix = Path(path).suffix.lower()
    if not suffix and flag == "--from":
        return "yaml"  # a shipped model's name
    if suffix not in table:
        raise CliError(f"{flag}: cannot tell the format of {path!r} from its extension "
                       f"({', '.join(sorted(table))}); give {flag}")
    return table[suffix]


def _read_robot(path: str, fmt: str, cables: str | None) -> Robot:
    if fmt == "yaml":
        return load_robot(path)
    from cdpr import io

    if fmt == "wirex":
        return io.load_wirex(path)
    if cables is None:
        raise CliError("--cables: a CASPR model is two files: give the cables XML with --cables (IN is the bodies XML)")
    return io.load_caspr(path, cables)


def cmd_view(args: argparse.Namespace) -> int:
    robot = load_robot(args.robot)
    pose, wrench = _pose(robot, args), _wrench(robot, args)
    out = _figure_file(args.out or f"{robot.name}.png", "--out")
    tensions, note, code = None, "cables grey (--no-tensions)", 0
    if not args.no_tensions:
        options = _tda_options(robot, args)
        tda = TensionDistribution(robot)
        tda.checked_settings(args.method, options)
        sol = _solved(args, tda.solve, pose, wrench, args.method, **options)
        if sol.status == "singular":  # as solve says it, with its status; there is nothing to draw
            _not_ok(robot, pose, sol.status, f"{sol.message} (no figure written)")
            return 1
        if sol.status == "ok":
            tensions, note = sol.tensions, f"tensions by {args.method}, {sol.tensions.min():.1f} to {sol.tensions.max():.1f} N"
        else:
            _not_ok(robot, pose, sol.status, sol.message)
            note, code = f"cables grey: {sol.status}", 1
    from cdpr.plots import robot_3d

    try:
        fig = robot_3d(robot, pose, tensions)
    except ValueError as e:  # a singular pose, without a solve to say so (--no-tensions)
        _not_ok(robot, pose, "singular", f"{e} (no figure written)")
        return 1
    fig.savefig(out, dpi=130, metadata={"Date": None} if out.suffix == ".svg" else None)
    _close(fig)
    print(f"wrote {out} ({robot.name}, {note})")
    return code


def cmd_bench(args: argparse.Namespace) -> int:
    from cdpr.bench import markdown_table, run

    json_out = _writable_file(args.json, "--json") if args.json else None
    md_out = _writable_file(args.markdown, "--markdown") if args.markdown else None
    result = run(quick=args.quick, progress=lambda text: print(f"cdpr bench: {text}", file=sys.stderr, flush=True))
    table = markdown_table(result)
    print(table)
    if json_out is not None:
        json_out.write_text(json.dumps(_strict(result), indent=1) + "\n")
    if md_out is not None:
        md_out.write_text(table + "\n")
    return 0


def cmd_explore(args: argparse.Namespace) -> int:
    robot = load_robot(args.robot)
    if not 0 <= args.port <= 65535:
        raise CliError(f"--port: expected 0 to 65535, got {args.port}")
    try:
        from cdpr.explore.server import listening_socket, serve
    except ImportError as e:
        raise CliError(str(e)) from None
    try:  # bound before the URL is printed: a port in use is said now, and port 0 prints the port it got
        sock = listening_socket(args.host, args.port)
    except OSError as e:
        reason = os.strerror(e.errno) if e.errno else str(e)
        raise CliError(f"--host {args.host} --port {args.port}: cannot serve there ({reason})") from None
    try:
        serve(robot, args.host, args.port, open_browser=args.open, sock=sock)
    except ImportError as e:
        raise CliError(str(e)) from None
    except KeyboardInterrupt:
        pass
    finally:
        sock.close()
    return 0


# The options of a MuJoCo export, which no other output takes.
_MJCF_FLAGS = (("pose", "--pose"), ("tensions", "--tensions"), ("method", "--method"), ("winches", "--winches"))


def _same_file(a: str, b: str) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:  # one of them does not exist (or a shipped model's name)
        return False


def _convert_paths(args: argparse.Namespace, target: str) -> Path:
    """OUT, checked before anything is read: not an input, not an existing file without --force,
    and the MJCF options only for an MJCF output."""
    if target != "mjcf":
        given = [flag for key, flag in _MJCF_FLAGS if getattr(args, key) not in (None, False)]
        if given:
            raise CliError(f"{' / '.join(given)}: only for a MuJoCo model (OUT ending in .xml, or --to mjcf)")
    for flag, path in (("IN", args.input), ("--cables", args.cables)):
        if path is not None and _same_file(path, args.output):
            raise CliError(f"OUT {args.output}: is {flag} itself; write the conversion to another file")
    if Path(args.output).exists() and not args.force:
        raise CliError(f"OUT {args.output}: exists (--force replaces it)")
    return _writable_file(args.output, "OUT")


def _cable_values(robot: Robot, values: Sequence[float], flag: str) -> np.ndarray:
    """One tension per cable, N: finite and >= 0 (a cable only pulls)."""
    t = np.asarray(values, dtype=float)
    if t.shape != (robot.n_cables,):
        raise CliError(f"{flag}: expected {robot.n_cables} values (one per cable), got {t.size}")
    bad = np.flatnonzero(~(np.isfinite(t) & (t >= 0)))
    if bad.size:
        raise CliError(f"{flag}: cable {bad[0] + 1}'s tension {t[bad[0]]:g} N is not a finite number >= 0 (a cable "
                       "only pulls)")
    return t


def _mjcf_tensions(robot: Robot, pose: np.ndarray, args: argparse.Namespace) -> np.ndarray | None:
    """The MJCF cables' tensions: --tensions, or --method's at the pose under gravity, or None
    (the export's default, the barycenter's)."""
    if args.tensions is not None:
        return _cable_values(robot, args.tensions, "--tensions")
    if args.method is None:
        return None
    sol = TensionDistribution(robot).solve(pose, np.zeros(robot.dof), args.method)
    if sol.status != "ok":
        raise CliError(f"--method {args.method}: no tensions hold robot {robot.name} at this pose ({sol.status}: "
                       f"{sol.message})")
    return sol.tensions


def cmd_convert(args: argparse.Namespace) -> int:
    source = _format(args.input, args.from_format, _READ_BY_SUFFIX, "--from")
    target = _format(args.output, args.to_format, _WRITE_BY_SUFFIX, "--to")
    if args.cables is not None and source != "caspr":
        raise CliError("--cables: goes with a CASPR model (--from caspr)")
    out = _convert_paths(args, target)
    robot = _read_robot(args.input, source, args.cables)
    if target == "yaml":
        from cdpr import io

        io.save_yaml(robot, out)
    else:
        from cdpr.mujoco import to_mjcf

        pose = _pose(robot, args)
        tensions = _mjcf_tensions(robot, pose, args)
        try:
            out.write_text(to_mjcf(robot, pose, tensions, winches=args.winches) + "\n")
        except ValueError as e:
            raise CliError(f"OUT {args.output}: {e}") from None
    print(f"wrote {out} ({robot.name}, {source} -> {target})")
    return 0


def cmd_models(args: argparse.Namespace) -> int:
    for name in shipped_models():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            robot = load_robot(name)
        first = robot.description.splitlines()[0] if robot.description else ""
        print(f"{name:10s} {robot.n_cables} cables, {robot.motion_pattern:4s}  {textwrap.shorten(first, 80, placeholder=' ...')}")
    return 0


def _version() -> str:
    from cdpr import __version__
    return f"cdpr {__version__}"


# Units, as every help line that takes a pose states them.
_POSE_UNITS = "m for positions, rad for angles"


def build_parser() -> argparse.ArgumentParser:
    parser = CliParser(prog="cdpr", description="Cable-driven parallel robots: geometry, stiffness "
                       "and stiffness-oriented tension distribution.")
    parser.add_argument("--version", action="version", version=_version())
    sub = parser.add_subparsers(dest="command", required=True)
    robot_help = "a shipped model name (see 'cdpr models') or a robot YAML file"
    pose_help = f"pose in the pattern's coordinates ({_POSE_UNITS}; default: the home pose)"
    p = sub.add_parser("show", help="cable lengths, wrench matrix, stiffness and winches of a robot at a pose")
    p.add_argument("robot", help=robot_help)
    p.add_argument("--pose", type=_floats, help=pose_help)
    g = p.add_mutually_exclusive_group()
    g.add_argument("--tension", type=float, default=100.0, help="one tension for every cable (N, default 100)")
    g.add_argument("--tensions", type=_floats, help="one tension per cable (N)")
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    p.set_defaults(func=cmd_show)

    def wrench_options(p: argparse.ArgumentParser, group: Any) -> None:
        group.add_argument("--wrench", type=_floats, help="external wrench w_e (N, N m): the pattern's n coordinates, "
                           "or 6 values [fx, fy, fz, mx, my, mz] (default: zero; gravity is added)")
        group.add_argument("--force", type=_floats, help="external force [fx, fy, fz] at P, in F_b (N)")

    def method_arguments(p: argparse.ArgumentParser) -> None:
        p.add_argument("--method", default="sotda", choices=METHODS, help="the tension distribution method "
                       "(default sotda)")
        p.add_argument("--nu", type=float, help="SOTDA blend coefficient in [0, 1], no unit (default 0)")
        p.add_argument("--mode", choices=SOTDA_MODES, help="SOTDA candidates (default vertices)")
        p.add_argument("--direction", type=_floats, help="SOTDA direction d in F_b, no unit: only its direction "
                       "counts (default: the external force's direction, else the pattern's lateral axis)")
        p.add_argument("--option", action="append", type=_option, metavar="KEY=VALUE",
                       help="any other option of the method, in SI units (e.g. max_iterations=500, p=4); repeatable")

    for name, help_text in (("solve", "cable tensions by a tension distribution method"),
                            ("polygon", "the feasible set at a pose (and a plot of the polygon)")):
        p = sub.add_parser(name, help=help_text)
        p.add_argument("robot", help=robot_help)
        p.add_argument("--pose", type=_floats, help=pose_help)
        wrench_options(p, p.add_mutually_exclusive_group())
        p.add_argument("--json", action="store_true", help="print JSON instead of a table")
        if name == "solve":
            method_arguments(p)
            p.set_defaults(func=cmd_solve)
        else:
            p.add_argument("--direction", type=_floats, help="SOTDA direction d in F_b for the map, no unit (default: "
                           "the external force's direction, else the pattern's lateral axis)")
            p.add_argument("--plot", help="save a figure (.png, .svg or .pdf) with the d^T dp colour map")
            p.add_argument("--nu", type=_floats, help="IS points to mark, each in [0, 1], no unit (default 0, 0.1, "
                           "..., 0.9)")
            p.set_defaults(func=cmd_polygon)
    p = sub.add_parser("view", help="a 3-D figure of the robot at a pose, cables coloured by tension")
    p.add_argument("robot", help=robot_help)
    p.add_argument("--pose", type=_floats, help=pose_help)
    wrench_options(p, p.add_mutually_exclusive_group())
    method_arguments(p)
    p.add_argument("--no-tensions", action="store_true", help="draw the cables grey, without solving")
    p.add_argument("--out", help="the figure (.png, .svg or .pdf; default ROBOT.png)")
    p.set_defaults(func=cmd_view)
    p = sub.add_parser("bench", help="every solver timed beside the generic solvers a user would call instead")
    p.add_argument("--quick", action="store_true", help="fewer cases and rounds (a smoke run)")
    p.add_argument("--json", help="also write every record as JSON")
    p.add_argument("--markdown", help="also write the table as Markdown")
    p.set_defaults(func=cmd_bench)
    p = sub.add_parser("explore", help="a local web page to explore a robot's tension distribution live")
    p.add_argument("robot", nargs="?", default="rowc", help=robot_help + " (default rowc)")
    p.add_argument("--host", default="127.0.0.1", help="address to serve on (default 127.0.0.1: this machine only)")
    p.add_argument("--port", type=int, default=8050, help="port, 0 to 65535 (default 8050; 0: any free port)")
    p.add_argument("--open", action="store_true", help="open the page in a browser")
    p.set_defaults(func=cmd_explore)
    p = sub.add_parser("simulate", help="closed-loop simulation (PD + feedforward + TDA + winches)")
    p.add_argument("robot", help=robot_help)
    g = p.add_mutually_exclusive_group()
    g.add_argument("--path", nargs=2, type=_floats, metavar=("START", "END"), help="a straight line between two "
                   f"poses ({_POSE_UNITS})")
    g.add_argument("--hold", type=_floats, help=f"hold a pose ({_POSE_UNITS}; default: the home pose)")
    p.add_argument("--duration", type=float, default=2.0, help="s (default 2)")
    p.add_argument("--law", default="quintic", choices=("quintic", "trapezoidal"), help="the path's time law "
                   "(default quintic)")
    g = p.add_mutually_exclusive_group()
    wrench_options(p, g)
    g.add_argument("--water-jet", type=float, help="a water jet of this many newtons (N) along --jet-axis")
    p.add_argument("--jet-axis", type=_floats, help="the water jet's axis in F_p, no unit: only its direction counts "
                   "(default: the pattern's lateral axis, y for 3R3T and 3T, x for 1R2T and 2T)")
    method_arguments(p)
    p.add_argument("--feedback", default="encoders", choices=_core.FEEDBACKS, help="what the controller "
                   "measures (default encoders)")
    p.add_argument("--plant", default="builtin", choices=PLANTS,
                   help="the C++ plant, or MuJoCo (needs the mujoco package)")
    p.add_argument("--winch", type=_assignments, metavar="KEY=VALUE,...",
                   help="change the robot's winch, in SI units (e.g. torque_limit=10 in N m, drum_radius=0.05 in m)")
    p.add_argument("--run-anyway", action="store_true",
                   help="run a path the robot cannot follow (a warning and exit status 1 instead of an error)")
    p.add_argument("--out", required=True, help="output folder")
    p.set_defaults(func=cmd_simulate)
    p = sub.add_parser("reproduce", help="the seed study's experiments on ROWC, with figures and a report")
    p.add_argument("--out", default="reproduction", help="output folder (default: reproduction/)")
    p.add_argument("--study", action="append", metavar="STUDY",
                   help="run only this study (repeatable; the studies: docs/reproduction.md)")
    p.add_argument("--quick", action="store_true", help="reduced grids and durations (for tests)")
    p.set_defaults(func=cmd_reproduce)
    p = sub.add_parser("convert", help="a robot from one format to another: robot files, CASPR, WireX, MuJoCo (MJCF)")
    p.add_argument("input", metavar="IN", help="a robot file (.yaml) or shipped model name, a WireX file (.wcrfx), or "
                   "CASPR's bodies XML (.xml, with --cables)")
    p.add_argument("output", metavar="OUT", help="a robot file (.yaml) or a MuJoCo model (.xml)")
    p.add_argument("--from", dest="from_format", choices=("yaml", "wirex", "caspr"), help="IN's format (default: "
                   "from its extension)")
    p.add_argument("--to", dest="to_format", choices=("yaml", "mjcf"), help="OUT's format (default: from its extension)")
    p.add_argument("--cables", help="CASPR's cables XML")
    p.add_argument("--force", action="store_true", help="replace OUT if it exists")
    p.add_argument("--pose", type=_floats, help=f"MJCF: the platform's pose ({_POSE_UNITS}; default: the home pose)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--tensions", type=_floats, help="MJCF: the cables' tensions at the pose, one per cable (N; "
                   "default: by --method)")
    g.add_argument("--method", choices=METHODS, help="MJCF: the tension distribution method that gives the "
                   "tensions holding the platform at the pose under gravity (default barycenter)")
    p.add_argument("--winches", action="store_true", help="MJCF: winch carriages driven by motors (default: the "
                   "cables run from the exit points, winches locked)")
    p.set_defaults(func=cmd_convert)
    from cdpr.cli_studies import add_commands

    add_commands(sub, robot_help, _floats, wrench_options)
    p = sub.add_parser("models", help="list the shipped robot models")
    p.set_defaults(func=cmd_models)
    return parser


def _show_warning(message: Any, category: type, filename: str, lineno: int, file: Any = None, line: Any = None) -> None:
    print(f"cdpr: warning: {message}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    # The command line only writes figures to files: a non-interactive backend unless the user
    # chose one (the library itself never chooses).
    os.environ.setdefault("MPLBACKEND", "Agg")
    args = build_parser().parse_args(argv)
    previous = warnings.showwarning
    warnings.showwarning = _show_warning  # one line per warning, no source location
    try:
        return args.func(args)
    except KeyboardInterrupt:  # Ctrl-C: one line, what was kept, the shell's status for SIGINT
        kept = getattr(args, "kept", None)
        print(f"\ncdpr: interrupted{': ' + kept if kept else ''}", file=sys.stderr)
        return 130
    except (CliError, RobotFileError, ValueError) as e:
        print(f"cdpr: error: {e}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # e.g. `cdpr show rowc | head`: the reader has gone
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # so that the interpreter's final flush stays quiet
        return 0
    except OSError as e:  # a file that could not be written after all
        print(f"cdpr: error: {e.filename or ''}: {e.strerror}", file=sys.stderr)
        return 2
    finally:
        warnings.showwarning = previous


if __name__ == "__main__":
    sys.exit(main())
