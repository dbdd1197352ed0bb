"""Robot files: the YAML format, its loading and its validation.

The format (every key is listed here; any other key is an error)::

    name: rowc                      # required, a string
    description: ...                # optional text
    source: ...                     # optional citation / provenance text
    motion_pattern: 3R3T            # required: 3R3T, 1R2T, 3T or 2T
    gravity: [0, 0, -9.81]          # optional, m/s^2 in F_b (documented default: [0, 0, -9.81])
    home_pose: [1.5, 0.35, 0.59, 0, 0, 0]   # required, in the pattern's coordinates
    defaults:                       # optional per-cable values, used by every cable that has none
      t_min: 10.0                   # N
      t_max: 200.0                  # N
      E: 80.0e9                     # Pa, together with S (m^2) ...
      S: 0.75e-6
      # EA: 60000.0                 # ... or the axial stiffness E S directly (N), not both
      l_extra: 0.0                  # m, drum to exit point (documented default: 0)
      pulley: {radius: 0.02, axis: [0, 0, 1]}   # a swivelling pulley at every exit point (optional)
      frame_stiffness: 2.0e6        # N/m along the cable at the exit point, in series (default .inf: rigid)
    platform:                       # required
      mass: 3.0                     # kg
      com: [0, 0, 0]                # m in F_p (documented default: [0, 0, 0])
      inertia: [0.025, 0.0325, 0.0125]   # kg m^2 at the centre of mass, in F_p: a 3x3 matrix or
                                         # its diagonal; required except for point-mass patterns
    cables:                         # required list, one entry per cable
      - exit_point: [3.0, 0.14, 1.5]     # a_i in F_b (m)
        anchor_point: [0.1, -0.05, -0.15] # b_i^p in F_p (m); omitted (= P) for point masses
        # optional per cable: name, t_min, t_max, E, S, EA, l_extra, pulley, frame_stiffness (override the
        # defaults; pulley key by key: radius in m, 0 for a point exit; axis, the swivel axis)
    winch:                          # optional, every cable's winch and motor; each key optional,
      drum_radius: 0.045            # m          (documented default: ROWC's winch, as here)
      gear_ratio: 5.0               # motor turns per drum turn
      rotor_inertia: 1.5e-4         # kg m^2 at the motor
      drum_inertia: 5.0e-4          # kg m^2 at the drum
      viscous_friction: 0.0         # N m s/rad at the drum
      coulomb_friction: 0.0         # N m at the drum
      coulomb_smoothing: 0.01       # rad/s, tanh width of the Coulomb term
      torque_limit: 2.6             # N m at the motor: the cable tension it holds is G torque_limit / r
      speed_limit: 219.9114857512855  # rad/s at the motor (2100 rpm)

Points have 3 coordinates; planar patterns (1R2T, 2T) also accept [x, z] (y = 0). Every cable
must end up with t_min, t_max and an axial stiffness (E and S, or EA) from itself or from
``defaults``: nothing else is defaulted. The structure (keys, types, counts) is checked here;
the numbers (finite, t_min <= t_max, t_min >= 0, E S > 0, mass >= 0, inertia, winch, no
zero-length cable at the home pose, at least n cables) by the C++ core, which names the field
the same way (``platform.mass``, ``cables[2].t_min``, ``winch.drum_radius``). Every error is a
``RobotFileError`` (a ``ValueError``) whose one-line message names the file and field.
``Robot.from_arrays`` builds the same description and goes through the same checks.

A ``pulley`` (docs/robot-files.md, "Pulleys") puts the exit point on a swivelling pulley of that
radius: the swivel axis (any nonzero vector, normalised; [x, z] for planar patterns) points the
way the cable travels as it arrives from the winch. Without one, the cable leaves from the exit
point itself.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from cdpr import _core
from cdpr._checks import shown, shown_path
from cdpr.model.patterns import PATTERNS, dof, is_planar, is_point_mass
from cdpr.model.winch import WinchParameters

__all__ = ["RobotFileError", "RobotSpec", "read_robot_file", "parse_robot_dict"]

# The keys of each section: the core's list (robot_file_keys.hpp), which its C++ loader reads too.
TOP_KEYS = set(_core.ROBOT_FILE_KEYS["top"])
DEFAULT_KEYS = set(_core.ROBOT_FILE_KEYS["defaults"])
PLATFORM_KEYS = set(_core.ROBOT_FILE_KEYS["platform"])
PULLEY_KEYS = set(_core.ROBOT_FILE_KEYS["pulley"])
CABLE_KEYS = set(_core.ROBOT_FILE_KEYS["cables"])
WINCH_KEYS = set(_core.WINCH_FIELDS)  # the core's kWinchFields (winch.hpp)


class RobotFileError(ValueError):
    """A robot file or robot description that cannot be used; the message names the field."""


@dataclass(frozen=True)
class RobotSpec:
    """Everything a robot file says, as arrays (per-cable values expanded)."""

    name: str
    motion_pattern: str
    exit_points: np.ndarray  # (m, 3)
    anchor_points: np.ndarray  # (m, 3)
    t_min: np.ndarray  # (m,)
    t_max: np.ndarray  # (m,)
    ES: np.ndarray  # (m,)
    l_extra: np.ndarray  # (m,)
    mass: float
    com: np.ndarray  # (3,)
    inertia: np.ndarray  # (3, 3)
    gravity: np.ndarray  # (3,)
    home_pose: np.ndarray  # (n,)
    winch: WinchParameters = field(default_factory=WinchParameters)
    pulley_radius: np.ndarray | None = None  # (m,), 0 for a point exit; None: no pulleys
    pulley_axis: np.ndarray | None = None  # (m, 3) swivel axes; None: no pulleys
    frame_stiffness: np.ndarray | None = None  # (m,) N/m in series with each cable; None: a rigid frame
    description: str = ""
    source: str = ""
    cable_names: tuple[str, ...] = field(default_factory=tuple)
    origin: str = ""  # where the description came from (file name), for error messages
    # The fields a cable took from ``defaults``, as the core names them ("cables[2].t_max",
    # "cables[2]: E S") to the field the file wrote ("defaults.t_max", "defaults: E S").
    defaulted: dict[str, str] = field(default_factory=dict)

    def named_as_written(self, message: str) -> str:
        """``message`` (the core's check) with a field a cable took from ``defaults`` named as
        the file wrote it."""
        for taken, written in self.defaulted.items():
            if message.startswith(taken):
                return written + message[len(taken):]
        return message


def _number(value: Any, where: str) -> float:
    # Whether it is finite and in range is the core's check (one place for file and arrays).
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise RobotFileError(f"{where}: expected a number, got {shown(value)}")
    try:
        return float(value)
    except OverflowError:  # an integer beyond the double range
        raise RobotFileError(f"{where}: {shown(value)} is beyond the range of a number (about 1.8e308)") from None


def _vector(value: Any, size: int | tuple[int, ...], where: str) -> np.ndarray:
    sizes = (size,) if isinstance(size, int) else size
    if not isinstance(value, (list, tuple)) or len(value) not in sizes:
        want = " or ".join(str(s) for s in sizes)
        raise RobotFileError(f"{where}: expected a list of {want} numbers, got {shown(value)}")
    return np.array([_number(v, f"{where}[{k}]") for k, v in enumerate(value)])


def _point(value: Any, pattern: str, where: str) -> np.ndarray:
    planar = is_planar(pattern)
    v = _vector(value, (3, 2) if planar else 3, where)
    return np.array([v[0], 0.0, v[1]]) if v.size == 2 else v


def _check_keys(d: Any, allowed: set[str], where: str) -> dict:
    if not isinstance(d, dict):
        raise RobotFileError(f"{where}: expected a mapping, got {type(d).__name__}")
    for key in d:
        if key not in allowed:
            raise RobotFileError(f"{where}: unknown key {shown(key)} (allowed: {', '.join(sorted(allowed))})")
    return d


def _stiffness(d: dict, where: str) -> float | None:
    """E S from a mapping holding E and S, or EA, or neither (None)."""
    has_es = "E" in d or "S" in d
    if has_es and "EA" in d:
        raise RobotFileError(f"{where}: give either E and S or EA, not both")
    if "EA" in d:
        return _number(d["EA"], f"{where}.EA")
    if has_es:
        if "E" not in d or "S" not in d:
            raise RobotFileError(f"{where}: E and S go together (missing {'S' if 'E' in d else 'E'})")
        return _number(d["E"], f"{where}.E") * _number(d["S"], f"{where}.S")
    return None


def _pulley(own: dict | None, defaults: dict | None, pattern: str, where: str,
            defaulted: dict[str, str]) -> tuple[float, np.ndarray]:
    """A cable's pulley radius and axis, key by key from its own ``pulley`` or the defaults'."""
    own = {} if own is None else _check_keys(own, PULLEY_KEYS, f"{where}.pulley")
    found: dict[str, tuple[Any, str]] = {}
    for key in ("radius", "axis"):
        if key in own:
            found[key] = (own[key], f"{where}.pulley.{key}")
        elif defaults and key in defaults:
            found[key] = (defaults[key], f"defaults.pulley.{key}")
            defaulted[f"{where}.pulley.{key}"] = f"defaults.pulley.{key}"
    if "radius" not in found:
        raise RobotFileError(f"{where}.pulley.radius: required key is missing (m; 0 for a point exit)")
    radius = _number(*found["radius"])
    if "axis" in found:
        value, at = found["axis"]
        axis = _point(value, pattern, at)
    elif radius != 0.0:
        raise RobotFileError(f"{where}.pulley.axis: required key is missing (the swivel axis, a vector)")
    else:
        axis = np.zeros(3)
    return radius, axis


def parse_robot_dict(data: Any, origin: str = "robot") -> RobotSpec:
    """Validates a robot description read from YAML (a dict) and returns its RobotSpec.

    Parameters
    ----------
    data : dict
        The parsed YAML document.
    origin : str
        Prefix of every error message (the file name).

    Raises
    ------
    RobotFileError
        For an unknown key, a missing key, a wrong shape or a non-finite number.
    """
    try:
        spec = _parse(data)
    except RobotFileError as e:
        raise RobotFileError(f"{origin}: {e}") from None
    return replace(spec, origin=origin)


def _parse(data: Any) -> RobotSpec:
    d = _check_keys(data, TOP_KEYS, "top level")
    for key in ("name", "motion_pattern", "home_pose", "platform", "cables"):
        if key not in d:
            raise RobotFileError(f"{key}: required key is missing")
    name = d["name"]
    if not isinstance(name, str) or not name:
        raise RobotFileError(f"name: expected a non-empty string, got {shown(name)}")
    pattern = d["motion_pattern"]
    if pattern not in PATTERNS:
        raise RobotFileError(f"motion_pattern: expected one of {', '.join(PATTERNS)}, got {shown(pattern)}")
    for key in ("description", "source"):
        if key in d and not isinstance(d[key], str):
            raise RobotFileError(f"{key}: expected text, got {type(d[key]).__name__}")
    gravity = _vector(d["gravity"], 3, "gravity") if "gravity" in d else np.array([0.0, 0.0, -9.81])
    home = _vector(d["home_pose"], dof(pattern), f"home_pose ({pattern} coordinates)")

    defaults = _check_keys(d.get("defaults", {}), DEFAULT_KEYS, "defaults")
    default_es = _stiffness(defaults, "defaults")
    default_pulley = _check_keys(defaults["pulley"], PULLEY_KEYS, "defaults.pulley") if "pulley" in defaults else None

    platform = _check_keys(d["platform"], PLATFORM_KEYS, "platform")
    if "mass" not in platform:
        raise RobotFileError("platform.mass: required key is missing")
    mass = _number(platform["mass"], "platform.mass")
    com = _vector(platform["com"], 3, "platform.com") if "com" in platform else np.zeros(3)
    point_mass = is_point_mass(pattern)
    if "inertia" in platform:
        raw = platform["inertia"]
        if isinstance(raw, (list, tuple)) and raw and isinstance(raw[0], (list, tuple)):
            if len(raw) != 3:
                raise RobotFileError(f"platform.inertia: expected a 3x3 matrix or 3 diagonal values, got {shown(raw)}")
            inertia = np.array([_vector(row, 3, f"platform.inertia[{k}]") for k, row in enumerate(raw)])
        else:
            inertia = np.diag(_vector(raw, 3, "platform.inertia"))
    elif point_mass:
        inertia = np.zeros((3, 3))
    else:
        raise RobotFileError(f"platform.inertia: required for motion pattern {pattern}")

    cables = d["cables"]
    if not isinstance(cables, list) or not cables:
        raise RobotFileError("cables: expected a non-empty list of cables")
    rows: dict[str, list] = {k: [] for k in ("exit", "anchor", "t_min", "t_max", "ES", "l_extra", "name",
                                              "pulley_radius", "pulley_axis", "frame_stiffness")}
    defaulted: dict[str, str] = {}
    for i, c in enumerate(cables):
        where = f"cables[{i}]"
        c = _check_keys(c, CABLE_KEYS, where)
        if "exit_point" not in c:
            raise RobotFileError(f"{where}.exit_point: required key is missing")
        rows["exit"].append(_point(c["exit_point"], pattern, f"{where}.exit_point"))
        if "anchor_point" in c:
            rows["anchor"].append(_point(c["anchor_point"], pattern, f"{where}.anchor_point"))
        elif point_mass:
            rows["anchor"].append(np.zeros(3))
        else:
            raise RobotFileError(f"{where}.anchor_point: required for motion pattern {pattern}")
        for key in ("t_min", "t_max"):
            if key in c:
                rows[key].append(_number(c[key], f"{where}.{key}"))
            elif key in defaults:
                rows[key].append(_number(defaults[key], f"defaults.{key}"))
                defaulted[f"{where}.{key}"] = f"defaults.{key}"
            else:
                raise RobotFileError(f"{where}.{key}: not given, and defaults has no {key}")
        es = _stiffness(c, where)
        if es is None:
            if default_es is None:
                raise RobotFileError(f"{where}: no axial stiffness (E and S, or EA), and defaults has none")
            es = default_es
            defaulted[f"{where}: E S"] = "defaults: E S"
        rows["ES"].append(es)
        if "l_extra" in c:
            rows["l_extra"].append(_number(c["l_extra"], f"{where}.l_extra"))
        else:
            rows["l_extra"].append(_number(defaults.get("l_extra", 0.0), "defaults.l_extra"))
            defaulted[f"{where}.l_extra"] = "defaults.l_extra"
        if "pulley" in c or default_pulley is not None:
            radius, axis = _pulley(c.get("pulley"), default_pulley, pattern, where, defaulted)
        else:
            radius, axis = 0.0, np.zeros(3)
        if "frame_stiffness" in c:
            rows["frame_stiffness"].append(_number(c["frame_stiffness"], f"{where}.frame_stiffness"))
        else:
            rows["frame_stiffness"].append(_number(defaults.get("frame_stiffness", np.inf), "defaults.frame_stiffness"))
            defaulted[f"{where}.frame_stiffness"] = "defaults.frame_stiffness"
        rows["pulley_radius"].append(radius)
        rows["pulley_axis"].append(axis)
        cname = c.get("name", str(i + 1))
        if not isinstance(cname, (str, int)):
            raise RobotFileError(f"{where}.name: expected text, got {shown(cname)}")
        rows["name"].append(str(cname))

    winch = _check_keys(d.get("winch", {}), WINCH_KEYS, "winch")
    winch = WinchParameters(**{k: _number(v, f"winch.{k}") for k, v in winch.items()})

    return RobotSpec(
        name=name,
        motion_pattern=pattern,
        exit_points=np.array(rows["exit"]),
        anchor_points=np.array(rows["anchor"]),
        t_min=np.array(rows["t_min"]),
        t_max=np.array(rows["t_max"]),
        ES=np.array(rows["ES"]),
        l_extra=np.array(rows["l_extra"]),
        mass=mass,
        com=com,
        inertia=inertia,
        gravity=gravity,
        home_pose=home,
        winch=winch,
        pulley_radius=np.array(rows["pulley_radius"]),
        pulley_axis=np.array(rows["pulley_axis"]),
        frame_stiffness=np.array(rows["frame_stiffness"]),
        description=d.get("description", "").strip(),
        source=d.get("source", "").strip(),
        cable_names=tuple(rows["name"]),
        defaulted=defaulted,
    )


class _Loader(yaml.SafeLoader):
    """PyYAML's safe loader with YAML 1.2 floats: PyYAML (YAML 1.1) reads 80.0e9 or 1e-6, without
    an exponent sign or a dot, as text; robot files write numbers that way. A scalar PyYAML's
    constructors cannot convert (a '!!bool maybe', a date out of range, an integer of 5000 digits)
    is a YAML error with its line, not a Python exception from inside PyYAML."""

    def construct_object(self, node: yaml.Node, deep: bool = False) -> Any:
        try:
            return super().construct_object(node, deep)
        except (ValueError, TypeError, KeyError, AttributeError, OverflowError) as e:
            if isinstance(e, yaml.YAMLError):
                raise
            value = node.value if isinstance(node, yaml.ScalarNode) else node.tag
            raise yaml.constructor.ConstructorError(None, None, f"cannot read {shown(value)} as {node.tag.split(':')[-1]}",
                                                    node.start_mark) from None


    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        """A mapping with a key written twice is an error at the second (PyYAML keeps the last
        silently); keys merged in with ``<<`` may be overridden, as YAML means them to."""
        if isinstance(node, yaml.MappingNode):
            first: dict[Any, int] = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=deep)
                try:
                    if key in first:
                        raise yaml.constructor.ConstructorError(
                            None, None, f"key {shown(key)} given twice (first at line {first[key] + 1})",
                            key_node.start_mark)
                except TypeError:  # an unhashable key: PyYAML's own error names it
                    break
                first[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep)


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^[-+]?(?:[0-9][0-9_]*\.[0-9_]*(?:[eE][-+]?[0-9]+)?|\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                   |[0-9][0-9_]*[eE][-+]?[0-9]+|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."),
)


def read_robot_file(path: str | os.PathLike) -> RobotSpec:
    """Reads and validates a robot YAML file.

    Raises
    ------
    RobotFileError
        If the file cannot be read or parsed, or fails validation (the message names the field).
    """
    p = Path(path)
    name = shown_path(p.name)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as e:
        raise RobotFileError(f"{shown_path(p)}: cannot read the robot file ({e.strerror})") from None
    except UnicodeDecodeError as e:
        raise RobotFileError(f"{name}: cannot read the robot file: not UTF-8 text (byte {e.start})") from None
    except ValueError as e:  # a NUL in the path
        raise RobotFileError(f"{shown_path(p)}: cannot read the robot file ({e})") from None
    try:
        data = yaml.load(text, Loader=_Loader)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        at = f" at line {mark.line + 1}" if mark is not None else ""
        problem = f": {e.problem}" if isinstance(e, yaml.constructor.ConstructorError) and e.problem else ""
        raise RobotFileError(f"{name}: not valid YAML{at}{problem}") from None
    except RecursionError:
        raise RobotFileError(f"{name}: not valid YAML: nested too deeply") from None
    try:
        return parse_robot_dict(data, name)
    except RecursionError:  # a structure built from aliases that refers to itself
        raise RobotFileError(f"{name}: a value is nested too deeply (a recursive YAML alias?)") from None
