"""Robots from and to other formats: CASPR's model XML (:func:`load_caspr`), WireX's robot files
(:func:`load_wirex`) and the project's own robot file (:func:`save_yaml`). docs/import.md
describes each format as read. Depends on ``cdpr.model`` only."""

from cdpr.io.caspr import CASPR_IDEAL_ES, load_caspr
from cdpr.io.wirex import load_wirex
from cdpr.io.yaml_format import robot_to_dict, save_yaml

__all__ = ["load_caspr", "load_wirex", "save_yaml", "robot_to_dict", "CASPR_IDEAL_ES"]
