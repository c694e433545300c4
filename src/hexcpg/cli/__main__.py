"""``python -m hexcpg.cli``."""
from .._launch import run

run()
