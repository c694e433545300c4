"""Heavy third-party modules loaded on first use.

``mujoco = lazy_import("mujoco")`` at the top of a module names the
dependency where a reader expects it, but MuJoCo (0.2-0.3 s), matplotlib
(0.5 s) and the like load only when an attribute is first read, so
``import hexcpg``, ``hexcpg --help`` and every command's error messages do
not pay for what they do not use.  hexcpg's own modules are never loaded
this way (their imports stay at the top, where the layer checks see them).
"""
from __future__ import annotations

import importlib
from typing import Any, Callable

#: What to do once a module is first used through hexcpg (e.g. install
#: MuJoCo's warning handler), by module name; each runs once.
_ON_LOAD: dict[str, list[Callable[[Any], None]]] = {}
_LOADED: set[str] = set()


class LazyModule:
    """Stands for ``module.attr...``; the first attribute read imports it."""

    __slots__ = ("_name", "_path", "_target")

    def __init__(self, name: str, path: tuple[str, ...] = ()):
        self._name = name
        self._path = path
        self._target = None

    def _resolve(self) -> Any:
        if self._target is None:
            obj = importlib.import_module(self._name)
            _LOADED.add(self._name)
            for hook in _ON_LOAD.pop(self._name, ()):
                hook(obj)
            for part in self._path:
                obj = getattr(obj, part)
            self._target = obj
        return self._target

    def __getattr__(self, attr: str) -> Any:
        return getattr(self._resolve(), attr)

    def __call__(self, *args, **kwargs):
        return self._resolve()(*args, **kwargs)

    def __repr__(self) -> str:
        state = "loaded" if self._target is not None else "not loaded yet"
        return f"<lazy {'.'.join((self._name, *self._path))} ({state})>"


def lazy_import(name: str, *path: str) -> Any:
    """The module ``name`` (or ``name``'s attribute ``path``), imported on
    first use."""
    return LazyModule(name, path)


def when_loaded(name: str, hook: Callable[[Any], None]) -> None:
    """Run ``hook(module)`` when hexcpg first uses ``name`` through a
    lazy_import (before that use); at once if that has happened."""
    if name in _LOADED:
        hook(importlib.import_module(name))
    else:
        _ON_LOAD.setdefault(name, []).append(hook)
