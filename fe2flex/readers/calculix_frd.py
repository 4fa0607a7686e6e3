"""CalculiX .frd result files: nodes, elements and the DISP blocks of a *FREQUENCY step.

Format: the CalculiX GraphiX manual, "Result Format" (cgx 2.20 section 11), checked
against files ccx 2.20 writes. Block headers are text in both forms; the records are
either text (format 0: 5-digit ids; 1: 10-digit ids; values ``%12.5E``) or binary
(format 2: int32 id + float32 values; 3: int32 id + float64 values, which ccx 2.20
writes with ``*NODE FILE, DOUBLE``). Element records in binary are int32 (number,
type, group, material, nodes...). Binary blocks have no ``-3`` terminator.

Per mode ccx writes ``1PGK`` (generalised stiffness = the eigenvalue omega^2 for
mass-normalised modes, 7 digits), ``1PMODE`` and the ``100CL`` record whose value
field is the frequency in cycles per time unit (6 digits).

No meshio, no numbers changed: ids and node orders are the file's (see
FRD_TO_VTK for the permutations).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ReadError

#: frd element type number -> (fe2flex kind, number of nodes)
FRD_TYPES = {
    1: ("hex8", 8), 2: ("wedge6", 6), 3: ("tet4", 4), 4: ("hex20", 20), 5: ("wedge15", 15),
    6: ("tet10", 10), 7: ("tri3", 3), 8: ("tri6", 6), 9: ("quad4", 4), 10: ("quad8", 8),
    11: ("line2", 2), 12: ("line3", 3),
}

#: frd node order -> meshio/VTK node order, per kind: vtk_nodes = frd_nodes[perm].
#: ccx writes the 20-node hex with the deck's nodes 13-16 (top mid-edges) and 17-20
#: (vertical mid-edges) swapped (checked on beam_hex20r: frd positions 13-16 lie at
#: mid-height); the 15-node wedge likewise (deck 10-12 top, 13-15 vertical).
#: Everything else is the deck's (= VTK's) order.
FRD_TO_VTK = {
    "hex20": np.r_[0:12, 16:20, 12:16],
    "wedge15": np.r_[0:9, 12:15, 9:12],
}


@dataclass
class FrdMode:
    number: int          # 1-based solver mode number (1PMODE)
    frequency: float     # Hz (cycles per time unit) from the 100CL record
    eigenvalue: float | None  # (rad/time)^2 from 1PGK
    node_ids: np.ndarray     # (n,) int
    disp: np.ndarray         # (n, 3)


@dataclass
class FrdFile:
    """What an .frd holds: node_ids (n,), coords (n,3), elements {id: (type, nodes tuple)}
    in frd order, the modes of the DISP datasets, and the record format of the blocks."""

    path: str
    node_ids: np.ndarray
    coords: np.ndarray
    elements: dict = field(default_factory=dict)
    modes: list = field(default_factory=list)
    binary: bool = False
    double: bool = False


class _Cursor:
    """Position in the bytes of the file, with line and binary reads that fail with
    a message naming the file and the byte offset."""

    def __init__(self, data: bytes, path: str):
        self.data, self.pos, self.path = data, 0, path

    def eof(self) -> bool:
        return self.pos >= len(self.data)

    def line(self) -> str:
        end = self.data.find(b"\n", self.pos)
        if end < 0:
            end = len(self.data)
        raw = self.data[self.pos:end]
        self.pos = end + 1
        return raw.decode("latin-1").rstrip("\r")

    def take(self, nbytes: int, what: str) -> bytes:
        if self.pos + nbytes > len(self.data):
            raise ReadError(f"{self.path}: truncated .frd: {what} needs {nbytes} bytes at byte "
                            f"{self.pos}, the file ends at {len(self.data)}")
        b = self.data[self.pos:self.pos + nbytes]
        self.pos += nbytes
        return b


def _f(s: str, where: str) -> float:
    try:
        return float(s)
    except ValueError:
        raise ReadError(f"{where}: cannot read the number {s!r}") from None


def _i(s: str, where: str) -> int:
    try:
        return int(s)
    except ValueError:
        raise ReadError(f"{where}: cannot read the integer {s!r}") from None


def _header_count_format(line: str, where: str) -> tuple[int, int]:
    # "    2C                  nnodes                                     format"
    parts = line[6:].split()
    if len(parts) < 2:
        raise ReadError(f"{where}: malformed block header {line.strip()!r}")
    return _i(parts[0], where), _i(parts[-1], where)


def _read_nodes(cur: _Cursor, line: str, lineno: str):
    n, fmt = _header_count_format(line, lineno)
    if fmt in (2, 3):
        w = 4 if fmt == 2 else 8
        raw = cur.take(n * (4 + 3 * w), f"the {n} node records")
        dt = np.dtype([("id", "<i4"), ("x", f"<f{w}", 3)])
        rec = np.frombuffer(raw, dtype=dt, count=n)
        return rec["id"].astype(np.int64), rec["x"].astype(float), fmt
    ids, xyz = [], []
    idw = 5 if fmt == 0 else 10
    while True:
        if cur.eof():
            raise ReadError(f"{cur.path}: truncated .frd: the node block ends without its -3 record")
        ln = cur.line()
        if ln.startswith(" -3"):
            break
        if not ln.startswith(" -1"):
            raise ReadError(f"{cur.path}: unexpected record {ln[:20]!r} in the node block")
        body = ln[3 + idw:]
        ids.append(_i(ln[3:3 + idw], cur.path))
        xyz.append([_f(body[12 * k:12 * k + 12], f"{cur.path}: node {ids[-1]}") for k in range(3)])
    return np.asarray(ids, dtype=np.int64), np.asarray(xyz, dtype=float).reshape(-1, 3), fmt


def _read_elements(cur: _Cursor, line: str, where: str) -> dict:
    n, fmt = _header_count_format(line, where)
    out = {}
    if fmt in (2, 3):
        for _ in range(n):
            eid, etype, _g, _m = np.frombuffer(cur.take(16, "an element record"), "<i4")
            if etype not in FRD_TYPES:
                raise ReadError(f"{cur.path}: element {eid}: unknown frd element type {etype}")
            nn = FRD_TYPES[etype][1]
            out[int(eid)] = (int(etype), tuple(int(v) for v in np.frombuffer(
                cur.take(4 * nn, f"the nodes of element {eid}"), "<i4")))
        return out
    idw = 5 if fmt == 0 else 10
    eid = etype = None
    nodes: list[int] = []
    while True:
        if cur.eof():
            raise ReadError(f"{cur.path}: truncated .frd: the element block ends without its -3 record")
        ln = cur.line()
        if ln.startswith(" -3"):
            break
        if ln.startswith(" -1"):
            if eid is not None:
                out[eid] = (etype, tuple(nodes))
            f = ln[3:].split()
            eid, etype, nodes = _i(f[0], cur.path), _i(f[1], cur.path), []
            if etype not in FRD_TYPES:
                raise ReadError(f"{cur.path}: element {eid}: unknown frd element type {etype}")
        elif ln.startswith(" -2"):
            body = ln[3:]
            nodes += [_i(body[k:k + idw], cur.path) for k in range(0, len(body.rstrip()), idw)]
        else:
            raise ReadError(f"{cur.path}: unexpected record {ln[:20]!r} in the element block")
    if eid is not None:
        out[eid] = (etype, tuple(nodes))
    for e, (t, nd) in out.items():
        if len(nd) != FRD_TYPES[t][1]:
            raise ReadError(f"{cur.path}: element {e}: {len(nd)} nodes, type {t} "
                            f"({FRD_TYPES[t][0]}) has {FRD_TYPES[t][1]}")
    return out


def _read_result(cur: _Cursor, line: str, params: dict):
    """A 100C block; returns (name, ids, values (n, ncomp)) or None for non-DISP sets."""
    # "  100CL  101 0.00000E+00         157                     2    1MODAL      1"
    value = _f(line[12:24], f"{cur.path}: result header")
    rest = line[24:].split()
    n = _i(rest[0], cur.path)
    fmt = _i(rest[-1], cur.path)
    hdr = cur.line()
    if not hdr.startswith(" -4"):
        raise ReadError(f"{cur.path}: result block without its -4 dataset record")
    name = hdr[5:13].strip()
    ncomp_decl = _i(hdr[13:18], cur.path)
    stored = 0
    for _ in range(ncomp_decl):
        comp = cur.line()
        if not comp.startswith(" -5"):
            raise ReadError(f"{cur.path}: dataset {name}: missing -5 component record")
        # a component with the iexist flag 1 (e.g. ALL, the magnitude) is not stored
        if comp[33:38].strip() != "1":
            stored += 1
    if fmt in (2, 3):
        w = 4 if fmt == 2 else 8
        dt = np.dtype([("id", "<i4"), ("v", f"<f{w}", stored)])
        rec = np.frombuffer(cur.take(n * dt.itemsize, f"dataset {name}'s {n} records"), dt, count=n)
        ids, vals = rec["id"].astype(np.int64), rec["v"].astype(float).reshape(n, stored)
    else:
        ids, rows = [], []
        idw = 5 if fmt == 0 else 10
        while True:
            if cur.eof():
                raise ReadError(f"{cur.path}: truncated .frd: dataset {name} ends without its -3 record")
            ln = cur.line()
            if ln.startswith(" -3"):
                break
            if ln.startswith(" -2"):  # continuation of a record with more than 6 values
                body = ln[3 + idw:]
                rows[-1] += [_f(body[12 * k:12 * k + 12], cur.path) for k in range(len(body) // 12)]
                continue
            if not ln.startswith(" -1"):
                raise ReadError(f"{cur.path}: unexpected record {ln[:20]!r} in dataset {name}")
            ids.append(_i(ln[3:3 + idw], cur.path))
            body = ln[3 + idw:]
            rows.append([_f(body[12 * k:12 * k + 12], f"{cur.path}: dataset {name}, node {ids[-1]}")
                         for k in range(len(body.rstrip()) // 12)])
        if len(ids) != n:
            raise ReadError(f"{cur.path}: dataset {name}: {len(ids)} records, the header says {n}")
        if any(len(r) != stored for r in rows):
            raise ReadError(f"{cur.path}: dataset {name}: records with other than {stored} values")
        ids = np.asarray(ids, dtype=np.int64)
        vals = np.asarray(rows, dtype=float).reshape(n, stored)
    return name, value, ids, vals, fmt


def read_frd(path) -> FrdFile:
    """Parse an .frd (ASCII or binary). Raises ReadError naming the file and the record."""
    path = str(path)
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except OSError as e:
        raise ReadError(f"{path}: cannot read: {e.strerror}") from None
    if not data.rstrip().endswith(b"9999"):
        raise ReadError(f"{path}: truncated .frd: it does not end with the 9999 end record "
                        f"({len(data)} bytes)")
    cur = _Cursor(data, path)
    node_ids = coords = None
    elements: dict = {}
    modes: list[FrdMode] = []
    params: dict = {}
    binary = double = False
    ended = False
    while not cur.eof():
        line = cur.line()
        key = line[:6].strip()
        if key == "2C":
            node_ids, coords, fmt = _read_nodes(cur, line, path)
            binary, double = fmt in (2, 3), fmt == 3
        elif key == "3C":
            elements = _read_elements(cur, line, path)
        elif key.startswith("1P"):
            tok = line[5:].split()
            if tok:
                params[tok[0]] = tok[1] if len(tok) > 1 else ""
        elif key == "100C":
            name, value, ids, vals, fmt = _read_result(cur, line, params)
            if name == "DISP":
                if vals.shape[1] < 3:
                    raise ReadError(f"{path}: DISP dataset with {vals.shape[1]} components")
                number = _i(params.get("PMODE", str(len(modes) + 1)), path)
                ev = params.get("PGK")
                modes.append(FrdMode(number, value, _f(ev, path) if ev else None, ids, vals[:, :3]))
            params = {}
        elif key == "9999":
            ended = True
            break
    if node_ids is None:
        raise ReadError(f"{path}: no node block (2C) found: not a CalculiX .frd?")
    if not ended:
        raise ReadError(f"{path}: truncated .frd: no 9999 end record")
    return FrdFile(path, node_ids, coords, elements, modes, binary, double)
