"""A Nastran SOL 103 run (OP2, F06 or punch, with its bulk data deck) -> FEModes.

The deck gives the geometry, coordinate systems and mass (mass.py, in the deck's
units with WTMASS applied); the result file gives the eigenvectors, the
eigenvalues and what Nastran printed about the mass (results.py). Eigenvectors
come in each grid's displacement (CD) frame, Nastran's "global" system (MSC
QRG, PARAM,POST: "by default the displacements are output in the global
coordinate system; to output in the basic coordinate system, specify
PARAM,OUGCORD,BASIC"), and are turned into basic with each grid's own basis
(per point for cylindrical and spherical frames). Offset points (shell ZOFFS,
bar offsets, CONM2 offsets) move rigidly with their grid: u = u_g + theta_g x d.

Modes normalised to Nastran's mass (EIGRL/EIGR NORM=MASS, the default) are
mass-normalised in the deck's consistent mass unit (WTMASS applied); NORM=MAX
modes are not (their generalized mass is LAMA's, or the deck says NORM=MAX).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...errors import ReadError
from ...fem.mesh import FEModes
from .bdf import read_deck
from .mass import NastranMass, deck_mass
from .results import Results

#: deck names looked for beside a result file, in this order
DECK_SUFFIXES = (".bdf", ".dat", ".nas")


@dataclass
class NastranRun:
    """What the cross-check needs (the reader's opaque record, FEModes.solver).

    results: the run's printed results; mass: the deck's mass (NastranMass) with
    Nastran's rules; deck: path; vectors (N, n, 6) T1-R3 of the deck's grids
    (mass.grid_ids) in basic, deck units; mode_numbers (N,); ougcord: the PARAM
    value; unitsys: PARAM,UNITSYS or ""; grdpnt: PARAM,GRDPNT (-1 if not given);
    massless, skipped: card counts from the deck; bar_rotary_inertia: whether this
    Nastran lumps CBAR rotary inertia (bar_rule)."""

    results: Results
    mass: NastranMass
    deck: Path
    vectors: np.ndarray
    mode_numbers: np.ndarray
    ougcord: str = ""
    unitsys: str = ""
    grdpnt: int = -1
    massless: dict = field(default_factory=dict)
    skipped: dict = field(default_factory=dict)
    bar_rotary_inertia: bool = False


def bar_rule(version: str) -> bool:
    """Whether the Nastran that wrote the run lumps rho I1, rho I2 at a CBAR's ends:
    what the shipped runs show (NX 2022.1 does: satk_meffmass's RBMASSS, MPFACS and
    generalized masses come out to 8 digits only with it; Simcenter 2019 and NX 8
    do not: beam_modes' GPWG and generalized masses to 8 digits without it). Releases
    named by year from 2020 on are taken to do it; no shipped run tells 2020-2021."""
    import re
    m = re.match(r"^(?:NX|SIMCENTER)\s*(\d{4})", version.strip().upper())
    return bool(m) and int(m.group(1)) >= 2020


def find_deck(path: Path, deck) -> Path:
    """The deck given, or the one beside ``path`` with the same name (.bdf, .dat, .nas)."""
    if deck is not None:
        return Path(deck)
    for s in DECK_SUFFIXES:
        for cand in (path.with_suffix(s), path.with_suffix(s.upper())):
            if cand.exists():
                return cand
    names = ", ".join(path.with_suffix(s).name for s in DECK_SUFFIXES)
    raise ReadError(f"{path}: no bulk data deck beside it ({names}); give it with deck= / --deck (the geometry, "
                    f"properties and masses come from it)")


def _normalisation(deck, res: Results) -> bool | None:
    """True when the modes are normalised to unit generalized mass: LAMA says so, or
    (no LAMA) every EIGRL/EIGR of the deck asks NORM=MASS (its default)."""
    if res.lama is not None and res.lama.generalized_mass.size:
        gm = res.lama.generalized_mass
        return bool(np.all(np.abs(gm - 1.0) < 1e-4))
    norms = []
    for card in deck.methods.values():
        norms.append(card.word(7 if card.name == "EIGRL" else 8, "MASS"))
    if not norms:
        return None
    return all(n == "MASS" for n in norms)


def to_basic(run_vectors: np.ndarray, mass: NastranMass, deck, ougcord: str) -> np.ndarray:
    """(N, n, 6) T1-R3 in each grid's CD frame -> basic, per grid (PARAM,OUGCORD,BASIC:
    already basic). Grids whose CD is basic are left as they are (no copy when all are)."""
    if ougcord == "BASIC":
        return run_vectors
    from .coords import displacement_bases
    cds = np.array([deck.grids[int(g)].cd for g in mass.grid_ids])
    rot = np.flatnonzero((cds != 0) & (cds != -1))
    if rot.size == 0:
        return run_vectors
    B = displacement_bases(deck, mass.systems, mass.grid_ids[rot], mass.grid_x[rot])     # (k, 3, 3)
    out = np.array(run_vectors, dtype=float)
    v = out[:, rot]
    out[:, rot, :3] = np.einsum("mna,nab->mnb", v[..., :3], B)
    out[:, rot, 3:] = np.einsum("mna,nab->mnb", v[..., 3:], B)
    return out


def modes_on_grids(res: Results, mass: NastranMass, path: Path) -> np.ndarray:
    """(N, n, 6) the result's eigenvectors on the deck's grids (mass.grid_ids order);
    ReadError for a result grid the deck lacks or a massy grid with no vector."""
    ev = res.modes
    n = len(mass.grid_ids)
    pos = np.searchsorted(mass.grid_ids, ev.grid_ids)
    pos = np.clip(pos, 0, max(n - 1, 0))
    unknown = mass.grid_ids[pos] != ev.grid_ids if n else np.ones(len(ev.grid_ids), bool)
    if np.any(unknown):
        g = int(ev.grid_ids[np.argmax(unknown)])
        raise ReadError(f"{path}: grid {g} has an eigenvector but is not in the deck: is this the deck of "
                        f"this run?")
    if np.array_equal(ev.grid_ids, mass.grid_ids):
        out = ev.values                              # the usual case: every grid, in id order
    else:
        out = np.zeros((ev.n_modes, n, 6), dtype=ev.values.dtype)
        out[:, pos] = ev.values
    have = np.zeros(n, dtype=bool)
    have[pos] = True
    used = np.zeros(n, dtype=bool)
    for b in mass.blocks:
        used[mass.parent[b.connectivity.ravel()]] = True
    used[mass.lumped_grid] = True
    used |= mass.lumped_diag > 0
    missing = used & ~have
    if missing.any():
        g = int(mass.grid_ids[np.argmax(missing)])
        raise ReadError(f"{path}: no eigenvector for grid {g}, which carries mass (request DISPLACEMENT "
                        f"= ALL)")
    return out


def read_nastran(path, *, deck=None) -> FEModes:
    """Read a Nastran modal run: ``path`` an .op2, .f06 or .pch, ``deck`` its bulk
    data (default: the .bdf/.dat/.nas beside it). FEModes in the deck's units with
    WTMASS applied, points in basic (module docstring)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".op2":
        from .op2 import read_op2
        res = read_op2(path)
    elif suffix == ".f06":
        from .f06 import read_f06
        res = read_f06(path)
    elif suffix in (".pch", ".punch"):
        from .pch import read_pch
        res = read_pch(path)
    else:
        raise ReadError(f"{path}: not a Nastran result (.op2, .f06, .pch)")
    if res.modes is None or res.modes.n_modes == 0:
        raise ReadError(f"{path}: no real eigenvectors in it (a SOL 103 run with DISPLACEMENT = ALL writes them)")
    deck_path = find_deck(path, deck)
    dk = read_deck(deck_path)
    mass = deck_mass(dk, res.geometry)
    ougcord = (dk.param("OUGCORD", "") or "").upper()
    grid = modes_on_grids(res, mass, path)
    vec = to_basic(grid, mass, dk, ougcord)
    ev = res.modes
    # the grids' own vectors, then the offset points' (u_g + theta_g x d): one
    # float64 copy of the translations, the rotations as read where no point is added
    n, par = len(mass.grid_ids), mass.parent
    T, R = vec[..., :3], vec[..., 3:]
    shapes = np.empty((ev.n_modes, len(par), 3))
    shapes[:, :n] = T
    rotations = R
    if len(par) > n:
        extra = par[n:]
        shapes[:, n:] = T[:, extra] + np.cross(R[:, extra], mass.offset[n:])
        rotations = np.concatenate([R, R[:, extra]], axis=1)
    freq, eig = _frequencies(res)
    normalised = _normalisation(dk, res)
    constrained = mass.constrained[mass.parent, :3]
    notes = list(dk.notes) + list(res.notes) + list(mass.notes)
    warnings = list(mass.warnings)
    if dk.massless:
        notes.append("massless cards read past (they shape the modes, not the mass): "
                     + ", ".join(f"{k} x{v}" for k, v in sorted(dk.massless.items())))
    if dk.skipped:
        notes.append(f"{sum(dk.skipped.values())} cards not needed for the mass skipped: "
                     + ", ".join(f"{k} x{v}" for k, v in sorted(dk.skipped.items())))
    notes.append("Nastran's mass rules used by the cross-check: "
                 + "; ".join(f"{k} {v}" for k, v in sorted(mass.rules.items())))
    if normalised is False:
        notes.append("the modes are not normalised to unit generalized mass (EIGRL/EIGR NORM=MAX): "
                     "the cross-check compares the modal mass with LAMA's generalized mass")
    unitsys = (dk.param("UNITSYS", "") or "").upper()
    if unitsys:
        notes.append(f"PARAM,UNITSYS {unitsys}: the deck's unit system (give units= / --units to match)")
    run = NastranRun(results=res, mass=mass, deck=deck_path, vectors=vec, mode_numbers=ev.mode_numbers,
                     ougcord=ougcord, unitsys=unitsys, grdpnt=dk.param_int("GRDPNT", -1),
                     massless=dict(dk.massless), skipped=dict(dk.skipped),
                     bar_rotary_inertia=bar_rule(res.version))
    if len(mass.bending_grid):
        notes.append(f"CBAR rotary inertia {'is' if run.bar_rotary_inertia else 'is not'} in Nastran's lumped "
                     f"mass for this run (written by {res.version or 'an unnamed version'})")
    return FEModes(points=mass.points, blocks=mass.blocks, shapes=shapes, frequency=freq, eigenvalue=eig,
                   rotations=rotations, mode_numbers=ev.mode_numbers, source=str(path),
                   constrained=constrained, warnings=warnings, notes=notes, mass_normalised=normalised,
                   solver=run)


def _frequencies(res: Results) -> tuple[np.ndarray, np.ndarray]:
    """(frequency Hz, eigenvalue (rad/s)^2) per mode of the eigenvectors: LAMA's where
    it has the mode, else the eigenvector table's own eigenvalue."""
    ev = res.modes
    lam = np.asarray(ev.eigenvalues, dtype=float).copy()
    if res.lama is not None:
        pos = {int(m): k for k, m in enumerate(res.lama.mode)}
        for i, m in enumerate(ev.mode_numbers):
            k = pos.get(int(m))
            if k is not None:
                lam[i] = res.lama.eigenvalue[k]
    freq = np.sqrt(np.clip(lam, 0.0, None)) / (2 * np.pi)
    return freq, lam
