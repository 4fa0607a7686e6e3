"""CalculiX output (.frd + .inp deck [+ .dat]) -> FEModes, in the deck's own units.

The .frd gives the mode shapes (and node coordinates); the deck gives what the .frd
does not: element types (C3D20 vs C3D20R, shells and beams, which ccx expands into
solids in the .frd), densities, sections, point masses and the constrained dofs.
Coordinates come from the deck where it has them (exact) rather than from an ASCII
.frd's six digits. Shells and beams are read either way ccx writes them: with
``*NODE FILE, OUTPUT=2D`` the .frd holds the deck's own mid-surface and axis nodes
(integrated with rho*t and rho*A: the "2-D route"); by default it holds ccx's
expanded solids, integrated as solids (the "expanded route",
fe2flex.readers.calculix_expanded). What the run printed and the deck said beyond the
mesh (the .dat beside the .frd, element types, sets, the route) is the FEModes'
``solver`` record, a CalculixRecord, for the cross-check (calculix_crosscheck.py).
Without a deck (none beside the .frd, none given) the .frd's own elements are read
with one density for all, and the FEModes carry a warning that the deck's knowledge
is missing.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ParameterError, ReadError
from ..fem.mesh import CellBlock, FEModes
from . import calculix_expanded as cx
from .calculix_dat import read_dat
from .calculix_frd import FRD_TO_VTK, FRD_TYPES, read_frd
from .calculix_inp import DECK_TYPES, included_files, read_deck

ALL = None  # key of an override that applies to every element set


@dataclass
class CalculixRecord:
    """What a CalculiX run printed and its deck said, beyond the mesh (FEModes.solver).

    dat: the parsed .dat beside the .frd (a calculix_dat.DatFile) or None; deck: the
    deck's path or None; node_ids (n,): the deck/.frd node number of each point;
    elsets: {set name: element ids}; element_types: {element id: deck type, e.g.
    "C3D20R"} (empty without a deck); route: "2-D", "expanded" or "no deck";
    frd_binary, frd_double: how the .frd was written; ccx_z: on the expanded route,
    the unit rigid-body vectors ccx puts at the nodes it ties by MPCs (rows, Zt
    rows, Zr rows) or None; knots: the deck nodes where beams and shells meet in
    ccx's expansion (expanded route); shell_beam: whether the deck has shells or
    beams (which ccx expands into solids); clamped_shell_beam_nodes: how many of
    their nodes have rotations in *BOUNDARY (ccx makes each a rigid knot);
    junction_nodes: how many are shared with an element of another family (solid,
    shell, beam), where ccx ties or knots the expansions;
    rotary_inertia: on the 2-D route, the estimate (t k)^2/12 of the share of the
    modal mass a mid-surface file cannot carry (_rotary_inertia_note), else 0."""

    dat: object
    deck: str | None
    node_ids: np.ndarray
    elsets: dict = field(default_factory=dict)
    element_types: dict = field(default_factory=dict)
    route: str = "2-D"
    frd_binary: bool = False
    frd_double: bool = False
    ccx_z: tuple | None = None
    knots: list = field(default_factory=list)
    shell_beam: bool = False
    clamped_shell_beam_nodes: int = 0
    junction_nodes: int = 0
    rotary_inertia: float = 0.0


def _shell_beam_facts(dk) -> dict:
    """The CalculixRecord fields that say how ccx expands the deck's shells and beams."""
    family = {}            # node -> the element families it belongs to
    for t, ns in dk.elements.values():
        kind = DECK_TYPES[t][0]
        f = "beam" if kind.startswith("line") else "shell" if kind in cx.SHELL_BEAM_KINDS else (
            "mass" if kind == "vertex" else "solid")
        for n in ns:
            family.setdefault(n, set()).add(f)
    nodes = [n for n, fs in family.items() if fs & {"shell", "beam"}]
    clamped = sum(1 for n in nodes if any(d > 3 for d in dk.boundary.get(n, ())))
    junctions = sum(1 for n in nodes if len(family[n] - {"mass"}) > 1)
    return dict(shell_beam=bool(nodes), clamped_shell_beam_nodes=clamped, junction_nodes=junctions)


def _override(table: dict | None, eid: int, memberships: dict) -> float | None:
    """The value ``table`` gives element ``eid``: a set-specific one wins over ALL."""
    if not table:
        return None
    for name in memberships.get(eid, ()):
        if name in table:
            return table[name]
    return table.get(ALL)


def _memberships(deck) -> dict:
    out: dict = {}
    for name, ids in deck.elsets.items():
        for e in ids:
            out.setdefault(e, []).append(name)
    return out


def _norm(table):
    if table is None:
        return None
    if not isinstance(table, dict):
        return {ALL: float(table)}
    return {(k.upper() if isinstance(k, str) else k): float(v) for k, v in table.items()}


def _element_density(deck, eid, etype, sec, rho_o, t_o, a_o, where):
    kind = DECK_TYPES[etype][0]
    dim = {"vertex": 0}.get(kind, None)
    if dim == 0:
        if sec is None or "mass" not in sec:
            raise ReadError(f"{where}: MASS element {eid} has no *MASS card for its element set")
        return sec["mass"]
    rho = _solid_density(deck, eid, sec, rho_o, where)
    if kind in ("tri3", "tri6", "quad4", "quad8", "quad9"):
        t = t_o if t_o is not None else (sec or {}).get("thickness")
        if t is None:
            raise ReadError(f"{where}: shell element {eid} (set {deck.element_set.get(eid, '?')}) "
                            f"has no thickness; give one with thickness= / --thickness")
        return rho * t
    if kind in ("line2", "line3"):
        a = a_o if a_o is not None else (sec or {}).get("area")
        if a is None:
            raise ReadError(f"{where}: beam element {eid} (set {deck.element_set.get(eid, '?')}) "
                            f"has no cross-section area; give one with area= / --area")
        return rho * a
    return rho


def read_calculix(path, *, deck=None, density=None, thickness=None, area=None) -> FEModes:
    """Read a ccx .frd (ASCII or binary) with its deck (``deck`` or the .inp of the same
    name beside it). density / thickness / area: a number for every element set or
    {SET: value} overrides (deck units). Returns FEModes in the deck's units."""
    path = Path(path)
    frd = read_frd(path)
    if not frd.modes:
        raise ReadError(f"{path}: no modes found (no DISP dataset): not a *FREQUENCY step "
                        f"with *NODE FILE U?")
    deck_path = Path(deck) if deck is not None else path.with_suffix(".inp")
    if deck is None and not deck_path.exists():
        if density is None or isinstance(density, dict) and set(density) != {ALL}:
            raise ReadError(f"{path}: no deck {deck_path.name} beside it; give the .inp with deck= / --deck "
                            f"(densities, sections and element types come from it), or one density for "
                            f"all elements (density= / --density) to use the .frd's own")
        return _read_without_deck(path, frd, _norm(density)[ALL], _norm(thickness), _norm(area))
    dk = read_deck(deck_path)
    rho_o, t_o, a_o = _norm(density), _norm(thickness), _norm(area)
    members = _memberships(dk)
    for table, what in ((density, "density"), (thickness, "thickness"), (area, "area")):
        for k in (table if isinstance(table, dict) else {}):
            if k is not ALL and str(k).upper() not in dk.elsets:
                # named as the user typed it; ccx upper-cases set names, so any case matches
                raise ParameterError(what, f"no element set {k!r} in {deck_path} (any case; its sets: "
                                           f"{', '.join(sorted(dk.elsets))})")
    section_of: dict = {}
    for sec in dk.sections:
        if sec["elset"] not in dk.elsets:
            raise ReadError(f"{sec['where']}: section for unknown element set {sec['elset']}")
        for e in dk.elsets[sec["elset"]]:
            section_of[e] = sec

    if cx.detect(dk, frd, path):
        if t_o or a_o:
            warn = ["thickness / area (--thickness, --area) ignored: the .frd holds ccx's expanded solids, whose geometry "
                    "carries the sections"]
        else:
            warn = []
        return _read_expanded(path, frd, dk, deck_path, rho_o, members, section_of, warn)

    # points: every node an element uses, in id order; deck coordinates
    used = sorted({n for _, nodes in dk.elements.values() for n in nodes})
    missing = [n for n in used if n not in dk.nodes]
    if missing:
        raise ReadError(f"{deck_path}: node {missing[0]} is used by an element but has no *NODE")
    index = {n: i for i, n in enumerate(used)}
    points = np.array([dk.nodes[n] for n in used], dtype=float)

    # solids: the .frd must hold the same element (checks the node permutations)
    for eid, (etype, nodes) in dk.elements.items():
        kind = DECK_TYPES[etype][0]
        if kind in FRD_TO_VTK or kind in ("tet10", "hex8", "tet4", "wedge6"):
            f = frd.elements.get(eid)
            if f is None or FRD_TYPES[f[0]][0] != kind:
                continue
            fn = np.asarray(f[1])
            perm = FRD_TO_VTK.get(kind)
            if tuple(fn[perm] if perm is not None else fn) != tuple(nodes):
                raise ReadError(f"{path}: element {eid}: the .frd's nodes {tuple(fn)} do not match "
                                f"the deck's {nodes}: is {deck_path.name} the deck of this .frd?")

    groups: dict = {}
    for eid in sorted(dk.elements):
        etype, nodes = dk.elements[eid]
        kind, _, perm = DECK_TYPES[etype]
        conn = np.array([index[n] for n in nodes])
        if perm is not None:
            conn = conn[perm]
        sec = section_of.get(eid)
        if sec is None and kind != "vertex" and _override(rho_o, eid, members) is None:
            raise ReadError(f"{deck_path}: element {eid} (set {dk.element_set.get(eid, '(none)')}) "
                            f"has no section and no density was given")
        rho = _element_density(dk, eid, etype, sec, _override(rho_o, eid, members),
                               _override(t_o, eid, members), _override(a_o, eid, members), deck_path)
        _add_cell(groups, kind, conn, rho, eid, dk.element_set.get(eid, ""))
    blocks = _cell_blocks(groups)

    # mode shapes at the used nodes
    n = len(used)
    ids = np.asarray(used)
    hint = (" (shells and beams need *NODE FILE, OUTPUT=2D so that the .frd holds their own nodes)"
            if any(DECK_TYPES[t][0] in ("quad8", "quad4", "tri3", "tri6", "line2", "line3")
                   for t, _ in dk.elements.values()) else "")
    shapes = _mode_shapes(path, frd, ids, hint)
    freq, eig = _frequencies(frd)

    constrained = np.zeros((n, 3), dtype=bool)
    for node, dofs in dk.boundary.items():
        if node in index:
            for d in dofs:
                if 1 <= d <= 3:
                    constrained[index[node], d - 1] = True

    dat_path = path.with_suffix(".dat")
    dat = read_dat(dat_path) if dat_path.exists() else None
    bound = _rotary_inertia_bound(dk, section_of)
    notes = [] if not bound else [_rotary_inertia_note(*bound)]
    return FEModes(points=points, blocks=blocks, shapes=shapes, frequency=freq,
                   eigenvalue=eig,
                   mode_numbers=np.array([m.number for m in frd.modes]), source=str(path),
                   constrained=constrained, mass_normalised=True, notes=notes,
                   solver=CalculixRecord(dat=dat, deck=str(deck_path), node_ids=ids, elsets=dk.elsets,
                                         element_types={eid: t for eid, (t, _) in dk.elements.items()},
                                         route="2-D", frd_binary=frd.binary, frd_double=frd.double,
                                         rotary_inertia=bound[0] if bound else 0.0, **_shell_beam_facts(dk)))


def _rotary_inertia_bound(dk, section_of) -> tuple | None:
    """On the 2-D route: (estimate, t, h) of the share of the modal mass a
    mid-surface / axis file cannot carry, (t k)^2/12 for the thickest section t and
    the shortest half-wave one element h long (k = pi / h), or None without shells
    and beams."""
    sizes = []
    for eid, (etype, nodes) in dk.elements.items():
        kind = DECK_TYPES[etype][0]
        sec = section_of.get(eid) or {}
        if kind in cx.SHELL_BEAM_KINDS:
            t = sec.get("thickness") or (np.sqrt(sec["area"]) if sec.get("area") else None)
            X = np.array([dk.nodes[n] for n in nodes])
            h = np.linalg.norm(X[1:] - X[:-1], axis=1).max()
            if t and h > 0:
                sizes.append((t, h))
    if not sizes:
        return None
    t = max(s[0] for s in sizes)
    h = min(s[1] for s in sizes)
    return (t * np.pi / h) ** 2 / 12, t, h


def _rotary_inertia_note(est: float, t: float, h: float) -> str:
    """What _rotary_inertia_bound means, for the report."""
    return (f"2-D route (*NODE FILE, OUTPUT=2D): shells and beams integrated on their mid-surface/axis "
            f"with rho*t and rho*A; the section's rotary inertia (rho t^3/12 per area, rho I per length) is "
            f"not in a mid-surface file: about (t k)^2/12 of the modal mass for bending wave number k, "
            f"<= {est:.1e} here (t = {t:.3g}, shortest half-wave one element of {h:.3g}; deck units). "
            f"ccx's default (expanded) output has it: write the .frd without OUTPUT=2D for ccx's own mass")


def _solid_density(dk, eid, sec, rho, where) -> float:
    """rho (given) or the density of the element's section's material (deck units)."""
    if rho is None and sec is not None and sec.get("material"):
        rho = dk.densities.get(sec["material"])
    if rho is None:
        sets = dk.element_set.get(eid, "(no set)")
        mat = f" (material {sec['material']} has no *DENSITY)" if sec and sec.get("material") else ""
        raise ReadError(f"{where}: no density for element set {sets}{mat}: element {eid}; "
                        f"give one with density= / --density {sets}=RHO")
    return rho


def _read_expanded(path, frd, dk, deck_path, rho_o, members, section_of, warnings) -> FEModes:
    """The expanded route: the .frd's nodes (deck coordinates where the deck has
    them), the deck's solids, ccx's expanded solids in place of the shells and
    beams (density of the deck element's material, its set), point masses on their
    deck nodes (calculix_expanded's module docstring)."""
    ids = np.asarray(frd.node_ids)
    coords = {int(n): x for n, x in zip(ids, frd.coords)}
    ex = cx.expand(dk, frd, coords, path)
    points = [np.asarray(dk.nodes[int(n)], float) if int(n) in dk.nodes else coords[int(n)] for n in ids]
    index = {int(n): i for i, n in enumerate(ids)}
    # deck nodes a mass sits on that the .frd does not hold: one more point each
    extra_nodes = []
    for eid, (etype, nodes) in dk.elements.items():
        if etype == "MASS" and nodes[0] not in index:
            if nodes[0] not in ex.of_node:
                raise ReadError(f"{deck_path}: MASS element {eid} on node {nodes[0]}, which no element "
                                f"of the .frd uses")
            index[nodes[0]] = len(points)
            points.append(np.asarray(dk.nodes[nodes[0]], float))
            extra_nodes.append(nodes[0])

    groups: dict = {}
    types: dict = {}
    for eid in sorted(dk.elements):
        etype, nodes = dk.elements[eid]
        kind, _, perm = DECK_TYPES[etype]
        sec = section_of.get(eid)
        rho = _override(rho_o, eid, members)
        if eid in ex.elements:
            kind, vtk, types[eid] = ex.elements[eid]
            conn = np.array([index[int(n)] for n in vtk])
            dens = _solid_density(dk, eid, sec, rho, deck_path)
        else:
            missing = [n for n in nodes if n not in index]
            if missing:
                raise ReadError(f"{path}: node {missing[0]} of element {eid} is not in the .frd")
            conn = np.array([index[n] for n in nodes])
            if perm is not None:
                conn = conn[perm]
            if sec is None and kind != "vertex" and rho is None:
                raise ReadError(f"{deck_path}: element {eid} (set {dk.element_set.get(eid, '(none)')}) "
                                f"has no section and no density was given")
            dens = _element_density(dk, eid, etype, sec, rho, None, None, deck_path)
            types[eid] = etype
        _add_cell(groups, kind, conn, dens, eid, dk.element_set.get(eid, ""))
    blocks = _cell_blocks(groups)

    shapes = np.concatenate([_mode_shapes(path, frd, ids), np.zeros((len(frd.modes), len(extra_nodes), 3))],
                            axis=1)
    # the .frd writes the through-thickness mean at a shell node shared with a solid:
    # its own displacement is the MPC's (calculix_expanded)
    for dn, w in ex.mpc.items():
        if dn in index:
            shapes[:, index[dn]] = sum(c * shapes[:, index[k]] for k, c in w.items())
    for dn in extra_nodes:
        w = ex.mpc.get(dn) or {k: 1.0 / len(ex.of_node[dn]) for k in ex.of_node[dn]}
        shapes[:, index[dn]] = sum(c * shapes[:, index[k]] for k, c in w.items())
    freq, eig = _frequencies(frd)

    n = len(points)
    constrained = np.zeros((n, 3), dtype=bool)
    loose = []
    for node, dofs in dk.boundary.items():
        if node in index:
            for d in dofs:
                if 1 <= d <= 3:
                    constrained[index[node], d - 1] = True
        if node in ex.of_node:
            if node in ex.knots:
                if {1, 2, 3, 4, 5, 6} <= set(dofs):
                    constrained[[index[k] for k in ex.of_node[node]]] = True
            elif any(d <= 3 for d in dofs):
                loose.append(node)
    if loose:
        warnings.append(f"*BOUNDARY on translations only of shell/beam node(s) {loose[:5]}: ccx fixes the "
                        f"mean of their expanded nodes, which fe2flex's ccx-convention check does not model "
                        f"(fix the rotations too for a clamped edge)")
    dat_path = path.with_suffix(".dat")
    dat = read_dat(dat_path) if dat_path.exists() else None
    n_exp = sum(1 for k in ids if int(k) not in dk.nodes)
    note = (f"expanded route: the .frd holds ccx's expanded solids of {len(ex.elements)} shell/beam elements "
            f"({n_exp} nodes beyond the deck's), integrated as solids with their deck material's density"
            + ("" if frd.double else "; their node coordinates come from the ASCII .frd's 6 digits, so a "
               "thickness t carries an error of about 5e-6 |x| / t relative (write *NODE FILE, DOUBLE)"))
    return FEModes(points=np.array(points), blocks=blocks, shapes=shapes, frequency=freq, eigenvalue=eig,
                   mode_numbers=np.array([m.number for m in frd.modes]), source=str(path),
                   constrained=constrained, mass_normalised=True, warnings=warnings, notes=[note],
                   solver=CalculixRecord(dat=dat, deck=str(deck_path), node_ids=np.r_[ids, extra_nodes],
                                         elsets=dk.elsets, element_types=types, route="expanded",
                                         frd_binary=frd.binary, frd_double=frd.double,
                                         ccx_z=cx.ccx_rigid_vectors(ex, dk, index), knots=sorted(ex.knots),
                                         **_shell_beam_facts(dk)))


def _mode_shapes(path, frd, ids: np.ndarray, hint: str = "") -> np.ndarray:
    """(N, n, 3) displacements of the nodes ``ids`` in every DISP block of ``frd``."""
    n = len(ids)
    shapes = np.empty((len(frd.modes), n, 3))
    for k, m in enumerate(frd.modes):
        order = np.argsort(m.node_ids)
        sid = m.node_ids[order]
        pos = np.clip(np.searchsorted(sid, ids), 0, len(sid) - 1)
        bad = sid[pos] != ids
        if bad.any():
            node = int(ids[np.argmax(bad)])
            if len(sid) < n:
                raise ReadError(f"{path}: mode {m.number}: the DISP block has {len(sid)} nodes, the "
                                f"mesh {n} (no displacement for node {node})")
            raise ReadError(f"{path}: mode {m.number}: no displacement for node {node}{hint}")
        shapes[k] = m.disp[order][pos]
        if not np.all(np.isfinite(shapes[k])):
            node = int(ids[np.argmax(~np.isfinite(shapes[k]).all(axis=1))])
            raise ReadError(f"{path}: mode {m.number}: non-finite displacement at node {node}")
    return shapes


def _frequencies(frd):
    eig = np.array([np.nan if m.eigenvalue is None else m.eigenvalue for m in frd.modes])
    # 1PGK carries 7 digits, the 100CL frequency 6: use the eigenvalue where it is there
    freq = np.array([m.frequency for m in frd.modes])
    have = np.isfinite(eig)
    freq[have] = np.sqrt(np.clip(eig[have], 0.0, None)) / (2 * np.pi)
    return freq, (eig if have.all() else None)


def _read_without_deck(path, frd, rho, t_o, a_o) -> FEModes:
    """The .frd's own nodes and elements with one density for all (no deck): what the
    deck would say (C3D20 vs C3D20R, sections, *MASS, *BOUNDARY) is unknown."""
    index = {int(n): i for i, n in enumerate(frd.node_ids)}
    groups: dict = {}
    for eid in sorted(frd.elements):
        etype, nodes = frd.elements[eid]
        kind = FRD_TYPES[etype][0]
        conn = np.array([index[n] for n in nodes])
        perm = FRD_TO_VTK.get(kind)
        groups.setdefault(kind, ([], []))[0].append(conn if perm is None else conn[perm])
        groups[kind][1].append(eid)
    blocks = []
    for kind, (conn, ids) in groups.items():
        dens = rho
        if kind in ("tri3", "tri6", "quad4", "quad8"):
            if not t_o or ALL not in t_o:
                raise ReadError(f"{path}: shell element {ids[0]} ({kind}) and no deck: give thickness= / --thickness")
            dens = rho * t_o[ALL]
        elif kind in ("line2", "line3"):
            if not a_o or ALL not in a_o:
                raise ReadError(f"{path}: beam element {ids[0]} ({kind}) and no deck: give area= / --area")
            dens = rho * a_o[ALL]
        blocks.append(CellBlock(kind, np.array(conn), np.full(len(ids), dens), np.array(ids)))
    freq, eig = _frequencies(frd)
    dat_path = path.with_suffix(".dat")
    warn = (f"{path.name}: no deck, so the .frd's own elements with density {rho:g} for all: element "
            f"types (C3D20 vs C3D20R), sections, point masses and constraints are unknown (solver rules "
            f"and ccx's convention cannot be applied); give deck= / --deck for them")
    return FEModes(points=frd.coords, blocks=blocks, shapes=_mode_shapes(path, frd, frd.node_ids),
                   frequency=freq, eigenvalue=eig, mode_numbers=np.array([m.number for m in frd.modes]),
                   source=str(path), mass_normalised=True, warnings=[warn],
                   solver=CalculixRecord(dat=read_dat(dat_path) if dat_path.exists() else None, deck=None,
                                         node_ids=frd.node_ids, route="no deck", frd_binary=frd.binary,
                                         frd_double=frd.double))


def input_files(path, deck=None) -> list[Path]:
    """The files read_calculix(path, deck=deck) reads besides the .frd: the deck
    (given or beside it) with its *INCLUDEs, and the .dat beside the .frd."""
    path = Path(path)
    deck_path = Path(deck) if deck is not None else path.with_suffix(".inp")
    return [deck_path, *included_files(deck_path), path.with_suffix(".dat")]


def _register():
    from . import register
    from .calculix_crosscheck import crosscheck
    register((".frd",), read_calculix, "CalculiX .frd (+ .inp deck, + .dat)", crosscheck, input_files)


_register()


def _add_cell(groups: dict, kind: str, conn, density: float, eid: int, elset: str) -> None:
    """Collect one element into the per-kind lists (connectivity, density, id, set)."""
    g = groups.setdefault(kind, ([], [], [], []))
    g[0].append(conn)
    g[1].append(density)
    g[2].append(eid)
    g[3].append(elset)


def _cell_blocks(groups: dict) -> list:
    """The collected elements as one CellBlock per kind."""
    return [CellBlock(k, np.array(c), np.array(d), np.array(i), np.array(s, dtype=object))
            for k, (c, d, i, s) in groups.items()]
