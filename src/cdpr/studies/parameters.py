"""The parameters a study can sweep, one table: what each changes and its unit.

A robot parameter gives a new robot (:meth:`Robot.replace`); a wrench parameter sets one
component of the external wrench; a controller parameter scales the closed loop's gains; ``nu``
is SOTDA's blend coefficient.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from cdpr.model import patterns
from cdpr.model.robot import Robot

__all__ = ["PARAMETERS", "Parameter", "apply_robot_parameters"]


def _scaled_spread(robot: Robot, factor: float, axes: tuple[int, ...]) -> dict[str, Any]:
    """Exit points moved away from (factor > 1) or towards their centroid along ``axes``."""
    a = np.array(robot.exit_points, dtype=float)
    c = a.mean(axis=0)
    a[:, axes] = c[list(axes)] + factor * (a[:, axes] - c[list(axes)])
    return {"exit_points": a}


@dataclass(frozen=True)
class Parameter:
    """One sweepable parameter: its kind ("robot", "wrench", "controller", "sotda"), unit,
    description and, for robot parameters, the :meth:`Robot.replace` fields for a value.

    Parameters
    ----------
    kind : {"robot", "wrench", "controller", "sotda"}
    unit : str
        The value's unit ("1" for a factor).
    description : str
    change : callable, optional
        Robot parameters: ``change(robot, value)`` gives the :meth:`Robot.replace` keyword
        arguments for ``value``.

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.studies import PARAMETERS
    >>> p = PARAMETERS["t_max"]
    >>> p.kind, p.unit
    ('robot', 'N')
    >>> p.change(cdpr.load_robot("rowc"), 300.0)["t_max"].tolist()
    [300.0, 300.0, 300.0, 300.0, 300.0, 300.0, 300.0, 300.0]
    """

    kind: str
    unit: str
    description: str
    change: Callable[[Robot, float], dict[str, Any]] | None = None


PARAMETERS: dict[str, Parameter] = {
    "t_min": Parameter("robot", "N", "the lower tension limit of every cable",
                       lambda r, v: {"t_min": np.full(r.n_cables, v)}),
    "t_max": Parameter("robot", "N", "the upper tension limit of every cable",
                       lambda r, v: {"t_max": np.full(r.n_cables, v)}),
    "ES_scale": Parameter("robot", "1", "a factor on every cable's axial stiffness E S",
                          lambda r, v: {"ES": np.asarray(r.ES) * v}),
    "l_extra": Parameter("robot", "m", "extra cable length in series with every cable, k_i = E S / (l_i + l_extra): "
                         "the compliance of winch, drum and pulleys as an equivalent length",
                         lambda r, v: {"l_extra": np.full(r.n_cables, v)}),
    "pulley_radius": Parameter("robot", "m", "a swivelling pulley of this radius at every exit point (0: point exits); "
                               "the robot's own axes, vertical (+z) where it has none",
                               lambda r, v: {"pulley_radius": np.full(r.n_cables, v),
                                             "pulley_axis": np.where(r.pulley_radius[:, None] > 0, r.pulley_axis,
                                                                     [0.0, 0.0, 1.0]) if v > 0 else None}),
    "frame_compliance": Parameter("robot", "m/N", "1 / the frame's stiffness along the cable at every exit point, "
                                  "a spring in series with the cable (0: rigid)",
                                  lambda r, v: {"frame_stiffness": np.full(r.n_cables, 1.0 / v if v != 0 else np.inf)}),
    "frame_scale": Parameter("robot", "1", "the exit points scaled about their centroid",
                             lambda r, v: _scaled_spread(r, v, (0, 1, 2))),
    "exit_spread_x": Parameter("robot", "1", "the exit points' spread along x scaled about their centroid",
                               lambda r, v: _scaled_spread(r, v, (0,))),
    "exit_spread_y": Parameter("robot", "1", "the exit points' spread along y (the frame's depth) scaled about "
                               "their centroid", lambda r, v: _scaled_spread(r, v, (1,))),
    "exit_spread_z": Parameter("robot", "1", "the exit points' spread along z scaled about their centroid",
                               lambda r, v: _scaled_spread(r, v, (2,))),
    "kp_scale": Parameter("controller", "1", "a factor on the closed loop's proportional gains"),
    "kd_scale": Parameter("controller", "1", "a factor on the closed loop's derivative gains"),
    "nu": Parameter("sotda", "1", "SOTDA's blend coefficient (0: barycenter, 1: stiffness-oriented)"),
    **{name: Parameter("wrench", "N" if name[0] == "f" else "N m", f"the external wrench's {name} component")
       for name in ("fx", "fy", "fz", "mx", "my", "mz")},
}


def apply_robot_parameters(robot: Robot, values: Mapping[str, float]) -> Robot:
    """``robot`` with every robot parameter of ``values`` applied, in the table's order."""
    current = robot
    for name, p in PARAMETERS.items():
        if name in values and p.kind == "robot" and p.change is not None:
            current = current.replace(**p.change(current, float(values[name])))
    return current


def check_parameter(name: str, pattern: str, where: str) -> Parameter:
    """The parameter ``name``, or a ValueError naming ``where`` (a wrench component the pattern
    cannot take is an error too)."""
    if name not in PARAMETERS:
        raise ValueError(f"{where}: unknown parameter {name!r} (expected one of {', '.join(PARAMETERS)})")
    if PARAMETERS[name].kind == "wrench" and name not in patterns.wrench_names(pattern):
        raise ValueError(f"{where}: the {pattern} pattern has no {name} component "
                         f"(its wrench: {', '.join(patterns.wrench_names(pattern))})")
    return PARAMETERS[name]
