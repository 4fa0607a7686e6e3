"""CalculiX / Abaqus .inp decks: the model data an .frd does not carry.

Reads *NODE, *ELEMENT (TYPE=, ELSET=), *ELSET and *NSET (with GENERATE),
*MATERIAL/*DENSITY, *SOLID SECTION, *SHELL SECTION (thickness on the next line),
*BEAM SECTION (RECT, CIRC, PIPE, BOX: area computed), *MASS, *BOUNDARY and
*INCLUDE. Keywords are case-insensitive; ``**`` starts a comment line; a data
line ending in a comma continues on the next line. Other keywords are skipped.
Numbers stay in the deck's own units.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ReadError

#: deck element type -> (fe2flex kind, nodes, deck -> VTK permutation or None).
#: The deck's (Abaqus) order is VTK's for solids, shells and tets; B31/B32 list
#: the mid node second, VTK's line3 last.
DECK_TYPES = {
    "C3D4": ("tet4", 4, None), "C3D10": ("tet10", 10, None), "C3D10T": ("tet10", 10, None),
    "C3D8": ("hex8", 8, None), "C3D8R": ("hex8", 8, None),
    "C3D20": ("hex20", 20, None), "C3D20R": ("hex20", 20, None),
    "C3D6": ("wedge6", 6, None), "C3D15": ("wedge15", 15, None),
    "S3": ("tri3", 3, None), "S6": ("tri6", 6, None), "S4": ("quad4", 4, None),
    "S4R": ("quad4", 4, None), "S8": ("quad8", 8, None), "S8R": ("quad8", 8, None),
    "B31": ("line2", 2, None), "B31R": ("line2", 2, None),
    "B32": ("line3", 3, np.array([0, 2, 1])), "B32R": ("line3", 3, np.array([0, 2, 1])),
    "MASS": ("vertex", 1, None),
}

#: types whose stiffness carries internal (incompatible-mode) degrees of freedom
#: the .frd does not hold
INTERNAL_DOF_TYPES = {"C3D8I", "S4I", "B31I", "C3D8IT"}


@dataclass
class Deck:
    """Deck contents: nodes {id: (x,y,z)}; elements {id: (type, node ids)};
    elsets/nsets {NAME: [ids]}; element_set {element id: first ELSET= name};
    densities {MATERIAL: rho}; sections: list of dicts (kind, elset, material,
    thickness | area | mass); boundary {node id: set of dofs 1..6}."""

    path: str
    nodes: dict = field(default_factory=dict)
    elements: dict = field(default_factory=dict)
    element_set: dict = field(default_factory=dict)
    elsets: dict = field(default_factory=dict)
    nsets: dict = field(default_factory=dict)
    densities: dict = field(default_factory=dict)
    sections: list = field(default_factory=list)
    boundary: dict = field(default_factory=dict)


def _params(card: str) -> tuple[str, dict]:
    parts = [p.strip() for p in card.split(",")]
    kw = parts[0].upper()
    opts = {}
    for p in parts[1:]:
        if not p:
            continue
        k, _, v = p.partition("=")
        opts[k.strip().upper()] = v.strip()
    return kw, opts


def _lines(path: Path, seen: tuple = ()):
    """Yield (where, text) of the deck's non-comment lines, expanding *INCLUDE."""
    if path in seen:
        raise ReadError(f"{path}: *INCLUDE loop")
    try:
        text = path.read_text(encoding="latin-1")
    except OSError as e:
        raise ReadError(f"{path}: cannot read deck: {e.strerror}") from None
    for n, raw in enumerate(text.splitlines(), 1):
        s = raw.strip()
        if not s or s.startswith("**"):
            continue
        if s.startswith("*") and s[1:].lstrip().upper().startswith("INCLUDE"):
            _, opts = _params(s)
            inc = opts.get("INPUT", "").strip('"')
            if not inc:
                raise ReadError(f"{path}:{n}: *INCLUDE without INPUT=")
            yield from _lines((path.parent / inc), seen + (path,))
            continue
        yield f"{path}:{n}", s


def included_files(path: Path) -> list[Path]:
    """The files the deck at ``path`` pulls in with *INCLUDE, recursively (none
    when it cannot be read: read_deck names that problem)."""
    out: list[Path] = []

    def walk(p: Path, seen: tuple) -> None:
        try:
            text = p.read_text(encoding="latin-1")
        except OSError:
            return
        for raw in text.splitlines():
            s = raw.strip()
            if s.startswith("*") and not s.startswith("**") and s[1:].lstrip().upper().startswith("INCLUDE"):
                inc = _params(s)[1].get("INPUT", "").strip('"')
                if inc and (p.parent / inc) not in seen:
                    out.append(p.parent / inc)
                    walk(p.parent / inc, seen + (p,))

    walk(Path(path), ())
    return out


def _cards(path: Path):
    """Group lines into (where, keyword, options, data rows); rows joined over
    trailing-comma continuations."""
    card = None
    rows: list = []
    pending = ""
    for where, s in _lines(path):
        if s.startswith("*"):
            if card is not None:
                yield card + (rows,)
            kw, opts = _params(s[1:])
            card, rows, pending = (where, kw, opts), [], ""
            continue
        if card is None:
            continue
        pending += s
        if s.endswith(","):
            continue
        rows.append((where, [t.strip() for t in pending.split(",") if t.strip()]))
        pending = ""
    if card is not None:
        yield card + (rows,)


def _num(tok: str, where: str) -> float:
    try:
        return float(tok)
    except ValueError:
        raise ReadError(f"{where}: cannot read the number {tok!r}") from None


def _int(tok: str, where: str) -> int:
    try:
        return int(tok)
    except ValueError:
        raise ReadError(f"{where}: cannot read the integer {tok!r}") from None


def beam_area(section: str, dims: list[float], where: str) -> float:
    """Cross-section area of a ccx *BEAM SECTION (deck length units squared).

    RECT: thicknesses in the local 1 and 2 directions. CIRC: the ellipse's extents
    (diameters) in 1 and 2, area pi d1 d2 / 4 (ccx 2.20's own 50-point CIRC rule
    integrates 1.2 % less: measured with EMAS). PIPE: outer radius, wall thickness.
    BOX: outer sides a, b and walls t1..t4, area a b - (a - t1 - t3)(b - t2 - t4)
    (the weights of ccx's beamintscheme.f sum to it; EMAS agrees)."""
    s = section.upper()
    if s == "RECT":
        return dims[0] * dims[1]
    if s == "CIRC":
        return math.pi * dims[0] * dims[1] / 4.0
    if s == "PIPE":
        ro, t = dims[0], dims[1]
        return math.pi * (ro ** 2 - (ro - t) ** 2)
    if s == "BOX":
        a, b, t1, t2, t3, t4 = dims[:6]
        return a * b - (a - t1 - t3) * (b - t2 - t4)
    raise ReadError(f"{where}: *BEAM SECTION, SECTION={section}: area unknown; give it with area= / --area")


def _set_members(rows, generate: bool, named: dict, where_kw: str) -> list:
    ids = []
    for where, toks in rows:
        if generate:
            a, b = _int(toks[0], where), _int(toks[1], where)
            step = _int(toks[2], where) if len(toks) > 2 else 1
            ids += list(range(a, b + 1, step))
            continue
        for t in toks:
            if t.lstrip("-").isdigit():
                ids.append(int(t))
            elif t.upper() in named:
                ids += named[t.upper()]
            else:
                raise ReadError(f"{where}: {where_kw}: unknown set or number {t!r}")
    return ids


def read_deck(path) -> Deck:
    """Parse a CalculiX deck. Raises ReadError (file:line, what) on what it cannot read."""
    path = Path(path)
    deck = Deck(str(path))
    material = None
    for where, kw, opts, rows in _cards(path):
        if kw == "NODE":
            for w, t in rows:
                deck.nodes[_int(t[0], w)] = tuple(_num(x, w) for x in (t[1:4] + ["0", "0"])[:3])
            if "NSET" in opts:
                deck.nsets.setdefault(opts["NSET"].upper(), []).extend(_int(t[0], w) for w, t in rows)
        elif kw == "ELEMENT":
            et = opts.get("TYPE", "").upper()
            if et in INTERNAL_DOF_TYPES:
                first = rows[0][1][0] if rows else "?"
                raise ReadError(f"{where}: element type {et} (element {first}) has internal "
                                f"(incompatible-mode) degrees of freedom that the .frd does not "
                                f"contain, so its mass cannot be integrated from the .frd; "
                                f"use {et[:-1] if et.endswith('I') else et}R or a quadratic type")
            if et not in DECK_TYPES:
                first = rows[0][1][0] if rows else "?"
                raise ReadError(f"{where}: unknown element type {et!r} (element {first})")
            nn = DECK_TYPES[et][1]
            name = opts.get("ELSET", "").upper()
            for w, t in rows:
                eid = _int(t[0], w)
                nodes = tuple(_int(x, w) for x in t[1:])
                if len(nodes) != nn:
                    raise ReadError(f"{w}: element {eid} ({et}): {len(nodes)} nodes, expected {nn}")
                deck.elements[eid] = (et, nodes)
                if name:
                    deck.element_set.setdefault(eid, name)
                    deck.elsets.setdefault(name, []).append(eid)
        elif kw == "ELSET":
            name = opts.get("ELSET", "").upper()
            deck.elsets.setdefault(name, []).extend(
                _set_members(rows, "GENERATE" in opts, deck.elsets, "*ELSET"))
        elif kw == "NSET":
            name = opts.get("NSET", "").upper()
            deck.nsets.setdefault(name, []).extend(
                _set_members(rows, "GENERATE" in opts, deck.nsets, "*NSET"))
        elif kw == "MATERIAL":
            material = opts.get("NAME", "").upper()
        elif kw == "DENSITY":
            if material is None or not rows:
                raise ReadError(f"{where}: *DENSITY outside a *MATERIAL or without a value")
            deck.densities[material] = _num(rows[0][1][0], rows[0][0])
        elif kw in ("SOLID SECTION", "SHELL SECTION", "BEAM SECTION", "MASS"):
            elset = opts.get("ELSET", "").upper()
            sec = {"kind": kw.split()[0].lower(), "elset": elset, "where": where,
                   "material": opts.get("MATERIAL", "").upper()}
            if kw == "SHELL SECTION":
                if not rows:
                    raise ReadError(f"{where}: *SHELL SECTION without its thickness line")
                sec["thickness"] = _num(rows[0][1][0], rows[0][0])
            elif kw == "BEAM SECTION":
                if not rows:
                    raise ReadError(f"{where}: *BEAM SECTION without its dimensions line")
                dims = [_num(x, rows[0][0]) for x in rows[0][1]]
                sec["area"] = beam_area(opts.get("SECTION", "?"), dims, where)
            elif kw == "MASS":
                if not rows:
                    raise ReadError(f"{where}: *MASS without its mass line")
                sec["mass"] = _num(rows[0][1][0], rows[0][0])
            deck.sections.append(sec)
        elif kw == "BOUNDARY":
            for w, t in rows:
                if len(t) < 2:
                    raise ReadError(f"{w}: *BOUNDARY needs node (or set), first dof[, last dof]")
                first = _int(t[1], w)
                last = _int(t[2], w) if len(t) > 2 and t[2] else first
                if t[0].lstrip("-").isdigit():
                    targets = [int(t[0])]
                elif t[0].upper() in deck.nsets:
                    targets = deck.nsets[t[0].upper()]
                else:
                    raise ReadError(f"{w}: *BOUNDARY: unknown node set {t[0]!r}")
                for n in targets:
                    deck.boundary.setdefault(n, set()).update(range(first, last + 1))
    if not deck.elements:
        raise ReadError(f"{path}: no *ELEMENT found in the deck")
    return deck
