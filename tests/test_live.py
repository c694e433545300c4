"""`hexcpg live` for real: MuJoCo's viewer in an Xvfb display, keys sent
with xdotool, a screenshot taken with ffmpeg's X11 grabber (the project's
set-up installs Xvfb and xdotool)."""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import hexcpg
from hexcpg.core.trajectory import Trajectory

HEXCPG = [sys.executable, "-m", "hexcpg"]


@pytest.fixture
def display():
    for tool in ("Xvfb", "xdotool"):
        assert shutil.which(tool), f"{tool} is missing: bash scripts/setup.sh --test installs it"
    read, write = os.pipe()
    server = subprocess.Popen(["Xvfb", "-displayfd", str(write), "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
                              pass_fds=(write,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(write)
    with os.fdopen(read) as f:
        number = f.readline().strip()
    try:
        yield f":{number}"
    finally:
        server.terminate()
        server.wait(timeout=10)


def xdotool(disp: str, *args: str, timeout: float = 60) -> str:
    return subprocess.run(["xdotool", *args], env={**os.environ, "DISPLAY": disp}, capture_output=True, text=True,
                          timeout=timeout, check=True).stdout


def focus(disp: str, window: str, within: float = 30.0) -> None:
    """Give the window the keyboard; a window just mapped may refuse it for a moment (BadMatch)."""
    deadline = time.monotonic() + within
    while True:
        r = subprocess.run(["xdotool", "windowfocus", "--sync", window], env={**os.environ, "DISPLAY": disp},
                           capture_output=True, text=True, timeout=60)
        if r.returncode == 0:
            return
        if time.monotonic() > deadline:
            raise AssertionError(f"xdotool could not focus the viewer's window: {r.stderr.strip()}")
        time.sleep(0.3)


def screenshot(disp: str, path: Path) -> np.ndarray:
    import imageio.v3 as iio
    import imageio_ffmpeg
    subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-loglevel", "error", "-y", "-f", "x11grab", "-video_size",
                    "1024x768", "-i", disp, "-frames:v", "1", str(path)], check=True, timeout=60)
    return iio.imread(path)


def body_pixels(image: np.ndarray) -> int:
    """Pixels of the body box's blue (rgba 0.2 0.35 0.6, lit or shaded)."""
    r, g, b = (image[..., i].astype(int) for i in range(3))
    return int(((b > r + 40) & (b > g + 25) & (b > 60)).sum())


def open_live(disp: str, args: list[str], shot: Path, settle: float) -> tuple[subprocess.Popen, np.ndarray]:
    """Start `hexcpg live ARGS` on the display, give its window the keyboard, wait ``settle`` seconds
    and take a screenshot: (the process, the screenshot)."""
    env = {**os.environ, "DISPLAY": disp}
    env.pop("MUJOCO_GL", None)   # a window needs GLFW, not the headless EGL
    proc = subprocess.Popen([*HEXCPG, "live", *args], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)
    try:
        window = xdotool(disp, "search", "--sync", "--onlyvisible", "--name", "MuJoCo").split()[0]
        focus(disp, window)
        time.sleep(settle)
        return proc, screenshot(disp, shot)
    except BaseException:
        proc.kill()
        raise


def test_live_opens_a_window_follows_the_keys_and_writes_the_walk(display, tmp_path):
    out = tmp_path / "live"
    proc, shot = open_live(display, ["--duration", "12", "--out", str(out), "--no-video"], tmp_path / "live.png", 2.0)
    try:
        assert body_pixels(shot) > 300, "the screenshot shows no robot"
        for key in ("Left", "Left", "Left"):
            xdotool(display, "key", key)
            time.sleep(0.2)
        xdotool(display, "key", "space")     # pause ...
        time.sleep(1.5)
        xdotool(display, "key", "space")     # ... and resume
        time.sleep(0.3)
        xdotool(display, "key", "1")         # wave, through the transition
        stdout, _ = proc.communicate(timeout=240)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, stdout
    # the keys became commands, in the order sent
    assert re.findall(r"left -> turn ([\d.]+)", stdout) == ["0.1", "0.2", "0.3"], stdout
    paused = re.search(r"t = ([\d.]+) s: paused", stdout)
    resumed = re.search(r"t = ([\d.]+) s: resumed", stdout)
    assert paused and resumed and paused.group(1) == resumed.group(1), stdout   # the walk stood still
    assert "wave -> gait wave" in stdout and f"wrote {out}" in stdout, stdout
    log = json.loads((out / "commands.json").read_text())["commands"]
    assert [c["gait"] for c in log] == [None, None, None, "wave"] and log[-1]["transition"] == 2.0
    # ... and changed the walk: it turned left, more than the same walk walked straight
    traj = Trajectory.from_csv(out / "trajectory.csv")
    assert traj.t[-1] == pytest.approx(12.0)
    straight = hexcpg.Simulation(duration=12)
    straight.reset()
    for _ in range(600):
        straight.step()
    turned = traj.euler[-1, 2] - straight.trajectory().euler[-1, 2]
    assert turned > 0.15, f"heading {traj.euler[-1, 2]:.3f} rad against {straight.trajectory().euler[-1, 2]:.3f}"


def test_live_without_a_display_is_one_line(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    r = subprocess.run([*HEXCPG, "live", "--duration", "1"], env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode != 0
    assert r.stderr.strip().splitlines() == ["hexcpg: error: hexcpg live needs a display (DISPLAY is not set): run it on a "
                                             "desktop, or under xvfb-run for a virtual one"], r.stderr


def femur_pixels(image: np.ndarray) -> int:
    """Pixels of a three-joint leg's femur orange (rgba 0.8 0.6 0.2, lit or shaded)."""
    r, g, b = (image[..., i].astype(int) for i in range(3))
    return int(((r > g + 20) & (g > b + 50) & (r > 90)).sum())


def test_live_walks_the_three_joint_body_too(display, tmp_path):
    """The same viewer with `--body phantomx`: its window shows the legs' segments, a key turns it,
    and quitting writes the walk (the inverse kinematics runs in the live loop as in a batch walk)."""
    out = tmp_path / "live"
    proc, shot = open_live(display, ["--body", "phantomx", "--duration", "6", "--out", str(out), "--no-video"],
                           tmp_path / "live.png", 1.5)
    try:
        assert femur_pixels(shot) > 100, "the screenshot shows no three-joint legs"
        xdotool(display, "key", "Left")
        stdout, _ = proc.communicate(timeout=240)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, stdout
    assert re.findall(r"left -> turn ([\d.]+)", stdout) == ["0.1"], stdout
    traj = Trajectory.from_csv(out / "trajectory.csv")
    assert traj.t[-1] == pytest.approx(6.0) and traj.pos[-1, 0] - traj.pos[0, 0] > 0.3   # it walked
    assert "phantomx" in (out / "config.toml").read_text()
