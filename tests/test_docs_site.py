"""The documentation site builds from docs/ and the docstrings with MkDocs
in strict mode (any warning fails), and holds the CLI and API references."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_the_docs_site_builds_with_warnings_as_errors(tmp_path):
    pytest.importorskip("mkdocs", reason="the test extra installs mkdocs")
    site = tmp_path / "site"
    p = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(site)], cwd=ROOT,
                       capture_output=True, text=True, timeout=300, env={**os.environ, "NO_MKDOCS_2_WARNING": "1"})
    assert p.returncode == 0, p.stdout + p.stderr
    assert "WARNING" not in p.stderr, p.stderr
    cli = (site / "cli" / "index.html").read_text()
    for command in ("walk", "cpg", "analyze", "sweep", "results", "plot", "view", "compare-circuits", "model"):
        assert f"hexcpg {command}" in cli, command
    assert "--hip-scale" in cli  # the help text itself, generated from the parser
    api = (site / "api" / "index.html").read_text()
    assert "Simulate the robot walking" in api and "Trajectory" in api
    for page in ("worksheet", "experiments", "architecture", "trajectory"):
        assert (site / page / "index.html").exists(), page
