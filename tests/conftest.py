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
