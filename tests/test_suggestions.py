"""Misspellings get 'did you mean', every command explains itself, and the
project says how to cite it."""
from __future__ import annotations

import pytest

from hexcpg.cli import build_parser

CASES = [
    (["wlak"], "did you mean 'walk'?"),
    (["walk", "--durtion", "3"], "unrecognized arguments: --durtion 3 (did you mean '--duration'?)"),
    (["walk", "--gait", "trpod"], "did you mean 'tripod'?"),
    (["walk", "--terrain", "rugh"], "did you mean 'rough'?"),
    (["walk", "--controller", "hybird"], "did you mean 'hybrid'?"),
    (["sweep", "gait-sped"], "did you mean 'gait-speeds'?"),
]


@pytest.mark.parametrize("args,hint", CASES, ids=[" ".join(a) for a, _h in CASES])
def test_misspelled_commands_options_and_names_get_a_suggestion(hexcpg_run, args, hint):
    rc, out, err = hexcpg_run(*args)
    assert rc == 2 and hint in err and len(err.strip().splitlines()) == 1, err


def test_a_misspelled_metric_or_parameter_gets_a_suggestion_and_the_list(hexcpg_run, tmp_path):
    exp = tmp_path / "e.toml"
    exp.write_text('[base]\nduration = 1.0\n[grid]\nfreq = [1.0, 1.5]\n')
    assert hexcpg_run("sweep", exp, "--workers", "1", "--out", tmp_path / "s")[0] == 0
    rc, out, err = hexcpg_run("plot", tmp_path / "s", "--x", "freq", "--y", "spede")
    assert rc == 2 and "did you mean 'speed'?" in err and "(metrics: speed, path_speed," in err, err
    bad = tmp_path / "bad.toml"
    bad.write_text('[grid]\nfrq = [1.0, 1.5]\n')
    rc, out, err = hexcpg_run("sweep", bad, "--out", tmp_path / "b")
    assert rc == 2 and "unknown parameter 'frq'" in err and "did you mean 'freq'?" in err, err
    rc, out, err = hexcpg_run("walk", "--terrain", "flat", "--gap-width", "0.1")
    assert rc == 2 and "gap_width is an option of terrain 'gaps' or 'mixed', not of 'flat'" in err, err


def test_every_command_has_a_description():
    parser = build_parser()
    missing = [name for name, p in parser.commands.items() if not (p.description or "").strip()]
    assert missing == []


def test_the_project_says_how_to_cite_it():
    from pathlib import Path
    text = (Path(__file__).resolve().parents[1] / "CITATION.cff").read_text()
    assert text.startswith("cff-version: 1.2.0") and "title:" in text and "license: MIT" in text
