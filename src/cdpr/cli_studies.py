"""The ``cdpr workspace`` and ``cdpr study`` commands (registered by cli.py).

    cdpr workspace ROBOT [--points N | --grid NX,NY,NZ] [--lower ...] [--upper ...] [--inset M]
                   [--orientation ...] [--wrench W | --force F | --box LOWER UPPER] [--quantity Q ...]
                   [--scheduler S] [--threads N] [--table FILE] [--overwrite] --out DIR
    cdpr study CONFIG.yaml [--scheduler S] [--threads N] [--table FILE] [--overwrite] --out DIR
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np


def _run(study: Any, args: argparse.Namespace, out: Path, name: str) -> Any:
    from cdpr.studies import run_study

    scheduler = None if args.scheduler in (None, "threads") else args.scheduler
    store = out / f"{name}.zarr"
    args.kept = f"the chunks finished so far are kept in {store}; the same command resumes from them"
    return run_study(study, store, scheduler=scheduler, threads=args.threads,
                     progress=not args.quiet and sys.stderr.isatty(), overwrite=args.overwrite)


def _table(args: argparse.Namespace) -> Path | None:
    """The --table file, checked before the work: a format that is written, a folder that takes it."""
    from cdpr._cli_base import CliError, _writable_file
    from cdpr.studies import StudyError, check_table_path

    if not args.table:
        return None
    try:
        check_table_path(args.table)
    except StudyError as e:
        raise CliError(f"--{e}") from None
    return _writable_file(args.table, "--table")


def _check_size(cases: float, bytes_per_case: int, flag: str, what: str) -> None:
    from cdpr._cli_base import check_memory

    check_memory(cases * bytes_per_case, flag, f"{what} of {cases:.4g} {'positions' if 'grid' in what else 'cases'}")


def _summary(result: Any, study: Any) -> dict:
    ds = result.dataset
    feasible = np.asarray(ds.feasible.values)
    return {"robot": study.robot.name, "cases": int(feasible.size), "feasible_cases": int(feasible.sum()),
            "chunks": result.chunks, "computed": result.computed, "skipped": result.skipped,
            "store": str(result.path)}


def _report(args: argparse.Namespace, out: Path, summary: dict, text: str) -> int:
    """summary.json in ``out``, and the summary printed (as JSON with --json)."""
    (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(json.dumps(summary, indent=1) if args.json else text)
    return 0


def _wrenches(robot: Any, args: argparse.Namespace) -> Any:
    from cdpr._cli_base import _wrench

    if args.box is not None:
        return {"lower": args.box[0], "upper": args.box[1]}
    if args.wrench is not None or args.force is not None:
        return _wrench(robot, args)
    return None


def _nu(robot: Any, args: argparse.Namespace) -> dict:
    """SOTDA's options from --nu, checked against the method's option table as a solve checks them."""
    from cdpr._cli_base import CliError
    from cdpr.tension.solve import TensionDistribution

    if args.nu is None:
        return {}
    try:
        TensionDistribution(robot).checked_settings("sotda", {"nu": args.nu})
    except ValueError as e:
        raise CliError(f"--nu: {e}") from None
    return {"nu": args.nu}


def cmd_workspace(args: argparse.Namespace) -> int:
    from cdpr.analysis import Grid
    from cdpr._cli_base import CliError, _output_folder, _warn_angles
    from cdpr.model.robot import load_robot
    from cdpr.studies import Study, StudyError

    robot = load_robot(args.robot)
    names = list(robot.pattern.translation_names)
    k = len(names)
    if args.grid is not None and args.points is not None:
        raise CliError("--grid / --points: give one")
    points = args.grid if args.grid is not None else [args.points or 25] * k
    if len(points) != k:
        raise CliError(f"--grid: expected {k} whole numbers ({', '.join(names)}), got {len(points)}")
    # the dataset, held in memory for the figures: positions and every variable, 8 bytes each
    _check_size(float(np.prod(points, dtype=float)), 8 * (k + 5 + 2 * len(args.quantity or [])),
                "--grid" if args.grid is not None else "--points", "a grid")
    out = _output_folder(args.out, "--out")
    table = _table(args)
    if args.orientation is not None:
        _warn_angles(robot.motion_pattern, args.orientation, "--orientation", rotation_only=True)
    try:
        frame = Grid.over_frame(robot, points, inset=args.inset)
    except ValueError as e:  # "inset: expected ..."
        raise CliError(f"--{e}") from None
    try:
        lower = frame.lower if args.lower is None else tuple(args.lower)
        upper = frame.upper if args.upper is None else tuple(args.upper)
        grid = Grid(lower, upper, tuple(points))
    except ValueError as e:
        raise CliError(f"--lower / --upper / --grid: {e}") from None
    wrenches = _wrenches(robot, args)
    try:
        study = Study(robot, grid, wrenches=wrenches, orientation=args.orientation, quantities=args.quantity or [],
                      options=_nu(robot, args))
    except StudyError as e:
        raise CliError(str(e).replace("wrenches", "--box" if args.box is not None else "--wrench", 1)) from None
    result = _run(study, args, out, "workspace")
    ds = result.dataset.compute()
    summary = _summary(result, study)
    cell = grid.cell_volume
    a = np.asarray(robot.exit_points)[:, ["xyz".index(n) for n in names]]
    volume = summary["feasible_cases"] * cell
    summary.update(volume=volume, volume_unit="m^3" if k == 3 else "m^2",
                   frame_fraction=volume / float(np.prod(a.max(axis=0) - a.min(axis=0))),
                   fraction=summary["feasible_cases"] / summary["cases"])
    if table is not None:
        summary["table"] = str(result.to_table(table))
    from cdpr.plots import workspace_slices
    import matplotlib.pyplot as plt

    figures = []
    for q in ["margin", *[q for q in ds.data_vars if q not in ("feasible", "margin", "status_code", "limiting_wrench",
                                                               "static_feasible")]]:
        fig = workspace_slices(ds, q, robot=robot)
        fig.savefig(out / f"workspace_{q}.png", dpi=120)
        plt.close(fig)
        figures.append(f"workspace_{q}.png")
    summary["figures"] = figures
    return _report(args, out, summary, f"{robot.name}: {summary['feasible_cases']} of {summary['cases']} positions "
                   f"feasible ({100 * summary['fraction']:.1f} %), volume {volume:.4g} {summary['volume_unit']} "
                   f"({100 * summary['frame_fraction']:.1f} % of the frame's box); wrote {result.path}, "
                   f"{', '.join(figures)} and summary.json in {out}")


def cmd_study(args: argparse.Namespace) -> int:
    from cdpr._cli_base import CliError, _output_folder
    from cdpr.studies import StudyError, load_study
    from cdpr.studies.evaluate import output_variables

    try:
        study = load_study(args.config)  # (its errors name the file)
        # the summary reads the feasible flags (a byte a case); a table, every variable
        _check_size(float(study.cases), 8 * (len(study.dims) + len(output_variables(study))) if args.table else 1,
                    args.config, "a study")
        out = _output_folder(args.out, "--out")
        table = _table(args)
        result = _run(study, args, out, "study")
    except StudyError as e:
        raise CliError(str(e)) from None
    summary = _summary(result, study)
    if table is not None:
        summary["table"] = str(result.to_table(table))
    return _report(args, out, summary, f"{study.robot.name}: {summary['cases']} cases ({summary['feasible_cases']} "
                   f"feasible) in {summary['chunks']} chunks ({summary['computed']} computed, {summary['skipped']} "
                   f"already done); wrote {result.path}")


def add_commands(sub: Any, robot_help: str, floats: Any, wrench_options: Any) -> None:
    """Registers the two commands on the ``cdpr`` parser's subcommands."""
    from cdpr._cli_base import _count, _counts
    from cdpr.analysis import QUANTITIES
    from cdpr.studies.run import TABLE_FORMATS

    def common(p: argparse.ArgumentParser) -> None:
        p.add_argument("--scheduler", help="threads (default), dask (a local cluster) or a Dask scheduler's address "
                       "(tcp://host:8786)")
        p.add_argument("--threads", type=_count, help="threads or local Dask workers (default: every core)")
        p.add_argument("--table", help=f"also write the results as a table ({' or '.join(TABLE_FORMATS)})")
        p.add_argument("--overwrite", action="store_true", help="replace an output store holding another study")
        p.add_argument("--quiet", action="store_true", help="no progress bar (none is drawn when stderr is not a "
                       "terminal)")
        p.add_argument("--json", action="store_true", help="print the summary as JSON")
        p.add_argument("--out", required=True, help="output folder")

    p = sub.add_parser("workspace", help="the wrench-feasible workspace over a grid, with maps of its quantities")
    p.add_argument("robot", help=robot_help)
    p.add_argument("--points", type=_count, help="grid points along each translation (default 25)")
    p.add_argument("--grid", type=_counts, help="grid points per translation, e.g. 40,8,30")
    p.add_argument("--lower", type=floats, help="the grid's lower corner (m; default: the frame's box)")
    p.add_argument("--upper", type=floats, help="the grid's upper corner (m; default: the frame's box)")
    p.add_argument("--inset", type=float, default=0.0, help="shrink the frame's box by this much per side (m)")
    p.add_argument("--orientation", type=floats, help="the platform's rotation coordinates (rad; default: home)")
    g = p.add_mutually_exclusive_group()
    wrench_options(p, g)
    g.add_argument("--box", nargs=2, type=floats, metavar=("LOWER", "UPPER"),
                   help="a box of external wrenches (N, N m; every one must be balanced)")
    p.add_argument("--quantity", action="append", choices=QUANTITIES, help="a quantity to map (repeatable)")
    p.add_argument("--nu", type=float, help="SOTDA's nu in [0, 1], no unit, for the directional_displacement_is "
                   "quantity")
    common(p)
    p.set_defaults(func=cmd_workspace)
    p = sub.add_parser("study", help="a study from a YAML file: a product of axes, on every core or a Dask cluster")
    p.add_argument("config", help="the study file, or a shipped study's name (docs/workspace-and-studies.md)")
    common(p)
    p.set_defaults(func=cmd_study)
