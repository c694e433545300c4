"""Rough ground laid out from a seed: gaps across the path, a grid of blocks
of random heights, both mixed, and a smooth random heightfield.

Default difficulties: where the open-loop tripod (tripod preset) crosses the
field (2 m in 20 s, no fall) on half of 20 seeds or fewer, found by
bisection on that success rate (scripts/calibrate_terrain.py): gaps 10.2 cm
wide (50 %; 60 % at 9.9 cm), blocks up to 5.7 cm (50 %; 55 % at 5.56 cm),
mixed 8.4 cm gaps (the width the tripod crosses on 90 % of the seeds alone)
with blocks up to 1.7 cm (40 %; 60 % at 1.58 cm), rough bumps up to 13.8 cm
(50 %; 55 % at 13.7 cm).

Each arena covers a field ``field_length`` long from terrain_start and
``field_width`` wide, centred on the path; before it is the flat run-up the
robot spawns on, after it a flat landing.  Everything random comes from
``terrain_seed`` through numpy's default generator, so a seed gives the
same arena on every machine and another seed another one.  Where there are
gaps the walking surface is made of boxes over a pit (the floor plane sits
PIT_DEPTH below), so a foot that misses finds nothing to stand on.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ...core.errors import HexcpgError
from ...core.options import option
from .base import HALF_WIDTH, OBSTACLE_RGBA, OBSTACLE_RGBA_ALT, Arena, G
from ...core.lazy import lazy_import

mujoco = lazy_import("mujoco")

#: Depth of the pit under gaps [m], and how the floor is drawn there.
PIT_DEPTH = 0.3
#: Grid step of the rough heightfield [m].
HFIELD_STEP = 0.02


@dataclass(frozen=True, kw_only=True)
class FieldArena(Arena):
    """What the seeded arenas share: the field's extent and the seed."""

    measures = frozenset({"crossing"})

    terrain_seed: int = option(0, unit="-", help="seed of the terrain's random layout", low=0, high=2**31 - 1)
    field_length: float = option(4.0, unit="m", help="length of the rough field along the path", low=0.1,
                                 high=100.0)
    field_width: float = option(1.2, unit="m", help="width of the rough field across the path", low=0.3,
                                high=2 * HALF_WIDTH)

    @property
    def field_end(self) -> float:
        return self.terrain_start + self.field_length

    def rng(self) -> np.random.Generator:
        return np.random.default_rng(self.terrain_seed)

    def in_field(self, x, y) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        y = np.zeros_like(x) if y is None else np.asarray(y, dtype=float)
        return (x >= self.terrain_start) & (x < self.field_end) & (np.abs(y) <= 0.5 * self.field_width)

    def top_view(self) -> tuple[np.ndarray, list[float]] | None:
        """(heights [m] on a grid, extent [x0, x1, y0, y1]) for drawing from above."""
        xs = np.linspace(self.terrain_start - 0.2, self.field_end + 0.2, 400)
        ys = np.linspace(-0.5 * self.field_width - 0.1, 0.5 * self.field_width + 0.1, 80)
        X, Y = np.meshgrid(xs, ys)
        return self.height_at(X, Y), [xs[0], xs[-1], ys[0], ys[-1]]


def _gap_list(arena, rng: np.random.Generator) -> list[tuple[float, float]]:
    """(start, end) of each gap: one every gap_spacing (jittered by up to a
    quarter of it), widths jittered by up to 20 %."""
    out, x = [], arena.terrain_start + 0.5 * arena.gap_spacing
    while x < arena.field_end - arena.gap_width:
        w = arena.gap_width * rng.uniform(0.8, 1.2)
        start = x + rng.uniform(-0.25, 0.25) * arena.gap_spacing
        out.append((start, start + w))
        x += arena.gap_spacing
    return out


@dataclass(frozen=True, kw_only=True)
class Gaps(FieldArena):
    name = "gaps"
    description = "gaps across the path, over a pit"

    gap_width: float = option(0.102, unit="m", help="width of each gap along the path", low=0.0, low_open=True,
                              high=1.0)
    gap_spacing: float = option(0.5, unit="m", help="distance from one gap to the next", low=0.05, high=10.0)

    def validated(self) -> "Gaps":
        super().validated()
        if self.gap_width > 0.4 * self.gap_spacing:
            raise HexcpgError(f"gap_width must be at most 0.4 x gap_spacing = {0.4 * self.gap_spacing:g} m "
                              f"(jittered gaps would merge), got {self.gap_width:g} m")
        return self

    @cached_property
    def gaps(self) -> list[tuple[float, float]]:
        return _gap_list(self, self.rng())

    def build(self, spec: mujoco.MjSpec, contact: dict) -> None:
        spec.worldbody.add_geom(name="floor", type=G.mjGEOM_PLANE, size=[0, 0, 0.05], material="grid",
                                pos=[0, 0, -PIT_DEPTH], rgba=[1, 1, 1, 1], **self.surface(**contact))
        edges = [-HALF_WIDTH] + [e for g in self.gaps for e in g] + [self.field_end + self.landing]
        for i in range(0, len(edges), 2):
            x0, x1 = edges[i], edges[i + 1]
            self.add_box(spec, contact, f"ground{i // 2}", [0.5 * (x0 + x1), 0, -0.5 * PIT_DEPTH],
                         [0.5 * (x1 - x0), HALF_WIDTH, 0.5 * PIT_DEPTH],
                         rgba=OBSTACLE_RGBA_ALT if i // 2 % 2 else OBSTACLE_RGBA)

    def height_at(self, x, y=None) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        h = np.zeros_like(x)
        for a, b in self.gaps:
            h = np.where((x >= a) & (x < b), -PIT_DEPTH, h)
        return h


@dataclass(frozen=True, kw_only=True)
class Blocks(FieldArena):
    name = "blocks"
    description = "a grid of blocks of random heights"

    block_size: float = option(0.1, unit="m", help="side of each square block", low=0.02, high=1.0)
    block_height: float = option(0.057, unit="m", help="blocks' heights are uniform in [0, this]", low=0.0,
                                 high=0.3)

    @cached_property
    def grid(self) -> np.ndarray:
        """Block heights [m], rows along x, columns across."""
        nx = max(1, int(round(self.field_length / self.block_size)))
        ny = max(1, int(round(self.field_width / self.block_size)))
        return self.rng().uniform(0.0, self.block_height, size=(nx, ny))

    def cell(self, x, y) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        x = np.asarray(x, dtype=float)
        y = np.zeros_like(x) if y is None else np.asarray(y, dtype=float)
        i = np.floor((x - self.terrain_start) / self.block_size).astype(int)
        j = np.floor((y + 0.5 * self.field_width) / self.block_size).astype(int)
        inside = (i >= 0) & (i < self.grid.shape[0]) & (j >= 0) & (j < self.grid.shape[1])
        return np.clip(i, 0, self.grid.shape[0] - 1), np.clip(j, 0, self.grid.shape[1] - 1), inside

    @cached_property
    def open_rows(self) -> np.ndarray:
        """Rows of the block grid where no block stands (none here; a gap's, in mixed)."""
        return np.zeros(self.grid.shape[0], dtype=bool)

    def add_obstacles(self, spec: mujoco.MjSpec, contact: dict) -> None:
        s = self.block_size
        for (i, j), h in np.ndenumerate(self.grid):
            if h < 1e-4 or self.open_rows[i]:
                continue
            x = self.terrain_start + (i + 0.5) * s
            y = -0.5 * self.field_width + (j + 0.5) * s
            self.add_box(spec, contact, f"block{i}_{j}", [x, y, 0.5 * h], [0.5 * s, 0.5 * s, 0.5 * h],
                         rgba=OBSTACLE_RGBA_ALT if (i + j) % 2 else OBSTACLE_RGBA)

    def height_at(self, x, y=None) -> np.ndarray:
        i, j, inside = self.cell(x, y)
        return np.where(inside & ~self.open_rows[i] & (self.grid[i, j] >= 1e-4), self.grid[i, j], 0.0)


@dataclass(frozen=True, kw_only=True)
class Mixed(Blocks, Gaps):
    name = "mixed"
    description = "blocks of random heights with gaps across the path, over a pit"

    # narrower gaps and lower blocks than alone: together they are as hard (scripts/calibrate_terrain.py)
    gap_width: float = option(0.084, unit="m", help="width of each gap along the path", low=0.0, low_open=True,
                              high=1.0)
    block_height: float = option(0.017, unit="m", help="blocks' heights are uniform in [0, this]", low=0.0,
                                 high=0.3)

    def build(self, spec: mujoco.MjSpec, contact: dict) -> None:
        Gaps.build(self, spec, contact)
        self.add_obstacles(spec, contact)

    @cached_property
    def open_rows(self) -> np.ndarray:
        """Rows of the block grid that a gap crosses: no block stands there."""
        x0 = self.terrain_start + np.arange(self.grid.shape[0]) * self.block_size
        return np.array([any(a < x + self.block_size and b > x for a, b in self.gaps) for x in x0], dtype=bool)

    def height_at(self, x, y=None) -> np.ndarray:
        return np.where(Gaps.height_at(self, x) < 0, -PIT_DEPTH, Blocks.height_at(self, x, y))


@dataclass(frozen=True, kw_only=True)
class Rough(FieldArena):
    name = "rough"
    description = "a smooth random heightfield"

    amplitude: float = option(0.138, unit="m", help="height of the highest bump above the flat ground", low=0.0,
                              high=0.3)
    feature_size: float = option(0.15, unit="m", help="typical width of a bump (the smoothing length)",
                                 low=HFIELD_STEP, high=2.0)

    @cached_property
    def heights(self) -> np.ndarray:
        """Heights [m] on the field's grid (rows across the path, columns along it, as MuJoCo's hfield)."""
        nx = int(round(self.field_length / HFIELD_STEP)) + 1
        ny = int(round(self.field_width / HFIELD_STEP)) + 1
        from scipy.ndimage import gaussian_filter  # 0.5 s to import: only for the rough field

        noise = gaussian_filter(self.rng().standard_normal((ny, nx)), self.feature_size / HFIELD_STEP,
                                mode="reflect")
        noise -= noise.min()
        h = self.amplitude * noise / noise.max() if noise.max() > 0 else noise
        # taper the first and last 0.3 m (and the sides) to the flat ground, so the field has no cliff edge
        ramp = lambda n, k: np.clip(np.minimum(np.arange(n), np.arange(n)[::-1]) / k, 0.0, 1.0)  # noqa: E731
        taper = int(round(0.3 / HFIELD_STEP))
        return h * ramp(nx, taper)[None, :] * ramp(ny, max(1, taper // 2))[:, None]

    def add_obstacles(self, spec: mujoco.MjSpec, contact: dict) -> None:
        if self.amplitude <= 0:
            return
        h = self.heights
        top = max(float(h.max()), 1e-6)
        ny, nx = h.shape
        spec.add_hfield(name="rough", size=[0.5 * self.field_length, 0.5 * self.field_width, top, 0.05],
                        nrow=ny, ncol=nx, userdata=(h / top).ravel().tolist())
        spec.worldbody.add_geom(name="rough", type=G.mjGEOM_HFIELD, hfieldname="rough",
                                pos=[self.terrain_start + 0.5 * self.field_length, 0, 0],
                                rgba=list(OBSTACLE_RGBA), **self.surface(**contact))

    def height_at(self, x, y=None) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        y = np.zeros_like(x) if y is None else np.asarray(y, dtype=float)
        h = self.heights
        ny, nx = h.shape
        fx = np.clip((x - self.terrain_start) / HFIELD_STEP, 0, nx - 1)
        fy = np.clip((y + 0.5 * self.field_width) / HFIELD_STEP, 0, ny - 1)
        i0, j0 = np.floor(fy).astype(int), np.floor(fx).astype(int)
        i1, j1 = np.minimum(i0 + 1, ny - 1), np.minimum(j0 + 1, nx - 1)
        a, b = fy - i0, fx - j0
        v = ((1 - a) * (1 - b) * h[i0, j0] + (1 - a) * b * h[i0, j1] + a * (1 - b) * h[i1, j0] + a * b * h[i1, j1])
        return np.where(self.in_field(x, y), v, 0.0)
