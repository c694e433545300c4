"""A metric registered once reaches every view: gait.json, summary.json, the
sweep store, the printed walk summary and the `results` table."""
from __future__ import annotations

import json
import sqlite3

import pytest

from hexcpg.analysis.metrics import BY_NAME, Metric, register_metric, unregister_metric
from hexcpg.core.errors import HexcpgError


@pytest.fixture
def top_height():
    m = register_metric(Metric("top_height", "m", "REAL", "highest body centre",
                               lambda a: a.motion["body_height_m"]["max"], ".4f",
                               definition="the body centre's highest world z after the settle time"))
    yield m
    unregister_metric("top_height")
    assert "top_height" not in BY_NAME


def test_a_registered_metric_reaches_all_five_views(tmp_path, hexcpg_run, top_height):
    rc, out, err = hexcpg_run("walk", "--duration", "3", "--no-video", "--no-viewer", "--out", tmp_path / "w")
    assert rc == 0, err
    gait = json.loads((tmp_path / "w" / "gait.json").read_text())
    summary = json.loads((tmp_path / "w" / "summary.json").read_text())
    value = gait["metrics"]["top_height"]
    assert value == summary["metrics"]["top_height"] == summary["body_height_m"]["max"]  # gait.json, summary.json
    assert gait["units"]["top_height"] == "m" and "highest world z" in gait["definitions"]["top_height"]
    assert f"top_height {value:.4f} m" in out  # the printed walk summary
    exp = tmp_path / "e.toml"
    exp.write_text('[base]\nduration = 2.0\n[grid]\nfreq = [1.0, 1.5]\n')
    rc, out, err = hexcpg_run("sweep", exp, "--workers", "1", "--out", tmp_path / "s")
    assert rc == 0, err
    db = sqlite3.connect(tmp_path / "s" / "results.sqlite")
    assert "top_height" in {r[1] for r in db.execute("PRAGMA table_info(results)")}  # the store: a column
    stored = [r[0] for r in db.execute("SELECT top_height FROM results")]
    db.close()
    assert len(stored) == 2 and all(isinstance(v, float) for v in stored)
    rc, out, err = hexcpg_run("results", tmp_path / "s")
    assert rc == 0 and "top_height [m]" in out.splitlines()[0] and "damaged" not in err, (out, err)  # the table


def test_a_metric_name_is_refused_when_taken_or_not_a_column_name():
    with pytest.raises(HexcpgError, match="already registered"):
        register_metric(Metric("speed", "m/s", "REAL", "again", lambda a: 0.0))
    with pytest.raises(HexcpgError, match="lower-case letters, digits and '_'"):
        register_metric(Metric("drop table", "-", "REAL", "bad", lambda a: 0.0))
    with pytest.raises(HexcpgError, match="one of hexcpg's own metrics"):
        unregister_metric("speed")
