"""A corpus of bad or edge-case inputs (issue 16's classes): each gets one
line naming the field, never a traceback, a hang or a half-written folder."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import hexcpg
from hexcpg.app.experiments.runner import run_sweep
from hexcpg.app.experiments.spec import experiment_from_dict
from hexcpg.app.report import analyze_folder
from hexcpg.core.errors import HexcpgError
from hexcpg.core.files import atomic_write

from .faults import _alive, _cmdline, _descendants

QUICK = dict(duration=1.0, video=False)

REFUSED = [  # options -> the message's start (checked before anything runs)
    (dict(alpha=1e12), "alpha must satisfy 0 < alpha <= 1000"),
    (dict(freq=1e6), "freq must satisfy 0.01 <= freq <= 20 Hz"),
    (dict(freq=1e-300), "freq must satisfy 0.01 <= freq <= 20 Hz"),
    (dict(friction=1e3), "friction must satisfy 0 < friction <= 5"),
    (dict(ground_friction=0.0), "ground_friction must satisfy 0 < ground_friction"),
    (dict(solref=1e-9), "solref must be >= 2 x timestep"),
    (dict(duration=1e9), "duration must satisfy 0 < duration <= 100000 s"),
    (dict(sample_rate=1e9), "sample_rate must satisfy 0 < sample_rate <= 10000 Hz"),
    (dict(timestep=1e-9, duration=10.0), r"duration / timestep = 1e\+10 physics steps"),
    (dict(playback_speed=1e-6), "playback_speed must satisfy 0.01 <= playback_speed"),
    (dict(duration=True), "duration must be a number, got True"),
    (dict(duration="2"), "duration must be a number, got '2'"),
    (dict(turn_schedule=[[0, True]]), r"turn_schedule\[0\] value must be a number"),
    (dict(mode="closed", rtol=5.0), "rtol must satisfy 0 < rtol <= 0.1"),
    (dict(gait="gallop"), "gait must be one of wave, ripple, tripod"),
    (dict(terrain="hills"), "terrain must be one of flat, ramp, steps"),
    (dict(slope=10.0), "slope is an option of terrain 'ramp', not of 'flat'"),
    (dict(seed=-1), "seed must satisfy 0 <= seed"),
    (dict(rule2=0.5), "rule2 is a gain of controller 'rules', not of 'cpg'"),
    (dict(controller="rules", load_feedback=0.1), "load_feedback is a gain of controller 'hybrid', not of 'rules'"),
]


def test_a_config_records_only_the_driving_controllers_gains():
    assert hexcpg.resolve().tables()["controller"] == {"controller": "cpg"}
    hybrid = hexcpg.resolve(controller="hybrid", load_feedback=0.1).tables()["controller"]
    assert hybrid["load_feedback"] == 0.1 and "rule2" not in hybrid
    hexcpg.resolve(controller="hybrid", rule2=0.3)  # another controller's gain at its default changes nothing: accepted


@pytest.mark.parametrize("options,message", REFUSED, ids=[str(o) for o, _m in REFUSED])
def test_bad_walk_options_are_refused_with_one_line(options, message):
    t0 = time.perf_counter()
    with pytest.raises(HexcpgError, match=message) as e:
        hexcpg.walk(**{**QUICK, **options})
    assert "\n" not in str(e.value) and time.perf_counter() - t0 < 10


def test_a_key_twice_in_a_schedule_is_refused():
    with pytest.raises(HexcpgError, match="gait is given twice"):
        hexcpg.walk(**QUICK, schedule="0:gait=wave,gait=tripod")


EXPERIMENTS = [
    ({"experiment": {"seeds": [1, 2, -1, 3]}, "base": {"duration": 1.0}}, "experiment.seeds must satisfy 0 <= seed"),
    ({"grid": {"freq": [2.0, 2]}}, "grid.freq lists 2.0 twice"),
    ({"grid": {"freq": {"start": 1, "stop": 2, "num": 3, "step": 0.5}}}, "give num or step, not both"),
    ({"grid": {"freq": {"start": 1, "stop": 2, "num": 1_000_000_000}}}, r"grid.freq.num must be a whole number in"),
    ({"experiment": {"repeats": 1_000_000_000}}, "experiment.repeats must be a whole number in"),
    ({"grid": {"freq": [1.0, 1.5], "alpha": [float(a) for a in range(1, 400)],
               "mu": [1.0 + 0.01 * i for i in range(300)]}}, r"the experiment has 2.394e\+05 points"),
    ({}, "the experiment is empty"),
    ({"base": {"sample-rate": 50.0, "sample_rate": 50.0}}, "'sample_rate' is given twice"),
    ({"base": {"duration": "long"}}, "duration must be a number"),
]


@pytest.mark.parametrize("data,message", EXPERIMENTS, ids=[m for _d, m in EXPERIMENTS])
def test_bad_experiments_are_refused_before_running(data, message):
    t0 = time.perf_counter()
    with pytest.raises(HexcpgError, match=message):
        experiment_from_dict(data)
    assert time.perf_counter() - t0 < 10


def test_experiment_names_become_safe_folder_names():
    assert experiment_from_dict({"experiment": {"name": "../../escaped"}, "base": {"duration": 1.0}}).name == "escaped"
    assert experiment_from_dict({"experiment": {"name": "/abs/path"}, "base": {"duration": 1.0}}).name == "abs-path"


def test_one_failing_point_is_stored_and_the_sweep_goes_on(tmp_path, monkeypatch):
    import hexcpg.app.experiments.points as points
    real = points.analyze_walk

    def flaky(traj, cfg, targets, mass):
        if cfg.run.seed == 2:
            raise ZeroDivisionError("boom")
        return real(traj, cfg, targets, mass)

    monkeypatch.setattr(points, "analyze_walk", flaky)
    exp = experiment_from_dict({"experiment": {"seeds": [1, 2, 3]}, "base": {"duration": 1.0}})
    r = run_sweep(exp, tmp_path / "s", workers=1, progress=False)
    assert r["recorded"] == 3
    from hexcpg.app.experiments.store import open_existing
    _names, rows = open_existing(tmp_path / "s").rows()
    assert [row["status"] for row in rows] == ["ok", "failed", "ok"]
    assert rows[1]["error"] == "ZeroDivisionError: boom"


def test_cli_io_problems_are_one_line(hexcpg_run, tmp_path):
    f = tmp_path / "a-file"
    f.write_text("x")
    cases = [
        (["walk", "--duration", "1", "--no-video", "--out", f], "is a file, not a folder"),
        (["walk", "--duration", "1", "--no-video", "--out", ""], "argument --out: must name a folder, got ''"),
        (["analyze", tmp_path], "has no trajectory.csv"),
        (["results", tmp_path], "has no results.sqlite"),
        (["walk", "--config", tmp_path], "is a folder, not a file"),
    ]
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "results.sqlite").write_bytes(b"not a database at all" * 100)
    cases.append((["results", tmp_path / "bad"], "is not a readable hexcpg results store"))
    latin = tmp_path / "latin.toml"
    latin.write_bytes("duration = 1.0 # caf\xe9\n".encode("latin-1"))
    cases.append((["walk", "--config", latin], "is not UTF-8 text"))
    for args, message in cases:
        rc, so, se = hexcpg_run(*args)
        assert rc == 2 and message in se and "Traceback" not in se and len(se.strip().splitlines()) == 1, (args, se)


def test_damaged_run_folders_are_refused(tmp_path):
    run = tmp_path / "run"
    hexcpg.walk(run, gait="tripod", duration=3, video=False)
    analyze_folder(run)  # a whole folder analyses
    lines = (run / "trajectory.csv").read_text().splitlines()
    (run / "trajectory.csv").write_text("\n".join(lines[: len(lines) // 2]) + "\n")
    with pytest.raises(HexcpgError, match="trajectory.csv was changed after the walk wrote it"):
        analyze_folder(run)
    (run / "trajectory.csv").write_text("\n".join(lines) + "\n")
    analyze_folder(run)  # restored: whole again
    (run / "summary.json").write_text("{}")
    with pytest.raises(HexcpgError, match="summary.json was changed after the walk wrote it"):
        analyze_folder(run)
    from hexcpg.core.folders import update_manifest
    update_manifest(run, ["summary.json"])  # a manifest made to match: the content is checked too
    with pytest.raises(HexcpgError, match="is not a hexcpg walk summary"):
        analyze_folder(run)


def test_the_atomic_writer_leaves_nothing_on_failure(tmp_path):
    def fail(fh):
        fh.write("half")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        atomic_write(tmp_path / "x.csv", fail)
    assert list(tmp_path.iterdir()) == []


def test_an_output_name_starting_with_a_dash_is_a_folder(hexcpg_cli, tmp_path):
    rc, so, se = hexcpg_cli("walk", "--duration", "1", "--fps", "5", "--width", "64", "--height", "48",
                            "--out=-vf", cwd=tmp_path, timeout=120)
    assert rc == 0, se
    assert (tmp_path / "-vf" / "walk.mp4").stat().st_size > 0


def test_two_walks_into_one_folder_never_mix(tmp_path):
    out = tmp_path / "shared"
    env = {**os.environ, "TQDM_DISABLE": "1"}
    procs = [subprocess.Popen([sys.executable, "-m", "hexcpg.cli", "walk", "--gait", g, "--duration", "3",
                               "--no-video", "--overwrite", "--out", str(out)], stderr=subprocess.PIPE, text=True,
                              env=env)
             for g in ("wave", "tripod")]
    for p in procs:
        p.wait(timeout=300)
        assert p.returncode in (0, 2), p.stderr.read()
    summary = json.loads((out / "summary.json").read_text())
    gait = summary["parameters"]["circuit"]["gait"]
    assert f'gait = "{gait}"' in (out / "config.toml").read_text()
    analyze_folder(out)  # the files all belong to that one run
    assert not list(out.glob(".hexcpg-tmp-*"))


def test_a_killed_walk_leaves_the_old_run_complete(tmp_path):
    out = tmp_path / "run"
    hexcpg.walk(out, gait="tripod", duration=3, video=False)
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file() and not p.name.startswith(".")}
    p = subprocess.Popen([sys.executable, "-m", "hexcpg.cli", "walk", "--gait", "wave", "--duration", "20",
                          "--fps", "10", "--overwrite", "--out", str(out)], stderr=subprocess.DEVNULL,
                         env={**os.environ, "TQDM_DISABLE": "1"})
    time.sleep(4.0)  # inside the physics or the video, before anything is moved in
    assert p.poll() is None, "the walk ended before it was killed: nothing was tested"
    p.send_signal(signal.SIGKILL)
    p.wait(timeout=30)
    after = {q.name: q.read_bytes() for q in out.iterdir() if q.is_file() and not q.name.startswith(".")}
    assert after == before
    analyze_folder(out)


# --- item 14: settings that run but cannot mean what was asked are warned about -------------

@pytest.mark.parametrize("circuit", ["reference", "quadrature"])
def test_a_threshold_beyond_the_oscillator_amplitude_is_warned_and_really_silences_the_legs(circuit):
    from hexcpg.circuit import make_circuit
    from hexcpg.circuit.spec import silent_legs
    amp = 2.25 ** 0.5
    assert silent_legs(make_circuit(circuit, thresh=amp - 0.05).spec) == []
    assert silent_legs(make_circuit(circuit, thresh=-amp + 0.05).spec) == []
    for thresh in (amp + 0.05, -amp - 0.05):
        warned = silent_legs(make_circuit(circuit, thresh=thresh).spec)
        assert len(warned) == 1 and "legs LF, LM, LR, RF, RM, RR" in warned[0], warned
    # the warning's claim, checked by integration: beyond the amplitude the leg neurons never
    # switch (their output stays at one level); just inside it they do
    for thresh, switches in ((amp + 0.05, False), (amp - 0.05, True)):
        legs = make_circuit(circuit, thresh=thresh).integrate(8.0).legs
        late = legs[:, legs.shape[1] // 2:]
        assert (np.ptp(late, axis=1) > 1.0).all() == switches, (thresh, np.ptp(late, axis=1))


def test_walk_warnings_are_logged_recorded_and_silenced_by_quiet(hexcpg_run, tmp_path):
    rc, so, se = hexcpg_run("walk", "--thresh", "2", "--sample-rate", "5", "--duration", "2", "--no-video",
                            "--out", tmp_path / "w")
    assert rc == 0, se
    lines = [l for l in se.splitlines() if l.startswith("hexcpg: warning:")]
    assert any("never crosses its threshold 2" in l for l in lines), se
    assert any("sample_rate 5 Hz records" in l for l in lines), se
    s = json.loads((tmp_path / "w" / "summary.json").read_text())
    assert len(s["warnings"]) == 2
    rc, so, se = hexcpg_run("walk", "-q", "--thresh", "2", "--duration", "2", "--no-video", "--out", tmp_path / "q")
    assert rc == 0 and se.strip() == "", se
    rc, so, se = hexcpg_run("walk", "--duration", "2", "--no-video", "--out", tmp_path / "ok")
    assert rc == 0 and "warning" not in se, se


# --- item 8: pool workers die with the sweep's parent -------------------------------------

@pytest.mark.parametrize("path", [[], ["--dask"]], ids=["local", "dask"])
def test_sweep_worker_processes_exit_when_the_parent_is_killed(tmp_path, path):
    # local workers are forked from the sweep; Dask's are nannies and their workers
    exp = tmp_path / "long.toml"
    exp.write_text('[experiment]\nname = "long"\nseeds = [1, 2, 3, 4]\n[base]\nduration = 1000.0\nsample_rate = 10.0\n')
    p = subprocess.Popen([sys.executable, "-m", "hexcpg.cli", "sweep", str(exp), "--workers", "2", *path, "--out",
                          str(tmp_path / "s")], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                         env={**os.environ, "TQDM_DISABLE": "1"})
    workers: list[int] = []
    deadline = time.time() + 90
    while time.time() < deadline and len(workers) < 2:
        time.sleep(0.5)
        workers = [c for c in _descendants(p.pid) if "resource_tracker" not in _cmdline(c)]
    assert len(workers) >= 2, _descendants(p.pid)
    time.sleep(2.0)  # let them take points
    workers = _descendants(p.pid)  # workers (and nannies) and multiprocessing's resource tracker
    p.send_signal(signal.SIGKILL)
    p.wait(timeout=30)
    deadline = time.time() + 60
    while time.time() < deadline and any(_alive(w) for w in workers):
        time.sleep(0.5)
    assert not any(_alive(w) for w in workers), [w for w in workers if _alive(w)]
