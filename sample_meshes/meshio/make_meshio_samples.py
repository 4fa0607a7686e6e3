"""Convert CalculiX samples (../calculix, real ccx 2.20 output) into the formats
meshio writes, for fe2flex's meshio input path. Run from anywhere:

    python sample_meshes/meshio/make_meshio_samples.py

Each file holds the same points, cells, mode shapes and frequencies as the .frd it
came from (read with fe2flex's CalculiX reader), in the conventions of
docs/inputs.md ("Files meshio reads"):

- bus.vtu     the free-free bus (hex20, quad8 shells, line3 beams, point masses):
              point data mode_1..mode_18, cell data density / areal_density /
              line_density / mass, field data frequency [Hz] and eigenvalue
              [(rad/s)^2] (added as VTK's own writer places <FieldData>: meshio's
              VTU writer writes none)
- bus.msh     the bus minus its point masses in Gmsh 2.2 format, with the deck's
              element sets as physical groups and the frequencies in the field
              names (mode_1_0.00067...Hz); densities go on the command line per
              set (meshio cannot read float cell data of several blocks of .msh back)
- bus.med     the bus in MED (cell data kept, frequencies in the field names)
- beam.xdmf   the hex20 cantilever (+ beam.h5): meshio's XDMF reader takes mixed
              topologies of linear cells only, so one quadratic block per file
- beam.exo    the same cantilever in Exodus II, connectivity in Exodus's own
              HEX20 order (as Cubit or SEACAS write it); Exodus through meshio
              keeps no cell data, so its density goes on the command line
              (needs the netCDF4 package; skipped without it)
"""
from __future__ import annotations

import re
import sys
import warnings
from pathlib import Path

import meshio
import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1]))

from fe2flex.fem.mesh import FEModes  # noqa: E402
from fe2flex.readers.calculix import read_calculix  # noqa: E402
from fe2flex.readers.meshio_adapter import MESHIO_TO_KIND, NATIVE_TO_VTK  # noqa: E402

CALCULIX = HERE.parent / "calculix"
KIND_TO_MESHIO = {kind: t for t, kind in MESHIO_TO_KIND.items() if t != "tetra4"}
#: the cell-data name holding CellBlock.density, by the dimension of the element
DENSITY_NAME = {3: "density", 2: "areal_density", 1: "line_density", 0: "mass"}


def mode_names(fe: FEModes, with_frequency: bool) -> list[str]:
    """mode_<k>, or mode_<k>_<f>Hz with f printed to round-trip exactly."""
    if not with_frequency:
        return [f"mode_{k}" for k in fe.mode_numbers]
    return [f"mode_{k}_{float(f)!r}Hz" for k, f in zip(fe.mode_numbers, fe.frequency)]


def to_meshio(fe: FEModes, blocks, names, cell_data=True, physical=False) -> meshio.Mesh:
    cells = [(KIND_TO_MESHIO[b.kind], b.connectivity) for b in blocks]
    point_data = dict(zip(names, fe.shapes))
    data, field = {}, {}
    if cell_data:
        for name in sorted({DENSITY_NAME[b.dimension] for b in blocks}):
            data[name] = [b.density if DENSITY_NAME[b.dimension] == name else np.zeros(len(b.density))
                          for b in blocks]
    if physical:
        set_names = sorted({str(s) for b in blocks for s in b.sets})
        tag = {name: i + 1 for i, name in enumerate(set_names)}
        tags = [np.array([tag[str(s)] for s in b.sets]) for b in blocks]
        data["gmsh:physical"] = tags
        data["gmsh:geometrical"] = tags
        dims = {str(s): b.dimension for b in blocks for s in b.sets}
        field = {name: np.array([tag[name], dims[name]]) for name in set_names}
    return meshio.Mesh(fe.points, cells, point_data=point_data, cell_data=data, field_data=field)


def add_vtu_field_data(path: Path, arrays: dict) -> None:
    """Insert <FieldData> where VTK's XML writer puts it (first child of the grid)."""
    items = "".join(
        f'<DataArray type="Float64" Name="{name}" NumberOfTuples="{len(v)}" format="ascii">'
        + " ".join(repr(float(x)) for x in v) + "</DataArray>" for name, v in arrays.items())
    text = path.read_text()
    text, n = re.subn(r"(<UnstructuredGrid>)", r"\1<FieldData>" + items + "</FieldData>", text,
                      count=1)
    assert n == 1, path
    path.write_text(text)


def write(mesh: meshio.Mesh, path: Path, **kw) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # meshio's notes on what a format drops
        mesh.write(path, **kw)
    print(f"wrote {path.relative_to(HERE)} ({path.stat().st_size} bytes)")


def main() -> None:
    bus = read_calculix(CALCULIX / "bus.frd")
    beam = read_calculix(CALCULIX / "beam_hex20r.frd")

    path = HERE / "bus.vtu"
    write(to_meshio(bus, bus.blocks, mode_names(bus, False)), path)
    fields = {"frequency": bus.frequency}
    if bus.eigenvalue is not None:
        fields["eigenvalue"] = bus.eigenvalue
    add_vtu_field_data(path, fields)

    structural = [b for b in bus.blocks if b.kind != "vertex"]
    write(to_meshio(bus, structural, mode_names(bus, True), cell_data=False, physical=True),
          HERE / "bus.msh", file_format="gmsh22")
    write(to_meshio(bus, bus.blocks, mode_names(bus, True)), HERE / "bus.med")
    write(to_meshio(beam, beam.blocks, mode_names(beam, True)), HERE / "beam.xdmf")

    try:
        import netCDF4  # noqa: F401  (meshio's Exodus I/O needs it)
    except ImportError:
        print("netCDF4 not installed: beam.exo not written")
        return
    # store HEX20 in Exodus's own order, the inverse of the Exodus -> VTK permutation
    to_native = np.argsort(NATIVE_TO_VTK["exodus"]["hex20"])
    native = [type(b)(kind=b.kind, connectivity=b.connectivity[:, to_native], density=b.density)
              for b in beam.blocks]
    write(to_meshio(beam, native, mode_names(beam, True), cell_data=False), HERE / "beam.exo")


if __name__ == "__main__":
    main()
