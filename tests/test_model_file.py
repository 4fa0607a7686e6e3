"""The model file: every dataset round-trips, bare h5py reads it by the documented
names, and the format rules (version, units, atomic writes) hold."""
import json
from pathlib import Path

import h5py
import numpy as np
import pytest

import fe2flex
from fe2flex.atomic import atomic_path
from fe2flex.errors import ModelFileError
from fe2flex.formats.schema import model_arrays, model_spec
from model_factory import point_cloud_model

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def model():
    return point_cloud_model(np.random.default_rng(1), N=3, K=3)


def test_every_dataset_round_trips_exactly(model, tmp_path):
    path = tmp_path / "m.h5"
    model.save(path)
    back = fe2flex.load(path)
    a, b = model_arrays(model), model_arrays(back)
    assert a.keys() == b.keys()
    assert len(a) == len(model_spec().datasets)  # wheels and surface present: every dataset
    for k in a:
        assert np.array_equal(a[k], b[k]), k
    assert back.source == model.source


def test_bare_h5py_reads_the_documented_names(model, tmp_path):
    path = tmp_path / "m.h5"
    model.save(path)
    N, K = model.n_modes, model.n_wheels
    table = {  # the table of names and shapes, written out independently of the schema
        "/structure/mass": (), "/structure/first_moment": (3,), "/structure/inertia": (3, 3),
        "/structure/origin": (3,), "/structure/axes": (3, 3), "/modes/frequency": (N,),
        "/modes/modal_mass": (N, N), "/modes/modal_stiffness": (N, N), "/modes/modal_damping": (N, N),
        "/modes/L": (N, 3), "/modes/S": (N, 3), "/modes/G": (N, 3, 3), "/modes/P": (N, N, 3),
        "/modes/H": (N, N, 3, 3), "/actuators/wheels/position": (K, 3), "/actuators/wheels/gimbal_axis": (K, 3),
        "/actuators/wheels/spin_axis": (K, 3), "/actuators/wheels/mass": (K,), "/actuators/wheels/Yg": (K,),
        "/actuators/wheels/Ys": (K,), "/actuators/wheels/Yt": (K,), "/actuators/wheels/Iws": (K,),
        "/actuators/wheels/kind": (K,),
        "/mesh/surface/points": (5 * 0 + len(model.surface.points), 3), "/mesh/surface/triangles": (2, 3),
        "/mesh/surface/mode_shapes": (N, len(model.surface.points), 3),
    }
    with h5py.File(path, "r") as f:
        assert f.attrs["format"] == b"fe2flex-model"  # fixed-length ASCII: bytes in h5py
        assert f.attrs["format_version"] == b"1.1"
        for a in ("created_by", "created_at", "source"):
            assert a in f.attrs
        for name, shape in table.items():
            assert f[name].shape == shape, name
            assert "units" in f[name].attrs, name
        assert f["/structure/mass"].attrs["units"] == b"kg"
        assert f["/modes/H"].attrs["units"] == b"kg"
        np.testing.assert_array_equal(f["/modes/H"][0, 1], model.H[0, 1])  # mode first: H[i, k] is H_ik
        np.testing.assert_array_equal(f["/modes/P"][2, 0], model.P[2, 0])
        assert [k.decode() for k in f["/actuators/wheels/kind"][()]] == list(model.wheels.kind)


def test_rigid_model_with_no_modes_is_a_valid_file(tmp_path):
    m = fe2flex.FlexModel.rigid(100.0, np.diag([10.0, 20.0, 25.0]))
    m.save(tmp_path / "r.h5")
    back = fe2flex.load(tmp_path / "r.h5")
    assert back.n_modes == 0 and back.n_wheels == 0 and back.surface is None
    with h5py.File(tmp_path / "r.h5", "r") as f:
        assert f["/modes/H"].shape == (0, 0, 3, 3)
        assert "actuators" not in f


def test_newer_format_version_is_refused(model, tmp_path):
    path = tmp_path / "m.h5"
    model.save(path)
    with h5py.File(path, "r+") as f:
        f.attrs["format_version"] = "1.2"
    with pytest.raises(ModelFileError, match=r"format_version 1.2 is newer than this fe2flex reads \(1.1\)"):
        fe2flex.load(path)


def test_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    path = tmp_path / "m.h5"
    path.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_path(path) as tmp:
            tmp.write_text("half")
            raise RuntimeError("crash while writing")
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["m.h5"]


def test_the_written_file_is_synced_before_its_rename_and_the_directory_after(tmp_path, monkeypatch):
    # the data must reach the disk before the name does: otherwise, after a power
    # cut, the final name can hold an empty file (what the temporary name is for)
    import os
    events = []
    real_fsync, real_replace = os.fsync, os.replace

    def fsync(fd):
        events.append(("fsync", os.path.realpath(f"/proc/self/fd/{fd}")))
        real_fsync(fd)

    def replace(a, b):
        events.append(("replace", str(a), str(b)))
        real_replace(a, b)
    monkeypatch.setattr(os, "fsync", fsync)
    monkeypatch.setattr(os, "replace", replace)
    path = tmp_path / "m.h5"
    with atomic_path(path) as tmp:
        tmp.write_text("data")
    assert events == [("fsync", str(tmp)), ("replace", str(tmp), str(path)), ("fsync", str(tmp_path))]
    assert path.read_text() == "data"


def test_a_library_write_error_without_errno_names_the_final_file_and_the_library_reason(tmp_path):
    # h5py raises OSError("Can't synchronously write data (...)") with no errno and
    # no strerror: the reason is its text, with the temporary name put back as the
    # final one (before: "cannot write: OSError")
    from fe2flex.errors import Fe2flexError
    path = tmp_path / "m.h5"
    with pytest.raises(Fe2flexError) as e:
        with atomic_path(path) as tmp:
            raise OSError(f"Can't synchronously write data ({tmp}: no conversion path)")
    assert str(e.value) == f"{path}: cannot write: Can't synchronously write data ({path}: no conversion path)"
    assert list(tmp_path.iterdir()) == []


def test_schema_json_lists_the_units_of_every_dataset():
    raw = json.loads((ROOT / "schemas" / "model-v1.json").read_text())
    for g in raw["groups"]:
        for d in g["datasets"]:
            assert d["units"], (g["path"], d["name"])
            assert d["dtype"] in ("float64", "int64", "string")


def test_format_document_is_the_one_generated_from_the_json():
    from fe2flex.formats.schema_doc import render
    assert (ROOT / "schemas" / "model.md").read_text() == render("model-v1.json"), \
        "schemas/model.md is stale: python -m fe2flex.formats.schema_doc model-v1.json > schemas/model.md"
