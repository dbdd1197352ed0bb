"""WireX's robot files (``.wcrfx`` XML) read into a Robot: the ``<chain>`` geometry, the platform's
mass, centre of gravity and inertia, the winch and the cable. What is read and what is rejected:
docs/import.md."""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np

from cdpr._checks import shown_path
from cdpr.io._xml import attribute, build_robot, child, describe, read_xml
from cdpr.model.patterns import is_planar, is_point_mass
from cdpr.model.robot import Robot
from cdpr.model.robot_file import RobotFileError
from cdpr.model.winch import WinchParameters

__all__ = ["load_wirex"]

PATTERNS = ("3R3T", "3T", "1R2T", "2T")
# Elements read; elements known and left out (their content has no place in the model).
ROBOT_READ = {"geometry", "platform"}
ROBOT_IGNORED = {"controller", "application"}
WINCH_READ = {"cable", "motor", "drum"}
WINCH_IGNORED = {"guidinglimit", "anchoring"}
INERTIA = (("Ixx", 0, 0), ("Iyy", 1, 1), ("Izz", 2, 2), ("Ixy", 0, 1), ("Ixz", 0, 2), ("Iyz", 1, 2))


def _xyz(element: ET.Element, where: str, planar: bool) -> list[float]:
    """x, y, z of an element; a planar robot's (x, y) plane is the project's (x, z) plane."""
    x, y, z = (attribute(element, k, where) for k in "xyz")
    if planar:
        if z != 0.0:
            raise RobotFileError(f"{where}: a planar robot's points lie in WireX's x-y plane (z = 0), got z = {z:g}")
        return [x, 0.0, y]
    return [x, y, z]


def _check_children(parent: ET.Element, read: set[str], ignored: set[str], where: str) -> None:
    for e in parent:
        if e.tag not in read | ignored:
            raise RobotFileError(f"{where}: {describe(e)} is not supported (read: {', '.join(sorted(read))}; "
                                 f"left out: {', '.join(sorted(ignored))})")


def _winch(models: ET.Element, winch_name: str, origin: str) -> tuple[WinchParameters, float]:
    """The winch named by the chains: its parameters and f_max (N)."""
    found = [w for w in models.findall("winch") if w.attrib.get("name") == winch_name]
    if len(found) != 1:
        present = ", ".join(repr(w.attrib.get("name", "")) for w in models.findall("winch")) or "none"
        raise RobotFileError(f"{origin}: <winch name={winch_name!r}> (the chains' winchtype): expected one, found "
                             f"{len(found)} (present: {present})")
    w = found[0]
    where = f"{origin}: {describe(w)}"
    _check_children(w, WINCH_READ, WINCH_IGNORED, where)
    cable, motor, drum = (child(w, tag, where) for tag in ("cable", "motor", "drum"))
    f_max = attribute(cable, "f_max", f"{where}: <cable>")
    for key in ("dfriction", "sfriction", "backlash"):
        if attribute(drum, key, f"{where}: <drum>", 0.0) != 0.0:
            raise RobotFileError(f"{where}: <drum> attribute {key!r}: only 0 is supported (its units are not given)")
    radius = attribute(drum, "r_drum", f"{where}: <drum>")
    gear = attribute(motor, "gear_ratio", f"{where}: <motor>")
    base = WinchParameters()
    params = WinchParameters(
        drum_radius=radius,
        gear_ratio=gear,
        rotor_inertia=attribute(motor, "inertia", f"{where}: <motor>"),
        drum_inertia=base.drum_inertia,
        viscous_friction=base.viscous_friction,
        coulomb_friction=base.coulomb_friction,
        coulomb_smoothing=base.coulomb_smoothing,
        # the motor torque at which the cable carries f_max: G torque / r = f_max
        torque_limit=f_max * radius / gear if gear > 0 else base.torque_limit,
        speed_limit=attribute(motor, "angular_velocity", f"{where}: <motor>") * 2.0 * math.pi / 60.0,  # rpm
    )
    return params, f_max


def load_wirex(path: str | os.PathLike, *, home_pose: Any = None, name: str | None = None) -> Robot:
    """A robot from a WireX robot file (``.wcrfx``).

    Each ``<chain>`` is a cable: its ``<base>`` x, y, z the exit point, its ``<platform>`` x, y, z
    the anchor point. The ``<platform>`` gives the mass, ``<centerofgravity>`` the centre of
    mass and ``<inertiatensor>`` the inertia (attributes Ixx ... Iyz; one left out is 0). The
    ``<winch>`` the chains name gives ``t_max`` (its cable's ``f_max``), the drum radius, gear
    ratio, rotor inertia (``<motor inertia>``), speed limit (``<motor angular_velocity>``, rpm)
    and the torque limit at which the motor gives f_max; the ``<cable>`` gives
    ``t_min`` (``minimum_load``) and E S (``elasticity`` x pi ``radius``^2). WireX's planar
    robots move in its x-y plane, written here as the project's x-z plane.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.wcrfx`` file.
    home_pose : array_like, optional
        In the pattern's coordinates; WireX has none. Default: the centroid of the exit points,
        not turned (as ``Robot.from_arrays``).
    name : str, optional
        Default: the ``<robot name>``, lower case, spaces as ``_``.

    Returns
    -------
    cdpr.Robot

    Raises
    ------
    RobotFileError
        A file that cannot be read, an unsupported motion pattern or element, chains naming
        different winches, a missing winch, cable or attribute: the message names the element.

    Examples
    --------
    >>> from cdpr.io import load_wirex
    >>> robot = load_wirex("tests/data/wirex/IPAnema.wcrfx")  # doctest: +SKIP
    >>> robot.n_cables, float(robot.t_max[0])  # doctest: +SKIP
    (8, 720.0)
    """
    origin = shown_path(Path(path).name)
    models = read_xml(path, "WireX robot")
    if models.tag != "models":
        raise RobotFileError(f"{origin}: expected <models> as the root element, got <{models.tag}>")
    robots = models.findall("robot")
    if len(robots) != 1:
        raise RobotFileError(f"{origin}: <models>: expected one <robot>, found {len(robots)}")
    robot = robots[0]
    rw = f"{origin}: {describe(robot)}"
    _check_children(robot, ROBOT_READ, ROBOT_IGNORED, rw)
    pattern = robot.attrib.get("motionpattern", "")
    if pattern not in PATTERNS:
        raise RobotFileError(f"{rw}: attribute 'motionpattern' = {pattern!r} is not supported "
                             f"(supported: {', '.join(PATTERNS)})")
    planar, point_mass = is_planar(pattern), is_point_mass(pattern)

    chains = child(robot, "geometry", rw).findall("chain")
    if not chains:
        raise RobotFileError(f"{rw}: <geometry> holds no <chain>")
    winch_types = {c.attrib.get("winchtype", "") for c in chains}
    if len(winch_types) != 1:
        raise RobotFileError(f"{rw}: <chain> winchtype: every chain must use the same winch, got "
                             f"{', '.join(sorted(map(repr, winch_types)))}")
    winch, f_max = _winch(models, winch_types.pop(), origin)
    cables_el = models.findall("cable")
    if len(cables_el) != 1:
        raise RobotFileError(f"{origin}: <models>: expected one <cable> (elasticity, radius), found {len(cables_el)}")
    cw = f"{origin}: {describe(cables_el[0])}"
    E = attribute(cables_el[0], "elasticity", cw)
    S = math.pi * attribute(cables_el[0], "radius", cw) ** 2
    t_min = attribute(cables_el[0], "minimum_load", cw, 0.0)

    cables = []
    for c in chains:
        cwh = f"{origin}: {describe(c)}"
        cable: dict[str, Any] = {"name": c.attrib.get("id", str(len(cables) + 1)),
                                 "exit_point": _xyz(child(c, "base", cwh), f"{cwh}: <base>", planar)}
        anchor = _xyz(child(c, "platform", cwh), f"{cwh}: <platform>", planar)
        if point_mass:  # no rotation: the platform point's offset moves the cable's base point
            cable["exit_point"] = (np.array(cable["exit_point"]) - anchor).tolist()
        else:
            cable["anchor_point"] = anchor
        cables.append(cable)

    platform = child(robot, "platform", rw)
    pw = f"{rw}: {describe(platform)}"
    inertia = np.zeros((3, 3))
    tensor = platform.findall("inertiatensor")
    if len(tensor) > 1:
        raise RobotFileError(f"{pw}: expected at most one <inertiatensor>, found {len(tensor)}")
    for key, i, j in INERTIA:
        if tensor:
            inertia[i, j] = inertia[j, i] = attribute(tensor[0], key, f"{pw}: <inertiatensor>", 0.0)
    cog = platform.findall("centerofgravity")
    com = _xyz(cog[0], f"{pw}: <centerofgravity>", planar) if cog else [0.0, 0.0, 0.0]
    if home_pose is None:
        centre = np.mean([c["exit_point"] for c in cables], axis=0)
        home_pose = {"3R3T": [*centre, 0, 0, 0], "3T": list(centre), "1R2T": [centre[0], centre[2], 0],
                     "2T": [centre[0], centre[2]]}[pattern]
    robot_name = robot.attrib.get("name", "") or Path(path).stem
    description = robot.attrib.get("description", "")
    data = {
        "name": name or robot_name.lower().replace(" ", "_"),
        "description": f"{robot_name} (WireX robot file{': ' + description if description else ''}).",
        "source": f"Imported from the WireX robot file {origin} by cdpr.io.load_wirex.",
        "motion_pattern": pattern,
        "home_pose": [float(v) for v in np.asarray(home_pose, dtype=float).ravel()],
        "defaults": {"t_min": t_min, "t_max": f_max, "E": E, "S": S},
        "platform": {"mass": attribute(platform, "mass", pw), "com": com, "inertia": inertia.tolist()},
        "cables": cables,
        "winch": winch.as_dict(),
    }
    return build_robot(data, origin)
