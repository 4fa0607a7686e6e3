"""ccx's default output of shells and beams: the expanded 3-D solids in the .frd.

Without ``*NODE FILE, OUTPUT=2D`` ccx 2.20 writes, for every shell (S3/S6/S4R/S8/S8R)
and beam (B31R/B32/B32R) of the deck, the solid it expanded it into (C3D6/C3D15/
C3D8R/C3D20/C3D20R), under the deck element's number and on new node numbers beyond
the deck's. That solid is what ccx's mass matrix is made of (the modes are
mass-normalised in it to 1e-13), so it is integrated as a solid: the deck element's
material density (kg/m^3: thickness and area are in the geometry), its element set,
ccx's rule of the expanded type. What ccx does around the expansion (gen3delem.f,
and measured on the samples, tests/test_extract_vs_ccx.py):

- a node of a shell that is also a node of a solid is tied by the MPC
  u_bottom + u_top = 2 u_node (a beam's: the mean of its four section corners);
  the .frd, however, writes at such a node the through-thickness (Simpson) mean of
  the expanded nodes, not the node's own displacement, so that is rebuilt from the
  MPC here (else the modal mass is off by 1e-5 on the free-free bus);
- a node where expansions meet (beam and shell, shells at an angle) or whose
  rotations are constrained becomes a "knot": its expanded nodes follow it as a
  rigid body through a rotation node (rigidmpc.f); ccx's participation factors
  set the unit rigid-body vector on every active dof, the rotation node's too, so
  at a knot's expanded nodes ccx's "translation" vector also rotates (e_a x r);
  that is reproduced for the ccx-convention cross-check (``ccx_z``);
- a *MASS on an expanded node (not in the .frd) sits on the deck node, whose
  displacement is the same MPC mean (beam: the four corners; a knot: the mean of
  its expanded nodes, which is the reference node's for a symmetric section);
- a *BOUNDARY on translations and rotations of a knot fixes its expanded nodes.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ReadError
from .calculix_frd import FRD_TO_VTK, FRD_TYPES
from .calculix_inp import DECK_TYPES

#: deck shell/beam type -> (frd kind of ccx's expanded solid, its ccx type name)
EXPANDED = {
    "S8R": ("hex20", "C3D20R"), "S8": ("hex20", "C3D20"), "S6": ("wedge15", "C3D15"),
    "S4R": ("hex8", "C3D8R"), "S3": ("wedge6", "C3D6"),
    "B32R": ("hex20", "C3D20R"), "B32": ("hex20", "C3D20"), "B31R": ("hex8", "C3D8R"),
}
#: types ccx expands into C3D8I, whose incompatible modes the .frd does not hold
EXPANDED_INCOMPATIBLE = {"S4": "C3D8I", "B31": "C3D8I"}
SHELL_BEAM_KINDS = ("tri3", "tri6", "quad4", "quad8", "quad9", "line2", "line3")


@dataclass
class Expansion:
    """How the .frd's expanded solids relate to the deck.

    elements {deck eid: (frd kind, VTK-ordered frd node ids, ccx type name)};
    of_node {deck node: sorted frd node ids it was expanded into};
    offset {frd node id: (deck node, offset (3,) from it)}; knots: deck nodes
    ccx made rigid knots; mpc {deck node: ({frd node id: weight}) its displacement
    is, for a non-knot node}."""

    elements: dict = field(default_factory=dict)
    of_node: dict = field(default_factory=dict)
    offset: dict = field(default_factory=dict)
    knots: set = field(default_factory=set)
    mpc: dict = field(default_factory=dict)


def shell_beam_elements(deck) -> dict:
    return {e: (t, n) for e, (t, n) in deck.elements.items() if DECK_TYPES[t][0] in SHELL_BEAM_KINDS}


def detect(deck, frd, where) -> bool:
    """True when the .frd holds ccx's expansion of the deck's shells/beams (their
    numbers with 3-D element types and nodes beyond the deck's), False when it
    holds the deck's own (OUTPUT=2D) or there are none; mixed is an error."""
    sb = shell_beam_elements(deck)
    if not sb:
        return False
    solid = [e for e in sb if e in frd.elements and FRD_TYPES[frd.elements[e][0]][0] not in SHELL_BEAM_KINDS]
    if not solid:
        return False
    if len(solid) != len(sb):
        other = next(e for e in sb if e not in solid)
        raise ReadError(f"{where}: shell/beam element {other} is not expanded in the .frd but element "
                        f"{solid[0]} is: is the deck the one of this .frd?")
    for e in solid:
        etype = sb[e][0]
        if etype in EXPANDED_INCOMPATIBLE:
            raise ReadError(f"{where}: {etype} element {e} is expanded by ccx into {EXPANDED_INCOMPATIBLE[etype]}, "
                            f"whose incompatible modes the .frd does not hold: write the .frd with "
                            f"*NODE FILE, OUTPUT=2D, or use {etype}R")
        kind = FRD_TYPES[frd.elements[e][0]][0]
        if etype not in EXPANDED or EXPANDED[etype][0] != kind:
            raise ReadError(f"{where}: element {e} ({etype}) is a {kind} in the .frd; ccx expands "
                            f"{etype} into {EXPANDED.get(etype, ('?',))[0]}: is the deck the one of this .frd?")
    if not any(n not in deck.nodes for n in frd.elements[solid[0]][1]):
        raise ReadError(f"{where}: element {solid[0]} is a solid in the .frd on the deck's own nodes: "
                        f"not ccx's expansion of the deck's {sb[solid[0]][0]}")
    return True


def expand(deck, frd, coords: dict, where) -> Expansion:
    """The Expansion of the deck's shells/beams in ``frd`` (detect() said so).
    coords {frd node id: (3,)}: the .frd's node coordinates."""
    ex = Expansion()
    per_element_count: dict = {}
    beam_nodes = set()
    for eid, (etype, dnodes) in shell_beam_elements(deck).items():
        ftype, fnodes = frd.elements[eid]
        kind = FRD_TYPES[ftype][0]
        fn = np.asarray(fnodes)
        perm = FRD_TO_VTK.get(kind)
        vtk = fn[perm] if perm is not None else fn
        ex.elements[eid] = (kind, vtk, EXPANDED[etype][1])
        D = np.array([deck.nodes[n] for n in dnodes])
        if DECK_TYPES[etype][0].startswith("line"):
            beam_nodes.update(dnodes)
        count: dict = {}
        for k in vtk:
            x = np.asarray(coords[int(k)])
            j = int(np.argmin(np.linalg.norm(D - x, axis=1)))
            dn = dnodes[j]
            if int(k) in ex.offset and ex.offset[int(k)][0] != dn:
                raise ReadError(f"{where}: expanded node {k} lies nearest to deck node {dn} in element "
                                f"{eid} but to {ex.offset[int(k)][0]} in another: elements thinner than their "
                                f"section? cannot map ccx's expansion")
            ex.offset[int(k)] = (dn, x - D[j])
            ex.of_node.setdefault(dn, set()).add(int(k))
            count[dn] = count.get(dn, 0) + 1
        for dn, c in count.items():
            per_element_count[dn] = max(per_element_count.get(dn, 0), c)
    for dn, nodes in ex.of_node.items():
        ex.of_node[dn] = sorted(nodes)
        rot_bc = any(d > 3 for d in deck.boundary.get(dn, ()))
        if len(nodes) > per_element_count[dn] or rot_bc:
            ex.knots.add(dn)
            continue
        off = np.array([np.linalg.norm(ex.offset[k][1]) for k in ex.of_node[dn]])
        if dn in beam_nodes:   # the four section corners (the farthest from the axis)
            sel = np.argsort(-off)[:4]
        else:                  # bottom and top, not the mid-layer node
            sel = np.flatnonzero(off > 0.25 * off.max())
        ex.mpc[dn] = {ex.of_node[dn][i]: 1.0 / len(sel) for i in sel}
    return ex


def ccx_rigid_vectors(ex: Expansion, deck, index: dict):
    """The rows of ccx's unit rigid-body vectors at the knots' expanded nodes
    (see the module docstring): (rows (m,), Zt (m,3,3), Zr (m,3,3)) with Zt[k, a]
    the vector ccx puts at node k for "translation a", Zr[k, a] for "rotation
    about axis a through the origin". The rotation node has coordinates 0 (ccx
    leaves them unset), so for a rotation its contribution is nil."""
    rows, Zt, Zr = [], [], []
    E = np.eye(3)
    for dn in sorted(ex.knots):
        bc = deck.boundary.get(dn, set())
        tfree = np.array([d not in bc for d in (1, 2, 3)], dtype=float)
        rfree = np.array([d not in bc for d in (4, 5, 6)], dtype=float)
        xr = np.asarray(deck.nodes[dn], dtype=float)
        for k in ex.of_node[dn]:
            r = ex.offset[k][1]
            rows.append(index[k])
            Zt.append(np.array([tfree[a] * E[a] + rfree[a] * np.cross(E[a], r) for a in range(3)]))
            Zr.append(np.array([np.cross(E[a], xr) * tfree for a in range(3)]))
    if not rows:
        return None
    return np.array(rows), np.array(Zt), np.array(Zr)
