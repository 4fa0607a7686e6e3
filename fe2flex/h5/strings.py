"""How fe2flex files store text (format 1.1): fixed-length strings, never HDF5
variable-length ones.

Why: GNU Octave's ``load`` (and other readers built on the HDF5 C library's
conversion paths) cannot convert a variable-length string dataset and then gives
up on every group of the file; fixed-length strings load everywhere. Text that is
plain ASCII is stored with the ASCII character set; free text that is not (a path
or a scenario with non-ASCII characters) keeps its characters as fixed-length
UTF-8. h5py reads either back as ``numpy.bytes_``; ``text`` decodes both.
"""
from __future__ import annotations

import h5py
import numpy as np


def _encoded(text: str) -> tuple[bytes, str]:
    b = str(text).encode("utf-8")
    return b, ("ascii" if b.isascii() else "utf-8")


def string_type(values) -> np.dtype:
    """The fixed-length HDF5 string type that holds every string of ``values``
    (length at least 1: HDF5 has no zero-length fixed strings)."""
    encoded = [_encoded(v) for v in values]
    n = max([len(b) for b, _ in encoded] + [1])
    charset = "utf-8" if any(c == "utf-8" for _, c in encoded) else "ascii"
    return h5py.string_dtype(charset, n)


def set_text_attr(obj, name: str, text: str) -> None:
    """Attribute ``name`` of ``obj`` (file, group or dataset) = ``text`` as a
    fixed-length string scalar."""
    b, _ = _encoded(text)
    dt = string_type([text])
    obj.attrs.create(name, data=np.array(b, dtype=f"S{dt.itemsize}"), dtype=dt)


def create_text_dataset(group, name: str, values):
    """A 1-D dataset of fixed-length strings (all of one length, NUL-padded)."""
    values = [str(v) for v in values]
    dt = string_type(values)
    data = np.array([v.encode("utf-8") for v in values], dtype=f"S{dt.itemsize}")
    ds = group.create_dataset(name, shape=data.shape, dtype=dt)
    if data.size:
        # the bytes are already the file's: written with the dataset's own type as the
        # memory type, since HDF5 has no conversion path from numpy's "S" (ASCII) to a
        # UTF-8 fixed-length type and refuses the write otherwise
        ds.id.write(h5py.h5s.ALL, h5py.h5s.ALL, data, mtype=ds.id.get_type())
    return ds


def text(value) -> str:
    """A string attribute or element as str, whichever way it was stored (fixed
    or variable length, bytes or str)."""
    return value.decode("utf-8") if isinstance(value, bytes) else str(value)
