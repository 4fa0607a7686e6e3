"""Text that is not ASCII (a unit with µ or °, a point named by a French or German
user) is stored as fixed-length UTF-8 (fe2flex/h5/strings.py, schemas/model.md
"What changed" 1.1) and reads back character for character with bare h5py and with
the HDF5 C library's own h5dump."""
from __future__ import annotations

import shutil
import subprocess

import h5py
import numpy as np
import pytest

from fe2flex.h5.strings import create_text_dataset

from cli_helpers import run
from model_factory import point_cloud_model

H5DUMP = shutil.which("h5dump")
TEXT = ["µrad", "°C", "kg m^2", "", "tête ✓"]


def test_non_ascii_text_dataset_is_fixed_length_utf8_read_back_by_bare_h5py(tmp_path):
    with h5py.File(tmp_path / "t.h5", "w") as f:
        create_text_dataset(f, "names", TEXT)
        create_text_dataset(f, "none", [])
    with h5py.File(tmp_path / "t.h5", "r") as f:
        info = h5py.check_string_dtype(f["names"].dtype)
        assert (info.encoding, info.length) == ("utf-8", max(len(t.encode()) for t in TEXT))
        assert [v.decode("utf-8") for v in f["names"][()]] == TEXT
        assert f["none"].shape == (0,)


@pytest.mark.skipif(H5DUMP is None, reason="h5dump is not installed: apt-get install hdf5-tools "
                                           "(CI installs it)")
def test_h5dump_reads_the_utf8_bytes_fe2flex_wrote(tmp_path):
    with h5py.File(tmp_path / "t.h5", "w") as f:
        create_text_dataset(f, "names", TEXT)
    out = tmp_path / "names.bin"
    done = subprocess.run([H5DUMP, "-d", "/names", "-b", "-o", str(out), str(tmp_path / "t.h5")],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    header = subprocess.run([H5DUMP, "-H", "-d", "/names", str(tmp_path / "t.h5")],
                            capture_output=True, text=True, timeout=60).stdout
    assert "H5T_CSET_UTF8" in header and "H5T_STR_NULLPAD" in header, header
    n = max(len(t.encode()) for t in TEXT)
    assert out.read_bytes() == b"".join(t.encode().ljust(n, b"\0") for t in TEXT)


def test_linearize_writes_a_point_named_in_utf8(tmp_path):
    # --point NAME=... names three outputs: a non-ASCII name used to end in
    # "cannot write: OSError" (HDF5 has no ASCII -> UTF-8 conversion path)
    model = point_cloud_model(np.random.default_rng(5), N=2, K=0)
    model.save(tmp_path / "m.h5")
    x, y, z = model.surface.points[0]
    r = run("linearize", tmp_path / "m.h5", "--point", f"tête={x},{y},{z}", "-o", tmp_path / "lin.h5", "-q")
    assert r.exit_code == 0, r.stderr
    with h5py.File(tmp_path / "lin.h5", "r") as f:
        names = [v.decode("utf-8") for v in f["/outputs/name"][()]]
    assert names[-3:] == ["tête_x", "tête_y", "tête_z"], names
    # said, since GNU Octave 7's load() cannot convert UTF-8 strings (tried: it stops at /outputs)
    assert "warning: --point tête: not ASCII" in r.stderr and "GNU Octave's load() stops" in r.stderr
    r = run("linearize", tmp_path / "m.h5", "--point", f"tip={x},{y},{z}", "-o", tmp_path / "lin2.h5", "-q")
    assert r.exit_code == 0 and "warning" not in r.stderr, r.stderr
