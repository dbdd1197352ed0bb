"""The winch of every cable (drum, gearbox, motor): part of a robot, from its file's ``winch``
section, ``Robot.from_arrays(winch=...)`` or the CLI's ``--winch``. The fields and their defaults
(ROWC's winch) are the C++ core's (``cpp/include/cdpr/model/winch.hpp``); the core validates them.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

from cdpr import _core
__all__ = ["WinchParameters", "ROWC_WINCH"]

# ROWC's winch, the documented default: the core's defaults, read once (no core object is kept,
# so that none outlives the extension module at exit).
_DEFAULT = {name: float(getattr(_core.WinchParameters(), name)) for name in _core.WINCH_FIELDS}


@dataclass(frozen=True)
class WinchParameters:
    """Winch and motor of every cable. The default is ROWC's winch: a 45 mm drum, gearbox 5,
    2.6 N m nominal motor torque, 2100 rpm. Inertias in kg m^2 (rotor at the motor, drum at the
    drum), friction at the drum (viscous N m s/rad, Coulomb N m, smoothed by tanh over
    ``coulomb_smoothing`` rad/s), limits at the motor (N m, rad/s). ROWC's inertias are ASSUMED
    typical values (a ~0.75 kW servo rotor, a 0.5 kg drum): the prototype's are not published.
    With encoder feedback a much lighter winch destabilises the loop (the D term sees
    cable-stretch changes as fast motion).

    The values are checked when a robot is built with the winch (a RobotFileError naming the
    field: r, G, speed_limit and coulomb_smoothing > 0; inertias, frictions and torque_limit
    >= 0; all finite), not here.

    Parameters
    ----------
    drum_radius : float, default 0.045
        r, m.
    gear_ratio : float, default 5.0
        G: motor turns per drum turn.
    rotor_inertia : float, default 1.5e-4
        At the motor, kg m^2.
    drum_inertia : float, default 5e-4
        At the drum, kg m^2.
    viscous_friction : float, default 0.0
        At the drum, N m s/rad.
    coulomb_friction : float, default 0.0
        At the drum, N m.
    coulomb_smoothing : float, default 0.01
        The tanh width of the Coulomb term, rad/s.
    torque_limit : float, default 2.6
        At the motor, N m.
    speed_limit : float, default 219.9 (2100 rpm)
        At the motor, rad/s.

    Examples
    --------
    >>> import cdpr
    >>> round(cdpr.WinchParameters().max_tension, 1)  # G torque_limit / r, N
    288.9
    >>> cdpr.WinchParameters(torque_limit=10.0).max_tension > 1000
    True
    """

    drum_radius: float = _DEFAULT["drum_radius"]
    gear_ratio: float = _DEFAULT["gear_ratio"]
    rotor_inertia: float = _DEFAULT["rotor_inertia"]
    drum_inertia: float = _DEFAULT["drum_inertia"]
    viscous_friction: float = _DEFAULT["viscous_friction"]
    coulomb_friction: float = _DEFAULT["coulomb_friction"]
    coulomb_smoothing: float = _DEFAULT["coulomb_smoothing"]
    torque_limit: float = _DEFAULT["torque_limit"]
    speed_limit: float = _DEFAULT["speed_limit"]

    @property
    def max_tension(self) -> float:
        """The cable tension at which the motor saturates: G torque_limit / r (N, the core's
        ``max_tension``)."""
        return float(self.core().max_tension)

    def core(self) -> Any:
        """As the C++ core's ``WinchParameters``."""
        w = _core.WinchParameters()
        for f in fields(self):
            setattr(w, f.name, float(getattr(self, f.name)))
        return w

    def as_dict(self) -> dict[str, float]:
        """The fields as a robot file's ``winch`` section writes them."""
        return {f.name: float(getattr(self, f.name)) for f in fields(self)}


if tuple(f.name for f in fields(WinchParameters)) != tuple(_core.WINCH_FIELDS):  # a build of another winch.hpp
    raise ImportError(f"cdpr.WinchParameters' fields differ from the core's {tuple(_core.WINCH_FIELDS)} "
                      f"(cpp/include/cdpr/model/winch.hpp): rebuild cdpr")
ROWC_WINCH = WinchParameters()
