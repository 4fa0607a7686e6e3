"""Read an fe2flex model file, checking it against schemas/model-v1.json.

Reads every 1.x file: 1.0 stored strings as variable-length UTF-8, 1.1 as
fixed-length ASCII (strings.py); both decode to the same str.

`read_raw` collects every layout problem (for `validate`); `read_model` refuses a
file with any and returns a FlexModel.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from ..errors import ModelError, ModelFileError
from ..model import FlexModel, SurfaceMesh, WheelCluster
from ..formats.schema import FileSpec, model_spec, parse_version
from .strings import text


@dataclass
class RawFile:
    """What a file holds, by dataset path, plus the layout problems found."""

    path: str
    attrs: dict
    data: dict = field(default_factory=dict)
    problems: list = field(default_factory=list)
    symbols: dict = field(default_factory=dict)


def open_checked(path, spec: FileSpec) -> h5py.File:
    """Open ``path`` read-only and check it is a file of ``spec``'s format and a
    version this reader knows; every failure is a ModelFileError naming the file."""
    p = Path(path)
    if not p.exists():
        raise ModelFileError(f"{p}: no such file")
    if p.is_dir():
        raise ModelFileError(f"{p}: is a directory, not a model file")
    if not h5py.is_hdf5(p):
        raise ModelFileError(f"{p}: not an HDF5 file")
    try:
        f = h5py.File(p, "r")
    except OSError as e:
        msg = str(e).split("(", 1)[-1].rstrip(")") if "(" in str(e) else str(e)
        raise ModelFileError(f"{p}: cannot be read as HDF5, truncated or corrupt ({msg})") from None
    fmt = f.attrs.get("format")
    fmt = None if fmt is None else text(fmt)
    if fmt != spec.format:
        f.close()
        what = "no 'format' attribute" if fmt is None else f"format attribute is {fmt!r}"
        raise ModelFileError(f"{p}: not an {spec.format} file ({what}, expected {spec.format!r})")
    ver = f.attrs.get("format_version")
    ver = None if ver is None else text(ver)
    try:
        file_ver = parse_version(ver)
    except (ValueError, AttributeError):
        f.close()
        raise ModelFileError(f"{p}: format_version {ver!r} is not of the form MAJOR.MINOR") from None
    if file_ver > parse_version(spec.format_version):
        f.close()
        raise ModelFileError(f"{p}: format_version {ver} is newer than this fe2flex reads "
                             f"({spec.format_version}); upgrade fe2flex")
    return f


def _check_dataset(raw: RawFile, d, obj) -> None:
    if not isinstance(obj, h5py.Dataset):
        raw.problems.append(f"{d.path}: is a group, expected a dataset")
        return
    if "units" not in obj.attrs:
        raw.problems.append(f"{d.path}: no 'units' attribute (expected {d.units!r})")
    else:
        u = text(obj.attrs["units"])
        if u != d.units:
            raw.problems.append(f"{d.path}: units {u!r}, expected {d.units!r}")
    if d.dtype == "string":
        if obj.dtype.kind not in "OSU":
            raw.problems.append(f"{d.path}: dtype {obj.dtype}, expected strings")
            return
        value = np.array([text(v) for v in obj[()].reshape(-1)], dtype=object).reshape(obj.shape)
    else:
        want = np.dtype(d.dtype)
        if obj.dtype.kind not in ("f", "i", "u") or (want.kind == "i" and obj.dtype.kind == "f"):
            raw.problems.append(f"{d.path}: dtype {obj.dtype}, expected {d.dtype}")
            return
        value = obj[()].astype(want)
    # symbolic shape: the first dataset that has a symbol binds it
    if value.ndim != len(d.shape):
        raw.problems.append(f"{d.path}: shape {value.shape}, expected "
                            f"({', '.join(map(str, d.shape))}{',' if len(d.shape) == 1 else ''})")
        return
    for axis, (n, s) in enumerate(zip(value.shape, d.shape)):
        if isinstance(s, str):
            if s not in raw.symbols:
                raw.symbols[s] = n
            elif raw.symbols[s] != n:
                raw.problems.append(f"{d.path}: axis {axis} has length {n}, but {s} = {raw.symbols[s]} "
                                    f"elsewhere in the file")
                return
        elif n != s:
            want = tuple(raw.symbols.get(x, x) for x in d.shape)
            raw.problems.append(f"{d.path}: shape {value.shape}, expected {want}")
            return
    if d.dtype != "string" and not np.all(np.isfinite(value)):
        bad = tuple(int(i) for i in np.argwhere(~np.isfinite(value))[0])
        raw.problems.append(f"{d.path}: non-finite value {value[bad] if bad else value} at index {bad}")
        return
    raw.data[d.path] = value


#: what h5py raises on a file that opens but whose object headers, B-trees, heaps
#: or strings are damaged, by where the damage falls (and a string that is not UTF-8)
DAMAGE = (OSError, RuntimeError, KeyError, ValueError, UnicodeDecodeError)


def _damage(e: Exception) -> str:
    return str(e).strip("'\"") or type(e).__name__


def read_raw(path, spec: FileSpec | None = None) -> RawFile:
    """Every dataset the schema names, with the layout problems found (not raised).
    A dataset that cannot be read is a problem; a file whose root or groups
    cannot be read is a ModelFileError."""
    spec = spec or model_spec()
    with open_checked(path, spec) as f:
        try:
            attrs = {k: (text(v) if isinstance(v, (bytes, str)) else v) for k, v in f.attrs.items()}
        except DAMAGE as e:
            raise ModelFileError(f"{path}: damaged, its root attributes cannot be read "
                                 f"({_damage(e)})") from None
        raw = RawFile(str(path), attrs)
        for a in spec.root_attributes:
            if a.get("required") and a["name"] not in attrs:
                raw.problems.append(f"/: missing root attribute {a['name']!r}")
        for g in spec.groups:
            try:
                present = g.path in f
            except DAMAGE as e:
                raise ModelFileError(f"{path}: damaged, group {g.path} cannot be read ({_damage(e)})") from None
            if not present:
                if g.required:
                    raw.problems.append(f"{g.path}: missing required group")
                continue
            for d in g.datasets:
                try:
                    if d.path not in f:
                        if d.required:
                            raw.problems.append(f"{d.path}: missing required dataset")
                        continue
                    _check_dataset(raw, d, f[d.path])
                except DAMAGE as e:  # a truncated or damaged file can open yet fail on data
                    raw.problems.append(f"{d.path}: cannot be read, damaged ({_damage(e)})")
    return raw


def model_from_raw(raw: RawFile) -> FlexModel:
    """Build the FlexModel from a RawFile that has no layout problems."""
    d = raw.data
    wheels = WheelCluster.empty()
    if "/actuators/wheels/kind" in d:
        w = {k: d[f"/actuators/wheels/{k}"] for k in
             ("position", "gimbal_axis", "spin_axis", "mass", "Yg", "Ys", "Yt", "Iws")}
        wheels = WheelCluster(**w, kind=tuple(d["/actuators/wheels/kind"]))
    surface = None
    if "/mesh/surface/points" in d:
        surface = SurfaceMesh(d["/mesh/surface/points"], d["/mesh/surface/triangles"],
                              d["/mesh/surface/mode_shapes"])
    s, m = "/structure/", "/modes/"
    return FlexModel(
        mass=d[s + "mass"], first_moment=d[s + "first_moment"], inertia=d[s + "inertia"],
        origin=d[s + "origin"], axes=d[s + "axes"], frequency=d[m + "frequency"],
        modal_mass=d[m + "modal_mass"], modal_stiffness=d[m + "modal_stiffness"],
        modal_damping=d[m + "modal_damping"], L=d[m + "L"], S=d[m + "S"], G=d[m + "G"],
        P=d[m + "P"], H=d[m + "H"], wheels=wheels, surface=surface,
        source=str(raw.attrs.get("source", "")))


def read_model(path) -> FlexModel:
    """Read ``path`` into a FlexModel; any layout problem is a ModelFileError."""
    raw = read_raw(path)
    if raw.problems:
        more = f" (and {len(raw.problems) - 1} more; run 'fe2flex validate {path}')" if len(raw.problems) > 1 else ""
        raise ModelFileError(f"{path}: {raw.problems[0]}{more}")
    try:
        return model_from_raw(raw)
    except ModelError as e:
        raise ModelFileError(f"{path}: {e}") from None
