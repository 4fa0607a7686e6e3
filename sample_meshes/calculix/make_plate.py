#!/usr/bin/env python3
"""Write the stiff-plate decks and run ccx on them (CalculiX 2.20, `ccx` on PATH).

    python sample_meshes/calculix/make_plate.py            # decks + ccx outputs
    python sample_meshes/calculix/make_plate.py --decks    # decks only

An aluminium plate 0.55 x 0.44 x 0.012 m (7.8408 kg) centred on the origin, 8 x 6 x 1
C3D20 (full integration: on these affine bricks ccx's 3x3x3 mass rule is exact, so
ccx's mass matrix, fe2flex's and the one Exudyn is given are one matrix), in two
supports:

- ``plate_free``: free-free, 14 modes (6 rigid, then 8 elastic from 162 to 781 Hz);
- ``plate_hub_clamped``: the nodes of the central 2 x 2 elements (|x| <= 0.06875,
  |y| <= 0.0733 m) fixed: the plate's cantilevered modes about a rigid hub, 8 modes
  from 223 to 792 Hz, with L and S non-zero (they couple to the platform linearly).

A few high modes that are an explicit integrator's stability limit (issue 8, item 6):
``plate_matrix_deck`` writes the same mesh with ``*FREQUENCY, SOLVER=MATRIXSTORAGE``
so that ccx stores its stiffness and mass matrices (JOB.sti, JOB.mas: "row column
value" of the upper triangle, 1-based over the dofs JOB.dof lists as node.direction),
which is what benchmarks/bench_peers.py hands to Exudyn's FEM interface (the files are
1.5 MB each, so they are made there, not kept here).
"""
from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from make_samples import Nodes, element_card, hex20_block, nset_card, run_jobs  # noqa: E402

#: plate size (m) and mesh
SIZE = (0.55, 0.44, 0.012)
CELLS = (8, 6, 1)
#: half-widths of the clamped hub patch (m): the central 2 x 2 elements
HUB = (0.06875, 0.07333333334)


def _mesh():
    nodes = Nodes()
    a, b, t = SIZE
    cells = hex20_block(nodes, (-a / 2, -b / 2, -t / 2), (a / 2, b / 2, t / 2), CELLS)
    el, _ = element_card("C3D20", "PLATE", cells, 1)
    hub = [i + 1 for i, p in enumerate(nodes.xyz) if abs(p[0]) <= HUB[0] and abs(p[1]) <= HUB[1]]
    return nodes.card() + el + nset_card("HUB", hub)


def plate_deck(heading: str, clamped: bool, step: str) -> str:
    """The plate's deck with ``step`` (a *STEP ... *END STEP block)."""
    return ("*HEADING\n" + heading + "\n" + _mesh()
            + "*MATERIAL, NAME=AL\n*ELASTIC\n70e9, 0.33\n*DENSITY\n2700.\n"
            "*SOLID SECTION, ELSET=PLATE, MATERIAL=AL\n"
            + ("*BOUNDARY\nHUB, 1, 3\n" if clamped else "") + step)


def _frequency_step(n_modes: int) -> str:
    return (f"*STEP\n*FREQUENCY\n{n_modes}\n*NODE FILE, DOUBLE\nU\n"
            "*EL PRINT, ELSET=PLATE, TOTALS=ONLY\nEMAS\n*END STEP\n")


def plate_matrix_deck(clamped: bool = False) -> str:
    """The plate with ccx storing its stiffness and mass matrices instead of solving."""
    return plate_deck("fe2flex stiff plate: stiffness and mass matrices (SOLVER=MATRIXSTORAGE)", clamped,
                      "*STEP\n*FREQUENCY, SOLVER=MATRIXSTORAGE\n1\n*END STEP\n")


def decks() -> dict[str, str]:
    return {"plate_free": plate_deck("fe2flex sample: free-free C3D20 plate, 8 elastic modes to 781 Hz, SI",
                                     False, _frequency_step(14)),
            "plate_hub_clamped": plate_deck("fe2flex sample: the C3D20 plate clamped on its central hub, "
                                            "8 modes to 792 Hz, SI", True, _frequency_step(8))}


def main(argv):
    jobs = decks()
    for name, deck in jobs.items():
        (HERE / f"{name}.inp").write_text(deck)
    if "--decks" in argv:
        return 0
    return run_jobs(jobs)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
