"""What the I/O-fault and crash-safety tests share: real read-only
folders and full disks, the command line run in this process, a finished
walk and sweep to damage copies of, and /proc readers for the processes a
sweep starts.  Not a test module (no test_ prefix): the tests import it."""
from __future__ import annotations

import contextlib
import os
import subprocess

import pytest

import hexcpg
from hexcpg.app.experiments.runner import run_sweep
from hexcpg.app.experiments.spec import experiment_from_dict

from .conftest import run_in_process


def _children(pid: int) -> list[int]:
    out = []
    for stat in os.listdir("/proc"):
        if stat.isdigit():
            try:
                fields = open(f"/proc/{stat}/stat").read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(stat))
    return out


def _alive(pid: int) -> bool:
    try:
        state = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _descendants(pid: int) -> list[int]:
    out, todo = [], [pid]
    while todo:
        kids = _children(todo.pop())
        out += kids
        todo += kids
    return out



def _cmdline(pid: int) -> str:
    """A process's command line ('' once it has exited: short-lived helpers come and go)."""
    try:
        with open(f"/proc/{pid}/cmdline") as f:
            return f.read()
    except FileNotFoundError:
        return ""


run_cli = run_in_process  # run_cli(capsys, *args): the command line in this process (nothing to import again)


def one_line(rc: int, err: str, *needles: str) -> None:
    """A refusal: a non-zero exit and one line on stderr (warnings aside), no traceback, naming each needle."""
    lines = [l for l in err.strip().splitlines() if not l.startswith("hexcpg: warning:")]
    assert rc not in (0, None) and len(lines) == 1 and "Traceback" not in err, err
    for n in needles:
        assert n in lines[0], (n, err)


@contextlib.contextmanager
def read_only(path):
    """``path`` read-only for real: a read-only bind mount as root (root ignores modes), else mode 555."""
    path = str(path)
    if os.geteuid() == 0:
        ok = subprocess.run(["mount", "--bind", path, path], capture_output=True).returncode == 0
        ok = ok and subprocess.run(["mount", "-o", "remount,bind,ro", path, path], capture_output=True).returncode == 0
        if not ok:
            subprocess.run(["umount", path], capture_output=True)
            pytest.skip("no read-only bind mount here (needs CAP_SYS_ADMIN)")
        try:
            yield
        finally:
            subprocess.run(["umount", path], check=True)
    else:
        os.chmod(path, 0o555)
        try:
            yield
        finally:
            os.chmod(path, 0o755)


@contextlib.contextmanager
def small_disk(path, size="400k"):
    os.makedirs(path, exist_ok=True)
    if os.geteuid() != 0 or subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)],
                                           capture_output=True).returncode != 0:
        pytest.skip("no tmpfs mount here (needs root)")
    try:
        yield
    finally:
        subprocess.run(["umount", str(path)], check=True)


QUICK_EXP = '[base]\nduration = 1.0\n[grid]\nfreq = { start = 1.0, stop = 2.0, num = 4 }\n'


def make_finished(d):
    """A finished walk and a finished sweep in ``d`` (the ``finished`` fixture's)."""
    hexcpg.walk(d / "walk", gait="tripod", duration=3, video=False)
    (d / "e.toml").write_text(QUICK_EXP)
    run_sweep(experiment_from_dict({"base": {"duration": 1.0}, "grid": {"freq": [1.0, 1.5, 2.0]},
                                    "experiment": {"seeds": [1, 2]}}), d / "sweep", workers=1, progress=False)
    return d


def copy_of(src, dst):
    import shutil
    shutil.copytree(src, dst)
    return dst
