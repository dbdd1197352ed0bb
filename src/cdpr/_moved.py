"""The deprecated module paths (``cdpr.robot``, ``cdpr.solve``, ...), importable until 0.3.

``from cdpr.robot import Robot`` works and warns (DeprecationWarning) that the module is
``cdpr.model.robot``; the public names themselves are importable from ``cdpr``. The three
modules that are public names of the package (``cdpr.trajectory``, ``cdpr.patterns``,
``cdpr.tuning``) are plain aliases of their modules, without a warning.
"""

from __future__ import annotations

import importlib
import sys
import types
import warnings
from typing import Any

MOVED = {
    "cdpr.robot": "cdpr.model.robot",
    "cdpr.robot_file": "cdpr.model.robot_file",
    "cdpr.pose": "cdpr.model.pose",
    "cdpr.winch": "cdpr.model.winch",
    "cdpr.solve": "cdpr.tension.solve",
    "cdpr.simulate": "cdpr.sim.simulate",
    "cdpr.sim_result": "cdpr.sim.result",
    "cdpr.controller": "cdpr.sim.controller",
    "cdpr.mujoco_plant": "cdpr.sim.mujoco_plant",
}
ALIASES = {"cdpr.trajectory": "cdpr.sim.trajectory", "cdpr.patterns": "cdpr.model.patterns",
           "cdpr.tuning": "cdpr.sim.tuning"}


class _MovedModule(types.ModuleType):
    """An old module path: each name read through it warns and comes from the new module."""

    def __init__(self, old: str, new: str):
        super().__init__(old, f"Deprecated (removed in 0.3): moved to {new}.")
        self._new = new

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__"):
            raise AttributeError(name)
        warnings.warn(f"{self.__name__} is deprecated (removed in 0.3): import {name} from {self._new} or from cdpr",
                      DeprecationWarning, stacklevel=2)
        return getattr(importlib.import_module(self._new), name)


def install() -> None:
    """Registers the old paths (called once by ``import cdpr``, after the new modules loaded).
    The old paths sit in ``sys.modules`` only, so that ``cdpr.simulate`` and ``cdpr.solve``
    stay the functions."""
    for old, new in MOVED.items():
        sys.modules.setdefault(old, _MovedModule(old, new))
    for old, new in ALIASES.items():
        sys.modules.setdefault(old, importlib.import_module(new))
