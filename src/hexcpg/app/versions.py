"""The software a run was made with (recorded in every run folder)."""
from __future__ import annotations

import platform
from functools import lru_cache

from ..core.lazy import lazy_import

mujoco = lazy_import("mujoco")
np = lazy_import("numpy")
#: importlib.metadata loads the email package (0.05 s): only when a version is read.
metadata = lazy_import("importlib.metadata")


@lru_cache(maxsize=1)
def hexcpg_version() -> str:
    try:
        return metadata.version("hexcpg")
    except metadata.PackageNotFoundError:  # a source tree that was never installed
        return "unknown"


def software_versions() -> dict[str, str]:
    return {"hexcpg": hexcpg_version(), "mujoco": mujoco.__version__, "numpy": np.__version__,
            "python": platform.python_version()}
