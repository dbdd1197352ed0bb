"""Faults injected into a run of the built-in plant: a cable that snaps, an encoder that freezes."""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Fault"]


@dataclass(frozen=True)
class Fault:
    """A fault injected into a run (the built-in plant), on one cable (0-based index).

    - ``Fault.cable_snap(cable, at)``: from time ``at`` the cable carries no tension.
    - ``Fault.encoder_freeze(cable, at, until=inf)``: over [at, until) the controller reads the
      winch's last length before ``at`` and a zero drum rate.

    The run goes on; its events and summary say what happened (``SimulationResult.event_log``).
    The values are checked against the robot when the simulation starts (a ValueError there).

    Parameters
    ----------
    kind : {"cable_snap", "encoder_freeze"}
    cable : int
        The cable, 0-based.
    at : float
        When the fault starts, s.
    until : float, default inf
        When an encoder freeze ends, s.

    Examples
    --------
    >>> import cdpr
    >>> cdpr.Fault.cable_snap(2, 0.1)
    Fault(kind='cable_snap', cable=2, at=0.1, until=inf)
    >>> cdpr.Fault.encoder_freeze(0, 0.05, until=0.1).until
    0.1
    """

    kind: str
    cable: int
    at: float
    until: float = math.inf

    @classmethod
    def cable_snap(cls, cable: int, at: float) -> "Fault":
        return cls("cable_snap", int(cable), float(at))

    @classmethod
    def encoder_freeze(cls, cable: int, at: float, until: float = math.inf) -> "Fault":
        return cls("encoder_freeze", int(cable), float(at), float(until))
