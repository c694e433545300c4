"""What got in a new user's way (issue 13), each checked by what it must now show."""
from __future__ import annotations

import json
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import hexcpg
from hexcpg.analysis.gait import GAIT_TABLES, enough_duration, irregular_reason

ROOT = Path(__file__).resolve().parents[1]


def test_a_turning_walk_reports_its_radius_and_speed_along_the_path(hexcpg_cli, tmp_path):
    rc, so, se = hexcpg_cli("walk", "--gait", "tripod", "--turn", "0.5", "--duration", "12", "--no-video",
                            "--no-viewer", "--out", tmp_path / "t")
    assert rc == 0, se
    line = next(l for l in so.splitlines() if l.strip().startswith("turning"))
    radius = float(re.search(r"radius ([\d.]+) m", line).group(1))
    yaw = float(re.search(r"yaw rate ([\d.]+) deg/s", line).group(1))
    path_speed = float(re.search(r"speed along the path ([\d.]+) m/s", line).group(1))
    assert path_speed > 0.2 and 0.5 < radius < 2.0
    # on a circle the speed along the path is radius x yaw rate
    assert path_speed == pytest.approx(radius * np.radians(yaw), rel=0.05)
    g = json.loads((tmp_path / "t" / "gait.json").read_text())
    assert 0.6 < g["metrics"]["slip"] < 1.3 and g["metrics"]["cot"] < 5
    assert g["slip_and_cost_basis"].startswith("distance along the path")
    assert "slip ratio (along the path)" in so
    # turning on the spot: no distance, so no slip or cost, and the reason is printed
    rc, so, se = hexcpg_cli("walk", "--gait", "tripod", "--turn", "1", "--turn-mode", "reverse", "--duration", "8",
                            "--no-video", "--no-viewer", "--out", tmp_path / "spot")
    assert rc == 0, se
    assert "cost of transport -" in so and "turns on the spot" in so


def test_a_straight_walk_keeps_forward_slip_and_cost():
    r = hexcpg.walk(gait="tripod", duration=6, video=False)
    g = r.analysis.gait
    assert g["turning"]["radius_m"] is None and g["slip_basis"].startswith("forward")
    assert g["slip_ratio"] == pytest.approx(g["mean_forward_speed_m_s"] / g["kinematic_speed_m_s"])
    # sampled once per stride, a straight path's length is its displacement
    assert g["path_speed_m_s"] == pytest.approx(g["mean_forward_speed_m_s"], rel=0.02)


def test_a_short_walk_says_why_and_what_would_be_enough(hexcpg_run, tmp_path):
    rc, so, se = hexcpg_run("walk", "--duration", "1", "--no-video", "--no-viewer", "--out", tmp_path / "s")
    assert rc == 0, se
    line = next(l for l in so.splitlines() if "gait analysis" in l)
    assert "too short" in line
    enough = float(re.search(r"a walk of ([\d.]+) s or more", line).group(1))
    # the claim holds: a walk that long has its gait analysed, for every preset
    for gait in ("wave", "ripple", "tripod"):
        freq = hexcpg.walk(gait=gait, duration=1, video=False).config.circuit["freq"]
        r = hexcpg.walk(gait=gait, duration=round(enough_duration(freq) + 0.05, 2), video=False)
        assert r.analysis.gait is not None, (gait, r.analysis.gait_error)
    assert enough == pytest.approx(enough_duration(1.87), abs=0.1)


def test_summaries_on_terrain_measure_height_above_the_ground_and_say_if_the_top_was_reached(hexcpg_cli, tmp_path):
    rc, so, se = hexcpg_cli("walk", "--gait", "tripod", "--terrain", "ramp", "--slope", "10", "--terrain-start", "0.4",
                            "--duration", "12", "--no-video", "--no-viewer", "--out", tmp_path / "r")
    assert rc == 0, se
    s = json.loads((tmp_path / "r" / "summary.json").read_text())
    above, world = s["body_height_above_ground_m"], s["body_height_m"]
    assert world["max"] - world["min"] > 0.05        # the body climbed
    assert above["max"] - above["min"] < 0.03        # but stayed at its standing height over the ground
    assert "m above the ground" in so
    assert re.search(r"obstacle +(reached the top at [\d.]+ s|did not reach the top)", so), so


def test_irregular_says_which_rule_made_it_so():
    legs = {leg: {"phase_spread_deg": 5.0} for leg in ("LF", "LM", "LR", "RF", "RM", "RR")}
    res = {"class": "irregular", "class_distances_deg": {"wave": 60.0, "tripod": 40.0}, "legs": legs}
    why = irregular_reason(res)
    assert "nearest table (tripod) is 40.0 deg away" in why and "25 deg" in why
    assert irregular_reason({"class": "tripod"}) is None
    assert set(GAIT_TABLES) >= {"wave", "ripple", "tripod"}


def test_version_licence_and_changelog(hexcpg_run):
    from importlib.metadata import version
    rc, so, se = hexcpg_run("--version")
    assert rc == 0 and so.strip() == f"hexcpg {version('hexcpg')}"
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert meta["license"] == "MIT" and (ROOT / "LICENSE").read_text().startswith("MIT License")
    assert f"## {meta['version']}" in (ROOT / "CHANGELOG.md").read_text()


def test_every_argument_of_every_command_has_help_and_defaults_are_shown():
    from hexcpg.cli import build_parser
    p = build_parser()
    sub = next(a for a in p._actions if a.__class__.__name__ == "_SubParsersAction")
    for name, cmd in sub.choices.items():
        for a in cmd._actions:
            if a.dest == "help":
                continue
            assert a.help and a.help.strip(), (name, a.dest)
    walk_help = sub.choices["walk"].format_help()
    for flag in ("--hip-offset", "--foot-scale", "--foot-offset"):
        block = walk_help[walk_help.index(f"\n  {flag} "):][:400]  # its entry, not the usage line
        assert "default" in block, (flag, block)


def test_notebook_sized_reprs():
    r = hexcpg.walk(gait="tripod", duration=3, video=False)
    assert len(repr(r)) < 300 and "tripod" in repr(r)
    c = hexcpg.reference_circuit(gait="wave")
    assert len(repr(c)) < 300 and "reference" in repr(c) and "states" in repr(c)


def test_abbreviations_are_refused():
    p = subprocess.run([sys.executable, "-m", "hexcpg.cli", "walk", "--dur", "1"], capture_output=True, text=True)
    assert p.returncode == 2 and "unrecognized arguments: --dur" in p.stderr


def test_trajectory_columns_are_named_for_what_they_are_and_documented(tmp_path):
    from hexcpg.core.files import read_csv
    from hexcpg.core.trajectory import Trajectory
    r = hexcpg.walk(tmp_path, gait="tripod", duration=2, video=False, viewer=False)
    text = (tmp_path / "trajectory.csv").read_text()
    assert text.startswith("# ") and "docs/trajectory.md" in text.splitlines()[0]
    header, _ = read_csv(tmp_path / "trajectory.csv")
    assert not any(h.startswith(("fx_", "fy_", "fz_")) for h in header) and "tip_x_LF" in header
    doc = (ROOT / "docs" / "trajectory.md").read_text()
    for h in header:  # every column is in the document (per-leg ones as name_LEG)
        name = re.sub(r"_(LF|LM|LR|RF|RM|RR)$", "_LEG", h)
        assert f"`{name}`" in doc, h
    # a file in the old naming still reads
    old = tmp_path / "old.csv"
    old.write_text("\n".join(text.splitlines()[1:]).replace("tip_x_", "fx_").replace("tip_y_", "fy_")
                   .replace("tip_z_", "fz_") + "\n")
    np.testing.assert_array_equal(Trajectory.from_csv(old).foot_pos, Trajectory.from_csv(tmp_path / "trajectory.csv").foot_pos)
    assert r.trajectory.foot_pos.shape[1:] == (6, 3)


def test_dask_is_an_extra_and_its_absence_is_one_line(monkeypatch):
    deps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert not any(d.startswith(("dask", "distributed")) for d in deps["dependencies"])
    assert any(d.startswith("distributed") for d in deps["optional-dependencies"]["dask"])
    from hexcpg.app.experiments import runner
    from hexcpg.core.errors import HexcpgError
    monkeypatch.setitem(sys.modules, "distributed", None)  # as if not installed
    with pytest.raises(HexcpgError, match=r"pip install 'hexcpg\[dask\]'"):
        runner.local_cluster(1)


def test_shipped_experiments_resolve_by_name(hexcpg_run, tmp_path):
    from hexcpg.app.experiments.spec import load_experiment, shipped_experiments
    from hexcpg.core.errors import HexcpgError
    assert {"gait-speeds", "oscillator-speed", "phase-scan", "turning-radius", "ramp", "steps"} <= set(shipped_experiments())
    assert load_experiment("gait-speeds").name == "gait-speeds"
    with pytest.raises(HexcpgError, match="neither an experiment file nor a shipped experiment"):
        load_experiment("gait-speedz")


def test_a_sweep_keeps_its_experiment_and_refuses_to_mix_software_versions(hexcpg_run, tmp_path):
    import sqlite3
    exp = tmp_path / "tiny.toml"
    exp.write_text('[experiment]\nname = "tiny"\n[base]\nduration = 2.0\n[grid]\nphase = [90.0, 180.0]\n')
    out = tmp_path / "s"
    assert hexcpg_run("sweep", exp, "--workers", "1", "--out", out)[0] == 0
    assert (out / "experiment.toml").read_text() == exp.read_text()
    db = sqlite3.connect(out / "results.sqlite")
    versions = json.loads(db.execute("SELECT value FROM experiment WHERE key = 'versions'").fetchone()[0])
    assert versions["hexcpg"] and versions["mujoco"]
    with db:  # as if an older MuJoCo had made these results
        db.execute("UPDATE experiment SET value = ? WHERE key = 'versions'", (json.dumps({**versions, "mujoco": "3.0.0"}),))
    db.close()
    rc, so, se = hexcpg_run("sweep", exp, "--workers", "1", "--out", out)
    assert rc == 2 and "made with mujoco 3.0.0" in se and "not mixed" in se, se


def test_the_shipped_experiments_come_with_an_installed_wheel(tmp_path):
    # a wheel built from this tree, installed into a fresh virtual environment (its dependencies
    # borrowed from this one's site-packages), finds a shipped experiment by name
    import site
    import venv
    wheels = tmp_path / "wheels"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(wheels),
                    str(ROOT)], check=True, capture_output=True, timeout=600)
    env_dir = tmp_path / "fresh"
    venv.create(env_dir, with_pip=True)
    py = env_dir / "bin" / "python"
    purelib = subprocess.run([py, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             capture_output=True, text=True, check=True).stdout.strip()
    Path(purelib, "borrowed.pth").write_text("\n".join(site.getsitepackages()) + "\n")
    subprocess.run([py, "-m", "pip", "install", "--no-deps", "-q", *map(str, wheels.glob("hexcpg-*.whl"))],
                   check=True, capture_output=True, timeout=300)
    out = subprocess.run([py, "-c", "import hexcpg, sys; from hexcpg.app.experiments.spec import load_experiment; "
                          "e = load_experiment('gait-speeds'); print(hexcpg.__file__, len(e.points))"],
                         capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert out.returncode == 0, out.stderr
    where, n = out.stdout.split()
    assert str(env_dir) in where and int(n) > 0  # the installed copy, not this source tree


def test_a_used_folder_is_refused_without_overwrite_and_foreign_files_survive(hexcpg_run, tmp_path):
    out = tmp_path / "run"
    base = ("walk", "--duration", "2", "--no-video", "--no-viewer", "--out", out)
    assert hexcpg_run("--version")[0] == 0
    rc, so, se = hexcpg_run("walk", "--gait", "tripod", *base[1:])
    assert rc == 0, se
    (out / "notes.txt").write_text("mine")
    rc, so, se = hexcpg_run("walk", "--gait", "wave", *base[1:])
    assert rc == 2 and "already holds a run (gait tripod" in se and "--overwrite" in se, se
    assert json.loads((out / "summary.json").read_text())["parameters"]["circuit"]["gait"] == "tripod"
    rc, so, se = hexcpg_run("walk", "--gait", "wave", *base[1:], "--overwrite")
    assert rc == 0, se
    assert json.loads((out / "summary.json").read_text())["parameters"]["circuit"]["gait"] == "wave"
    assert (out / "notes.txt").read_text() == "mine"
    with pytest.raises(Exception, match="already holds a run"):
        hexcpg.walk(out, duration=2, video=False)


def test_default_folders_are_named_after_what_was_asked():
    from hexcpg.cli.walk import default_out
    assert default_out({"gait": "wave"}) == Path("runs/walk-wave")
    assert default_out({}) == Path("runs/walk-tripod")
    assert default_out({"phase": 120.0}) == Path("runs/walk-phase120")
    assert default_out({"circuit": "my/own.toml"}) == Path("runs/walk-own")
    assert default_out({"gait": "tripod", "turn": 0.5, "terrain": "ramp"}) == Path("runs/walk-tripod-turn0.5-ramp")


def test_the_single_neuron_figure_shows_the_chains_neuron():
    from hexcpg.app.figures.cpg import neuron_figure_lag
    # 300 deg is an inverting input plus 3 x 40; 180 is 3 x 60; 90 is 3 x 30
    assert neuron_figure_lag(300.0) == pytest.approx(40.0)
    assert neuron_figure_lag(180.0) == pytest.approx(60.0)
    assert neuron_figure_lag(90.0) == pytest.approx(30.0)


def test_sweep_plots_order_categories_and_name_missing_classes():
    import matplotlib
    matplotlib.use("Agg")
    from hexcpg.app.figures.sweep import NO_CLASS, category_figure, line_figure
    rows = [{"gait": g, "speed": v, "gait_class": c} for g, v, c in
            [("tripod", 0.29, "tripod"), ("ripple", 0.11, "ripple"), ("wave", 0.10, None), ("ripple", 0.12, "ripple")]]
    fig = line_figure(rows, "gait", "speed")
    ax = fig.axes[0]
    assert [t.get_text() for t in ax.get_xticklabels()] == ["wave", "ripple", "tripod"]  # not alphabetical
    assert len(ax.patches) == 3  # bars, not a line joining categories
    heights = [p.get_height() for p in ax.patches]
    assert heights == pytest.approx([0.10, 0.115, 0.29])
    assert "[m/s]" in ax.get_ylabel()
    fig = category_figure(rows, "gait", "gait_class")
    labels = [t.get_text() for t in fig.axes[0].get_yticklabels()]
    assert "None" not in labels and NO_CLASS in labels and labels.index("ripple") < labels.index("tripod")


def test_trajectories_and_sweeps_as_dataframes(hexcpg_cli, tmp_path):
    pd = pytest.importorskip("pandas", reason="pandas comes with the test extra")
    r = hexcpg.walk(gait="tripod", duration=2, video=False)
    df = r.trajectory.to_dataframe()
    assert isinstance(df, pd.DataFrame) and len(df) == r.trajectory.t.size and "tip_x_LF" in df.columns
    np.testing.assert_array_equal(df["x"].to_numpy(), r.trajectory.pos[:, 0])
    exp = tmp_path / "tiny.toml"
    exp.write_text('[experiment]\nname = "tiny"\n[base]\nduration = 2.0\n[grid]\nphase = [90.0, 180.0]\n')
    assert hexcpg_cli("sweep", exp, "--workers", "1", "--out", tmp_path / "s")[0] == 0
    from hexcpg.app.experiments import sweep_dataframe
    sd = sweep_dataframe(tmp_path / "s")
    assert list(sd["phase"]) == [90.0, 180.0] and {"speed", "gait_class", "status"} <= set(sd.columns)


def test_the_video_draws_the_feet_pens_and_an_overlay(tmp_path):
    import imageio
    from hexcpg.app.video.render import stance_marks
    r = hexcpg.walk(tmp_path, gait="tripod", duration=3, width=320, height=240, fps=10, viewer=False)
    tr = r.trajectory
    marks = stance_marks(tr, lambda x: np.zeros_like(x))
    stances = sum(int(np.sum(np.diff(np.concatenate([[0], (tr.contact[:, l] > 0.5).astype(int)])) == 1))
                  for l in range(6))
    assert len(marks) == stances > 12  # one footprint per stance of each leg
    assert all(abs(a[2] - 0.003) < 1e-9 for _t, _l, a, _b in marks)  # on the ground
    frame = next(iter(imageio.get_reader(tmp_path / "walk.mp4")))
    band = frame[8:26, 10:150].mean(axis=2)
    assert band.mean() > 150 and (band < 80).mean() > 0.03  # a light band with dark text on it


def test_figures_are_200_dpi_png_and_vector_on_request(hexcpg_cli, tmp_path):
    import matplotlib.image as mpimg
    out = tmp_path / "run"
    rc, so, se = hexcpg_cli("walk", "--gait", "tripod", "--duration", "3", "--no-video", "--no-viewer",
                            "--format", "svg", "--out", out)
    assert rc == 0, se
    for name in ("path", "gait", "phases"):
        assert (out / f"{name}.svg").read_text().lstrip().startswith(("<?xml", "<svg")), name
    assert "gait.svg" in so.splitlines()[-1]  # the "wrote ..." line lists them
    # 200 dpi: the gait figure's PNG is at least 200 px per inch of its matplotlib size (>= 8 in wide)
    assert mpimg.imread(out / "gait.png").shape[1] >= 1600
    rc, so, se = hexcpg_cli("walk", "--gait", "tripod", "--duration", "3", "--no-video", "--no-viewer", "--overwrite",
                            "--out", out)
    assert rc == 0 and not (out / "gait.svg").exists(), se  # an older run's vector copies go with it
    rc, so, se = hexcpg_cli("cpg", "--duration", "2", "--format", "pdf", "--out", tmp_path / "c")
    assert rc == 0 and (tmp_path / "c" / "chain.pdf").read_bytes().startswith(b"%PDF"), se


def test_a_written_walk_displays_itself_in_a_notebook(tmp_path):
    r = hexcpg.walk(tmp_path, gait="tripod", duration=3, fps=10, width=160, height=120)
    h = r._repr_html_()
    assert "mean forward speed" in h and "m/s" in h
    assert h.count("data:image/png;base64,") == 2 and "data:video/mp4;base64," in h
    assert "data:" not in hexcpg.walk(gait="tripod", duration=3, video=False)._repr_html_()  # nothing written


def test_the_footfall_diagram_says_what_black_means():
    import matplotlib
    matplotlib.use("Agg")
    from hexcpg.app.figures.gait import gait_figure
    t = np.arange(0, 4, 0.01)
    contact = (np.sin(2 * np.pi * 1.5 * t)[:, None] + np.zeros(6) > 0).astype(float)
    fig = gait_figure(t, contact, {"LF": 0.0}, 0.5, 1 / 1.5)
    texts = [tx.get_text() for lg in fig.legends for tx in lg.get_texts()]
    assert "foot raised (swing)" in texts and "foot down (stance)" in texts
    from hexcpg.app.figures.gait import phases_figure
    fig = phases_figure({leg: 0.0 for leg in ("LF", "LM", "LR", "RF", "RM", "RR")}, {})
    texts = [tx.get_text() for tx in fig.axes[0].get_legend().get_texts()]
    assert any("phase behind LF" in t for t in texts) and any("phase difference" in t for t in texts)


def _stderr_on_a_terminal(args, env_extra, tmp_path) -> str:
    """Run the CLI with stderr on a pseudo-terminal (as a user at a shell sees it)."""
    import fcntl
    import os
    import pty
    import select
    import struct
    import termios
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 120, 0, 0))  # a terminal has a size
    p = subprocess.Popen([sys.executable, "-m", "hexcpg.cli", *map(str, args)], stdout=subprocess.DEVNULL,
                         stderr=slave, env={**os.environ, **env_extra}, cwd=tmp_path)
    os.close(slave)
    chunks = []
    while True:
        ready, _, _ = select.select([master], [], [], 0.2)
        if ready:
            try:
                data = os.read(master, 65536)
            except OSError:
                break
            if not data:
                break
            chunks.append(data)
        elif p.poll() is not None:
            break
    p.wait(timeout=120)
    os.close(master)
    return b"".join(chunks).decode(errors="replace")


def test_progress_bars_follow_the_terminal_the_environment_and_quiet(tmp_path, hexcpg_cli):
    args = ["walk", "--gait", "tripod", "--duration", "60", "--no-video", "--no-viewer", "--out", tmp_path / "w"]
    env = {"TQDM_DISABLE": ""}
    shown = _stderr_on_a_terminal(args, env, tmp_path)
    # the open-loop bar moves: some state past 0 of 60 simulated seconds is drawn
    assert re.search(r"\b([1-9]\d*\.\d)/60\.0 sim s", shown), shown[-500:]
    hidden = _stderr_on_a_terminal([*args, "--overwrite"], {"TQDM_DISABLE": "1"}, tmp_path)
    assert "sim s" not in hidden and "\r" not in hidden, hidden
    quiet = _stderr_on_a_terminal([*args, "--overwrite", "-q"], env, tmp_path)
    assert "sim s" not in quiet, quiet
    rc, so, se = hexcpg_cli(*args, "--overwrite")  # a pipe is not a terminal: no bar
    assert rc == 0 and "\r" not in se and "sim s" not in se, se
