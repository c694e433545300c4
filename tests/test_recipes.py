"""docs/architecture.md's recipes, followed as written: each is applied to a
copy of the package (only the files the recipe names are edited or added)
and the command line then offers what the recipe promises.  The metric,
circuit and controller-in-Python recipes have their own tests
(test_metric_registry.py, test_circuit.py's files, test_controller_registry.py)."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import hexcpg

PKG = Path(hexcpg.__file__).resolve().parent


@pytest.fixture
def package_copy(tmp_path):
    """A copy of the installed package, and a function that runs `hexcpg` on it."""
    root = tmp_path / "src"
    shutil.copytree(PKG, root / "hexcpg", ignore=shutil.ignore_patterns("__pycache__"))
    env = {**os.environ, "PYTHONPATH": str(root), "PYTHONDONTWRITEBYTECODE": "1"}

    def run(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, "-m", "hexcpg", *map(str, args)], capture_output=True, text=True,
                              env=env, timeout=300)

    def edit(rel: str, old: str, new: str) -> None:
        path = root / "hexcpg" / rel
        text = path.read_text(encoding="utf-8")
        assert text.count(old) == 1, f"{rel}: the recipe's anchor {old!r} is not there once"
        path.write_text(text.replace(old, new), encoding="utf-8")

    def add(rel: str, text: str) -> None:
        (root / "hexcpg" / rel).write_text(textwrap.dedent(text), encoding="utf-8")

    run.edit, run.add, run.root = edit, add, root / "hexcpg"
    return run


def _check_uses_the_copy(run) -> None:
    out = subprocess.run([sys.executable, "-c", "import hexcpg; print(hexcpg.__file__)"], capture_output=True,
                         text=True, env={**os.environ, "PYTHONPATH": str(run.root.parent)})
    assert str(run.root) in out.stdout, out.stdout + out.stderr


def test_add_an_option_two_files(package_copy, tmp_path):
    run = package_copy
    _check_uses_the_copy(run)
    run.edit("robot/config.py", '    hip_kp: float = option(',
             '    hip_damping: float = option(0.01, unit="N m s/rad", help="hip joint damping", low=0.0, high=10.0)\n'
             '    hip_kp: float = option(')
    run.edit("robot/builder.py", "armature=0.001, damping=0.01)", "armature=0.001, damping=r.hip_damping)")
    assert "--hip-damping" in run("walk", "--help").stdout
    base, damped = tmp_path / "base", tmp_path / "damped"
    assert run("walk", "--duration", "2", "--no-video", "--no-viewer", "--out", base).returncode == 0
    done = run("walk", "--duration", "2", "--no-video", "--no-viewer", "--hip-damping", "2", "--out", damped)
    assert done.returncode == 0, done.stderr
    assert "hip_damping = 2" in (damped / "config.toml").read_text()
    assert (damped / "trajectory.csv").read_text() != (base / "trajectory.csv").read_text()  # it acts
    bad = run("walk", "--hip-damping", "20", "--duration", "1", "--no-video")
    assert bad.returncode == 2 and "hip_damping" in bad.stderr and "10" in bad.stderr
    assert len(bad.stderr.strip().splitlines()) == 1, bad.stderr


def test_add_a_terrain_a_module_and_one_line(package_copy, tmp_path):
    run = package_copy
    run.add("robot/arenas/bumps.py", '''
        """Low bumps across the path (a recipe's terrain)."""
        from __future__ import annotations

        from dataclasses import dataclass

        import numpy as np

        from ...core.options import option
        from .base import HALF_WIDTH, Arena


        @dataclass(frozen=True, kw_only=True)
        class Bumps(Arena):
            name = "bumps"
            description = "low bumps across the path"
            bump_height: float = option(0.01, unit="m", help="height of each bump", low=0.0, high=0.1)

            def add_obstacles(self, spec, contact):
                for i in range(4):
                    x = self.terrain_start + 0.3 * i
                    self.add_box(spec, contact, f"bump{i}", [x, 0, 0.5 * self.bump_height],
                                 [0.04, HALF_WIDTH, 0.5 * self.bump_height])

            def height_at(self, x, y=None):
                x = np.asarray(x, dtype=float)
                on = np.zeros_like(x, dtype=bool)
                for i in range(4):
                    on |= np.abs(x - (self.terrain_start + 0.3 * i)) <= 0.04
                return np.where(on, self.bump_height, 0.0)
        ''')
    run.edit("robot/arenas/__init__.py", "(Flat, Ramp, Steps, Gaps, Blocks, Mixed, Rough)",
             "(Flat, Ramp, Steps, Gaps, Blocks, Mixed, Rough, Bumps)")
    run.edit("robot/arenas/__init__.py", "from .flat import", "from .bumps import Bumps\nfrom .flat import")
    out = tmp_path / "bumps"
    done = run("walk", "--terrain", "bumps", "--bump-height", "0.008", "--duration", "3", "--no-video", "--out", out)
    assert done.returncode == 0, done.stderr
    assert "bump_height = 0.008" in (out / "config.toml").read_text() and "bumps" in done.stdout
    refused = run("walk", "--terrain", "bumps", "--step-height", "0.02", "--duration", "1", "--no-video")
    assert refused.returncode == 2 and "step_height" in refused.stderr, refused.stderr  # another terrain's option


def test_add_a_controller_three_files_no_c(package_copy, tmp_path):
    run = package_copy
    run.add("control/half.py", '''
        """A recipe's controller: the cpg's circuit and mapping, and a Python stage that scales the hips."""
        from __future__ import annotations

        from ..core import native
        from .cpg import CpgController


        class HalfController(CpgController):
            name = "half"
            reads_sensors = True  # the closed loop, where its stage runs

            @classmethod
            def build(cls, request):
                me = cls(request.circuit, request.mapping, request.limits)
                me.gain = request.options.of(cls.name).hip_gain
                return me

            def closed_loop(self, y0, pointers):
                loop = super().closed_loop(y0, pointers)
                n, gain = self.targets.n_legs, self.gain

                def scale(_self, ctx):
                    for i in range(n):
                        ctx.contents.ctrl[i] *= gain
                    return native.OK

                loop.add(native.STAGE_FN(scale), None)
                return loop
        ''')
    run.edit("control/feedback.py", "#: Each controller's options class:",
             '@dataclass(frozen=True, kw_only=True)\nclass HalfOptions:\n'
             '    hip_gain: float = option(0.5, unit="-", help="half: scale of every hip target", low=0.0, high=1.0,\n'
             '                             affects="controller")\n\n\n'
             "#: Each controller's options class:")
    run.edit("control/feedback.py", '"rules": RulesOptions}', '"rules": RulesOptions, "half": HalfOptions}')
    run.edit("control/__init__.py", "from .rules import RulesController",
             "from .rules import RulesController\nfrom .half import HalfController")
    run.edit("control/__init__.py", "(CpgController, HybridController, RulesController)",
             "(CpgController, HybridController, RulesController, HalfController)")
    out = tmp_path / "half"
    done = run("walk", "--controller", "half", "--hip-gain", "0.4", "--duration", "2", "--no-video", "--out", out)
    assert done.returncode == 0, done.stderr
    assert 'controller = "half"' in (out / "config.toml").read_text() and "hip_gain = 0.4" in \
        (out / "config.toml").read_text()
    refused = run("walk", "--controller", "hybrid", "--hip-gain", "0.4", "--duration", "1", "--no-video")
    assert refused.returncode == 2 and "hip_gain is a gain of controller 'half'" in refused.stderr, refused.stderr


def test_add_a_body_one_entry(package_copy, tmp_path):
    run = package_copy
    run.edit("core/body.py", '    "octopod": legged_body(4,',
             '    "decapod": legged_body(5, "decapod (five leg pairs)"),\n    "octopod": legged_body(4,')
    out = tmp_path / "decapod"
    done = run("walk", "--body", "decapod", "--gait", "tripod", "--duration", "4", "--no-video", "--out", out)
    assert done.returncode == 0, done.stderr
    header = next(line for line in (out / "trajectory.csv").read_text().splitlines() if line.startswith("t,"))
    assert [c for c in header.split(",") if c.startswith("contact_")] == \
        [f"contact_{s}{i}" for s in "LR" for i in range(1, 6)]
    assert "gait class" in done.stdout


def test_add_a_built_in_circuit_a_builder_and_a_branch(package_copy, tmp_path):
    # the built-in circuit recipe; a circuit written as a TOML file needs no file of hexcpg at all
    # (docs/tutorial/files/lag120.toml, tested in test_docs_site.py)
    run = package_copy
    run.edit("circuit/builders.py", "def _as_dict(opts: CircuitOptions) -> dict:",
             'def slow_circuit(*, body: Body = BODY, **options) -> Circuit:\n'
             '    """A recipe\'s circuit: the reference circuit at half the frequency it is given."""\n'
             '    if options.get("freq"):\n'
             '        options = {**options, "freq": options["freq"] / 2}\n'
             '    c = reference_circuit(body=body, **options)\n'
             '    return Circuit(c.spec, {**c.options, "circuit": "slow"}, base_spec=c.base_spec)\n\n\n'
             "def _as_dict(opts: CircuitOptions) -> dict:")
    run.edit("circuit/__init__.py", '    if circuit == "quadrature":',
             '    if circuit == "slow":\n        return slow_circuit(body=body, **options)\n    if circuit == "quadrature":')
    run.edit("circuit/__init__.py", "from .builders import quadrature_circuit, reference_circuit, target_phases",
             "from .builders import quadrature_circuit, reference_circuit, slow_circuit, target_phases")
    run.edit("circuit/__init__.py", 'BUILT_IN = ("reference", "quadrature")', 'BUILT_IN = ("reference", "quadrature", "slow")')
    import json
    freqs = {}
    for circuit in ("reference", "slow"):
        out = tmp_path / circuit
        done = run("walk", "--circuit", circuit, "--gait", "tripod", "--duration", "6", "--no-video", "--out", out)
        assert done.returncode == 0, done.stderr
        freqs[circuit] = json.loads((out / "summary.json").read_text())["circuit_resolved"]["freq"]
    assert freqs["slow"] == pytest.approx(freqs["reference"] / 2)
    assert 'circuit = "slow"' in (tmp_path / "slow" / "config.toml").read_text()
