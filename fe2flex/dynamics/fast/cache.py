"""Where numba keeps fe2flex's compiled kernels: one directory per state of the
compiled sources, so that a kernel is never loaded as compiled against other
sources than the ones installed.

numba's cache checks only the caller's own source file (its modification time
and size): a kernel whose callee, in another module, changed is loaded as
compiled against the old callee. That happened here (a change to the
right-hand side's modules measured as no change: the loop came from
``__pycache__``), and it would happen to a user of a checkout after a pull that
changes only a callee. So the kernels live under
``<root>/fe2flex-numba-<digest>``: the digest (sha256) of numba's version and of
every module of the packages that hold kernels (dynamics, simulation, control),
and a different digest is a fresh directory. ``<root>`` is NUMBA_CACHE_DIR when
set, else the user's cache directory ($XDG_CACHE_HOME or ~/.cache): not
site-packages, so that uninstalling leaves no compiled files in it. Directories of
other digests not used for 30 days are removed when a new one is made.

``configure()`` sets numba.config.CACHE_DIR; it must run before the first
cached function is decorated (jit.py calls it on import, and every kernel module
imports jit.py first). Reading and hashing the ~60 sources takes a few ms.
"""
from __future__ import annotations

import hashlib
import os
import shutil
import time
from pathlib import Path

#: the packages whose modules hold kernels that call one another
KERNEL_PACKAGES = ("dynamics", "simulation", "control")
#: days a directory of another digest is kept unused
KEEP_DAYS = 30
PREFIX = "fe2flex-numba-"


def source_digest(package: Path, numba_version: str) -> str:
    """16 hex digits of sha256 over numba_version and each .py file (path and
    bytes) under ``package``'s KERNEL_PACKAGES, in a fixed order."""
    h = hashlib.sha256(numba_version.encode() + b"\0")
    for sub in KERNEL_PACKAGES:
        for src in sorted((package / sub).rglob("*.py")):
            h.update(src.relative_to(package).as_posix().encode() + b"\0" + src.read_bytes() + b"\0")
    return h.hexdigest()[:16]


def cache_root() -> Path:
    """NUMBA_CACHE_DIR when set, else $XDG_CACHE_HOME or ~/.cache."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return Path(os.environ["NUMBA_CACHE_DIR"])
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")


def _prune(root: Path, keep: str) -> None:
    for old in root.glob(PREFIX + "*"):
        try:
            if old.name != keep and time.time() - old.stat().st_mtime > KEEP_DAYS * 86400:
                shutil.rmtree(old, ignore_errors=True)
        except OSError:
            pass


def configure() -> str | None:
    """Point numba's cache at this source state's directory (module docstring);
    returns it, or None when it cannot be made (numba's own choice then stands)."""
    import numba
    package = Path(__file__).resolve().parents[2]
    try:
        name = PREFIX + source_digest(package, numba.__version__)
        root = cache_root()             # Path.home() raises RuntimeError without a home directory
    except (OSError, RuntimeError):
        return None
    path = root / name
    try:
        fresh = not path.is_dir()
        path.mkdir(parents=True, exist_ok=True)
        os.utime(path)                     # used now: not pruned by another state's first run
    except OSError:
        return None
    if fresh:
        _prune(root, name)
    numba.config.CACHE_DIR = str(path)
    return str(path)
