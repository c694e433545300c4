"""Crash safety, by class (reliability round 2): killed workers and
schedulers, Ctrl-C, values held to their documented ranges, run folders in
every kill window, symlinks out of a folder, damaged rows in a store. Each
case is tried for real: a killed worker is killed."""
from __future__ import annotations

import json
import os
import signal
import sqlite3
import struct
import subprocess
import sys
import time
from pathlib import Path

import pytest

import hexcpg
from hexcpg.app.experiments.runner import run_sweep
from hexcpg.app.experiments.spec import experiment_from_dict
from hexcpg.core.errors import HexcpgError
from hexcpg.core.folders import MANIFEST, update_manifest

from .faults import _children, _cmdline, copy_of, one_line, run_cli


# --- class 6: killed workers and schedulers, Ctrl-C ------------------------------------------

def test_a_killed_pool_worker_is_one_line_and_the_rerun_resumes(tmp_path):
    exp = tmp_path / "e.toml"
    exp.write_text('[base]\nduration = 20.0\nsample_rate = 20.0\n[grid]\nfreq = { start = 1.0, stop = 2.0, num = 30 }\n')
    cmd = [sys.executable, "-m", "hexcpg", "sweep", str(exp), "--workers", "2", "--out", str(tmp_path / "s")]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env={**os.environ, "TQDM_DISABLE": "1"})
    deadline, workers = time.time() + 60, []
    while time.time() < deadline and len(workers) < 2:
        time.sleep(0.2)
        workers = [c for c in _children(p.pid) if "resource_tracker" not in _cmdline(c)]
    time.sleep(1.0)
    assert p.poll() is None, "the sweep ended before a worker was killed: nothing was tested"
    os.kill(workers[-1], signal.SIGKILL)
    out, err = p.communicate(timeout=300)
    one_line(p.returncode, err, "a sweep worker process died", "rerun the same command")
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300, env={**os.environ, "TQDM_DISABLE": "1"})
    assert p.returncode == 0 and "30/30 recorded" in p.stdout, (p.stdout, p.stderr)


def test_a_pool_broken_while_submitting_is_one_line_and_keeps_what_finished(tmp_path, monkeypatch):
    """A worker that dies between two waits breaks the pool at the next submit, not in a result: the same
    one-line error, the finished points recorded (the race the kill above can hit, made certain)."""
    from concurrent.futures.process import BrokenProcessPool

    import hexcpg.app.experiments.runner as runner
    from hexcpg.app.experiments.store import ResultStore

    window = runner.IN_FLIGHT_PER_WORKER * 2

    class BreaksOnSubmit(runner.ProcessPoolExecutor):
        calls = 0

        def submit(self, *args, **kwargs):
            BreaksOnSubmit.calls += 1
            if BreaksOnSubmit.calls > window:  # the first submit after a wait: a point has finished
                raise BrokenProcessPool("a child process terminated abruptly")
            return super().submit(*args, **kwargs)

    monkeypatch.setattr(runner, "ProcessPoolExecutor", BreaksOnSubmit)
    n = window + 4
    exp = experiment_from_dict({"base": {"duration": 1.0}, "grid": {"freq": [1.0 + 0.05 * i for i in range(n)]}})
    with pytest.raises(HexcpgError, match="a sweep worker process died .* rerun the same command"):
        run_sweep(exp, tmp_path / "s", workers=2, progress=False)
    with ResultStore(tmp_path / "s") as store:
        assert 1 <= store.count() <= window   # what finished before the break is kept


def test_a_killed_dask_scheduler_is_one_line_and_the_rerun_resumes(tmp_path):
    pytest.importorskip("distributed")
    exp = tmp_path / "e.toml"
    # long enough that the kill below lands mid-sweep on a fast day too (16 points of 20 s once finished first)
    exp.write_text('[base]\nduration = 40.0\nsample_rate = 20.0\n[grid]\nfreq = { start = 1.0, stop = 2.0, num = 40 }\n')
    env = {**os.environ, "TQDM_DISABLE": "1"}
    port = 8786 + os.getpid() % 1000
    sched = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--port", str(port),
                              "--dashboard-address", ":0", "--no-show"], stderr=subprocess.DEVNULL, env=env)
    worker = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", f"tcp://127.0.0.1:{port}",
                               "--nthreads", "1", "--nworkers", "1", "--no-dashboard"], stderr=subprocess.DEVNULL,
                              env=env)
    try:
        p = subprocess.Popen([sys.executable, "-m", "hexcpg", "sweep", str(exp), "--scheduler",
                              f"tcp://127.0.0.1:{port}", "--out", str(tmp_path / "s")], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, env=env)
        deadline = time.time() + 90
        while time.time() < deadline and not (tmp_path / "s" / "results.sqlite").exists():
            time.sleep(0.3)
        time.sleep(4.0)
        sched.kill()
        out, err = p.communicate(timeout=180)
    finally:
        for q in (sched, worker):
            q.kill()
            q.wait()
    one_line(p.returncode, err, "the Dask cluster failed", "rerun the same command")
    p = subprocess.run([sys.executable, "-m", "hexcpg", "sweep", str(exp), "--workers", "1", "--out",
                        str(tmp_path / "s")], capture_output=True, text=True, timeout=300, env=env)
    assert p.returncode == 0 and "40/40 recorded" in p.stdout, (p.stdout, p.stderr)


def _with_ctrl_c(popen):
    """Start a process with Ctrl-C at its default, as a terminal's shell does, whatever this process
    inherited: a suite run as a background job has SIGINT ignored, and hexcpg keeps an ignore it is given."""
    inherited = signal.getsignal(signal.SIGINT)
    signal.signal(signal.SIGINT, signal.default_int_handler)  # a handler: the child's exec resets it to default
    try:
        return popen()
    finally:
        signal.signal(signal.SIGINT, inherited)


def test_ctrl_c_at_any_moment_of_start_up_exits_quietly_with_130(tmp_path):
    for delay in (0.1, 0.3, 0.6, 1.0, 1.5, 2.5):
        # a walk long enough to be still running at the last delay (start-up is now well under a second)
        p = _with_ctrl_c(lambda: subprocess.Popen(
            [sys.executable, "-m", "hexcpg", "walk", "--duration", "400", "--no-video", "--overwrite", "--out",
             str(tmp_path / "w")], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True))
        time.sleep(delay)
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=60)
        assert p.returncode == 130 and err.strip() == "hexcpg: interrupted", (delay, p.returncode, err, out)


# --- class 7: values held to their documented ranges -------------------------------------------

def _circuit_file(tmp_path, change) -> str:
    import tomllib
    from hexcpg.circuit.toml_io import spec_to_toml
    from hexcpg.sim.presets import reference_circuit
    data = tomllib.loads(spec_to_toml(reference_circuit(gait="tripod").spec))
    change(data)
    lines = [f"name = {json.dumps(data['name'])}", "[oscillator]",
             *(f"{k} = {json.dumps(v)}" for k, v in data["oscillator"].items())]
    for n in data["neuron"]:
        lines += ["[[neuron]]", *(f"{k} = {json.dumps(v) if not isinstance(v, dict) else _inline(v)}"
                                  for k, v in n.items())]
    for table in ("outputs", "legs", "targets"):
        lines += [f"[{table}]", *(f"{k} = {json.dumps(v) if not isinstance(v, dict) else _inline(v)}"
                                  for k, v in data.get(table, {}).items())]
    path = tmp_path / "c.toml"
    path.write_text("\n".join(lines) + "\n")
    return str(path)


def _inline(d: dict) -> str:
    return "{ " + ", ".join(f"{json.dumps(k)} = {json.dumps(v)}" for k, v in d.items()) + " }"


def _set_freq(d):
    d["oscillator"].pop("omega", None)
    d["oscillator"]["freq"] = 1e-300


@pytest.mark.parametrize("change,message", [
    (lambda d: d["neuron"][-1].__setitem__("tau", 1e308), r"tau must satisfy 0 < tau1 <= 100 s, got 1e\+308"),
    (_set_freq, r"oscillator.freq must satisfy 0.01 <= freq <= 20 Hz, got 1e-300"),
    (lambda d: d["oscillator"].__setitem__("alpha", 1e9), "oscillator.alpha must satisfy 0 < alpha <= 1000"),
], ids=["tau", "freq", "alpha"])
def test_circuit_file_values_go_through_the_flags_ranges(tmp_path, change, message):
    with pytest.raises(HexcpgError, match=message):
        hexcpg.walk(circuit=_circuit_file(tmp_path, change), duration=1.0, video=False)


def test_cpg_holds_rtol_to_its_documented_range(capsys, tmp_path):
    one_line(*run_cli(capsys, "cpg", "--rtol", "0.5", "--out", tmp_path / "c")[::2],
             "--rtol must satisfy 0 < rtol <= 0.1, got 0.5")


def test_a_keyframe_beyond_the_walk_is_refused():
    with pytest.raises(HexcpgError, match="schedule keyframe at 30 s is not before the walk's end"):
        hexcpg.resolve(duration=20.0, schedule="0:gait=wave;30:gait=tripod")


@pytest.mark.parametrize("damage,message", [
    (lambda run: (run / "summary.json").write_text((run / "summary.json").read_text()[:200]),
     "summary.json is not valid JSON"),
    (lambda run: (run / "trajectory.csv").write_text((run / "trajectory.csv").read_text().replace(
        "\n0.5,", "\nnan,", 1) if "\n0.5," in (run / "trajectory.csv").read_text() else
        _nan_row(run / "trajectory.csv")), "holds non-finite values"),
], ids=["truncated-summary", "nan-trajectory"])
def test_view_applies_the_checks_analyze_applies(tmp_path, capsys, finished, damage, message):
    run = copy_of(finished / "walk", tmp_path / "run")
    damage(run)
    for command in ("view", "analyze"):
        rc, out, err = run_cli(capsys, command, run)
        one_line(rc, err, "was changed after the walk wrote it")
    update_manifest(run, ["summary.json", "trajectory.csv"])  # damaged on purpose, manifest and all
    for command in ("view", "analyze"):
        one_line(*run_cli(capsys, command, run)[::2], message)


def _nan_row(path):
    lines = path.read_text().splitlines()
    i = next(k for k, l in enumerate(lines) if l and l[0].isdigit())
    cells = lines[i + 5].split(",")
    cells[1] = "inf"
    lines[i + 5] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")


# --- class 8: a run folder is complete or visibly incomplete in every kill window --------------

@pytest.mark.parametrize("moves", [0, 1, 3, 6, 8])
def test_a_walk_interrupted_while_moving_in_leaves_a_folder_every_reader_refuses(tmp_path, monkeypatch, moves,
                                                                              finished, capsys):
    import hexcpg.core.folders as folders
    out = copy_of(finished / "walk", tmp_path / "run")
    real, done = os.replace, []

    def replace(a, b):
        if Path(b).parent == out:
            if len(done) == moves:
                raise KeyboardInterrupt  # the kill lands here
            done.append(b)
        return real(a, b)

    monkeypatch.setattr(folders.os, "replace", replace)
    with pytest.raises(KeyboardInterrupt):
        hexcpg.walk(out, gait="wave", duration=2, video=False, overwrite=True)
    monkeypatch.undo()
    assert not (out / MANIFEST).exists() or moves >= 99
    for command in ("view", "analyze"):
        one_line(*run_cli(capsys, command, out)[::2], "is not a complete hexcpg walk folder")
    assert not list(out.glob(".hexcpg-tmp-*"))  # the staging folder went with the interrupted walk
    hexcpg.walk(out, gait="wave", duration=2, video=False, overwrite=True)  # and the next walk is whole
    assert run_cli(capsys, "analyze", out)[0] == 0


def test_cpg_over_an_earlier_run_leaves_none_of_its_files(tmp_path, capsys):
    from pathlib import Path as P
    out = tmp_path / "c"
    assert run_cli(capsys, "cpg", "--gait", "tripod", "--duration", "4", "--out", out)[0] == 0
    assert (out / "chain.png").exists() and (out / MANIFEST).exists()
    assert run_cli(capsys, "cpg", "--gait", "wave", "--duration", "4", "--no-figures", "--out", out)[0] == 0
    assert sorted(p.name for p in P(out).iterdir() if not p.name.startswith(".")) == \
        [MANIFEST, "neurons.csv", "summary.json"]
    assert json.loads((out / "summary.json").read_text())["parameters"]["gait"] == "wave"


# --- class 9: nothing is opened through a symlink that leads out of the folder -----------------

def test_no_write_or_read_goes_through_a_symlink_out_of_the_folder(tmp_path, capsys, finished):
    outside = tmp_path / "outside"
    outside.mkdir()
    w = tmp_path / "w"
    w.mkdir()
    (w / ".hexcpg.lock").symlink_to(outside / "lock")
    one_line(*run_cli(capsys, "walk", "--duration", "1", "--no-video", "--out", w)[::2], ".hexcpg.lock is a symlink")
    assert list(outside.iterdir()) == []
    s = tmp_path / "s"
    s.mkdir()
    (s / "results.sqlite").symlink_to(outside / "results.sqlite")
    one_line(*run_cli(capsys, "sweep", finished / "e.toml", "--out", s)[::2], "is a symlink that leads out of")
    (s / "results.sqlite").unlink()
    (s / "trajectories").symlink_to(outside)
    one_line(*run_cli(capsys, "sweep", finished / "e.toml", "--keep-trajectories", "--out", s)[::2],
             "trajectories is a symlink that leads out of")
    assert list(outside.iterdir()) == []
    run = copy_of(finished / "walk", tmp_path / "run")
    (outside / "trajectory.csv").write_bytes((run / "trajectory.csv").read_bytes())
    (run / "trajectory.csv").unlink()
    (run / "trajectory.csv").symlink_to(outside / "trajectory.csv")  # the same bytes, but outside
    one_line(*run_cli(capsys, "view", run)[::2], "is a symlink that leads out of")
    tmp = run / ".summary.json.4242.tmp"  # a planted temporary name is replaced, never followed
    tmp.symlink_to(outside / "planted")
    from hexcpg.core.files import write_text
    monkey_pid = os.getpid
    try:
        os.getpid = lambda: 4242
        write_text(run / "summary.json", "{}")
    finally:
        os.getpid = monkey_pid
    assert not (outside / "planted").exists() and (run / "summary.json").read_text() == "{}"


# --- class 10: damaged rows are found, reported and skipped by id ------------------------------

def test_a_flipped_bit_or_damaged_json_in_the_store_is_reported_and_skipped(tmp_path, capsys, finished):
    s = copy_of(finished / "sweep", tmp_path / "s")
    db = sqlite3.connect(s / "results.sqlite")
    (a, speed), (b, metrics), (c, params) = (
        db.execute("SELECT point_id, speed FROM results ORDER BY point_id LIMIT 1").fetchone(),
        db.execute("SELECT point_id, metrics FROM results ORDER BY point_id LIMIT 1 OFFSET 1").fetchone(),
        db.execute("SELECT point_id, params FROM points ORDER BY point_id LIMIT 1 OFFSET 2").fetchone())
    raw = bytearray(struct.pack("<d", speed))
    raw[7] ^= 0x01  # one exponent bit
    db.execute("UPDATE results SET speed = ? WHERE point_id = ?", (struct.unpack("<d", bytes(raw))[0], a))
    db.execute("UPDATE results SET metrics = ? WHERE point_id = ?", (metrics[:10] + "\x00}" + metrics[12:], b))
    edited = {**json.loads(params)}
    edited["freq"] += 0.25  # the parameters no longer match the point's id (a hash of them)
    db.execute("UPDATE points SET params = ? WHERE point_id = ?", (json.dumps(edited, sort_keys=True), c))
    db.commit()
    db.close()
    assert integrity_ok(s / "results.sqlite")  # SQLite itself sees nothing wrong
    rc, out, err = run_cli(capsys, "results", s)
    assert rc == 0 and out.count(" ok ") == 3, out
    for pid in (a, b, c):
        assert f"point {pid} is damaged" in err and pid in out.splitlines()[-1], (pid, err)
    rc, out, err = run_cli(capsys, "plot", s, "--x", "freq", "--y", "speed", "--out", tmp_path / "p.png")
    assert rc == 0 and all(f"point {pid} is damaged" in err for pid in (a, b, c)), err


def integrity_ok(path) -> bool:
    return sqlite3.connect(path).execute("PRAGMA integrity_check").fetchone()[0] == "ok"


def test_a_scheduled_points_damaged_series_does_not_crash_plot_over_time(tmp_path, capsys):
    exp = experiment_from_dict({"base": {"duration": 4.0, "schedule": "0:gait=wave;2:gait=tripod"},
                                "experiment": {"seeds": [1, 2]}})
    run_sweep(exp, tmp_path / "s", workers=1, progress=False)
    db = sqlite3.connect(tmp_path / "s" / "results.sqlite")
    pid, m = db.execute("SELECT point_id, metrics FROM results LIMIT 1").fetchone()
    db.execute("UPDATE results SET metrics = ? WHERE point_id = ?", (m.replace("[", "{", 1), pid))
    db.commit()
    db.close()
    rc, out, err = run_cli(capsys, "plot", tmp_path / "s", "--over-time", "--out", tmp_path / "o.png")
    assert rc == 0 and f"point {pid} is damaged" in err, err
