"""CASPR's model XML (a bodies file and a cables file) read into a Robot: one rigid link moved by
a spatial, planar or translational joint, cables from a base point (link 0) to a platform point
(link 1). What is read and what is rejected: docs/import.md."""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np

from cdpr._checks import shown_path
from cdpr.io._xml import build_robot, child, child_text, describe, numbers, parse_number, read_xml
from cdpr.model.pose import pose_from_rotation
from cdpr.model.robot import Robot
from cdpr.model.robot_file import RobotFileError
from cdpr.model.winch import WinchParameters

__all__ = ["load_caspr", "CASPR_IDEAL_ES"]

# E S given to CASPR's ideal (inextensible) cables unless the caller gives one: the shipped
# cogiro's ASSUMED 100 GPa x 12.57 mm^2 (a 4 mm cable), documented in docs/import.md.
CASPR_IDEAL_ES = 100.0e9 * 12.57e-6

# CASPR joint type -> (motion pattern, number of joint coordinates)
JOINTS = {"SPATIAL_EULER_XYZ": ("3R3T", 6), "PLANAR_XZ": ("1R2T", 3), "T_XYZ": ("3T", 3), "P_XZ": ("2T", 2)}
CABLE_TYPES = ("cable_ideal", "cable_linear_spring")
INERTIA_TAGS = ("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz")


def _rot(axis: int, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    i, j = [k for k in range(3) if k != axis]
    r = np.eye(3)
    r[i, i], r[i, j], r[j, i], r[j, j] = c, -s, s, c
    if axis == 1:  # about y the sine signs are the other way round (z x x = y)
        r[i, j], r[j, i] = s, -s
    return r


def _home_pose(joint_type: str, q: list[float], offset: np.ndarray) -> list[float]:
    """CASPR's joint coordinates as the project's pose (the joint frame's offset added)."""
    if joint_type == "SPATIAL_EULER_XYZ":  # R = Rx(a) Ry(b) Rz(g)
        rotation = _rot(0, q[3]) @ _rot(1, q[4]) @ _rot(2, q[5])
        return pose_from_rotation(np.asarray(q[:3]) + offset, rotation).tolist()
    if joint_type == "PLANAR_XZ":  # [x, z, theta], R = Ry(theta) as in 1R2T
        return [q[0] + offset[0], q[1] + offset[2], q[2]]
    if joint_type == "T_XYZ":
        return (np.asarray(q) + offset).tolist()
    return [q[0] + offset[0], q[1] + offset[2]]  # P_XZ


def _body(root: ET.Element, origin: str) -> dict[str, Any]:
    if root.tag != "bodies_system":
        raise RobotFileError(f"{origin}: expected <bodies_system> as the root element, got <{root.tag}>")
    links = child(root, "links", f"{origin}: <bodies_system>")
    rigid = list(links)
    if len(rigid) != 1 or rigid[0].tag != "link_rigid":
        kinds = ", ".join(f"<{e.tag}>" for e in rigid) or "none"
        raise RobotFileError(f"{origin}: <links>: only one <link_rigid> (a single-body robot) is supported, "
                             f"found {kinds}")
    link = rigid[0]
    where = f"{origin}: {describe(link)}"
    joint = child(link, "joint", where)
    joint_type = joint.attrib.get("type", "")
    if joint_type not in JOINTS:
        raise RobotFileError(f"{where}: <joint type={joint_type!r}> is not supported (supported: {', '.join(JOINTS)})")
    pattern, size = JOINTS[joint_type]
    q = numbers(joint.attrib["q_initial"], size, f"{where}: <joint> attribute 'q_initial'") \
        if "q_initial" in joint.attrib else [0.0] * size
    physical = child(link, "physical", where)
    pw = f"{where}: <physical>"
    mass = parse_number(child_text(physical, "mass", pw), f"{pw}: <mass>")
    com = np.array(numbers(child_text(physical, "com_location", pw), 3, f"{pw}: <com_location>"))
    inertia_el = child(physical, "inertia", pw)
    iw = f"{pw}: <inertia>"
    ref = inertia_el.attrib.get("ref", "com")
    if ref not in ("com", "joint"):
        raise RobotFileError(f"{iw}: attribute 'ref' must be 'com' or 'joint', got {ref!r}")
    v = {tag: parse_number(child_text(inertia_el, tag, iw), f"{iw}: <{tag}>") for tag in INERTIA_TAGS}
    inertia = np.array([[v["Ixx"], v["Ixy"], v["Ixz"]], [v["Ixy"], v["Iyy"], v["Iyz"]], [v["Ixz"], v["Iyz"], v["Izz"]]])
    if ref == "joint":  # parallel axis theorem: the inertia at the centre of mass
        inertia = inertia - mass * (com @ com * np.eye(3) - np.outer(com, com))
    parent = child(link, "parent", where)
    parent_num = parse_number(child_text(parent, "num", f"{where}: <parent>"), f"{where}: <parent>: <num>")
    if parent_num != 0:
        raise RobotFileError(f"{where}: <parent>: <num> must be 0 (the base), got {parent_num:g}")
    offset = np.array(numbers(child_text(parent, "location", f"{where}: <parent>"), 3, f"{where}: <parent>: <location>"))
    return {"name": link.attrib.get("name", ""), "pattern": pattern, "home_pose": _home_pose(joint_type, q, offset),
            "mass": mass, "com": com, "inertia": inertia}


def _cable(cable: ET.Element, com: np.ndarray, origin: str) -> dict[str, Any]:
    where = f"{origin}: {describe(cable)}"
    props = child(cable, "properties", where)
    pw = f"{where}: <properties>"
    t_min = parse_number(child_text(props, "force_min", pw), f"{pw}: <force_min>")
    t_max = parse_number(child_text(props, "force_max", pw), f"{pw}: <force_max>")
    out: dict[str, Any] = {"t_min": t_min, "t_max": t_max}
    if cable.tag == "cable_linear_spring":  # CASPR's K: k = K / l, the axial stiffness E S
        out["EA"] = parse_number(child_text(props, "K", pw), f"{pw}: <K>")
    reference = cable.attrib.get("attachment_reference", "")
    if reference not in ("joint", "com"):
        raise RobotFileError(f"{where}: attribute 'attachment_reference' must be 'joint' or 'com', got {reference!r}")
    attachments = list(child(cable, "attachments", where))
    if attachments and attachments[0].tag == "base_rotating_pulley":
        pulley = attachments.pop(0)
        pw = f"{where}: <base_rotating_pulley>"
        # the point where the cable enters the pulley, on its swivel axis, and the direction it
        # enters along: cdpr's exit point and pulley axis (docs/robot-files.md)
        out["exit_point"] = np.array(numbers(child_text(pulley, "fixed_location", pw), 3, f"{pw}: <fixed_location>"))
        out["pulley"] = {"radius": parse_number(child_text(pulley, "pulley_radius", pw), f"{pw}: <pulley_radius>"),
                         "axis": numbers(child_text(pulley, "cable_entry_vector", pw), 3, f"{pw}: <cable_entry_vector>")}
        if len(attachments) != 1 or attachments[0].tag != "attachment":
            raise RobotFileError(f"{where}: <attachments>: a <base_rotating_pulley> is followed by exactly one "
                                 f"<attachment> (on the platform), found {len(attachments)}")
    elif len(attachments) != 2 or any(a.tag != "attachment" for a in attachments):
        raise RobotFileError(f"{where}: <attachments>: exactly two <attachment> (base and platform), or a "
                             f"<base_rotating_pulley> and one <attachment>, are supported, found {len(attachments)} "
                             f"(routing through several points is not)")
    points: dict[int, np.ndarray] = {}
    for a in attachments:
        aw = f"{where}: <attachment>"
        link = parse_number(child_text(a, "link", aw), f"{aw}: <link>")
        if link not in (0, 1) or int(link) in points:
            raise RobotFileError(f"{aw}: <link> must be 0 (the base) for one attachment and 1 (the platform) for "
                                 f"the other, got {link:g}")
        points[int(link)] = np.array(numbers(child_text(a, "location", aw), 3, f"{aw}: <location>"))
    if "pulley" in out:
        if 1 not in points:
            raise RobotFileError(f"{where}: <attachment> after the <base_rotating_pulley>: <link> must be 1 (the platform)")
        points[0] = out["exit_point"]
    out["exit_point"] = points[0]
    out["anchor_point"] = points[1] + (com if reference == "com" else 0.0)
    if "name" in cable.attrib:
        out["name"] = cable.attrib["name"]
    return out


def _cable_set(root: ET.Element, cable_set: str | None, origin: str) -> ET.Element:
    if root.tag != "cables":
        raise RobotFileError(f"{origin}: expected <cables> as the root element, got <{root.tag}>")
    sets = root.findall("cable_set")
    ids = [s.attrib.get("id", "") for s in sets]
    wanted = cable_set if cable_set is not None else root.attrib.get("default_cable_set")
    if wanted is None:
        if len(sets) != 1:
            raise RobotFileError(f"{origin}: <cables> has no attribute 'default_cable_set' and {len(sets)} "
                                 f"<cable_set>: name one (cable_set=...; present: {', '.join(ids) or 'none'})")
        return sets[0]
    for s, i in zip(sets, ids):
        if i == wanted:
            return s
    raise RobotFileError(f"{origin}: <cable_set id={wanted!r}> not found (present: {', '.join(ids) or 'none'})")


def load_caspr(bodies_xml: str | os.PathLike, cables_xml: str | os.PathLike, cable_set: str | None = None, *,
               ES: float | None = None, winch: WinchParameters | None = None, name: str | None = None) -> Robot:
    """A robot from CASPR's model XML: a bodies file with one rigid link and a cables file.

    The link's joint gives the motion pattern (``SPATIAL_EULER_XYZ`` -> 3R3T, ``PLANAR_XZ`` ->
    1R2T, ``T_XYZ`` -> 3T, ``P_XZ`` -> 2T) and, from ``q_initial``, the home pose; its
    ``<physical>`` the mass, centre of mass and inertia. Each ``<cable_ideal>`` or
    ``<cable_linear_spring>`` of the cable set gives a cable: its link-0 attachment the exit
    point, its link-1 attachment the anchor point (a ``<base_rotating_pulley>`` first in place of
    the link-0 attachment: its ``fixed_location`` the exit point, its ``pulley_radius`` and
    ``cable_entry_vector`` the cable's swivelling pulley), ``force_min`` / ``force_max`` the tension
    limits, a spring's ``K`` the axial stiffness E S. For the point-mass patterns an anchor
    point off P is folded into the exit point (a_i - b_i: the same cable at every pose, as the
    platform does not turn).

    Parameters
    ----------
    bodies_xml, cables_xml : str or os.PathLike
        CASPR's ``*_bodies.xml`` and ``*_cables.xml``.
    cable_set : str, optional
        The ``<cable_set id>`` to read; default: the file's ``default_cable_set``.
    ES : float, optional
        Axial stiffness E S (N) of the ideal cables, which CASPR treats as inextensible; default
        ``CASPR_IDEAL_ES`` (100 GPa x 12.57 mm^2, ASSUMED, as the shipped cogiro).
    winch : cdpr.WinchParameters, optional
        Every cable's winch (CASPR has none); default: ROWC's winch with the torque limit raised
        or lowered so that the motors give exactly the largest ``force_max`` (G torque_limit / r).
    name : str, optional
        The robot's name; default: the link's ``name``, lower case.

    Returns
    -------
    cdpr.Robot
        Its ``source`` names the files and what was assumed.

    Raises
    ------
    RobotFileError
        A file that cannot be read, several links, an unsupported joint, a cable set not found,
        pulleys, an unknown cable type, a missing element or attribute: the message names the
        element.

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.io import load_caspr
    >>> robot = load_caspr("tests/data/caspr/CoGiRo_bodies.xml",
    ...                    "tests/data/caspr/CoGiRo_cables.xml")  # doctest: +SKIP
    >>> robot.n_cables, robot.motion_pattern  # doctest: +SKIP
    (8, '3R3T')
    """
    bodies_name, cables_name = shown_path(Path(bodies_xml).name), shown_path(Path(cables_xml).name)
    body = _body(read_xml(bodies_xml, "CASPR bodies"), bodies_name)
    chosen = _cable_set(read_xml(cables_xml, "CASPR cables"), cable_set, cables_name)
    cables = []
    for element in chosen:
        if element.tag not in CABLE_TYPES:
            raise RobotFileError(f"{cables_name}: {describe(element)} in <cable_set id={chosen.attrib.get('id', '')!r}>: "
                                 f"cable type not supported (supported: {', '.join(CABLE_TYPES)})")
        cables.append(_cable(element, body["com"], cables_name))
    if not cables:
        raise RobotFileError(f"{cables_name}: <cable_set id={chosen.attrib.get('id', '')!r}> holds no cable")
    ideal = [c for c in cables if "EA" not in c]
    stiffness = CASPR_IDEAL_ES if ES is None else float(ES)
    for c in ideal:
        c["EA"] = stiffness
    point_mass = body["pattern"] in ("3T", "2T")
    for c in cables:
        anchor = c.pop("anchor_point")
        if point_mass:
            c["exit_point"] = c["exit_point"] - anchor
        else:
            c["anchor_point"] = anchor.tolist()
        c["exit_point"] = c["exit_point"].tolist()
    t_max = max(c["t_max"] for c in cables)
    if winch is None:
        base = WinchParameters()
        winch = WinchParameters(**{**base.as_dict(), "torque_limit": t_max * base.drum_radius / base.gear_ratio})
    assumed = []
    if ideal and ES is None:
        assumed.append(f"E S = {stiffness:g} N of the ideal cables (CASPR gives none)")
    assumed.append("the winch (CASPR gives none)")
    source = (f"Imported from CASPR's model files {bodies_name} and {cables_name} (cable set "
              f"{chosen.attrib.get('id', '')!r}) by cdpr.io.load_caspr. ASSUMED: {'; '.join(assumed)}.")
    data = {"name": name or (body["name"].lower() or Path(bodies_xml).stem), "source": source,
            "motion_pattern": body["pattern"], "home_pose": body["home_pose"],
            "platform": {"mass": body["mass"], "com": body["com"].tolist(), "inertia": body["inertia"].tolist()},
            "cables": cables, "winch": winch.as_dict()}
    return build_robot(data, f"{bodies_name} + {cables_name}")
