"""What the command line's modules share: the usage error, number lists, the wrench flags and
the output folder check."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from cdpr.model.patterns import pattern_force, pattern_wrench
from cdpr.model.robot import Robot


class CliError(Exception):
    """A usage error: printed as one line, exit status 2."""


def _floats(text: str) -> list[float]:
    """Numbers separated by commas or spaces ("1,2 3"); 'nan' and 'inf' parse, and are rejected
    by the check of the value they give (which names it)."""
    parts = [p for p in text.replace(",", " ").split() if p]
    if not parts:
        raise argparse.ArgumentTypeError(f"expected numbers separated by commas or spaces, got {text!r}")
    try:
        return [float(v) for v in parts]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected numbers separated by commas or spaces, got {text!r}") from None


def _wrench(robot: Robot, args: argparse.Namespace) -> np.ndarray:
    """The external wrench of --wrench or --force, in the pattern's coordinates."""
    try:
        if getattr(args, "force", None) is not None:
            return pattern_wrench(robot.motion_pattern, np.r_[pattern_force(robot.motion_pattern, args.force, "--force"),
                                                              0.0, 0.0, 0.0], "--force")
        if args.wrench is not None:
            return pattern_wrench(robot.motion_pattern, args.wrench, "--wrench")
    except ValueError as e:
        raise CliError(str(e)) from None
    return np.zeros(robot.dof)


def _output_folder(path: str, flag: str) -> Path:
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
        probe = p / ".cdpr-write-test"
        probe.write_text("")
        probe.unlink()
    except FileExistsError:
        raise CliError(f"{flag} {path}: a file is in the way (not a folder)") from None
    except NotADirectoryError:
        raise CliError(f"{flag} {path}: part of the path is a file, not a folder") from None
    except OSError as e:
        raise CliError(f"{flag} {path}: cannot write there ({e.strerror})") from None
    return p
