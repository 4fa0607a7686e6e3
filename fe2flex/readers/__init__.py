"""Readers of FE modal output, registered by file suffix (STYLE.md section 6).

A reader is a function ``reader(path, **options) -> FEModes``; each reader module
ends with ``register(suffixes, reader, description)``. ``read(path, **options)``
picks the reader by the file's suffix. Options a reader does not take are an error
of that reader, not silently dropped.
"""
from __future__ import annotations

import importlib
from pathlib import Path
from typing import Callable

from ..errors import ReadError

#: suffix (lower case, with the dot) -> (reader, description)
READERS: dict[str, tuple[Callable, str]] = {}

#: reader modules in this package; imported on first use so each can register itself
_MODULES = ("calculix", "meshio_adapter")
_loaded = False


def register(suffixes, reader: Callable, description: str = "") -> None:
    """Make ``reader`` the one for files ending in each of ``suffixes`` (".frd", ...)."""
    for s in suffixes:
        READERS[s.lower()] = (reader, description)


def _load() -> None:
    global _loaded
    if _loaded:
        return
    _loaded = True
    for name in _MODULES:
        try:
            importlib.import_module(f"{__name__}.{name}")
        except ModuleNotFoundError as e:  # a reader module not written yet
            if e.name != f"{__name__}.{name}":
                raise


def reader_for(path) -> Callable:
    """The registered reader for ``path``'s suffix; ReadError naming the known ones if none."""
    _load()
    p = Path(path)
    for suffix in sorted(READERS, key=len, reverse=True):  # ".vtu" vs ".msh", "tar.gz"-style
        if p.name.lower().endswith(suffix):
            return READERS[suffix][0]
    known = ", ".join(sorted(READERS)) or "none"
    raise ReadError(f"{path}: no reader for files like this (known: {known})")


def read(path, **options):
    """Read FE modal output with the reader registered for its suffix -> FEModes."""
    return reader_for(path)(path, **options)
