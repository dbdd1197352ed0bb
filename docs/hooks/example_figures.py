"""MkDocs hook: runs every script in examples/ before the build, each writing its figure into a
temporary folder (CDPR_FIGURES), and adds those figures to the site as figures/NAME.png, so that
the Examples page shows what the scripts make today. A script that fails stops the build."""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

from mkdocs.structure.files import File

ROOT = Path(__file__).resolve().parents[2]
_SOURCE = Path(tempfile.mkdtemp(prefix="cdpr-figures-"))  # holds figures/NAME.png


def on_pre_build(config, **kwargs):  # noqa: ANN001, ANN003 - MkDocs' hook signature
    figures = _SOURCE / "figures"
    figures.mkdir(exist_ok=True)
    env = dict(os.environ, CDPR_FIGURES=str(figures), MPLBACKEND="Agg")
    for script in sorted((ROOT / "examples").glob("*.py")):
        done = subprocess.run([sys.executable, str(script)], env=env, capture_output=True, text=True)
        if done.returncode != 0:
            raise SystemExit(f"examples/{script.name} failed:\n{done.stderr}")


def on_files(files, config, **kwargs):  # noqa: ANN001, ANN003
    for figure in sorted((_SOURCE / "figures").glob("*.png")):
        files.append(File(f"figures/{figure.name}", str(_SOURCE), config["site_dir"], config["use_directory_urls"]))
    return files
