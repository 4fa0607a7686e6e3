"""Write a file under a temporary name and rename it into place, so a crash or an
error never leaves a half-written file under the final name."""
from __future__ import annotations

import contextlib
import errno
import os
from pathlib import Path

from .errors import Fe2flexError


def _reason(e: OSError, tmp: Path, final: Path) -> str:
    """The OS's reason without the temporary name (h5py puts its whole HDF5
    message in strerror; errno is the part a user can act on; without one, the
    library's own words, which name no file a user knows but the final one)."""
    if e.errno:
        return os.strerror(e.errno)
    return (e.strerror or str(e)).replace(str(tmp), str(final)) or type(e).__name__


def _checked(final: Path) -> Path:
    """The temporary name of ``final``, once its directory is known to exist."""
    if not final.parent.is_dir():
        raise Fe2flexError(f"{final}: cannot write, the directory {final.parent} does not exist")
    if final.is_dir():
        raise Fe2flexError(f"{final}: is a directory")
    return final.with_name(f".{final.name}.tmp-{os.getpid()}")


def _sync(path: Path) -> None:
    """fsync ``path`` (a file, or a directory to make a rename in it durable):
    without it, a rename can reach the disk before the data it names, and after a
    power cut the final name holds an empty or partial file (the very thing the
    temporary name is for). A file system that cannot sync a directory says so
    with EINVAL or EBADF: nothing more can be done there, and the write stands."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    except OSError as e:
        if not path.is_dir() or e.errno not in (errno.EINVAL, errno.EBADF):
            raise
    finally:
        os.close(fd)


def check_writable(path) -> None:
    """Fe2flexError now (naming ``path`` and the reason) if atomic_path could not
    write ``path`` later: a command checks its outputs before a long run, not after."""
    final = Path(path)
    tmp = _checked(final)
    try:
        tmp.touch()
    except OSError as e:
        raise Fe2flexError(f"{final}: cannot write: {_reason(e, tmp, final)}") from e
    with contextlib.suppress(OSError):
        tmp.unlink()


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path``; on success rename it to ``path``,
    on any exception remove it and re-raise (the old ``path``, if any, is kept).

    The temporary file is created empty before the writer runs, so a directory
    the OS will not write to is reported here, naming ``path`` and the reason,
    whichever writer (h5py, rerun, plain text) comes next; an OSError while
    writing or renaming is reported the same way (never by the temporary name)."""
    final = Path(path)
    tmp = _checked(final)
    try:
        try:
            tmp.touch()
            yield tmp
            _sync(tmp)
            os.replace(tmp, final)
            _sync(final.parent)
        except OSError as e:
            raise Fe2flexError(f"{final}: cannot write: {_reason(e, tmp, final)}") from e
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
