"""How fe2flex's figures compare with what Nastran printed (docs/theory.md §8.6):
the grid point weight generator (total mass, centre of gravity, inertia about it,
about its reference point), the real eigenvalue table (frequencies, generalized
masses) and the modal effective-mass tables (MEFFMASS's MPFACS, MEFMASS, RBMASSS;
NX's MEFF).

Each line compares like with like. fe2flex's model integrates exactly (consistent
mass); Nastran assembles its mass with its own rules (mass.py: lumped shells and
bars by default, the rigid coupling of offsets, CBEAM's torsional inertia), so the
figures that depend on the rules (inertia, generalized mass, participation) are
recomputed here with Nastran's mass matrix from the deck and Nastran's own
eigenvectors (6 dofs per grid), while total mass and centre of gravity (which any
rule that keeps each element's mass and centre gives alike) are fe2flex's own
model's. Units: GPWG (OGPWG, the F06) prints in input units, before WTMASS;
OGPWGM, LAMA, RBM0 and the MEFFMASS matrices are in mass units, after it.

Every line states its tolerance and what a difference above it means (the report
flags it and repeats it as a warning). Tolerances: 1e-6 on the total mass and centre of gravity (the
figures carry 7 or more digits), 1e-5 on everything the float32 eigenvectors of
an OP2 or the 7 printed digits of an F06 enter.
"""
from __future__ import annotations

import numpy as np

from ...fem.mesh import FEModes
from ..calculix_crosscheck import CrossCheck, mass_times

TOL_MASS = 1e-6
TOL_RULES = 1e-5


def _rigid_vectors(run, ref: np.ndarray, free: np.ndarray | None = None) -> np.ndarray:
    """(6, n, 6) the unit rigid motions (translations x y z, rotations about x y z
    through ``ref``) as grid vectors T1-R3 in basic; zero on dofs not ``free``."""
    x = run.mass.grid_x - ref
    n = len(x)
    V = np.zeros((6, n, 6))
    E = np.eye(3)
    for a in range(3):
        V[a, :, a] = 1.0
        V[3 + a, :, :3] = np.cross(E[a], x)
        V[3 + a, :, 3 + a] = 1.0
    if free is not None:
        V *= free[None].astype(float)
    return V


def nastran_mass_times(run, V: np.ndarray) -> np.ndarray:
    """M V for grid vectors V (k, n, 6) in basic (deck units): Nastran's mass matrix
    from the deck (lumped 6x6 blocks plus the consistent cells, whose points move
    rigidly with their grids) applied to each vector."""
    mass = run.mass
    V = np.asarray(V, dtype=float)
    out = np.zeros_like(V)
    out[..., :3] += mass.lumped_diag[None, :, None] * V[..., :3]
    g = mass.lumped_grid
    if g.size:
        out[:, g] += np.einsum("gab,kgb->kga", mass.lumped, V[:, g])
    g = mass.bending_grid
    if getattr(run, "bar_rotary_inertia", False) and g.size:
        out[:, g, 3:] += np.einsum("gab,kgb->kga", mass.bending, V[:, g, 3:])
    if mass.consistent:
        par, off = mass.parent, mass.offset
        k, npts = V.shape[0], len(par)
        U = V[:, par, :3] + np.cross(V[:, par, 3:], off)            # (k, npts, 3)
        fe = FEModes(mass.points, mass.consistent, np.zeros((0, npts, 3)), np.zeros(0))
        F = mass_times(fe, U.transpose(1, 0, 2).reshape(npts, 3 * k)).reshape(npts, k, 3).transpose(1, 0, 2)
        for j in range(k):
            np.add.at(out[j, :, :3], par, F[j])
            np.add.at(out[j, :, 3:], par, np.cross(off, F[j]))
    return out


def _inertia_about(MO: np.ndarray):
    """(mass, centre (3,), inertia tensor about the centre) from a rigid-body mass matrix."""
    m = MO[0, 0]
    c = np.array([MO[1, 5], MO[2, 3], MO[0, 4]]) / m      # MO[:3, 3:] = -m [c]x
    J = MO[3:, 3:] - m * (np.dot(c, c) * np.eye(3) - np.outer(c, c))
    return m, c, J


def gpwg_tensor(g) -> np.ndarray:
    """The inertia tensor about the centre of gravity in basic from a GPWG's I(S),
    which prints the products as +int x y dm (the tensor carries them negated)."""
    T = -np.asarray(g.IS, dtype=float)
    T[np.diag_indices(3)] *= -1
    return g.S.T @ T @ g.S


def _rel(a, b) -> float:
    return float(abs(a - b) / max(abs(b), 1e-300))


def _relmat(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300))


#: an informational line (fe2flex's exact model against Nastran's lumped figures):
#: their difference is the two mass rules', which no tolerance bounds
INFORMATIONAL = float("inf")
_WHY = {
    TOL_MASS: "the deck is not the run's, or a mass card reads differently here than in Nastran",
    TOL_RULES: "Nastran's mass rule for some element is not reproduced (see the note on the rules), "
               "or the deck is not the run's",
    INFORMATIONAL: "informational: fe2flex's exact integration against Nastran's lumped rules (a "
                   "discretisation difference, not an error)",
}


class _Lines:
    def __init__(self, cc: dict):
        self.cc = cc

    def add(self, name, a, b, r, tol, reason=None):
        self.cc[name] = CrossCheck(a, b, float(r), tol, reason or _WHY.get(tol, ""))


def crosscheck(fe, full, scale, s_mass: float, s_len: float, cc: dict, convention: dict) -> None:
    """Fill ``cc`` {name: CrossCheck(fe2flex, Nastran, relative difference, tolerance,
    reason)} from the run attached to ``fe`` (fe.solver, a NastranRun); ``full`` is
    fe2flex's model of all modes about the FE (basic) origin, SI; s_mass, s_len the
    deck-to-SI factors of mass and length."""
    run = fe.solver
    if run is None or not hasattr(run, "mass"):
        return
    res, lines = run.results, _Lines(cc)
    _units_said(run, s_mass, s_len, lines)
    w = run.mass.wtmass
    s_in = s_mass * s_len ** 2
    for g in res.gpwg:
        _gpwg(run, g, full, w, s_mass, s_len, s_in, lines, convention)
    if "RBM0" in res.matrices and res.matrices["RBM0"].shape == (6, 6):
        V = _rigid_vectors(run, np.zeros(3))       # RBM0: about the basic origin, all dofs
        MO = np.einsum("ina,jna->ij", V, nastran_mass_times(run, V))
        lines.add("RBM0 rigid-body mass about the origin, Nastran's rules", None, None,
                  _relmat(MO, res.matrices["RBM0"]), TOL_RULES)
    if res.lama is not None or res.matrices or fe.mass_normalised:
        _modal(run, fe, full, scale, s_mass, lines, convention)


#: Simcenter's PARAM,UNITSYS values -> (m per length unit, kg per mass unit)
UNITSYS = {"MN-MM": (1e-3, 1.0), "N-MM": (1e-3, 1e3), "N-M": (1.0, 1.0)}


def _units_said(run, s_mass: float, s_len: float, lines) -> None:
    """Where the deck states its units (PARAM,UNITSYS): the length and mass factors
    the extraction converted with against the deck's."""
    said = UNITSYS.get(run.unitsys)
    if said is None:
        return
    r = max(abs(s_len / said[0] - 1), abs(s_mass / said[1] - 1))
    lines.add(f"units against PARAM,UNITSYS {run.unitsys} (m, kg per unit)", None, None, r, 1e-12,
              f"the deck says {said[0]:g} m, {said[1]:g} kg per unit; the extraction used {s_len:g} m, "
              f"{s_mass:g} kg: give the matching units= / --units")


def _reference_point(run, g) -> np.ndarray:
    if g.reference_point > 0:
        i = np.searchsorted(run.mass.grid_ids, g.reference_point)
        if i < len(run.mass.grid_ids) and run.mass.grid_ids[i] == g.reference_point:
            return run.mass.grid_x[i]
    return np.zeros(3)


def _gpwg(run, g, full, w, s_mass, s_len, s_in, lines, convention) -> None:
    tag = "GPWG" if g.units == "input" else "GPWG (mass units)"
    f = w if g.units == "input" else 1.0               # input (weight) units -> mass units
    ref = _reference_point(run, g)
    m_ref = float(g.MO[0, 0]) * f * s_mass
    lines.add(f"{tag} total mass kg", full.mass, m_ref, _rel(full.mass, m_ref), TOL_MASS)
    size = float(np.ptp(run.mass.points, axis=0).max()) * s_len
    cog = full.first_moment / full.mass
    cog_ref = (ref + g.S.T @ g.centre_of_gravity) * s_len
    lines.add(f"{tag} centre of gravity m (/ size)", None, None,
              float(np.abs(cog - cog_ref).max() / max(size, 1e-300)), TOL_MASS)
    # inertia about the centre of gravity: Nastran's rules, then fe2flex's exact model
    V = _rigid_vectors(run, ref)
    MO = np.einsum("ina,jna->ij", V, nastran_mass_times(run, V))
    _, _, J_n = _inertia_about(MO)
    J_ref = gpwg_tensor(g) * f * s_in
    lines.add(f"{tag} inertia about CG, Nastran's rules kg m^2", float(J_n[0, 0] * s_in), float(J_ref[0, 0]),
              _relmat(J_n * s_in, J_ref), TOL_RULES)
    J_exact = full.inertia - full.mass * (np.dot(cog, cog) * np.eye(3) - np.outer(cog, cog))
    lines.add(f"{tag} inertia about CG, fe2flex's exact model", float(J_exact[0, 0]), float(J_ref[0, 0]),
              _relmat(J_exact, J_ref), INFORMATIONAL)
    lines.add(f"{tag} MO about the reference point, Nastran's rules", None, None,
              _relmat(MO, g.MO * f), TOL_RULES)
    convention.setdefault("gpwg", []).append(dict(units=g.units, reference=ref, MO_nastran=MO, MO=g.MO * f,
                                                  inertia_cg_nastran=J_n, inertia_cg=gpwg_tensor(g) * f))


def _modal(run, fe, full, scale, s_mass, lines, convention) -> None:
    res = run.results
    V = run.vectors                                    # (N, n, 6) basic, deck units
    MV = nastran_mass_times(run, V)
    m_n = np.einsum("ina,jna->ij", V, MV)             # generalized mass, Nastran's rules
    numbers = np.asarray(run.mode_numbers)
    if res.lama is not None:
        lam = res.lama
        pos = {int(m): k for k, m in enumerate(lam.mode)}
        rows = [(i, pos[int(n)]) for i, n in enumerate(numbers) if int(n) in pos]
        if rows:
            a, b = np.array(rows).T
            gm = lam.generalized_mass[b]
            lines.add("LAMA frequencies Hz", float(fe.frequency[a][-1]), float(lam.cycles[b][-1]),
                      _relmat(fe.frequency[a], lam.cycles[b]), TOL_RULES)
            lines.add("LAMA generalized mass, Nastran's rules", float(m_n[a[0], a[0]]), float(gm[0]),
                      float(np.max(np.abs(np.diag(m_n)[a] - gm) / np.abs(gm))), TOL_RULES)
            off = m_n - np.diag(np.diag(m_n))
            d = np.sqrt(np.abs(np.diag(m_n)))
            lines.add("orthogonality of the modes in Nastran's mass (max off-diag)", None, None,
                      float(np.max(np.abs(off) / np.outer(d, d))) if len(d) > 1 else 0.0, TOL_RULES)
            # fe2flex's exact modal mass in the deck's mass unit (informational)
            s = np.asarray(scale, float)[a]
            m_exact = np.diag(full.modal_mass)[a] / (s * s) / s_mass
            lines.add("LAMA generalized mass, fe2flex's exact model", float(m_exact[0]), float(gm[0]),
                      float(np.max(np.abs(m_exact - gm) / np.abs(gm))), INFORMATIONAL)
            convention.update(generalized_mass_nastran=np.diag(m_n)[a], generalized_mass=gm,
                              generalized_mass_exact=m_exact)
    elif fe.mass_normalised:
        # no LAMA (an OP2 written without it): the deck's EIGRL/EIGR asks NORM=MASS
        d = np.diag(m_n)
        lines.add("generalized mass against 1 (NORM=MASS, no LAMA), Nastran's rules", float(d.min()), 1.0,
                  float(np.abs(d - 1).max()), TOL_RULES)
        off = m_n - np.diag(d)
        lines.add("orthogonality of the modes in Nastran's mass (max off-diag)", None, None,
                  float(np.max(np.abs(off) / np.sqrt(np.outer(np.abs(d), np.abs(d))))) if len(d) > 1 else 0.0,
                  TOL_RULES)
    _meffmass(run, V, MV, m_n, lines, convention)


def _meffmass(run, V, MV, m_n, lines, convention) -> None:
    """MEFFMASS (participation factors, effective masses, rigid-body mass over the
    free dofs, about the basic origin or PARAM,GRDPNT) and NX's MEFF table."""
    mats = run.results.matrices
    if not mats:
        return
    free = ~run.mass.constrained
    ref = np.zeros(3)
    if run.grdpnt > 0:
        i = np.searchsorted(run.mass.grid_ids, run.grdpnt)
        if i < len(run.mass.grid_ids) and run.mass.grid_ids[i] == run.grdpnt:
            ref = run.mass.grid_x[i]
    D = _rigid_vectors(run, ref, free)
    L = np.einsum("ina,jna->ij", MV, D)              # (N, 6) participation factors phi^T M D
    gm = np.diag(m_n)
    meff = L ** 2 / gm[:, None]
    MD = nastran_mass_times(run, D)
    rb = np.einsum("ina,jna->ij", D, MD)
    mine = {"MPFACS": L.T, "MEFMASS": meff.T, "RBMASSS": rb, "EFMASSS": None}
    for name, ours in mine.items():
        ref_m = mats.get(name)
        if ref_m is None or ours is None or ref_m.shape != ours.shape:
            continue
        lines.add(f"MEFFMASS {name}, Nastran's rules", None, None, _relmat(ours, ref_m), TOL_RULES)
    if "MEFF" in mats:                                 # NX: modes x (T1..R3) effective masses
        ref_m = mats["MEFF"]
        if ref_m.shape == meff.shape:
            r_mass = _relmat(meff, ref_m)
            r_weight = _relmat(meff / run.mass.wtmass, ref_m)
            best = min(r_mass, r_weight)
            unit = "mass" if r_mass <= r_weight else "weight (/WTMASS)"
            lines.add(f"NX MEFF effective masses ({unit} units), Nastran's rules", None, None, best, TOL_RULES)
    convention.update(participation=L, effective_mass=meff, rigid_mass_free=rb)
