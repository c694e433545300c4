"""Builds the C core (csrc/) into the package as a shared library.

The library has no Python C-API code: hexcpg loads it with ctypes, so the
same sources also build as a plain C library (csrc/Makefile).
"""
import re
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

#: The ABI version is written once, in the binding (src/hexcpg/core/native.py).
ABI_VERSION = re.search(r"^ABI_VERSION = (\d+)$", Path(__file__).with_name("src").joinpath(
    "hexcpg", "core", "native.py").read_text(encoding="utf-8"), re.M).group(1)


class BuildPlainLibrary(build_ext):
    """An extension without a PyInit_ symbol: export every public symbol."""

    def get_export_symbols(self, ext):  # noqa: D401 - setuptools hook
        return []


setup(
    ext_modules=[
        Extension(
            "hexcpg.libhexcpg",
            sources=["csrc/hx_solver.c", "csrc/hx_methods.c", "csrc/hx_network.c", "csrc/hx_control.c", "csrc/hx_feedback.c",
                     "csrc/hx_cosim.c", "csrc/hx_ik.c", "csrc/hx_step.c",
                     "csrc/hx_abi.c"],
            include_dirs=["csrc"],
            define_macros=[("HX_ABI_VERSION", ABI_VERSION)],
            extra_compile_args=["-std=c99", "-O3", "-pthread"],
            extra_link_args=["-pthread"],
            libraries=["m"],
        )
    ],
    cmdclass={"build_ext": BuildPlainLibrary},
)
