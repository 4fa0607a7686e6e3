#!/usr/bin/env python3
"""Write the CalculiX sample decks and run ccx on them (CalculiX 2.20, `ccx` on PATH).

    python sample_meshes/calculix/make_samples.py            # decks + ccx outputs
    python sample_meshes/calculix/make_samples.py --decks    # decks only

Every sample is a *FREQUENCY step with mass-normalised modes (ccx's default),
*NODE FILE U (shells and beams with OUTPUT=2D so the .frd holds the deck's own
elements and nodes; the *_expanded jobs without it, ccx's default, so the .frd
holds the expanded solids) and *EL PRINT EMAS totals. See README.md beside this file.
"""
from __future__ import annotations

import itertools
import shutil
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


class Nodes:
    """Node numbering by position: the same point always gets the same number,
    so blocks, shells and beams built separately share their nodes."""

    def __init__(self):
        self.ids: dict[tuple, int] = {}
        self.xyz: list[tuple] = []

    def __call__(self, x, y, z) -> int:
        key = (round(x, 9), round(y, 9), round(z, 9))
        if key not in self.ids:
            self.xyz.append(key)
            self.ids[key] = len(self.xyz)
        return self.ids[key]

    def card(self) -> str:
        return "*NODE\n" + "".join(f"{i + 1}, {x:.10g}, {y:.10g}, {z:.10g}\n"
                                   for i, (x, y, z) in enumerate(self.xyz))


def _lin(a, b, n):
    return [a + (b - a) * k / n for k in range(n + 1)]


def hex20_block(nodes, lo, hi, n):
    """C3D20 connectivity (Abaqus order) of a structured block lo..hi with n=(nx,ny,nz) cells."""
    xs, ys, zs = (_lin(lo[d], hi[d], 2 * n[d]) for d in range(3))
    # corner and mid-edge offsets in half-cells, Abaqus/ccx C3D20 order
    corners = [(0, 0, 0), (2, 0, 0), (2, 2, 0), (0, 2, 0), (0, 0, 2), (2, 0, 2), (2, 2, 2), (0, 2, 2)]
    mids = [(1, 0, 0), (2, 1, 0), (1, 2, 0), (0, 1, 0), (1, 0, 2), (2, 1, 2), (1, 2, 2), (0, 1, 2),
            (0, 0, 1), (2, 0, 1), (2, 2, 1), (0, 2, 1)]
    cells = []
    for i, j, k in itertools.product(range(n[0]), range(n[1]), range(n[2])):
        cells.append([nodes(xs[2 * i + a], ys[2 * j + b], zs[2 * k + c]) for a, b, c in corners + mids])
    return cells


def tet10_block(nodes, lo, hi, n):
    """C3D10 connectivity: each hex cell of a structured block split into six tets (Kuhn)."""
    h = [(hi[d] - lo[d]) / n[d] for d in range(3)]
    cells = []
    for i, j, k in itertools.product(range(n[0]), range(n[1]), range(n[2])):
        base = (lo[0] + i * h[0], lo[1] + j * h[1], lo[2] + k * h[2])
        for perm in itertools.permutations(range(3)):
            v = [(0, 0, 0)]
            p = [0, 0, 0]
            for a in perm:
                p[a] = 1
                v.append(tuple(p))
            e1, e2, e3 = ([v[m][d] - v[0][d] for d in range(3)] for m in (1, 2, 3))
            det = (e1[0] * (e2[1] * e3[2] - e2[2] * e3[1]) - e1[1] * (e2[0] * e3[2] - e2[2] * e3[0])
                   + e1[2] * (e2[0] * e3[1] - e2[1] * e3[0]))
            if det < 0:
                v[1], v[2] = v[2], v[1]
            pts = [tuple(base[d] + h[d] * c[d] for d in range(3)) for c in v]
            mid = lambda a, b: tuple((pts[a][d] + pts[b][d]) / 2 for d in range(3))  # noqa: E731
            allp = pts + [mid(0, 1), mid(1, 2), mid(2, 0), mid(0, 3), mid(1, 3), mid(2, 3)]
            cells.append([nodes(*q) for q in allp])
    return cells


def s8_grid(nodes, origin, du, dv, nu, nv):
    """S8R connectivity on the parallelogram origin + s du + t dv, s,t in [0,1]."""
    P = lambda s, t: tuple(origin[d] + s * du[d] + t * dv[d] for d in range(3))  # noqa: E731
    cells = []
    for i, j in itertools.product(range(nu), range(nv)):
        s0, s1, t0, t1 = i / nu, (i + 1) / nu, j / nv, (j + 1) / nv
        sm, tm = (s0 + s1) / 2, (t0 + t1) / 2
        pts = [P(s0, t0), P(s1, t0), P(s1, t1), P(s0, t1), P(sm, t0), P(s1, tm), P(sm, t1), P(s0, tm)]
        cells.append([nodes(*q) for q in pts])
    return cells


def b32_line(nodes, a, b, n):
    """B32 connectivity (end, middle, end) along the segment a-b with n elements."""
    P = lambda s: tuple(a[d] + s * (b[d] - a[d]) for d in range(3))  # noqa: E731
    return [[nodes(*P(i / n)), nodes(*P((i + 0.5) / n)), nodes(*P((i + 1) / n))] for i in range(n)]


def element_card(etype, elset, cells, first):
    lines = [f"*ELEMENT, TYPE={etype}, ELSET={elset}"]
    for e, c in enumerate(cells):
        ids = [str(first + e)] + [str(x) for x in c]
        # ccx reads at most 16 entries a line: continue on the next one
        lines.append(", ".join(ids[:16]) + ("," if len(ids) > 16 else ""))
        if len(ids) > 16:
            lines.append(", ".join(ids[16:]))
    return "\n".join(lines) + "\n", first + len(cells)


def nset_card(name, ids):
    ids = sorted(set(ids))
    rows = [", ".join(str(i) for i in ids[k:k + 12]) for k in range(0, len(ids), 12)]
    return f"*NSET, NSET={name}\n" + ",\n".join(rows) + "\n"


def step(n_modes, elsets, double=False, shells=False):
    opts = ", OUTPUT=2D" if shells else ""
    opts += ", DOUBLE" if double else ""
    return (f"*STEP\n*FREQUENCY\n{n_modes}\n*NODE FILE{opts}\nU\n"
            f"*EL PRINT, ELSET={elsets}, TOTALS=ONLY\nEMAS\n*END STEP\n")


def beam_hex20r():
    """(a) Cantilever steel beam 1.0 x 0.1 x 0.1 m, C3D20R 10x2x2, clamped at x = 0; SI units."""
    nodes = Nodes()
    cells = hex20_block(nodes, (0, 0, 0), (1.0, 0.1, 0.1), (10, 2, 2))
    el, _ = element_card("C3D20R", "BEAM", cells, 1)
    clamp = [i + 1 for i, p in enumerate(nodes.xyz) if abs(p[0]) < 1e-12]
    mesh = ("** cantilever beam mesh, SI units (m, kg, s)\n" + nodes.card() + el + nset_card("CLAMP", clamp))
    common = ("*MATERIAL, NAME=STEEL\n*ELASTIC\n210e9, 0.3\n*DENSITY\n7850.\n"
              "*SOLID SECTION, ELSET=BEAM, MATERIAL=STEEL\n*BOUNDARY\nCLAMP, 1, 3\n")
    (HERE / "beam_hex20r_mesh.inc").write_text(mesh)
    for name, double in (("beam_hex20r", False), ("beam_hex20r_double", True)):
        (HERE / f"{name}.inp").write_text(
            f"*HEADING\nfe2flex sample (a): clamped C3D20R beam{' (double-precision binary .frd)' if double else ''}\n"
            "*INCLUDE, INPUT=beam_hex20r_mesh.inc\n" + common + step(12, "BEAM", double))
    return ["beam_hex20r", "beam_hex20r_double"]


def panel_s8r():
    """(b) Aluminium panel 600 x 400 x 2 mm, S8R 6x4, offset from the origin, clamped on x = 500 mm; mm-t-s."""
    nodes = Nodes()
    cells = s8_grid(nodes, (500.0, 200.0, 300.0), (600.0, 0.0, 0.0), (0.0, 400.0, 0.0), 6, 4)
    el, _ = element_card("S8R", "PANEL", cells, 1)
    clamp = [i + 1 for i, p in enumerate(nodes.xyz) if abs(p[0] - 500.0) < 1e-9]
    deck = ("*HEADING\nfe2flex sample (b): offset S8R panel, units mm-t-s (mm, tonne, s, N, MPa)\n"
            + nodes.card() + el + nset_card("ROOT", clamp)
            + "*MATERIAL, NAME=AL\n*ELASTIC\n70000., 0.33\n*DENSITY\n2.7e-9\n"
            "*SHELL SECTION, ELSET=PANEL, MATERIAL=AL\n2.0\n*BOUNDARY\nROOT, 1, 6\n"
            + step(12, "PANEL", shells=True))
    (HERE / "panel_s8r.inp").write_text(deck)
    # ccx's default output: the expanded C3D20R solids, double precision
    expanded = deck.replace("*NODE FILE, OUTPUT=2D", "*NODE FILE, DOUBLE").replace(
        "offset S8R panel,", "offset S8R panel, default (expanded) double-precision output,")
    (HERE / "panel_s8r_expanded.inp").write_text(expanded)
    return ["panel_s8r", "panel_s8r_expanded"]


def block_tet10():
    """(b') Aluminium plate 600 x 400 x 20 mm, C3D10 (6x4x1 cells split in six), clamped on x = 500 mm; mm-t-s."""
    nodes = Nodes()
    cells = tet10_block(nodes, (500.0, 200.0, 290.0), (1100.0, 600.0, 310.0), (6, 4, 1))
    el, _ = element_card("C3D10", "PLATE", cells, 1)
    clamp = [i + 1 for i, p in enumerate(nodes.xyz) if abs(p[0] - 500.0) < 1e-9]
    deck = ("*HEADING\nfe2flex sample (b'): offset C3D10 plate, units mm-t-s\n"
            + nodes.card() + el + nset_card("ROOT", clamp)
            + "*MATERIAL, NAME=AL\n*ELASTIC\n70000., 0.33\n*DENSITY\n2.7e-9\n"
            "*SOLID SECTION, ELSET=PLATE, MATERIAL=AL\n*BOUNDARY\nROOT, 1, 3\n" + step(10, "PLATE"))
    (HERE / "block_tet10.inp").write_text(deck)
    return ["block_tet10"]


def wedge15_block(nodes, lo, hi, n):
    """C3D15 connectivity (Abaqus order: bottom triangle 1-3 counter-clockwise seen from
    the top one 4-6, then bottom edges 1-2, 2-3, 3-1, top edges, vertical edges): each
    hex cell of a structured block lo..hi, n = (nx, ny, nz), split into two wedges."""
    h = [(hi[d] - lo[d]) / n[d] for d in range(3)]
    cells = []
    for i, j, k in itertools.product(range(n[0]), range(n[1]), range(n[2])):
        x0, y0, z0 = lo[0] + i * h[0], lo[1] + j * h[1], lo[2] + k * h[2]
        quad = [(x0, y0), (x0 + h[0], y0), (x0 + h[0], y0 + h[1]), (x0, y0 + h[1])]
        for tri in ((quad[0], quad[1], quad[2]), (quad[0], quad[2], quad[3])):
            bot = [(x, y, z0) for x, y in tri]
            top = [(x, y, z0 + h[2]) for x, y in tri]
            mid = lambda a, b: tuple((a[d] + b[d]) / 2 for d in range(3))  # noqa: E731
            pts = (bot + top + [mid(bot[a], bot[(a + 1) % 3]) for a in range(3)]
                   + [mid(top[a], top[(a + 1) % 3]) for a in range(3)]
                   + [mid(bot[a], top[a]) for a in range(3)])
            cells.append([nodes(*q) for q in pts])
    return cells


def plate_c3d15():
    """(d) Steel cantilever plate 0.6 x 0.4 x 0.02 m of C3D15 wedges (6x4x1 hexes split in
    two), clamped at x = 0; SI. 37.68 kg, centre (0.3, 0.2, 0.01)."""
    nodes = Nodes()
    cells = wedge15_block(nodes, (0.0, 0.0, 0.0), (0.6, 0.4, 0.02), (6, 4, 1))
    el, _ = element_card("C3D15", "PLATE", cells, 1)
    clamp = [i + 1 for i, p in enumerate(nodes.xyz) if abs(p[0]) < 1e-12]
    deck = ("*HEADING\nfe2flex sample (d): clamped C3D15 wedge plate, SI\n"
            + nodes.card() + el + nset_card("ROOT", clamp)
            + "*MATERIAL, NAME=STEEL\n*ELASTIC\n210e9, 0.3\n*DENSITY\n7850.\n"
            "*SOLID SECTION, ELSET=PLATE, MATERIAL=STEEL\n*BOUNDARY\nROOT, 1, 3\n" + step(10, "PLATE"))
    (HERE / "plate_c3d15.inp").write_text(deck)
    return ["plate_c3d15"]


def bus_deck(heading, double=False, clamped=False, n_modes=18, output_2d=True):
    """(c) Spacecraft-like bus, SI: a C3D20 core 1.0 x 1.0 x 1.2 m, two S8R solar panels
    (1.0 x 2.5 m, one on the top face reaching out in +y, one on the bottom face reaching
    out in -y; each shares its first rows of nodes with the core face), a B32R boom of
    square section along +x rooted on the top face, point masses (*MASS) for two
    instruments and a boom-tip magnetometer. Free-free, or (clamped) with every node of
    the core fixed: the appendages' cantilevered modes relative to a rigid hub.

    Dimensions and densities make every figure ccx prints for the set STRUCT an exact
    short decimal (7 printed digits lose nothing): core 300 kg, panels 2 x 44.6 kg
    (1784 kg/m^3 x 0.01 m), boom 10.8 kg (0.04 x 0.04 m, 2700 kg/m^3, 2.5 m), so
    400 kg in all with its centre at (8.1/400, 0, 6.48/400) = (0.02025, 0, 0.0162) m."""
    nodes = Nodes()
    box = hex20_block(nodes, (-0.5, -0.5, -0.6), (0.5, 0.5, 0.6), (2, 2, 2))
    core_nodes = sorted({n for c in box for n in c})
    top = s8_grid(nodes, (-0.5, 0.0, 0.6), (1.0, 0.0, 0.0), (0.0, 2.5, 0.0), 2, 5)
    bot = s8_grid(nodes, (-0.5, 0.0, -0.6), (1.0, 0.0, 0.0), (0.0, -2.5, 0.0), 2, 5)
    # the boom's first two elements lie along the top panel's root line on the box face
    # and share its nodes: a boom meeting the structure at one node is a free joint in
    # ccx (its rotation about its own axis has no stiffness: a seventh zero mode)
    boom = b32_line(nodes, (-0.5, 0.0, 0.6), (2.0, 0.0, 0.6), 5)
    text, nxt = element_card("C3D20", "BUS", box, 1)
    t2, nxt = element_card("S8R", "PANEL_TOP", top, nxt)
    t3, nxt = element_card("S8R", "PANEL_BOT", bot, nxt)
    t4, nxt = element_card("B32R", "BOOM", boom, nxt)
    mass_nodes = [nodes(0.5, 0.5, -0.6), nodes(-0.5, -0.5, 0.0)]
    t5, nxt = element_card("MASS", "INSTR", [[n] for n in mass_nodes], nxt)
    t6, nxt = element_card("MASS", "TIPMASS", [[nodes(2.0, 0.0, 0.6)]], nxt)
    # the shells' and the boom's nodes on the core get their rotations fixed too, so
    # ccx ties their expanded nodes rigidly to them (a *BOUNDARY on translations alone
    # leaves the expanded nodes free to move about a fixed mid node)
    shared = sorted(set(core_nodes) & {n for c in top + bot + boom for n in c})
    support = (nset_card("CORE", core_nodes) + nset_card("ROOTS", shared)
               + "*BOUNDARY\nCORE, 1, 3\nROOTS, 4, 6\n") if clamped else ""
    return ("*HEADING\n" + heading + "\n"
            + nodes.card() + text + t2 + t3 + t4 + t5 + t6
            + "*ELSET, ELSET=PANELS\nPANEL_TOP, PANEL_BOT\n"
            "*ELSET, ELSET=STRUCT\nBUS, PANELS, BOOM\n"
            "*MATERIAL, NAME=CORE\n*ELASTIC\n20e9, 0.3\n*DENSITY\n250.\n"
            "*MATERIAL, NAME=CFRP\n*ELASTIC\n60e9, 0.3\n*DENSITY\n1784.\n"
            "*MATERIAL, NAME=AL\n*ELASTIC\n70e9, 0.33\n*DENSITY\n2700.\n"
            "*SOLID SECTION, ELSET=BUS, MATERIAL=CORE\n"
            "*SHELL SECTION, ELSET=PANELS, MATERIAL=CFRP\n0.01\n"
            "*BEAM SECTION, ELSET=BOOM, MATERIAL=AL, SECTION=RECT\n0.04, 0.04\n0., 0., 1.\n"
            "*MASS, ELSET=INSTR\n20.\n*MASS, ELSET=TIPMASS\n2.\n" + support
            + step(n_modes, "STRUCT", double=double, shells=output_2d))


def bus():
    jobs = {"bus": bus_deck("fe2flex sample (c): free-free bus with two solar panels, a boom and point masses, SI"),
            "bus_double": bus_deck("fe2flex sample (c): the bus with a double-precision binary .frd", double=True),
            "bus_hub_clamped": bus_deck("fe2flex sample (c'): the bus with its core clamped (appendage modes "
                                        "relative to a rigid hub), double-precision .frd",
                                        double=True, clamped=True, n_modes=12),
            "bus_expanded": bus_deck("fe2flex sample (c): the bus, ccx's default (expanded 3-D) output, "
                                     "double precision", double=True, output_2d=False),
            "bus_hub_clamped_expanded": bus_deck("fe2flex sample (c'): the hub-clamped bus, ccx's default "
                                                 "(expanded 3-D) output, double precision",
                                                 double=True, clamped=True, n_modes=12, output_2d=False)}
    for name, deck in jobs.items():
        (HERE / f"{name}.inp").write_text(deck)
    return list(jobs)


def main(argv):
    jobs = beam_hex20r() + panel_s8r() + block_tet10() + bus() + plate_c3d15()
    if "--decks" in argv:
        return 0
    return run_jobs(jobs)


def run_jobs(jobs, cwd: Path = HERE) -> int:
    """Run ccx on each job in cwd (run_job); 0 when all ran, else 1 (the reason on stderr)."""
    ccx = shutil.which("ccx")
    if ccx is None:
        print("ccx not found on PATH (Debian: apt-get install calculix-ccx)", file=sys.stderr)
        return 1
    ok = all(run_job(ccx, job, cwd) for job in jobs)
    (cwd / "spooles.out").unlink(missing_ok=True)
    return 0 if ok else 1


def run_job(ccx: str, job: str, cwd: Path = HERE) -> bool:
    """ccx -i JOB in cwd (default: this directory); its scratch files removed.
    False (ccx's output's tail on stderr) when it failed."""
    r = subprocess.run([ccx, "-i", job], cwd=cwd, capture_output=True, text=True)
    if r.returncode != 0 or "*ERROR" in r.stdout:
        print(r.stdout[-2000:], file=sys.stderr)
        return False
    for ext in (".sta", ".cvg", ".12d"):
        (cwd / f"{job}{ext}").unlink(missing_ok=True)
    print(f"{job}: {(cwd / (job + '.frd')).stat().st_size} bytes .frd")
    return True


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
