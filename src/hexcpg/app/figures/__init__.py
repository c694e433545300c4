"""Figures (matplotlib).  The library never chooses a backend: a notebook
keeps its inline one; the command line picks the non-interactive Agg for
itself (hexcpg.cli.main), and matplotlib falls back to Agg where there is no
display."""
