"""The compiled kernels' cache is one directory per state of the compiled sources
(fe2flex/dynamics/fast/cache.py): numba checks only a caller's own file, so a
kernel compiled against an older callee must never be found for newer sources."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

from fe2flex.dynamics.fast import cache

PACKAGE = Path(cache.__file__).resolve().parents[2]
ROOT = PACKAGE.parent


def copy_package(dst: Path) -> Path:
    shutil.copytree(PACKAGE, dst / "fe2flex", ignore=shutil.ignore_patterns("__pycache__"))
    return dst / "fe2flex"


def test_an_edit_to_a_callee_module_is_another_cache_and_an_edit_elsewhere_is_not(tmp_path):
    pkg = copy_package(tmp_path)
    before = cache.source_digest(pkg, "0.68.1")
    terms = pkg / "dynamics" / "fast" / "terms.py"       # a callee: the loop's own file is unchanged
    terms.write_bytes(terms.read_bytes() + b"\n")
    after = cache.source_digest(pkg, "0.68.1")
    assert after != before
    cli = pkg / "cli" / "main.py"                         # no kernel there
    cli.write_bytes(cli.read_bytes() + b"\n")
    assert cache.source_digest(pkg, "0.68.1") == after
    assert cache.source_digest(pkg, "0.69.0") != after    # another numba: another cache


def test_numba_cache_dir_is_the_root_of_the_sources_directory(tmp_path):
    code = "from fe2flex.simulation.compiled import cache_location; print(cache_location())"
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path), PYTHONPATH=str(ROOT))
    out = subprocess.run([sys.executable, "-c", code], env=env, cwd=ROOT, capture_output=True, text=True, check=True)
    where = Path(out.stdout.strip())
    digest = cache.source_digest(PACKAGE, __import__("numba").__version__)
    assert where.parent == tmp_path / f"{cache.PREFIX}{digest}"


def test_a_new_sources_directory_prunes_those_unused_for_a_month_and_keeps_the_rest(tmp_path, monkeypatch):
    old, recent = tmp_path / f"{cache.PREFIX}old", tmp_path / f"{cache.PREFIX}recent"
    other = tmp_path / "not-ours"
    for d in (old, recent, other):
        d.mkdir()
    month = time.time() - (cache.KEEP_DAYS + 1) * 86400
    os.utime(old, (month, month))
    os.utime(other, (month, month))
    import numba
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(numba.config, "CACHE_DIR", numba.config.CACHE_DIR)   # restored after the test
    made = Path(cache.configure())
    assert made.is_dir() and made.parent == tmp_path
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([made.name, recent.name, other.name])
