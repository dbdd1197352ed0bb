"""WireX's robot files (``.wcrfx`` XML) read into a Robot: the ``<chain>`` geometry, the platform's
mass, centre of gravity and inertia, the winch and the cable. What is read and what is rejected:
docs/import.md."""

from __future__ import annotations

import dataclasses
import math
import os
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np

import warnings

from cdpr import _core
from cdpr._checks import shown_path
from cdpr.io._xml import attribute, build_robot, child, describe, read_xml
from cdpr.model.patterns import is_planar, is_point_mass
from cdpr.model.robot import Robot, RobotWarning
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
ASSUMED_ES = 6e4  # N: E S for a file without <cable> (ROWC's cable)


def _xyz(element: ET.Element, where: str, planar: bool) -> list[float]:
    """x, y, z of an element; a planar robot's (x, y) plane is the project's (x, z) plane."""
    x, y, z = (attribute(element, k, where) for k in "xyz")
    if planar:
        if z != 0.0:
            raise RobotFileError(f"{where}: a planar robot's points lie in WireX's x-y plane (z = 0), got z = {z:g}")
        return [x, 0.0, y]
    return [x, y, z]


def _pulley(base: ET.Element, where: str, planar: bool) -> dict[str, Any] | None:
    """The swivelling pulley of a chain's <base>: its ``radius`` and, as the swivel axis, the z
    axis of the base frame (the column a13, a23, a33 of its orientation; identity when not given),
    along which WireX's cable arrives from the winch, as in cdpr (docs/robot-files.md). None for
    no pulley (radius 0), and for a planar robot, whose pulley axes leave its plane (WireX's z)."""
    radius = attribute(base, "radius", where, 0.0)
    axis = [attribute(base, key, where, 1.0 if key == "a33" else 0.0) for key in ("a13", "a23", "a33")]
    if radius == 0.0 or planar:
        return None
    return {"radius": radius, "axis": axis}


def _check_children(parent: ET.Element, read: set[str], ignored: set[str], where: str) -> None:
    for e in parent:
        if e.tag not in read | ignored:
            raise RobotFileError(f"{where}: {describe(e)} is not supported (read: {', '.join(sorted(read))}; "
                                 f"left out: {', '.join(sorted(ignored))})")


def _winch(models: ET.Element, winch_name: str, origin: str,
           assumed: list[str]) -> tuple[WinchParameters, float | None]:
    """The winch named by the chains: its parameters and f_max (N). A file that defines no winch
    of that name gets the default winch (as WireX loads it with its own), noted in ``assumed``,
    and f_max None."""
    found = [w for w in models.findall("winch") if w.attrib.get("name") == winch_name]
    if len(found) > 1:
        raise RobotFileError(f"{origin}: <winch name={winch_name!r}> (the chains' winchtype): expected one, found "
                             f"{len(found)}")
    if not found:
        present = ", ".join(repr(w.attrib.get("name", "")) for w in models.findall("winch")) or "none"
        assumed.append(f"the project's default winch (docs/robot-files.md) for the winch {winch_name!r} the chains "
                       f"name, which the file does not define (it defines {present})")
        return WinchParameters(), None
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


def _cable(models: ET.Element, origin: str, application: ET.Element | None,
           assumed: list[str]) -> tuple[float, float, float | None]:
    """E, S and t_min of the file's one <cable>. Without one: ASSUMED_ES as E S (E 1, S ASSUMED_ES)
    and t_min from the <application>'s min_cable_load, else 0."""
    cables = models.findall("cable")
    if len(cables) > 1:
        raise RobotFileError(f"{origin}: <models>: expected one <cable> (elasticity, radius), found {len(cables)}")
    if cables:
        cw = f"{origin}: {describe(cables[0])}"
        return (attribute(cables[0], "elasticity", cw), math.pi * attribute(cables[0], "radius", cw) ** 2,
                attribute(cables[0], "minimum_load", cw, 0.0))
    assumed.append(f"no <cable>: E S = {ASSUMED_ES:g} N (ROWC's cable)")
    t_min = None
    if application is not None and "min_cable_load" in application.attrib:
        t_min = attribute(application, "min_cable_load", f"{origin}: {describe(application)}")
    return 1.0, ASSUMED_ES, t_min


def _box_inertia(mass: float, anchors: np.ndarray) -> np.ndarray:
    """The inertia of a uniform box of ``mass`` spanning the anchor points: each side at least a
    tenth of the longest and 1 cm (anchors in a plane make a plate, not a sheet of zero inertia)."""
    sides = np.ptp(anchors, axis=0)
    sides = np.maximum(sides, max(0.1 * sides.max(), 0.01))
    a, b, c = sides ** 2
    return mass / 12.0 * np.diag([b + c, a + c, a + b])


def _platform(platform: ET.Element, pw: str, pattern: str, planar: bool, anchors: np.ndarray,
              assumed: list[str]) -> dict[str, Any]:
    """Mass, centre of mass and inertia of the <platform>. WireX's files carry a placeholder
    platform (a lone Ixx, a centre of gravity far off the platform): an inertia no rigid body has
    becomes the box spanning the anchor points', a centre of mass off the anchors' box by more
    than its size the reference point P, each noted in ``assumed``."""
    mass = attribute(platform, "mass", pw)
    inertia = np.zeros((3, 3))
    tensor = platform.findall("inertiatensor")
    if len(tensor) > 1:
        raise RobotFileError(f"{pw}: expected at most one <inertiatensor>, found {len(tensor)}")
    for key, i, j in INERTIA:
        if tensor:
            inertia[i, j] = inertia[j, i] = attribute(tensor[0], key, f"{pw}: <inertiatensor>", 0.0)
    cog = platform.findall("centerofgravity")
    com = np.asarray(_xyz(cog[0], f"{pw}: <centerofgravity>", planar) if cog else [0.0, 0.0, 0.0])
    if is_point_mass(pattern):
        return {"mass": mass, "com": [0.0, 0.0, 0.0], "inertia": inertia.tolist()}
    why = _core.inertia_error(pattern, inertia)
    if why:
        box = _box_inertia(mass, anchors)
        assumed.append(f"the inertia of a uniform box spanning the anchor points, "
                       f"diag({', '.join(f'{v:.4g}' for v in np.diag(box))}) kg m^2, in place of the file's "
                       f"diag({', '.join(f'{v:g}' for v in np.diag(inertia))}) ({why})")
        inertia = box
    lo, hi = anchors.min(axis=0), anchors.max(axis=0)
    size = max(float(np.max(hi - lo)), 0.01)
    if np.any(com < lo - size) or np.any(com > hi + size):
        assumed.append(f"the centre of gravity at P in place of the file's ({', '.join(f'{v:g}' for v in com)}) m, "
                       f"off the anchor points' box by more than its size")
        com = np.zeros(3)
    return {"mass": mass, "com": com.tolist(), "inertia": inertia.tolist()}


def load_wirex(path: str | os.PathLike, *, home_pose: Any = None, name: str | None = None) -> Robot:
    """A robot from a WireX robot file (``.wcrfx``).

    Each ``<chain>`` is a cable: its ``<base>`` x, y, z the exit point, its ``<platform>`` x, y, z
    the anchor point. The ``<base>``'s ``radius`` is the cable's swivelling pulley there, its
    swivel axis the base frame's z axis (``a13``, ``a23``, ``a33``), as WireX's pulley model
    takes them (planar robots: no pulleys, their axes leave the plane). The ``<platform>`` gives the mass, ``<centerofgravity>`` the centre of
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
    assumed: list[str] = []
    applications = robot.findall("application")
    application = applications[0] if applications else None
    winch, f_max = _winch(models, winch_types.pop(), origin, assumed)
    E, S, t_min = _cable(models, origin, application, assumed)
    if f_max is None:  # the default winch: the application's largest cable load, else what the winch gives
        if application is not None and "max_cable_load" in application.attrib:
            f_max = attribute(application, "max_cable_load", f"{origin}: {describe(application)}")
            winch = dataclasses.replace(winch, torque_limit=f_max * winch.drum_radius / winch.gear_ratio)
        else:
            f_max = winch.max_tension
        assumed.append(f"t_max = {f_max:g} N (the <application>'s max_cable_load, else the default winch's), the "
                       f"motor torque limit {winch.torque_limit:.4g} N m that gives it")
    t_min = 0.0 if t_min is None else t_min

    cables = []
    for c in chains:
        cwh = f"{origin}: {describe(c)}"
        base = child(c, "base", cwh)
        cable: dict[str, Any] = {"name": c.attrib.get("id", str(len(cables) + 1)),
                                 "exit_point": _xyz(base, f"{cwh}: <base>", planar)}
        pulley = _pulley(base, f"{cwh}: <base>", planar)
        if pulley:
            cable["pulley"] = pulley
        anchor = _xyz(child(c, "platform", cwh), f"{cwh}: <platform>", planar)
        if point_mass:  # no rotation: the platform point's offset moves the cable's base point
            cable["exit_point"] = (np.array(cable["exit_point"]) - anchor).tolist()
        else:
            cable["anchor_point"] = anchor
        cables.append(cable)

    platform = child(robot, "platform", rw)
    anchors = np.array([c.get("anchor_point", [0.0, 0.0, 0.0]) for c in cables])
    platform_data = _platform(platform, f"{rw}: {describe(platform)}", pattern, planar, anchors, assumed)
    if home_pose is None:
        centre = np.mean([c["exit_point"] for c in cables], axis=0)
        home_pose = {"3R3T": [*centre, 0, 0, 0], "3T": list(centre), "1R2T": [centre[0], centre[2], 0],
                     "2T": [centre[0], centre[2]]}[pattern]
    robot_name = robot.attrib.get("name", "") or Path(path).stem
    description = robot.attrib.get("description", "")
    data = {
        "name": name or robot_name.lower().replace(" ", "_"),
        "description": f"{robot_name} (WireX robot file{': ' + description if description else ''}).",
        "source": f"Imported from the WireX robot file {origin} by cdpr.io.load_wirex."
                  + (f" ASSUMED: {'; '.join(assumed)}." if assumed else ""),
        "motion_pattern": pattern,
        "home_pose": [float(v) for v in np.asarray(home_pose, dtype=float).ravel()],
        "defaults": {"t_min": t_min, "t_max": f_max, "E": E, "S": S},
        "platform": platform_data,
        "cables": cables,
        "winch": winch.as_dict(),
    }
    if assumed:
        warnings.warn(f"{origin}: ASSUMED " + "; ".join(assumed), RobotWarning, stacklevel=2)
    return build_robot(data, origin)
