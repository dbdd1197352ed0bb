"""The documentation site builds with warnings as errors (mkdocs build --strict: broken links,
missing pages, API entries that do not resolve), its example scripts run and their figures are on
the Examples page, the API reference covers the public functions and shows no raw Sphinx role."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RAW_ROLE = re.compile(r":(?:py:)?(?:func|meth|class|attr|mod|data|obj|exc|const):(?:<code>|`)[^<`]*")


def test_the_site_builds_strictly(tmp_path):
    pytest.importorskip("mkdocs", reason="the docs extra (mkdocs, mkdocs-material, mkdocstrings) is not installed")
    pytest.importorskip("mkdocstrings", reason="the docs extra is not installed")
    site = tmp_path / "site"
    done = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-d", str(site)], cwd=ROOT,
                          capture_output=True, text=True, env=dict(os.environ, NO_MKDOCS_2_WARNING="1"))
    assert done.returncode == 0, done.stdout + done.stderr
    for figure in ("sotda_rowc.png", "stiffness_rowc.png", "workspace_rowc.png", "robot_view.png"):
        assert (site / "figures" / figure).stat().st_size > 10_000, figure
    examples = (site / "examples" / "index.html").read_text()
    assert all(f"figures/{f}" in examples for f in ("sotda_rowc.png", "workspace_rowc.png"))
    reference = "".join(p.read_text() for p in (site / "api").rglob("*.html"))
    for name in ("load_robot", "workspace_boundary", "run_study", "robot_3d", "TensionDistribution", "make_app"):
        assert f'id="cdpr.' in reference and name in reference, name
    # no Sphinx role reaches a page as text (":func:<code>cdpr.solve</code>"): docs/hooks/sphinx_roles.py
    # makes each a cross-reference
    raw = [(page.relative_to(site).as_posix(), role) for page in site.rglob("*.html")
           for role in RAW_ROLE.findall(page.read_text(encoding="utf-8"))]
    assert raw == []
    assert '<a class="autorefs autorefs-internal"' in (site / "api" / "plots" / "index.html").read_text()
    # every page in docs/ is in the navigation (a page left out is a page nobody finds)
    nav = (ROOT / "mkdocs.yml").read_text()
    pages = [p.relative_to(ROOT / "docs").as_posix() for p in (ROOT / "docs").rglob("*.md")]
    assert [p for p in pages if p not in nav] == []
