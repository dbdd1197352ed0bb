"""`cdpr reproduce`: the seed study's simulations on the ROWC model, end to end, with a report.

>>> from cdpr.reproduce import STUDIES
>>> sorted(STUDIES)
['map', 'prototype_gap', 'realtime_rule', 'sensitivity', 'static', 'trajectory', 'water_jet', 'workspace']
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Sequence

from cdpr.reproduce.report import write_report
from cdpr.reproduce import design_studies, studies

# Every study of the report, in its order: the seed's, then the shipped design studies.
STUDIES = {**studies.STUDIES, "workspace": design_studies.study_workspace,
           "sensitivity": design_studies.study_sensitivity, "prototype_gap": design_studies.study_prototype_gap}

__all__ = ["STUDIES", "run"]


def _clean(value: object) -> object:
    """JSON-ready numbers, rounded to 12 significant digits so that files are stable."""
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if isinstance(value, float):
        return float(f"{value:.12g}")
    return value


def run(out: str | os.PathLike, studies: Sequence[str] | None = None, *, quick: bool = False) -> dict:
    """Runs the studies (all by default) and writes figures, CSV, results.json, report.md and
    report.html into ``out``. Returns the results.

    Raises
    ------
    ValueError
        For an unknown study name.
    """
    names = list(STUDIES) if not studies else list(studies)
    unknown = [n for n in names if n not in STUDIES]
    if unknown:
        raise ValueError(f"study: unknown {', '.join(unknown)} (expected {', '.join(STUDIES)})")
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    _remove_previous(folder)
    before = set(os.listdir(folder))  # the user's own files: never touched
    results = {"quick": quick}
    for name in names:
        results[name] = STUDIES[name](folder, quick)
    results = _clean(results)
    (folder / "results.json").write_text(json.dumps(results, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    write_report(folder, results)
    written = sorted(set(os.listdir(folder)) - before - {_MANIFEST})
    (folder / _MANIFEST).write_text("".join(f"{name}\n" for name in written), encoding="utf-8")
    return results


_MANIFEST = ".cdpr-reproduce-files"  # what the last run wrote, removed by the next one


def _remove_previous(folder: Path) -> None:
    """Removes the files (and Zarr stores) the previous run wrote into ``folder``, so that a run
    of some studies leaves no other study's old files beside its report."""
    import shutil

    manifest = folder / _MANIFEST
    if not manifest.is_file():
        return
    for name in manifest.read_text(encoding="utf-8").split("\n"):
        path = folder / name
        if not name or path.parent != folder:  # one name per line, inside the folder only
            continue
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path)
        elif path.exists() or path.is_symlink():
            path.unlink()
    manifest.unlink()
