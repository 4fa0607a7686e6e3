"""Nastran F06 (printed output) -> Results: the real eigenvalue table, the real
eigenvector blocks and the grid point weight generator's block (numpy only).

Layout (what MSC and NX print):
- a page starts with "1" in column 1 and a header line ending with the program's
  name, its version date and "PAGE n"; a mode's eigenvector block runs over as
  many pages as it needs, each repeating "EIGENVALUE = x", "CYCLES = x   R E A L
  E I G E N V E C T O R   N O .   n" and the "POINT ID.   TYPE   T1 ... R3" line;
  then one line per point: id, G (six values) or S (a scalar point, one value),
  %15.6E or 0.0;
- "R E A L   E I G E N V A L U E S": per mode its number, extraction order,
  eigenvalue, radians, cycles, generalized mass and stiffness;
- "O U T P U T   F R O M   G R I D   P O I N T   W E I G H T   G E N E R A T O R":
  REFERENCE POINT = n, M O (6 rows between asterisks), S (3), the MASS AXIS
  SYSTEM rows X, Y, Z (mass, X-, Y-, Z-C.G.), I(S) (3), I(Q) (its diagonal), Q (3).

The modal effective-mass tables (MEFFMASS) are not read from an F06: none of the
runs fe2flex was checked on prints them (their OP2 matrices are read).
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ...errors import ReadError
from .results import Eigenvectors, Gpwg, Lama, Results

_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[EeDd][-+]?\d+)?"
_VECTOR = re.compile(r"R E A L\s+E I G E N V E C T O R\s+N O \.\s+(\d+)")
_EIGEN = re.compile(r"EIGENVALUE\s*=\s*(" + _NUM + ")")
_CYCLES = re.compile(r"CYCLES\s*=\s*(" + _NUM + ")")
_ROW = re.compile(r"^\s*(\d+)\s+([GSEH])\s+(.*)$")
_VERSION = re.compile(r"((?:MSC|NX|SIMCENTER|MD)[.\s]*NASTRAN\s+[\w/. ]*?)\s+PAGE\s+\d+\s*$")


def _f(s: str) -> float:
    return float(s.replace("D", "E").replace("d", "e"))


def text_lines(path: Path) -> list:
    """The lines of a printed Nastran file (latin-1: the F06 and punch are ASCII).
    Nastran ends every line it prints: a last line without its end is a file cut
    short inside it, and is left out (its last number may be cut: "1.545038E-02"
    read as "1.54"), so the block it belongs to is incomplete and refused as such."""
    try:
        text = path.read_text(encoding="latin-1")
    except OSError as e:
        raise ReadError(f"{path}: cannot read ({e.strerror})") from None
    lines = text.splitlines()
    if lines and not text.endswith(("\n", "\r")):
        lines.pop()
    return lines


def read_f06(path) -> Results:
    """Read the modal results printed in the F06 at ``path`` (module docstring)."""
    path = Path(path)
    lines = text_lines(path)
    out = Results(source=str(path), kind="f06")
    modes: dict = {}                   # mode -> {grid: 6 values}
    eig: dict = {}
    cyc: dict = {}
    mode = eigen = cycles = None
    in_vector = active = False         # active: this page's heading is an eigenvector's
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("1"):
            m = _VERSION.search(line)
            if m and not out.version:
                out.version = " ".join(m.group(1).split())
            in_vector = active = False  # a new page: the block continues after its headings
        m = _EIGEN.search(line)
        if m and "R E A L" not in line:
            eigen = _f(m.group(1))
        if "R E A L   E I G E N V E C T O R" in line or _VECTOR.search(line):
            v = _VECTOR.search(line)
            if v is None:
                raise ReadError(f"{path}:{i + 1}: an eigenvector heading without its number")
            mode = int(v.group(1))
            c = _CYCLES.search(line)
            cycles = _f(c.group(1)) if c else np.nan
            eig[mode], cyc[mode] = (np.nan if eigen is None else eigen), cycles
            modes.setdefault(mode, {})
            active = True
        elif "POINT ID." in line and "TYPE" in line:
            in_vector = active          # the same heading starts SPC forces, loads, ...
        elif in_vector:
            r = _ROW.match(line)
            if r:
                _vector_row(r, modes[mode], path, i)
            elif line.strip() and not line.startswith("0"):
                in_vector = False
        elif "R E A L   E I G E N V A L U E S" in line:
            i = _eigenvalues(lines, i + 1, out, path)
            continue
        elif "G R I D   P O I N T   W E I G H T   G E N E R A T O R" in line:
            i = _gpwg(lines, i + 1, out, path)
            continue
        i += 1
    if modes:
        out.modes = _stack(modes, eig, cyc, path)
        _check_cut_short(out, path)
    return out


def _check_cut_short(out: Results, path: Path) -> None:
    """The eigenvalue table comes before the eigenvectors: modes it lists with a
    generalized mass (an eigenvector was computed) after the last eigenvector
    printed mean an F06 that ends early; read, it would give fewer modes silently."""
    if out.lama is None:
        return
    last = int(out.modes.mode_numbers.max())
    listed = out.lama.mode[out.lama.generalized_mass != 0]
    after = listed[listed > last]
    if len(after):
        raise ReadError(f"{path}: eigenvectors end at mode {last}, but the eigenvalue table lists modes up to "
                        f"{int(after.max())} ({len(after)} more): the F06 is cut short (or OMODES printed only "
                        f"the first modes); read the run's OP2 or a whole F06")


def _vector_row(r, block: dict, path: Path, i: int) -> None:
    gid, kind = int(r.group(1)), r.group(2)
    vals = r.group(3).split()
    if kind != "G":
        return                             # scalar and extra points carry no geometry
    if len(vals) != 6:
        raise ReadError(f"{path}:{i + 1}: grid {gid}: {len(vals)} values in an eigenvector row (6 expected)")
    try:
        block[gid] = [_f(v) for v in vals]
    except ValueError:
        raise ReadError(f"{path}:{i + 1}: grid {gid}: {r.group(3).strip()!r} is not six numbers") from None


def _stack(modes: dict, eig: dict, cyc: dict, path: Path) -> Eigenvectors:
    numbers = sorted(modes)
    for m in numbers:
        if not modes[m]:
            raise ReadError(f"{path}: eigenvector {m} has no grid rows: the F06 ends early?")
    grids = sorted(modes[numbers[0]])
    vals = np.zeros((len(numbers), len(grids), 6))
    for k, m in enumerate(numbers):
        if sorted(modes[m]) != grids:
            missing = sorted(set(grids) ^ set(modes[m]))
            raise ReadError(f"{path}: eigenvector {m} has not the same grids as eigenvector {numbers[0]} "
                            f"(grid {missing[0]}): a page missing?")
        vals[k] = [modes[m][g] for g in grids]
    return Eigenvectors(grid_ids=np.array(grids, dtype=np.int64), values=vals,
                        mode_numbers=np.array(numbers, dtype=np.int64),
                        eigenvalues=np.array([eig[m] for m in numbers]),
                        cycles=np.array([cyc[m] for m in numbers]), table="F06")


def _eigenvalues(lines: list, i: int, out: Results, path: Path) -> int:
    """Rows of the real eigenvalue table from line i on (across page breaks)."""
    rows = []
    row = re.compile(r"^\s*(\d+)\s+(\d+)" + (r"\s+(" + _NUM + r")") * 5 + r"\s*$")
    while i < len(lines):
        line = lines[i]
        m = row.match(line)
        if m:
            rows.append([_f(g) for g in m.groups()])
        elif line.startswith("1") or "MODE" in line or "NO." in line or not line.strip() \
                or line.startswith("0") and not line[1:].strip():
            pass                           # page header, column titles, blank
        elif rows:
            break
        i += 1
    if rows:
        a = np.array(rows)
        old = out.lama
        new = Lama(mode=a[:, 0].astype(np.int64), order=a[:, 1].astype(np.int64), eigenvalue=a[:, 2],
                   radians=a[:, 3], cycles=a[:, 4], generalized_mass=a[:, 5], generalized_stiffness=a[:, 6])
        out.lama = new if old is None else old
    return i


def _starred(lines: list, i: int, n: int, path: Path) -> tuple[np.ndarray, int]:
    """n rows of numbers between asterisks from line i on."""
    rows = []
    while i < len(lines) and len(rows) < n:
        s = lines[i].strip()
        if s.startswith("*"):
            try:
                rows.append([_f(v) for v in s.strip("*").split()])
            except ValueError:
                raise ReadError(f"{path}:{i + 1}: the grid point weight generator block: cannot read "
                                f"{s!r}") from None
        i += 1
    if len(rows) < n:
        raise ReadError(f"{path}:{i}: the grid point weight generator block ends early")
    return rows, i


def _gpwg(lines: list, i: int, out: Results, path: Path) -> int:
    ref = None
    while i < len(lines) and ref is None:
        m = re.search(r"REFERENCE POINT\s*=\s*(\d+)", lines[i])
        if m:
            ref = int(m.group(1))
        i += 1
    if ref is None:
        raise ReadError(f"{path}: a grid point weight generator block without REFERENCE POINT")
    MO, i = _starred(lines, i, 6, path)
    S, i = _starred(lines, i, 3, path)
    while i < len(lines) and "MASS AXIS SYSTEM" not in lines[i]:
        i += 1
    axes = []
    i += 1
    while i < len(lines) and len(axes) < 3:
        p = lines[i].split()
        if p and p[0] in ("X", "Y", "Z"):
            try:
                axes.append([_f(v) for v in p[1:5]])
            except ValueError:
                raise ReadError(f"{path}:{i + 1}: the grid point weight generator block: cannot read "
                                f"{lines[i].strip()!r}") from None
        i += 1
    IS, i = _starred(lines, i, 3, path)
    IQ, i = _starred(lines, i, 3, path)
    Q, i = _starred(lines, i, 3, path)
    try:
        ax = np.array(axes, dtype=float).reshape(3, 4)
        g = Gpwg(reference_point=ref, MO=np.array(MO, float).reshape(6, 6), S=np.array(S, float).reshape(3, 3),
                 mass=ax[:, 0].copy(), cg=ax[:, 1:].copy(), IS=np.array(IS, float).reshape(3, 3),
                 IQ=np.array([r[0] for r in IQ], float), Q=np.array(Q, float).reshape(3, 3), units="input")
    except ValueError:
        raise ReadError(f"{path}:{i}: the grid point weight generator block is not laid out as expected") from None
    out.gpwg.append(g)
    return i
