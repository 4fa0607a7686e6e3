"""Fixtures shared by several test files."""
import hashlib
import os
import signal
from pathlib import Path

import pytest

# numba's cache checks only the caller's own source file: a kernel whose callee
# (in another module) changed is loaded as compiled against the old callee. In a
# checkout where kernels are being edited, the suite would test stale machine code
# (seen: a change to dynamics/fast measured as no change, the loop loaded from
# __pycache__). So the suite keeps its kernels in a cache of their own per state
# of the compiled sources: any edit to a module with kernels compiles afresh. Set
# before anything imports numba, which reads NUMBA_CACHE_DIR once. A cache the
# caller chose (NUMBA_CACHE_DIR already set) is left alone.
if "NUMBA_CACHE_DIR" not in os.environ:
    _package = Path(__file__).resolve().parents[1] / "fe2flex"
    _digest = hashlib.sha256()
    for _src in sorted(_package.rglob("*.py")):
        _text = _src.read_bytes()
        if any(mark in _text for mark in (b"numba", b"@kernel", b"@allocating", b"njit")):
            _digest.update(_src.relative_to(_package).as_posix().encode() + b"\0" + _text)
    _caches = Path.home() / ".cache" / "fe2flex-tests"
    os.environ["NUMBA_CACHE_DIR"] = str(_caches / _digest.hexdigest()[:16])
    import shutil
    import time
    for _old in _caches.glob("*"):      # the caches of sources no run has used for a week
        if _old.name != _digest.hexdigest()[:16] and time.time() - _old.stat().st_mtime > 7 * 86400:
            shutil.rmtree(_old, ignore_errors=True)

from cli_helpers import run  # noqa: E402  (after NUMBA_CACHE_DIR: it imports fe2flex)

# A shell without job control starts a background command (`.ci/run &`, nohup) with
# SIGINT ignored, Python then installs no handler, and the children inherit the
# ignoring: the interrupt tests would send SIGINT into nothing and fail (seen in a
# fresh-clone run). Ctrl-C is what they test, so the suite starts from Python's own
# handler, which its subprocesses see as the default (an exec resets a handled signal).
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture(scope="session")
def demo_run(tmp_path_factory):
    """`fe2flex demo --out-dir DIR --json` run once (15-20 s under load: the closed-loop slew,
    four truncated runs and the rigid one): (click Result, DIR)."""
    out = tmp_path_factory.mktemp("demo")
    return run("demo", "--out-dir", out, "--json"), out
