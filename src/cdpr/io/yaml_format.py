"""The project's own robot-file format (docs/robot-files.md) written from a Robot: what
``cdpr.load_robot`` reads back gives an equal robot."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from cdpr.model.robot import Robot

__all__ = ["robot_to_dict", "save_yaml"]


def _same(values: np.ndarray) -> bool:
    return bool(values.size) and bool(np.all(values == values[0]))


def robot_to_dict(robot: Robot) -> dict[str, Any]:
    """A robot as the dictionary its robot file holds (keys in the documented order).

    Per-cable values that every cable shares go to ``defaults``; the axial stiffness is written
    as ``EA`` (the product E S the robot holds), every number as the float it is, so that
    reading the file back gives the same arrays bit for bit.

    Parameters
    ----------
    robot : cdpr.Robot
        Any valid robot.

    Returns
    -------
    dict
        ``name``, ``description`` and ``source`` (when not empty), ``motion_pattern``,
        ``gravity``, ``home_pose``, ``defaults``, ``platform``, ``cables``, ``winch``.

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.io import robot_to_dict
    >>> d = robot_to_dict(cdpr.load_robot("rowc"))
    >>> d["motion_pattern"], len(d["cables"]), d["defaults"]["t_max"]
    ('3R3T', 8, 200.0)
    """
    data: dict[str, Any] = {"name": robot.name}
    if robot.description:
        data["description"] = robot.description
    if robot.source:
        data["source"] = robot.source
    data["motion_pattern"] = robot.motion_pattern
    data["gravity"] = robot.gravity.tolist()
    data["home_pose"] = robot.home_pose.tolist()
    per_cable = {"t_min": robot.t_min, "t_max": robot.t_max, "EA": robot.ES, "l_extra": robot.l_extra}
    if np.any(np.isfinite(robot.frame_stiffness)):
        per_cable["frame_stiffness"] = robot.frame_stiffness
    defaults = {key: float(v[0]) for key, v in per_cable.items() if _same(v)}
    pulleys = _pulleys(robot)
    if pulleys and all(p == pulleys[0] for p in pulleys):
        defaults["pulley"] = pulleys[0]
    if defaults:
        data["defaults"] = defaults
    inertia = robot.inertia
    diagonal = np.array_equal(inertia, np.diag(np.diag(inertia)))
    data["platform"] = {"mass": float(robot.mass), "com": robot.com.tolist(),
                        "inertia": np.diag(inertia).tolist() if diagonal else inertia.tolist()}
    point_mass = robot.pattern.point_mass
    cables = []
    for i in range(robot.n_cables):
        cable: dict[str, Any] = {}
        if robot.cable_names[i] != str(i + 1):
            cable["name"] = robot.cable_names[i]
        cable["exit_point"] = robot.exit_points[i].tolist()
        if not point_mass:
            cable["anchor_point"] = robot.anchor_points[i].tolist()
        cable.update({key: float(v[i]) for key, v in per_cable.items() if key not in defaults})
        if pulleys and "pulley" not in defaults:
            cable["pulley"] = pulleys[i]
        cables.append(cable)
    data["cables"] = cables
    data["winch"] = robot.winch.as_dict()
    return data


def _pulleys(robot: Robot) -> list[dict[str, Any]]:
    """Each cable's pulley as the file writes it (none when the robot has no pulleys)."""
    if not robot.has_pulleys:
        return []
    return [{"radius": float(r), "axis": a.tolist()} if r > 0 else {"radius": 0.0}
            for r, a in zip(robot.pulley_radius, robot.pulley_axis)]


class _Dumper(yaml.SafeDumper):
    """Lists of numbers on one line, cables one mapping a line, multi-line text as a block."""


def _list(dumper: yaml.SafeDumper, value: list) -> yaml.Node:
    flat = all(isinstance(v, (int, float)) for v in value)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", value, flow_style=flat)


def _text(dumper: yaml.SafeDumper, value: str) -> yaml.Node:
    style = "|" if "\n" in value else None
    return dumper.represent_scalar("tag:yaml.org,2002:str", value, style=style)


_Dumper.add_representer(list, _list)
_Dumper.add_representer(str, _text)


def save_yaml(robot: Robot, path: str | os.PathLike) -> Path:
    """Writes a robot as a robot file (docs/robot-files.md) that ``cdpr.load_robot`` reads back
    to an equal robot: every array, the winch, the name, description, source, pattern and home
    pose.

    Parameters
    ----------
    robot : cdpr.Robot
        The robot to write (from a robot file, ``Robot.from_arrays`` or an importer).
    path : str or os.PathLike
        The file to write (UTF-8; overwritten if it exists).

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    OSError
        If the file cannot be written.

    Examples
    --------
    >>> import tempfile, pathlib, numpy as np, cdpr
    >>> from cdpr.io import save_yaml
    >>> rowc = cdpr.load_robot("rowc")
    >>> path = save_yaml(rowc, pathlib.Path(tempfile.mkdtemp()) / "rowc.yaml")
    >>> bool(np.array_equal(cdpr.load_robot(path).exit_points, rowc.exit_points))
    True
    """
    p = Path(path)
    text = yaml.dump(robot_to_dict(robot), Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=110)
    p.write_text(text, encoding="utf-8")
    return p
