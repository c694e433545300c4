"""The C boundary is checked by name: the library exports every public
struct's size and every field's offset and size (hx_abi_fields), and the
binding refuses a library whose layout or ABI version differs from its
mirrors. Each case compiles a real copy of the C core."""
from __future__ import annotations

import ctypes as C
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from hexcpg.core import native

ROOT = Path(__file__).resolve().parents[1]
CC = shutil.which("cc") or shutil.which("gcc")
pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler")


def build(tmp_path: Path, name: str, edit=None, version: int = native.ABI_VERSION) -> C.CDLL:
    """A copy of csrc/ (edited by ``edit(folder)``) compiled into a shared library and loaded."""
    src = tmp_path / name
    shutil.copytree(ROOT / "csrc", src, ignore=shutil.ignore_patterns("tests", "build"))
    if edit:
        edit(src)
    lib = tmp_path / f"lib{name}.so"
    subprocess.run([CC, "-std=c99", "-O0", "-shared", "-fPIC", "-pthread", f"-DHX_ABI_VERSION={version}",
                    *map(str, sorted(src.glob("*.c"))), "-o", str(lib), "-lm"], check=True, capture_output=True)
    return C.CDLL(str(lib))


def test_an_intact_copy_passes_and_describes_every_mirrored_struct(tmp_path):
    lib = build(tmp_path, "intact")
    native.check_layout(lib)
    layout = native.library_layout(lib)
    assert set(layout) == set(native.MIRRORS)
    for name, mirror in native.MIRRORS.items():
        assert layout[name] == native.mirror_layout(mirror), name


def _swap_reflex_fields(src: Path) -> None:
    h = src / "hx_feedback.h"
    text = h.read_text()
    old = "double stumble_force, stumble_lift, stumble_retract, stumble_hold;"
    assert old in text
    h.write_text(text.replace(old, "double stumble_lift, stumble_force, stumble_retract, stumble_hold;"))


def _widen_a_count(src: Path) -> None:
    h = src / "hx_network.h"
    text = h.read_text()
    assert "    int n_shift;\n" in text
    h.write_text(text.replace("    int n_shift;\n", "    long n_shift;\n"))


@pytest.mark.parametrize("edit,field", [(_swap_reflex_fields, r"hx_reflex_par\.stumble_(lift|force)"),
                                        (_widen_a_count, r"hx_network\.n_shift")], ids=["swapped", "widened"])
def test_a_library_whose_structs_differ_is_refused_naming_the_field(tmp_path, edit, field):
    lib = build(tmp_path, "edited", edit)
    with pytest.raises(ImportError, match=f"disagrees on {field}: offset, size"):
        native.check_layout(lib)


def test_a_library_of_another_abi_version_is_refused(tmp_path):
    lib = build(tmp_path, "old", version=native.ABI_VERSION - 1)
    with pytest.raises(ImportError, match=f"has ABI {native.ABI_VERSION - 1}, this Python code expects"):
        native.check_layout(lib)


def test_the_abi_version_is_written_in_one_file():
    hits = []
    for path in [*ROOT.joinpath("csrc").rglob("*.[ch]"), ROOT / "csrc" / "Makefile", ROOT / "setup.py",
                 *ROOT.joinpath("src", "hexcpg").rglob("*.py")]:
        for line in path.read_text(encoding="utf-8").splitlines():
            if re.search(r"(ABI_VERSION\s*=\s*\d|define\s+HX_ABI_VERSION\s+\d)", line):
                hits.append(f"{path.relative_to(ROOT)}: {line.strip()}")
    assert hits == [f"src/hexcpg/core/native.py: ABI_VERSION = {native.ABI_VERSION}"], hits
