"""What the XML importers share: reading numbers from elements and attributes with errors that
name the element, and turning a robot-file dictionary into a validated Robot."""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

from cdpr._checks import shown_path
from cdpr.model.robot import Robot
from cdpr.model.robot_file import RobotFileError, parse_robot_dict


def read_xml(path: str | os.PathLike, kind: str) -> ET.Element:
    """The root element of an XML file; a RobotFileError when it cannot be read or parsed."""
    p = Path(path)
    try:
        return ET.parse(p).getroot()
    except OSError as e:
        raise RobotFileError(f"{shown_path(p)}: cannot read the {kind} file ({e.strerror})") from None
    except ET.ParseError as e:
        raise RobotFileError(f"{shown_path(p.name)}: not valid XML ({e})") from None


def describe(element: ET.Element) -> str:
    """``<tag name="..">`` or ``<tag id="..">``: how an error names an element."""
    for key in ("name", "id", "num"):
        if key in element.attrib:
            return f'<{element.tag} {key}="{element.attrib[key]}">'
    return f"<{element.tag}>"


def parse_number(text: str | None, where: str) -> float:
    """A finite number from XML text; ``where`` names the element or attribute."""
    try:
        value = float((text or "").strip())
    except ValueError:
        raise RobotFileError(f"{where}: expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise RobotFileError(f"{where}: expected a finite number, got {text!r}")
    return value


def numbers(text: str | None, size: int, where: str) -> list[float]:
    """``size`` whitespace-separated numbers from XML text."""
    parts = (text or "").split()
    if len(parts) != size:
        raise RobotFileError(f"{where}: expected {size} numbers, got {text!r}")
    return [parse_number(p, where) for p in parts]


def attribute(element: ET.Element, key: str, where: str, default: float | None = None) -> float:
    """A numeric attribute; missing is an error unless ``default`` is given."""
    if key not in element.attrib:
        if default is None:
            raise RobotFileError(f"{where}: attribute {key!r} is missing")
        return default
    return parse_number(element.attrib[key], f"{where} attribute {key!r}")


def child(parent: ET.Element, tag: str, where: str) -> ET.Element:
    """The one child ``<tag>`` of ``parent``; missing or repeated is an error."""
    found = parent.findall(tag)
    if len(found) != 1:
        raise RobotFileError(f"{where}: expected one <{tag}>, found {len(found)}")
    return found[0]


def child_text(parent: ET.Element, tag: str, where: str) -> str:
    return child(parent, tag, where).text or ""


def build_robot(data: dict[str, Any], origin: str) -> Robot:
    """A Robot from a robot-file dictionary, validated as a robot file is (errors name ``origin``)."""
    return Robot(parse_robot_dict(data, origin))
