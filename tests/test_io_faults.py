"""I/O faults and hostile data, by class (reliability round 2): each case
is tried for real. Read-only folders are read-only mounts (or chmod when
not root), a full disk is a small tmpfs, the file size limit is
setrlimit(RLIMIT_FSIZE), a locked store is held by another process; each
gives one line naming the path and the cause, never a traceback."""
from __future__ import annotations

import json
import os
import re
import resource
import sqlite3
import subprocess
import sys
import time

import pytest

import hexcpg
from hexcpg.app.experiments.runner import run_sweep
from hexcpg.app.experiments.spec import experiment_from_dict
from hexcpg.core.errors import HexcpgError
from hexcpg.core.folders import MANIFEST

from .faults import copy_of, one_line, read_only, run_cli, small_disk


# --- class 1: pages from hostile data (the Chromium cases are in test_viewer.py) -----------

def test_the_page_payload_escapes_every_markup_character():
    from hexcpg.app.viewer import page
    html_text = page({"kind": "sweep", "title": "t", "columns": ["a"], "units": {}, "x": None, "y": None,
                      "rows": [{"a": "<!--<script></script>&"}]})
    payload = html_text.split("<script id='hexcpg-data' type='application/json'>", 1)[1].split("</script>", 1)[0]
    assert "<" not in payload and ">" not in payload and "&" not in payload
    assert json.loads(payload)["rows"][0]["a"] == "<!--<script></script>&"


def test_a_replay_page_is_refused_when_its_kept_trajectory_was_swapped(tmp_path):
    from hexcpg.app.viewer.sweep import write_sweep_viewer
    exp = experiment_from_dict({"base": {"duration": 1.0}, "grid": {"freq": [1.0, 1.5]}})
    run_sweep(exp, tmp_path / "s", workers=1, progress=False, keep_trajectories=True)
    a, b = sorted((tmp_path / "s" / "trajectories").iterdir())
    a.write_bytes(b.read_bytes())
    with pytest.raises(HexcpgError, match="is not the trajectory the sweep recorded"):
        write_sweep_viewer(tmp_path / "s")


# --- class 2: results lost while reporting success ---------------------------------------------

@pytest.mark.parametrize("how", ["removed", "replaced"])
def test_a_store_removed_or_replaced_during_a_sweep_stops_it(tmp_path, monkeypatch, how):
    import hexcpg.app.experiments.runner as runner
    real, calls = runner.evaluate_batch, []

    def evaluate(points, keep, threads):
        calls.append(1)
        if len(calls) == 2:  # the first batch is committed; now the store goes away
            store = tmp_path / "s" / "results.sqlite"
            for suffix in ("", "-wal", "-shm"):
                (tmp_path / "s" / f"results.sqlite{suffix}").unlink(missing_ok=True)
            if how == "replaced":
                sqlite3.connect(store).execute("CREATE TABLE experiment (key, value)").connection.close()
        return real(points, keep, threads)

    monkeypatch.setattr(runner, "evaluate_batch", evaluate)
    monkeypatch.setattr(runner, "BATCH_PER_THREAD", 2)
    exp = experiment_from_dict({"base": {"duration": 1.0}, "grid": {"freq": [1.0, 1.2, 1.4, 1.6, 1.8, 2.0]}})
    with pytest.raises(HexcpgError, match="was removed or replaced while the sweep ran"):
        run_sweep(exp, tmp_path / "s", workers=1, progress=False)


# --- class 3: sized before expanded, refused in under a second ---------------------------------

SIZING = [
    ({"grid": {"freq": {"start": 0.5, "stop": 3, "num": 4000}, "phase": {"start": 1, "stop": 170, "num": 2500}}},
     "the experiment has 1e+07 points"),
    ({"grid": [{"freq": {"start": 0.5, "stop": 3, "num": 60000}}, {"phase": {"start": 1, "stop": 170, "num": 50000}}]},
     "60000 + 50000 grid points"),
    ({"experiment": {"repeats": 3}, "grid": {"freq": {"start": 0.5, "stop": 3, "num": 40000}}}, "times 3 seeds"),
    ({"experiment": {"seeds": [1, 2]}, "points": [{"freq": 1.0 + i * 1e-5} for i in range(60000)]},
     "60000 [[points]], times 2 seeds"),
    ({"grid": {"freq": {"start": 0.5, "stop": 3, "step": 1e-6}}}, "values; at most 100000"),
]


@pytest.mark.parametrize("data,message", SIZING, ids=[m for _d, m in SIZING])
def test_oversized_experiments_are_refused_in_under_a_second(data, message):
    t0 = time.perf_counter()
    with pytest.raises(HexcpgError, match=re.escape(message)):
        experiment_from_dict(data)
    assert time.perf_counter() - t0 < 1.0


def test_an_experiments_points_are_built_lazily():
    exp = experiment_from_dict({"base": {"duration": 1.0}, "grid": {"freq": {"start": 0.5, "stop": 3, "num": 50},
                                                                     "phase": {"start": 10, "stop": 170, "num": 20}}})
    assert len(exp.points) == 1000 and not isinstance(exp.points, (list, tuple))
    assert exp.points[999] == {"duration": 1.0, "freq": 3.0, "phase": 170.0, "video": False}
    assert exp.point_ids[0] != exp.point_ids[1] and len(set(exp.point_ids)) == 1000


@pytest.mark.parametrize("option", ["schedule", "turn_schedule"])
def test_a_huge_schedule_is_refused_by_its_length_before_parsing(option):
    text = "0:gait=tripod;" + "".join(f"{i}:freq=1.0;" for i in range(1, 2_000_000)) if option == "schedule" else \
        ",".join(f"{i}:0.1" for i in range(2_000_000))
    t0 = time.perf_counter()
    with pytest.raises(HexcpgError, match=f"{option} is {len(text)} characters long; at most"):
        hexcpg.resolve(**{option: text})
    assert time.perf_counter() - t0 < 1.0


def test_toml_nested_thousands_deep_is_one_line(tmp_path, capsys):
    deep = tmp_path / "deep.toml"
    deep.write_text("a = " + "[" * 5000 + "]" * 5000 + "\n")
    one_line(*run_cli(capsys, "walk", "--config", deep)[::2], "nested too deeply")


# --- class 4: empty work is refused by name ---------------------------------------------------

@pytest.mark.parametrize("data,message", [
    ({"grid": {"freq": {"start": 2, "stop": 1, "step": 0.1}}}, "grid.freq: the range from 2 to 1 by 0.1 is empty"),
    ({"grid": {}}, "grid is empty"),
    ({"grid": [{"freq": [1.0]}, {}]}, r"grid\[1\] is empty"),
    ({"grid": {"freq": []}}, "grid.freq is empty"),
])
def test_empty_ranges_and_grids_are_refused_by_name(data, message):
    with pytest.raises(HexcpgError, match=message):
        experiment_from_dict(data)


# --- class 5: I/O faults are one line naming the path and the cause ---------------------------

@pytest.mark.parametrize("command", ["walk", "cpg", "sweep", "model", "compare-circuits", "limit"])
def test_a_read_only_output_folder_is_refused_before_the_work(tmp_path, capsys, command, finished):
    ro = tmp_path / "ro"
    ro.mkdir()
    args = {"walk": ["walk", "--duration", "1", "--no-video", "--out", ro / "w"],
            "cpg": ["cpg", "--duration", "2", "--out", ro / "c"],
            "sweep": ["sweep", finished / "e.toml", "--workers", "1", "--out", ro / "s"],
            "model": ["model", "--out", ro / "m.xml"],
            "compare-circuits": ["compare-circuits", "--out", ro / "cc"],
            "limit": ["limit", "slope", "--json", ro / "l.json"]}[command]
    with read_only(ro):
        t0 = time.perf_counter()
        rc, out, err = run_cli(capsys, *args)
    one_line(rc, err, str(ro), "Read-only file system" if os.geteuid() == 0 else "Permission denied")
    assert time.perf_counter() - t0 < 5  # refused before simulating anything


@pytest.mark.parametrize("command", ["view", "analyze", "view-sweep"])
def test_reading_a_read_only_run_that_must_write_is_one_line(tmp_path, capsys, finished, command):
    src = copy_of(finished / ("sweep" if command == "view-sweep" else "walk"), tmp_path / "run")
    with read_only(src):
        rc, out, err = run_cli(capsys, command.split("-")[0], src)
    one_line(rc, err, f"cannot write into {src}")


def test_a_finished_store_opens_from_read_only_media(tmp_path, capsys, finished):
    src = copy_of(finished / "sweep", tmp_path / "s")
    assert sorted(p.name for p in src.iterdir()) == ["results.sqlite"]  # one file: no -wal, no -shm
    with read_only(src):
        rc, out, err = run_cli(capsys, "results", src)
        assert rc == 0 and out.count(" ok ") == 6, (out, err)
        rc, out, err = run_cli(capsys, "plot", src, "--x", "freq", "--y", "speed", "--out", tmp_path / "p.png")
        assert rc == 0, err


def test_a_store_left_in_wal_mode_still_opens_from_read_only_media(tmp_path, capsys, finished):
    src = copy_of(finished / "sweep", tmp_path / "s")
    db = sqlite3.connect(src / "results.sqlite")
    db.execute("PRAGMA journal_mode=WAL")
    db.close()  # (a killed sweep leaves its store so)
    with read_only(src):
        rc, out, err = run_cli(capsys, "results", src)
    assert rc == 0 and out.count(" ok ") == 6, (out, err)


def test_wrong_kinds_of_path_are_one_line(tmp_path, capsys, finished):
    a_file = tmp_path / "a-file"
    a_file.write_text("x")
    (tmp_path / "dangling").symlink_to(tmp_path / "nowhere" / "x")
    folder = tmp_path / "folder"
    folder.mkdir()
    walk = copy_of(finished / "walk", tmp_path / "walk")
    cases = [
        (["walk", "--duration", "1", "--no-video", "--out", a_file], "is a file, not a folder"),
        (["cpg", "--duration", "1", "--out", a_file], "is a file, not a folder"),
        (["sweep", finished / "e.toml", "--out", a_file], "is a file, not a folder"),
        (["walk", "--duration", "1", "--no-video", "--out", tmp_path / "dangling"], "which does not exist"),
        (["model", "--out", folder], "is a folder; a file is meant here"),
        (["view", walk, "--out", folder], "is a folder; a file is meant here"),
        (["results", finished / "sweep", "--csv", folder], "is a folder; a file is meant here"),
        (["plot", finished / "sweep", "--x", "freq", "--y", "speed", "--out", folder], "is a folder; a file is meant"),
    ]
    for args, message in cases:
        one_line(*run_cli(capsys, *args)[::2], message)


def _limited(limit_bytes: int):
    def set_limit():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))
    return set_limit


@pytest.mark.parametrize("args,message", [
    (["walk", "--duration", "2", "--fps", "10", "--width", "320", "--height", "240"], "the file size limit"),
    (["cpg", "--duration", "20", "--sample-rate", "2000"], "File too large (the file size limit, ulimit -f"),
    (["sweep", "E"], "disk I/O error (a full disk or the file size limit)"),
], ids=["walk", "cpg", "sweep"])
def test_the_file_size_limit_is_one_line_and_leaves_no_half_run(tmp_path, finished, args, message):
    exp = tmp_path / "e.toml"
    exp.write_text('[base]\nduration = 10.0\n[grid]\nfreq = { start = 1.0, stop = 2.0, num = 200 }\n')
    args = [str(exp) if a == "E" else a for a in args]
    p = subprocess.run([sys.executable, "-m", "hexcpg", *args, "--out", str(tmp_path / "o")], capture_output=True,
                       text=True, preexec_fn=_limited(150_000), timeout=300, env={**os.environ, "TQDM_DISABLE": "1"})
    one_line(p.returncode, p.stderr, message, str(tmp_path / "o"))
    if args[0] != "sweep":
        assert not (tmp_path / "o" / MANIFEST).exists()
        assert [f.name for f in (tmp_path / "o").iterdir()] == [".hexcpg.lock"]  # nothing half-written


@pytest.mark.parametrize("command", ["walk", "cpg", "sweep"])
def test_a_full_disk_is_one_line(tmp_path, capsys, finished, command):
    disk = tmp_path / "disk"
    exp = tmp_path / "e.toml"
    exp.write_text('[base]\nduration = 10.0\n[grid]\nfreq = { start = 1.0, stop = 2.0, num = 200 }\n')
    args = {"walk": ["walk", "--duration", "3", "--fps", "10"], "cpg": ["cpg", "--duration", "20", "--sample-rate",
                                                                          "2000"],
            "sweep": ["sweep", exp, "--workers", "1"]}[command]
    with small_disk(disk, "300k"):
        rc, out, err = run_cli(capsys, *args, "--out", disk / "o")
    one_line(rc, err, str(disk / "o"), "database or disk is full" if command == "sweep" else "No space left on device")


def test_a_locked_store_names_its_holder_and_waits_a_stated_time(tmp_path, monkeypatch, capsys, finished):
    import hexcpg.app.experiments.store as store_module
    src = copy_of(finished / "sweep", tmp_path / "s")
    holder = subprocess.Popen([sys.executable, "-c", "import sqlite3, sys, time\n"
                               f"d = sqlite3.connect({str(src / 'results.sqlite')!r}, isolation_level=None)\n"
                               "d.execute('BEGIN EXCLUSIVE'); print('held', flush=True); time.sleep(60)"],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        monkeypatch.setattr(store_module, "LOCK_WAIT_S", 2.0)
        (tmp_path / "e.toml").write_text('[base]\nduration = 1.0\n[grid]\nfreq = [1.0, 1.5, 2.0]\n'
                                         '[experiment]\nseeds = [1, 2]\n')
        t0 = time.perf_counter()
        rc, out, err = run_cli(capsys, "sweep", tmp_path / "e.toml", "--workers", "1", "--out", src)
        assert 2.0 <= time.perf_counter() - t0 < 10
    finally:
        holder.kill()
        holder.wait()
    one_line(rc, err, f"is locked by pid {holder.pid}", "(waited 2 s)")
    assert "waiting up to 2 s" in err  # said while it waited


def test_a_foreign_sqlite_file_is_not_taken_for_a_store(tmp_path, capsys, finished):
    (tmp_path / "s").mkdir()
    db = sqlite3.connect(tmp_path / "s" / "results.sqlite")
    db.execute("CREATE TABLE t (x)")
    db.commit()
    db.close()
    for args in (["results", tmp_path / "s"], ["sweep", finished / "e.toml", "--out", tmp_path / "s"]):
        one_line(*run_cli(capsys, *args)[::2], "is a SQLite file but not a hexcpg results store (its tables: t)")
    names = {r[0] for r in sqlite3.connect(tmp_path / "s" / "results.sqlite").execute("SELECT name FROM sqlite_master")}
    assert names == {"t"}  # nothing was added to it
