"""What the command line's modules share: the parser, the usage error, number lists, angles,
the wrench flags and the output folder check."""

from __future__ import annotations

import argparse
import math
import os
import sys
import warnings
from pathlib import Path
from typing import Any, NoReturn, Sequence

import numpy as np

from cdpr.model.patterns import coordinate_names, pattern_force, pattern_wrench, rows
from cdpr.model.robot import Robot


class CliError(Exception):
    """A usage error: printed as one line, exit status 2."""


class CliParser(argparse.ArgumentParser):
    """argparse with two of the command line's rules: a value may start with a minus sign
    (``--force -30,0,0``: argparse alone takes it for a flag), and a usage error is one line,
    ``cdpr: error: ...``, exit status 2."""

    def _parse_optional(self, arg_string: str) -> Any:
        if arg_string.startswith("-") and _is_numbers(arg_string):
            return None  # a value (positional or a flag's argument), not a flag
        return super()._parse_optional(arg_string)

    def error(self, message: str) -> NoReturn:
        where = self.prog.removeprefix("cdpr").strip()
        hint = f" (cdpr {where} --help)" if where else " (cdpr --help)"
        sys.stderr.write(f"cdpr: error: {' '.join(message.split())}{hint}\n")
        sys.exit(2)


def _is_numbers(text: str) -> bool:
    try:
        _floats(text)
    except argparse.ArgumentTypeError:
        return False
    return True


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


def _counts(text: str) -> list[int]:
    """Whole numbers >= 1 separated by commas or spaces ("40,8,30"): grid points."""
    parts = [p for p in text.replace(",", " ").split() if p]
    if not parts or not all(p.isdigit() and int(p) >= 1 for p in parts):
        raise argparse.ArgumentTypeError(f"expected whole numbers >= 1 separated by commas, got {text!r}")
    return [int(p) for p in parts]


def _count(text: str) -> int:
    """One whole number >= 1 (threads, grid points)."""
    if not text.strip().isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {text!r}")
    return int(text)


def _warn_angles(pattern: str, values: Sequence[float], flag: str, rotation_only: bool = False) -> None:
    """A warning for each angle of ``values`` above 2 pi in magnitude: the command line takes
    radians, and 90 typed for a right angle is almost certainly degrees. ``values`` is a pose in
    the pattern's coordinates, or its rotation coordinates alone (``rotation_only``)."""
    names = coordinate_names(pattern)
    angles = [k for k, r in enumerate(rows(pattern)) if r >= 3]
    pairs = zip(values, angles) if rotation_only else ((values[k], k) for k in angles if k < len(values))
    for value, k in pairs:
        if abs(value) > 2 * math.pi:
            warnings.warn(f"{flag}: {names[k]} = {value:g} rad is more than 2 pi (angles are in radians; "
                          f"{value:g} degrees would be {math.radians(value):.6g})", UserWarning, stacklevel=2)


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


def _writable_file(path: str, flag: str) -> Path:
    """A path a figure or log can be written to: its folder exists (or is made) and takes a file.
    Checked before the work starts, so that a long run does not fail at its end."""
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    if p.exists() and p.is_dir():
        raise CliError(f"{flag} {path}: is a folder, not a file")
    if not parent.exists():
        raise CliError(f"{flag} {path}: folder {parent} does not exist")
    if not parent.is_dir():
        raise CliError(f"{flag} {path}: {parent} is a file, not a folder")
    if not os.access(parent, os.W_OK):
        raise CliError(f"{flag} {path}: folder {parent} is not writable")
    return p


def _memory() -> int:
    """This machine's memory, bytes (8 GiB where the system does not say)."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, ValueError, OSError):  # pragma: no cover - not a POSIX system
        return 8 << 30


def _size(n: float) -> str:
    """Bytes as a person reads them ("3.2 GiB")."""
    for unit in ("bytes", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if n < 1024 or unit == "PiB":
            return f"{n:.3g} {unit}"
        n /= 1024
    raise AssertionError("unreachable")


def check_memory(needed: float, flag: str, what: str) -> None:
    """A usage error when ``needed`` bytes (an estimate of what the command holds in memory)
    exceed half of this machine's memory: said now, instead of a numpy memory error later.

    Parameters
    ----------
    needed : float
        The estimate, bytes.
    flag : str
        The flag (or flags) that asked for it, as the message names them.
    what : str
        What takes the memory ("a log of 1e+12 control ticks").

    Raises
    ------
    CliError
        When the estimate is too large.

    Examples
    --------
    >>> check_memory(1e3, "--grid", "a grid of 100 points")
    >>> try:
    ...     check_memory(2.0**60, "--grid", "a grid of 1.4e+17 points")
    ... except CliError as e:
    ...     print(str(e).split(",")[0])
    --grid: a grid of 1.4e+17 points needs about 1.02e+03 PiB of memory
    """
    memory = _memory()
    if needed > memory / 2:
        raise CliError(f"{flag}: {what} needs about {_size(needed)} of memory, more than half of this machine's "
                       f"{_size(memory)}: ask for less")
