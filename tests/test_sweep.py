"""Sweeps: experiment files, the durable store, resume after SIGKILL, Dask, results and plots."""
import json
import os
import signal
import socket
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from hexcpg.core.errors import HexcpgError
from hexcpg.app.experiments.spec import load_experiment

SMALL = """
[experiment]
name = "small"
seeds = [1, 2]
[base]
duration = 3.0
settle = 1.0
[grid]
gait = ["ripple", "tripod"]
freq = { start = 1.2, stop = 1.8, num = 2 }
[[points]]
phase = 150.0
"""


def _write(tmp_path, text, name="exp.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def _rows(folder):
    db = sqlite3.connect(Path(folder) / "results.sqlite")
    rows = db.execute("SELECT p.params, r.status, r.speed, r.slip, r.gait_class, r.phase_LM FROM points p "
                      "JOIN results r USING (point_id) ORDER BY p.idx").fetchall()
    db.close()
    return rows


def test_experiment_points_are_the_grid_product_plus_extras(tmp_path):
    exp = load_experiment(_write(tmp_path, SMALL))
    assert len(exp.points) == (2 * 2 + 1) * 2
    assert set(exp.varied) >= {"gait", "freq", "seed", "phase"}
    assert {p["freq"] for p in exp.points if "freq" in p} == {1.2, 1.8}
    assert len(set(exp.point_ids)) == len(exp.points)


@pytest.mark.parametrize("text,match", [
    ("[grid]\nwalk_speed = [1, 2]\n", "grid: unknown parameter 'walk_speed'"),
    ("[grid]\nfreq = []\n", r"grid.freq is empty"),
    ("[grid]\nfreq = \"fast\"\n", r"grid.freq must be a list of values or a range table"),
    ("[base]\nduration = \"long\"\n", "duration must be a number"),
    ("[grid]\nfreq = [1.0, -2.0]\n", r"freq must satisfy 0.01 <= freq <= 20 Hz, got -2"),
    ("[grid]\ngait = [\"gallop\"]\n", "gait must be one of"),
    ("[grid]\nfreq = { start = 1, stop = 2 }\n", "a range needs num or step"),
    ("[base]\nvideo = true\n", "sweeps do not render video"),
    ("[oops]\nx = 1\n", "unknown table 'oops'"),
])
def test_malformed_experiments_are_refused_before_running(hexcpg_run, tmp_path, text, match):
    rc, so, se = hexcpg_run("sweep", _write(tmp_path, text), "--out", tmp_path / "out")
    assert rc == 2, se
    assert match in se and se.strip().count("\n") == 0 and "Traceback" not in se
    assert not (tmp_path / "out" / "results.sqlite").exists()


def test_sweep_metrics_equal_single_walks(hexcpg_cli, tmp_path):
    text = SMALL.replace('gait = ["ripple", "tripod"]', 'gait = ["tripod"]').replace("seeds = [1, 2]", "seeds = [3]")
    rc, so, se = hexcpg_cli("sweep", _write(tmp_path, text), "--out", tmp_path / "sw", "--workers", "2")
    assert rc == 0, se
    for params, status, speed, slip, cls, _ in _rows(tmp_path / "sw"):
        p = json.loads(params)
        args = ["walk", "--no-video", "--overwrite", "--out", tmp_path / "one", "--seed", str(p["seed"]),
                "--duration", str(p["duration"]), "--settle", str(p["settle"])]
        for k in ("gait", "freq", "phase"):
            if k in p:
                args += [f"--{k}", str(p[k])]
        rc, so, se = hexcpg_cli(*args)
        assert rc == 0, se
        s = json.loads((tmp_path / "one" / "summary.json").read_text())
        assert status == "ok"
        assert speed == s["mean_forward_speed_m_s"]
        if (tmp_path / "one" / "gait.json").exists():
            g = json.loads((tmp_path / "one" / "gait.json").read_text())
            (tmp_path / "one" / "gait.json").unlink()
            assert slip == g["metrics"]["slip"] and cls == g["metrics"]["gait_class"]
        else:  # too short to analyse: the sweep says so too
            assert cls is None and "error" in s["gait"]


def test_sigkill_then_resume_records_each_point_once(tmp_path):
    # 20 points of 6 s, so the kill lands mid-run
    text = SMALL.replace("duration = 3.0", "duration = 6.0").replace("seeds = [1, 2]", "seeds = [1, 2, 3, 4]")
    exp_file = _write(tmp_path, text)
    ref = tmp_path / "ref"
    subprocess.run([sys.executable, "-m", "hexcpg.cli", "sweep", str(exp_file), "--out", str(ref), "--workers", "2"],
                   check=True, capture_output=True, timeout=600)
    out = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, "-m", "hexcpg.cli", "sweep", str(exp_file), "--out", str(out),
                             "--workers", "2"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    db_path = out / "results.sqlite"
    deadline = time.time() + 300
    n = 0
    while time.time() < deadline:
        if db_path.exists():
            try:
                n = sqlite3.connect(db_path).execute("SELECT COUNT(*) FROM results").fetchone()[0]
            except sqlite3.OperationalError:
                n = 0
            if n >= 3:
                break
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGKILL)  # the whole process tree, workers included
    proc.wait()
    assert 3 <= n < 20
    rc = subprocess.run([sys.executable, "-m", "hexcpg.cli", "sweep", str(exp_file), "--out", str(out),
                         "--workers", "2"], capture_output=True, text=True, timeout=600)
    assert rc.returncode == 0, rc.stderr
    assert "were already done" in rc.stdout
    rows, ref_rows = _rows(out), _rows(ref)
    assert len(rows) == 20 and len({r[0] for r in rows}) == 20
    assert rows == ref_rows


def test_changed_experiment_is_detected(hexcpg_run, tmp_path):
    text = SMALL.replace("seeds = [1, 2]", "seeds = [1]").replace("duration = 3.0", "duration = 2.0")
    exp = _write(tmp_path, text)
    assert hexcpg_run("sweep", exp, "--out", tmp_path / "o", "--workers", "1")[0] == 0
    exp.write_text(text.replace("num = 2", "num = 3"))
    rc, so, se = hexcpg_run("sweep", exp, "--out", tmp_path / "o", "--workers", "1")
    assert rc == 2 and "the experiment changed" in se and "new points" in se


def _free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def test_dask_cluster_gives_the_same_rows_as_local(tmp_path):
    text = SMALL.replace("seeds = [1, 2]", "seeds = [1]").replace("duration = 3.0", "duration = 2.5")
    exp = _write(tmp_path, text)
    subprocess.run([sys.executable, "-m", "hexcpg.cli", "sweep", str(exp), "--out", str(tmp_path / "local"),
                    "--workers", "2"], check=True, capture_output=True, timeout=600)
    port = _free_port()
    bindir = Path(sys.executable).parent
    sched = subprocess.Popen([str(bindir / "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                              "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                             start_new_session=True)
    workers = subprocess.Popen([str(bindir / "dask"), "worker", f"tcp://127.0.0.1:{port}", "--nworkers", "2",
                                "--nthreads", "1", "--no-dashboard"], stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        from distributed import Client
        with Client(f"tcp://127.0.0.1:{port}", timeout=60) as c:
            c.wait_for_workers(2, timeout=120)
        rc = subprocess.run([sys.executable, "-m", "hexcpg.cli", "sweep", str(exp), "--out", str(tmp_path / "dask"),
                             "--scheduler", f"tcp://127.0.0.1:{port}"], capture_output=True, text=True, timeout=600)
        assert rc.returncode == 0, rc.stderr
    finally:
        for p in (workers, sched):
            os.killpg(p.pid, signal.SIGTERM)
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
    assert _rows(tmp_path / "dask") == _rows(tmp_path / "local")


def test_results_and_plots(hexcpg_run, tmp_path):
    text = SMALL.replace("duration = 3.0", "duration = 2.0")
    out = tmp_path / "r"
    assert hexcpg_run("sweep", _write(tmp_path, text), "--workers", "1", "--out", out)[0] == 0
    rc, so, se = hexcpg_run("results", out, "--csv", tmp_path / "t.csv", "--parquet", tmp_path / "t.parquet")
    assert rc == 0, se
    import csv

    import pyarrow.parquet as pq
    rows = list(csv.DictReader(open(tmp_path / "t.csv")))
    assert len(rows) == 10 and {"gait", "freq", "seed", "speed", "slip", "gait_class", "fell", "cot"} <= set(rows[0])
    assert pq.read_table(tmp_path / "t.parquet").num_rows == 10
    rc, so, se = hexcpg_run("plot", out, "--x", "freq", "--y", "speed", "--hue", "gait", "--out", tmp_path / "p.png")
    assert rc == 0, se
    assert (tmp_path / "p.png").read_bytes()[:4] == b"\x89PNG"
    rc, so, se = hexcpg_run("plot", out, "--x", "freq", "--y", "gait", "--z", "speed")
    # gait is categorical: no numeric y axis for a heat map, refused in one line
    assert rc == 2 and "heat map needs at least two values of freq and of gait" in se and "Traceback" not in se
    rc, so, se = hexcpg_run("plot", out, "--x", "nope", "--y", "speed")
    assert rc == 2 and "neither a varied parameter" in se


def test_store_refuses_duplicates(tmp_path):
    from hexcpg.app.experiments.spec import experiment_from_dict
    from hexcpg.app.experiments.store import ResultStore
    exp = experiment_from_dict({"base": {"duration": 2.0}, "grid": {"gait": ["tripod"]}})
    st = ResultStore(tmp_path)
    st.attach(exp)
    pid = exp.point_ids[0]
    assert st.record(pid, {"status": "ok", "metrics": {"speed": 0.1}})
    assert not st.record(pid, {"status": "ok", "metrics": {"speed": 0.2}})
    assert st.count() == 1
    with pytest.raises(HexcpgError):
        st.attach(experiment_from_dict({"base": {"duration": 2.0}, "grid": {"gait": ["wave"]}}))


def test_local_dask_cluster_flag(hexcpg_cli, tmp_path):
    text = "[base]\nduration = 2.0\n[grid]\ngait = [\"ripple\", \"tripod\"]\n"
    exp = _write(tmp_path, text)
    assert hexcpg_cli("sweep", exp, "--out", tmp_path / "local", "--workers", "1")[0] == 0
    rc, so, se = hexcpg_cli("sweep", exp, "--out", tmp_path / "dask", "--dask", "--workers", "2")
    assert rc == 0, se
    assert _rows(tmp_path / "dask") == _rows(tmp_path / "local")


def test_trajectories_only_when_asked(hexcpg_run, tmp_path):
    exp = _write(tmp_path, "[base]\nduration = 2.0\n[grid]\ngait = [\"ripple\", \"tripod\"]\n")
    assert hexcpg_run("sweep", exp, "--out", tmp_path / "a", "--workers", "1")[0] == 0
    assert not (tmp_path / "a" / "trajectories").exists()
    assert hexcpg_run("sweep", exp, "--out", tmp_path / "b", "--workers", "1", "--keep-trajectories")[0] == 0
    kept = sorted((tmp_path / "b" / "trajectories").glob("*.csv"))
    assert len(kept) == 2 and kept[0].read_text().splitlines()[1].startswith("t,x,y,z,roll,pitch,yaw")
    rc, so, se = hexcpg_run("results", tmp_path / "b")
    assert rc == 0 and "ripple" in so and "tripod" in so
