"""The ``cdpr`` command line.

    cdpr models                              list the shipped robot models
    cdpr show ROBOT [--pose ...] [--tension T | --tensions ...] [--json]
                                             cable lengths, wrench matrix and stiffness at a pose
    cdpr solve ROBOT [--pose ...] [--wrench ...] [--method M] [--nu NU] [--mode MODE] [--json]
                                             cable tensions by a tension distribution method
    cdpr polygon ROBOT [--pose ...] [--wrench ...] [--plot FILE.png|.svg] [--json]
                                             the feasible polygon (vertices, barycenter, SO point)
    cdpr simulate ROBOT [--path START END | --hold POSE] --duration T [--force F | --water-jet N]
                  [--method M] [--nu NU] [--feedback encoders|true_pose] --out DIR
                                             closed-loop simulation, logs and figures
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any, Sequence

import numpy as np

from cdpr.robot import Robot, load_robot, shipped_models
from cdpr.robot_file import RobotFileError
from cdpr.solve import solve


def _floats(text: str) -> list[float]:
    try:
        return [float(v) for v in text.replace(",", " ").split()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected numbers separated by commas or spaces, got {text!r}") from None


def _matrix(a: np.ndarray, fmt: str = "{:12.5g}") -> str:
    return "\n".join("  " + " ".join(fmt.format(v) for v in row) for row in np.atleast_2d(a))


def _tensions(robot: Robot, args: argparse.Namespace) -> np.ndarray:
    if args.tensions is not None:
        t = np.asarray(args.tensions, dtype=float)
        if t.shape != (robot.n_cables,):
            raise ValueError(f"--tensions: expected {robot.n_cables} values, got {t.size}")
        return t
    return np.full(robot.n_cables, args.tension)


def cmd_show(args: argparse.Namespace) -> int:
    robot = load_robot(args.robot)
    pose = robot.home_pose if args.pose is None else np.asarray(args.pose, dtype=float)
    t = _tensions(robot, args)
    lengths = robot.cable_lengths(pose)
    W = robot.wrench_matrix(pose)
    K_p, K_a, K_g = robot.stiffness(pose, t, parts=True)
    K = K_p + K_a + K_g
    if args.json:
        out = {"robot": robot.name, "pose": pose.tolist(), "tensions": t.tolist(), "cable_lengths": lengths.tolist(),
               "wrench_matrix": W.tolist(), "gravity_wrench": robot.gravity_wrench(pose).tolist(),
               "stiffness": K.tolist(), "stiffness_passive": K_p.tolist(), "stiffness_active": K_a.tolist(),
               "stiffness_gravity": K_g.tolist()}
        json.dump(out, sys.stdout, indent=1)
        print()
        return 0
    print(robot)
    print(f"\nPose: {np.array2string(pose, precision=4)}")
    print("\nCable lengths l_i (m):")
    print(_matrix(lengths))
    print(f"\nWrench matrix W ({W.shape[0]} x {W.shape[1]}):")
    print(_matrix(W, "{:9.4f}"))
    print(f"\nGravity wrench w_g: {np.array2string(robot.gravity_wrench(pose), precision=4)}")
    tension_text = f"all {t[0]:g} N" if np.ptp(t) == 0 else np.array2string(t, precision=4) + " N"
    print(f"\nStiffness K = K_p + K_a + K_g at tensions {tension_text} (SI units):")
    print(_matrix(K))
    print(f"\n|K_p| = {np.linalg.norm(K_p):.6g}, |K_a| = {np.linalg.norm(K_a):.6g}, |K_g| = {np.linalg.norm(K_g):.6g} "
          "(Frobenius norms)")
    return 0


def _pose_and_wrench(robot: Robot, args: argparse.Namespace) -> tuple[np.ndarray, np.ndarray]:
    pose = robot.home_pose if args.pose is None else np.asarray(args.pose, dtype=float)
    wrench = np.zeros(robot.dof) if args.wrench is None else np.asarray(args.wrench, dtype=float)
    return pose, wrench


def _table(header: Sequence[str], rows: list[Sequence[Any]]) -> str:
    cells = [[str(h) for h in header]] + [[f"{v:.4f}" if isinstance(v, float) else str(v) for v in r] for r in rows]
    widths = [max(len(row[c]) for row in cells) for c in range(len(header))]
    lines = ["  ".join(cell.rjust(w) for cell, w in zip(row, widths)) for row in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def cmd_solve(args: argparse.Namespace) -> int:
    robot = load_robot(args.robot)
    pose, wrench = _pose_and_wrench(robot, args)
    options: dict[str, Any] = {}
    if args.method == "sotda":
        options = {"nu": args.nu, "mode": args.mode}
        if args.direction is not None:
            options["direction"] = args.direction
    elif args.nu is not None or args.mode != "vertices" or args.direction is not None:
        raise ValueError("--nu, --mode and --direction are SOTDA options (use --method sotda)")
    if args.method == "sotda" and args.nu is None:
        options["nu"] = 0.0
    sol = solve(robot, pose, wrench, args.method, **options)
    if args.json:
        out = {"robot": robot.name, "method": sol.method, "status": sol.status, "pose": pose.tolist(),
               "wrench": wrench.tolist(), "tensions": sol.tensions.tolist(), "residual": sol.residual,
               "bound_violation": sol.bound_violation, "iterations": sol.iterations}
        if sol.tensions_so is not None:
            out.update(nu=options["nu"], mode=options["mode"], tensions_so=sol.tensions_so.tolist(),
                       tensions_bary=sol.tensions_bary.tolist(), displacement=sol.displacement.tolist(),
                       displacement_so=sol.displacement_so.tolist(), displacement_bary=sol.displacement_bary.tolist(),
                       dpd=sol.dpd, dpd_so=sol.dpd_so, dpd_bary=sol.dpd_bary)
        if sol.margin is not None:
            out["margin"] = sol.margin
        json.dump(out, sys.stdout, indent=1)
        print()
        return 0 if sol.status == "ok" else 1
    print(f"{robot.name}: method {sol.method}, status {sol.status}, |W t - f| = {sol.residual:.2e}, "
          f"bound violation {sol.bound_violation:.2e} N, {sol.iterations} iterations")
    if sol.tensions_so is None:
        rows = [[name, t, lo, hi] for name, t, lo, hi in zip(robot.cable_names, sol.tensions, robot.t_min, robot.t_max)]
        print(_table(["cable", "tension (N)", "t_min", "t_max"], rows))
    else:
        rows = [[name, ti, so, ba, lo, hi] for name, ti, so, ba, lo, hi in
                zip(robot.cable_names, sol.tensions, sol.tensions_so, sol.tensions_bary, robot.t_min, robot.t_max)]
        print(_table([f"cable", f"t_IS (nu={options['nu']:g})", "t_SO", "t_bary", "t_min", "t_max"], rows))
        print(f"d^T dp: IS {sol.dpd * 1e3:.4f} mm, SO {sol.dpd_so * 1e3:.4f} mm, barycenter {sol.dpd_bary * 1e3:.4f} mm "
              f"(mode {options['mode']}{', fallback to all vertices' if sol.fallback_used else ''})")
    if sol.margin is not None:
        print(f"margin to the nearest limit: {sol.margin:.4f} N")
    return 0 if sol.status == "ok" else 1


def cmd_polygon(args: argparse.Namespace) -> int:
    robot = load_robot(args.robot)
    pose, wrench = _pose_and_wrench(robot, args)
    fp = robot.feasible_polygon(pose, wrench)
    if args.json:
        out = {"robot": robot.name, "status": fp.status, "shape": fp.shape, "area": fp.area,
               "vertices": fp.vertices.tolist(), "tensions": fp.tensions.tolist(),
               "active_cables": (fp.active + 1).tolist(), "bounds": fp.bounds.tolist(),
               "barycenter": fp.barycenter.tolist(), "barycenter_tensions": fp.barycenter_tensions.tolist(),
               "t0": fp.t0.tolist(), "N": fp.N.tolist()}
        json.dump(out, sys.stdout, indent=1)
        print()
    else:
        print(f"{robot.name}: feasible set is a {fp.shape}, {len(fp.vertices)} vertices, area {fp.area:.6g} N^2")
        rows = [[k + 1, v[0], v[1], f"{a[0] + 1} {b[0]} / {a[1] + 1} {b[1]}"]
                for k, (v, a, b) in enumerate(zip(fp.vertices, fp.active, fp.bounds))]
        if rows:
            print(_table(["vertex", "lam_1", "lam_2", "cables at bounds"], rows))
            print(f"barycenter lam = {np.array2string(fp.barycenter, precision=4)}, tensions "
                  f"{np.array2string(fp.barycenter_tensions, precision=3)} N")
    if args.plot:
        from cdpr.plots import plot_polygon

        nu = [float(v) for v in args.nu] if args.nu else [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]
        fig = plot_polygon(robot, pose, wrench, nu=nu, direction=args.direction or (0.0, 1.0, 0.0))
        fig.savefig(args.plot, dpi=150)
        print(f"saved {args.plot}")
    return 0 if fp.status == "ok" else 1


def cmd_simulate(args: argparse.Namespace) -> int:
    from pathlib import Path

    from cdpr import trajectory
    from cdpr.simulate import ExternalWrench, simulate

    robot = load_robot(args.robot)
    if args.path:
        start, end = (np.asarray(p, dtype=float) for p in args.path)
        traj = trajectory.line(start, end, args.duration, law=args.law)
    else:
        traj = trajectory.hold(robot.home_pose if args.hold is None else np.asarray(args.hold, float), args.duration)
    if args.water_jet is not None:
        wrench = ExternalWrench.water_jet(args.water_jet)
    elif args.force is not None:
        f = list(args.force) + [0.0] * (6 - len(args.force))
        wrench = ExternalWrench.constant(f[:6])
    else:
        wrench = None
    options = {"nu": args.nu} if args.method == "sotda" else {}
    print(f"simulating {args.duration:g} s of {robot.name} ({args.method}, {args.feedback} feedback) ...", flush=True)
    def bar(fraction: float) -> None:  # a text progress bar on stderr
        done = int(40 * fraction)
        print(f"\r  [{'#' * done}{'.' * (40 - done)}] {100 * fraction:5.1f} %", end="" if fraction < 1 else "\n",
              file=sys.stderr, flush=True)

    res = simulate(robot, traj, external_wrench=wrench, method=args.method, feedback=args.feedback, plant=args.plant,
                   progress=bar if args.duration >= 2.0 else None, **options)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    res.to_csv(out / "result.csv")
    res.to_npz(out / "result.npz")
    for kind in ("tensions", "pose_error", "displacement"):
        res.plot(kind).savefig(out / f"{kind}.png", dpi=120)
    summary = {"robot": robot.name, "method": args.method, "duration": args.duration, "events": res.events,
               "max_position_error_mm": float(np.abs(res.pose_error[:, :3]).max() * 1e3),
               "max_tension_N": float(res.tensions.max()), "min_tension_N": float(res.tensions.min())}
    (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(json.dumps(summary, indent=1))
    print(f"wrote {out}/result.csv, result.npz, summary.json and 3 figures")
    return 0


def cmd_reproduce(args: argparse.Namespace) -> int:
    import time

    from cdpr.reproduce import run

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


def cmd_models(args: argparse.Namespace) -> int:
    for name in shipped_models():
        robot = load_robot(name)
        first = robot.description.splitlines()[0] if robot.description else ""
        print(f"{name:10s} {robot.n_cables} cables, {robot.motion_pattern:4s}  {first[:80]}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="cdpr", description="Cable-driven parallel robots: geometry, stiffness "
                                     "and stiffness-oriented tension distribution.")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("show", help="cable lengths, wrench matrix and stiffness of a robot at a pose")
    p.add_argument("robot", help="a shipped model name (see 'cdpr models') or a robot YAML file")
    p.add_argument("--pose", type=_floats, help="pose in the pattern's coordinates (default: the home pose)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--tension", type=float, default=100.0, help="one tension for every cable (N, default 100)")
    g.add_argument("--tensions", type=_floats, help="one tension per cable (N)")
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    p.set_defaults(func=cmd_show)
    methods = ("sotda", "barycenter", "qp", "lp", "optimally_safe", "dykstra", "gradient", "closed_form",
               "improved_closed_form", "puncture")
    for name, help_text in (("solve", "cable tensions by a tension distribution method"),
                            ("polygon", "the feasible polygon at a pose (and a plot of it)")):
        p = sub.add_parser(name, help=help_text)
        p.add_argument("robot", help="a shipped model name or a robot YAML file")
        p.add_argument("--pose", type=_floats, help="pose in the pattern's coordinates (default: home pose)")
        p.add_argument("--wrench", type=_floats, help="external wrench w_e (default: zero; gravity is added)")
        p.add_argument("--direction", type=_floats, help="SOTDA direction d in F_b (default: 0,1,0)")
        p.add_argument("--json", action="store_true", help="print JSON instead of a table")
        if name == "solve":
            p.add_argument("--method", default="sotda", choices=methods)
            p.add_argument("--nu", type=float, help="SOTDA blend coefficient in [0, 1] (default 0)")
            p.add_argument("--mode", default="vertices", choices=("vertices", "all_vertices", "grid", "optimal"))
            p.set_defaults(func=cmd_solve)
        else:
            p.add_argument("--plot", help="save a figure (.png or .svg) with the d^T dp colour map")
            p.add_argument("--nu", type=_floats, help="IS points to mark (default 0, 0.1, ..., 0.9)")
            p.set_defaults(func=cmd_polygon)
    p = sub.add_parser("simulate", help="closed-loop simulation (PD + feedforward + TDA + winches)")
    p.add_argument("robot", help="a shipped model name or a robot YAML file")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--path", nargs=2, type=_floats, metavar=("START", "END"), help="a straight line between two poses")
    g.add_argument("--hold", type=_floats, help="hold a pose (default: the home pose)")
    p.add_argument("--duration", type=float, default=2.0, help="seconds (default 2)")
    p.add_argument("--law", default="quintic", choices=("quintic", "trapezoidal"))
    g = p.add_mutually_exclusive_group()
    g.add_argument("--force", type=_floats, help="constant external wrench (3 or 6 values)")
    g.add_argument("--water-jet", type=float, help="a water jet of this many newtons along the platform's y axis")
    p.add_argument("--method", default="sotda", choices=methods)
    p.add_argument("--nu", type=float, default=0.0)
    p.add_argument("--feedback", default="encoders", choices=("encoders", "true_pose"))
    p.add_argument("--plant", default="builtin", choices=("builtin", "mujoco"),
                   help="the C++ plant, or MuJoCo (3R3T robots, needs the mujoco package)")
    p.add_argument("--out", required=True, help="output folder")
    p.set_defaults(func=cmd_simulate)
    p = sub.add_parser("reproduce", help="the seed study's experiments on ROWC, with figures and a report")
    p.add_argument("--out", default="reproduction", help="output folder (default: reproduction/)")
    p.add_argument("--study", action="append", choices=("map", "static", "trajectory", "water_jet", "realtime_rule"),
                   help="run only this study (repeatable)")
    p.add_argument("--quick", action="store_true", help="reduced grids and durations (for tests)")
    p.set_defaults(func=cmd_reproduce)
    p = sub.add_parser("models", help="list the shipped robot models")
    p.set_defaults(func=cmd_models)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (RobotFileError, ValueError) as e:
        print(f"cdpr: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
