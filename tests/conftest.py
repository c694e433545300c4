import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def hexcpg_cli():
    """Run the real command line: (returncode, stdout, stderr)."""
    import subprocess

    def run(*args, cwd=None, timeout=600):
        p = subprocess.run([sys.executable, "-m", "hexcpg.cli", *map(str, args)], capture_output=True,
                           text=True, cwd=cwd, timeout=timeout, env={**os.environ, "PYTHONUNBUFFERED": "1"})
        return p.returncode, p.stdout, p.stderr

    return run


def run_in_process(capsys, *args) -> tuple[int, str, str]:
    """The command line in this process: (returncode, stdout, stderr), as
    hexcpg_cli gives them, without a second's start-up per call (for
    commands that are refused or quick; argparse's exit is its return code)."""
    import logging

    from hexcpg.cli import main
    from hexcpg.core.files import set_figure_format
    from hexcpg.core.progress import set_quiet

    log = logging.getLogger("hexcpg")
    saved = (list(log.handlers), log.level, log.propagate)
    try:
        rc = main([str(a) for a in args])
    except SystemExit as e:
        rc = e.code
    finally:  # what main() set for its command (log handler, -q, --format) is not left to later tests
        log.handlers[:] = saved[0]
        log.setLevel(saved[1])
        log.propagate = saved[2]
        set_quiet(False)
        set_figure_format("png")
    out = capsys.readouterr()
    return rc, out.out, out.err


@pytest.fixture
def hexcpg_run(capsys):
    """run_in_process with this test's capsys: run(*args)."""
    return lambda *args: run_in_process(capsys, *args)


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A finished walk and a finished sweep, copied by the tests that damage them."""
    from .faults import make_finished
    return make_finished(tmp_path_factory.mktemp("finished"))
