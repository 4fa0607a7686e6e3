"""Write a file under a temporary name and rename it into place, so a crash or an
error never leaves a half-written file under the final name."""
from __future__ import annotations

import contextlib
import os
from pathlib import Path

from .errors import Fe2flexError


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path``; on success rename it to ``path``,
    on any exception remove it and re-raise (the old ``path``, if any, is kept)."""
    final = Path(path)
    if not final.parent.is_dir():
        raise Fe2flexError(f"{final}: cannot write, the directory {final.parent} does not exist")
    if final.is_dir():
        raise Fe2flexError(f"{final}: is a directory")
    tmp = final.with_name(f".{final.name}.tmp-{os.getpid()}")
    try:
        yield tmp
        os.replace(tmp, final)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise
