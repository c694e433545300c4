"""``python -m hexcpg``: the command line (as the `hexcpg` command)."""
from ._launch import run

run()
