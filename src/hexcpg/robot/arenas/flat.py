"""Flat ground: a plane."""
from __future__ import annotations

from dataclasses import dataclass

from .base import Arena


@dataclass(frozen=True, kw_only=True)
class Flat(Arena):
    name = "flat"
    description = "flat ground"
    measures = frozenset({"crossing"})  # the benchmark's flat baseline
