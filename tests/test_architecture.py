"""The layers import only downward, with no cycles and no imports hidden in
functions; the layer order is read from docs/architecture.md."""
from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "src" / "hexcpg"


def layer_order() -> list[str]:
    text = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    m = re.search(r"^\s*layers:\s*(.+)$", text, re.M)
    assert m, "docs/architecture.md must state the layers on a 'layers:' line"
    return m.group(1).split()


def module_name(path: Path, pkg: Path = PKG) -> str:
    rel = path.relative_to(pkg.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def imports_of(path: Path, pkg: Path = PKG) -> list[tuple[str, int, bool]]:
    """(imported hexcpg module, line, inside a function) for one file."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    me = module_name(path, pkg)
    package = me if path.name == "__init__.py" else me.rsplit(".", 1)[0]
    out = []

    def visit(node, in_function: bool):
        for child in ast.iter_child_nodes(node):
            inner = in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
            if isinstance(child, ast.Import):
                for a in child.names:
                    if a.name.split(".")[0] == "hexcpg":
                        out.append((a.name, child.lineno, in_function))
            elif isinstance(child, ast.ImportFrom):
                if child.level:
                    base = package.split(".")
                    base = base[:len(base) - (child.level - 1)]
                    target = ".".join(base + ([child.module] if child.module else []))
                else:
                    target = child.module or ""
                if target.split(".")[0] == "hexcpg":
                    if child.module is None:  # from . import a, b: each is a module
                        out.extend((f"{target}.{a.name}", child.lineno, in_function) for a in child.names)
                    else:
                        out.append((target, child.lineno, in_function))
            visit(child, inner)

    visit(tree, False)
    return out


def layer_of(module: str, layers: list[str]) -> int | None:
    parts = module.split(".")
    if len(parts) < 2:
        return None  # the top-level package re-exports everything
    return layers.index(parts[1]) if parts[1] in layers else -1


def graph() -> dict[str, list[tuple[str, int, bool]]]:
    return {module_name(p): imports_of(p) for p in sorted(PKG.rglob("*.py"))}


def test_every_package_is_a_layer():
    layers = layer_order()
    packages = sorted(p.name for p in PKG.iterdir() if p.is_dir() and (p / "__init__.py").exists())
    assert sorted(layers) == packages


def test_imports_only_go_down_and_none_hide_in_functions():
    layers = layer_order()
    upward, hidden = [], []
    for mod, imps in graph().items():
        mine = layer_of(mod, layers)
        for target, line, in_fn in imps:
            if in_fn:
                hidden.append(f"{mod}:{line} imports {target} inside a function")
            theirs = layer_of(target, layers)
            if mine is not None and theirs is not None and theirs > mine:
                upward.append(f"{mod}:{line} ({layers[mine]}) imports {target} ({layers[theirs]})")
    assert not upward, "\n".join(upward)
    assert not hidden, "\n".join(hidden)


def test_no_import_cycles():
    g = graph()
    edges = {m: sorted({t for t, _l, _f in imps if t in g and t != m}) for m, imps in g.items()}
    index, low, stack, on, cycles = {}, {}, [], set(), []
    counter = [0]

    def strong(v):  # Tarjan's strongly connected components
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges[v]:
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                cycles.append(sorted(comp))

    for v in edges:
        if v not in index:
            strong(v)
    # a package's __init__ that re-exports its own modules is not a cycle by itself
    real = [c for c in cycles if not all(m.startswith(c[0].rsplit(".", 1)[0]) and
                                         any(x == m.rsplit(".", 1)[0] for x in c) for m in c)]
    assert not real, f"import cycles: {real}"


def test_the_checker_sees_violations(tmp_path):
    pkg = tmp_path / "hexcpg"
    (pkg / "core").mkdir(parents=True)
    (pkg / "core" / "__init__.py").write_text("")
    bad = pkg / "core" / "x.py"
    bad.write_text("from ..app import walk\n\ndef f():\n    from ..sim import config\n")
    found = imports_of(bad, pkg)
    assert ("hexcpg.app", 1, False) in found and ("hexcpg.sim", 4, True) in found
    layers = layer_order()
    assert layer_of("hexcpg.app", layers) > layer_of("hexcpg.core.x", layers)


def test_deferred_loading_is_declared_in_one_place_each():
    """Two things load on first use, each declared in a table a reader (and
    this test) can see: the CLI's command modules (hexcpg.cli.commands,
    every one a module of the cli layer itself) and third-party modules
    (hexcpg.core.lazy.lazy_import, never one of hexcpg's own)."""
    from hexcpg.cli.commands import COMMANDS

    for name, (module, help_) in COMMANDS.items():
        assert (PKG / "cli" / f"{module}.py").exists(), (name, module)
        assert f'HELP["{name}"]' in (PKG / "cli" / f"{module}.py").read_text(), (name, module)
        assert help_ and not help_.endswith(".")
    calls = []
    for path in PKG.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "lazy_import":
                calls.append((path.name, node.args[0].value))
            if isinstance(node, ast.Call) and getattr(node.func, "attr", None) == "import_module" and \
                    path.name not in ("lazy.py", "__init__.py", "_launch.py"):
                raise AssertionError(f"{path}: importlib.import_module outside the declared places")
    assert calls and not [c for c in calls if c[1].split(".")[0] == "hexcpg"], calls


def test_the_commands_and_help_load_neither_mujoco_nor_matplotlib():
    code = ("import sys; sys.argv = ['hexcpg', '--help']; import hexcpg.cli as c; p = c.build_parser(None, "
            "everything=False); heavy = [m for m in ('mujoco', 'matplotlib', 'scipy') if m in sys.modules]; "
            "print(heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.stdout.strip() == "[]", out.stdout + out.stderr
