"""CalculiX .dat output of a *FREQUENCY step: what fe2flex cross-checks against.

Layouts as ccx 2.20 prints them (found by running it on the sample decks):
"E I G E N V A L U E   O U T P U T" (mode, eigenvalue, omega, f, imaginary),
"P A R T I C I P A T I O N   F A C T O R S" and "E F F E C T I V E   M O D A L   M A S S"
(mode, x, y, z, x-rot, y-rot, z-rot; rotations about the coordinate origin; only the
unconstrained dofs), "T O T A L   E F F E C T I V E   M A S S" (six numbers: the mass
and second-moment sums of the free dofs), and per mode the *EL PRINT EMAS totals
("total mass for set", "total mass moment of inertia (xx,yy,zz,xy,xz,yz)" = second
moments about the origin, not the inertia tensor, "center of gravity"). Every figure
is printed with 7 significant digits.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ReadError


@dataclass
class DatFile:
    """mode_numbers (N,); eigenvalue (N,) (rad/time)^2; frequency (N,) cycles/time;
    participation (N,6) and effective_mass (N,6) or None; total_effective_mass (6,)
    or None; emas {SET: {"mass": float, "second_moments": (6,), "cog": (3,)}} from
    the first mode's *EL PRINT block."""

    path: str
    mode_numbers: np.ndarray
    eigenvalue: np.ndarray
    frequency: np.ndarray
    participation: np.ndarray | None = None
    effective_mass: np.ndarray | None = None
    total_effective_mass: np.ndarray | None = None
    emas: dict = field(default_factory=dict)


def _table(lines, start, path, ncol):
    """Rows "  mode  v1 .. v_ncol" after the header at ``start``; stops at the first
    line that is not one."""
    rows, i = [], start
    while i < len(lines):
        t = lines[i].split()
        if t and t[0].isdigit() and len(t) == ncol + 1:
            try:
                rows.append([float(x) for x in t])
            except ValueError:
                raise ReadError(f"{path}:{i + 1}: cannot read {lines[i].strip()!r}") from None
        elif rows and (not t or t[0] == "TOTAL"):
            break
        i += 1
    return np.asarray(rows, dtype=float).reshape(-1, ncol + 1), i


def _numbers_after(lines, i, path, count):
    j = i + 1
    while j < len(lines) and not lines[j].strip():
        j += 1
    try:
        vals = [float(x) for x in lines[j].split()]
    except (IndexError, ValueError):
        raise ReadError(f"{path}:{j + 1}: expected {count} numbers after {lines[i].strip()!r}") from None
    if len(vals) != count:
        raise ReadError(f"{path}:{j + 1}: expected {count} numbers, found {len(vals)}")
    return np.asarray(vals)


def _span(modes) -> str:
    """[1, ..., 7] -> "1-7"; modes not in one run are listed."""
    modes = [int(n) for n in modes]
    if len(modes) > 1 and modes == list(range(modes[0], modes[0] + len(modes))):
        return f"{modes[0]}-{modes[-1]}"
    return ",".join(map(str, modes))


def _rows_match(table, eig, title, path):
    """The cross-check pairs a table's rows with the eigenvalue table's by mode: a
    table with other modes (a .dat cut short, a run stopped) is refused, not paired."""
    if table is not None and not np.array_equal(table[:, 0], eig[:, 0]):
        listed = f"modes {_span(table[:, 0])}" if len(table) else "no modes"
        raise ReadError(f"{path}: the {title} table lists {listed}, the eigenvalue table "
                        f"{_span(eig[:, 0])}: a .dat cut short or from another run")


def read_dat(path) -> DatFile:
    path = str(path)
    try:
        with open(path, encoding="latin-1") as fh:
            text = fh.read()
    except OSError as e:
        raise ReadError(f"{path}: cannot read: {e.strerror}") from None
    lines = text.splitlines()
    if lines and not text.endswith(("\n", "\r")):
        lines.pop()             # ccx ends every line: a last line without its end is cut short
    eig = part = eff = tot = None
    emas: dict = {}
    seen_mode = 0
    for i, ln in enumerate(lines):
        s = ln.strip()
        if s.startswith("E I G E N V A L U E   O U T P U T") and eig is None:
            eig, _ = _table(lines, i + 1, path, 4)
        elif s.startswith("P A R T I C I P A T I O N   F A C T O R S") and part is None:
            part, _ = _table(lines, i + 1, path, 6)
        elif s.startswith("E F F E C T I V E   M O D A L   M A S S") and eff is None:
            eff, _ = _table(lines, i + 1, path, 6)
        elif s.startswith("T O T A L   E F F E C T I V E   M A S S") and tot is None:
            j = i + 1
            while j < len(lines) and (not lines[j].strip() or lines[j].strip().startswith(("MODE", "T O T"))):
                j += 1
            tot = _numbers_after(lines, j - 1, path, 6)
        elif s.startswith("E I G E N V A L U E    N U M B E R"):
            seen_mode += 1
        elif seen_mode <= 1 and s.startswith(("total mass for set", "total mass moment of inertia (xx",
                                              "center of gravity for set")) and not s.split("set", 1)[1].split():
            raise ReadError(f"{path}:{i + 1}: {s!r} names no set")
        elif seen_mode <= 1 and s.startswith("total mass for set"):
            name = s.split("set", 1)[1].split()[0].upper()
            emas.setdefault(name, {})["mass"] = float(_numbers_after(lines, i, path, 1)[0])
        elif seen_mode <= 1 and s.startswith("total mass moment of inertia (xx"):
            name = s.split("set", 1)[1].split()[0].upper()
            emas.setdefault(name, {})["second_moments"] = _numbers_after(lines, i, path, 6)
        elif seen_mode <= 1 and s.startswith("center of gravity for set"):
            name = s.split("set", 1)[1].split()[0].upper()
            emas.setdefault(name, {})["cog"] = _numbers_after(lines, i, path, 3)
    if eig is None or len(eig) == 0:
        raise ReadError(f"{path}: no eigenvalue output: not the .dat of a *FREQUENCY step")
    _rows_match(part, eig, "participation factors", path)
    _rows_match(eff, eig, "effective modal mass", path)
    return DatFile(path, eig[:, 0].astype(int), eig[:, 1], eig[:, 3],
                   None if part is None else part[:, 1:], None if eff is None else eff[:, 1:],
                   tot, emas)
