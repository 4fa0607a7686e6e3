"""read_meshio: meshes with modes written by meshio (or by hand in a format's own
node order) read back as the FEModes they were made from."""
from __future__ import annotations

import warnings
from pathlib import Path

import meshio
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fe2flex.errors import ParameterError, ReadError
from fe2flex.fem.mesh import CELL_KINDS
from fe2flex.readers import meshio_adapter
from fe2flex.readers.meshio_adapter import MESHIO_TO_KIND, MODE_NAME, read_meshio

# VTK's quadratic hexahedron (vtkQuadraticHexahedron docs): mid-edge nodes 8..19 lie
# on the edges (0,1),(1,2),(2,3),(3,0),(4,5),(5,6),(6,7),(7,4),(0,4),(1,5),(2,6),(3,7).
VTK_HEX20_EDGES = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4),
                   (0, 4), (1, 5), (2, 6), (3, 7)]
UNIT_HEX_CORNERS = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
                             [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], dtype=float)


def _write(path, mesh, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mesh.write(path, **kw)


def _hex20_points():
    """A unit hex20 in VTK order: corners, then the mid-edge nodes."""
    mids = [0.5 * (UNIT_HEX_CORNERS[a] + UNIT_HEX_CORNERS[b]) for a, b in VTK_HEX20_EDGES]
    return np.vstack([UNIT_HEX_CORNERS, mids])


def _sample_mesh():
    """hex20 + tet10 + quad4 shell + line2 beam + one point mass, two modes,
    cell data density / areal_density / line_density / mass."""
    hexp = _hex20_points()
    tet = np.array([[2, 0, 0], [3, 0, 0], [2, 1, 0], [2, 0, 1]], dtype=float)
    tet_edges = [(0, 1), (1, 2), (2, 0), (0, 3), (1, 3), (2, 3)]
    tetp = np.vstack([tet, [0.5 * (tet[a] + tet[b]) for a, b in tet_edges]])
    extra = np.array([[0, 0, 2], [1, 0, 2], [1, 1, 2], [0, 1, 2], [5, 0, 0]], dtype=float)
    points = np.vstack([hexp, tetp, extra])
    n = len(points)
    cells = [("hexahedron20", np.arange(20)[None]), ("tetra10", 20 + np.arange(10)[None]),
             ("quad", np.array([[30, 31, 32, 33]])), ("line", np.array([[6, 30]])),
             ("vertex", np.array([[34]]))]
    rng = np.random.default_rng(3)
    phi = rng.normal(size=(2, n, 6))
    cell_data = {
        "density": [np.array([2700.0]), np.array([7800.0]), np.zeros(1), np.zeros(1), np.zeros(1)],
        "areal_density": [np.zeros(1), np.zeros(1), np.array([4.5]), np.zeros(1), np.zeros(1)],
        "line_density": [np.zeros(1), np.zeros(1), np.zeros(1), np.array([0.8]), np.zeros(1)],
        "mass": [np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(1), np.array([12.0])],
    }
    mesh = meshio.Mesh(points, cells, point_data={"mode_1": phi[0], "mode_2": phi[1]},
                       cell_data=cell_data)
    return mesh, phi


def test_vtu_round_trip_gives_points_cells_modes_densities(tmp_path):
    mesh, phi = _sample_mesh()
    _write(tmp_path / "s.vtu", mesh)
    fe = read_meshio(tmp_path / "s.vtu", frequencies=[3.0, 7.5])
    np.testing.assert_array_equal(fe.points, mesh.points)
    assert [b.kind for b in fe.blocks] == ["hex20", "tet10", "quad4", "line2", "vertex"]
    for block, source in zip(fe.blocks, mesh.cells):
        np.testing.assert_array_equal(block.connectivity, source.data)
    np.testing.assert_array_equal(fe.shapes, phi[:, :, :3])
    np.testing.assert_array_equal(fe.rotations, phi[:, :, 3:])
    np.testing.assert_array_equal(fe.frequency, [3.0, 7.5])
    assert [float(b.density[0]) for b in fe.blocks] == [2700.0, 7800.0, 4.5, 0.8, 12.0]
    np.testing.assert_array_equal(np.concatenate([b.ids for b in fe.blocks]), np.arange(1, 6))


@pytest.mark.parametrize("suffix", [".vtu", ".vtk", ".med"])
def test_formats_with_cell_data_read_back_the_same_modes(tmp_path, suffix):
    mesh, phi = _sample_mesh()
    reference = read_meshio(_written(tmp_path, mesh, ".vtu"), frequencies=[3.0, 7.5])
    fe = read_meshio(_written(tmp_path, mesh, suffix), frequencies=[3.0, 7.5])
    _assert_same_modes(fe, reference)


def _gmsh_mesh(mesh, n_blocks):
    """The first n_blocks of mesh as Gmsh physical groups block/tet/skin/boom/pm."""
    cells = mesh.cells[:n_blocks]
    tags = [np.full(len(b.data), i + 1) for i, b in enumerate(cells)]
    names = {"block": [1, 3], "tet": [2, 3], "skin": [3, 2], "boom": [4, 1], "pm": [5, 0]}
    # Gmsh fields have 1, 3 or 9 components: translations only
    translations = {k: v[:, :3] for k, v in mesh.point_data.items()}
    return meshio.Mesh(mesh.points, cells, point_data=translations,
                       cell_data={"gmsh:physical": tags, "gmsh:geometrical": tags},
                       field_data={k: np.array(v) for k, v in list(names.items())[:n_blocks]})


def test_gmsh_msh_round_trip_with_physical_groups_as_sets(tmp_path):
    # meshio's Gmsh writer does not carry float cell data of several blocks back
    # (its reader fails on it), so Gmsh densities go by physical group name.
    mesh, phi = _sample_mesh()
    path = tmp_path / "s.msh"
    _write(path, _gmsh_mesh(mesh, 4), file_format="gmsh22")
    # skin and boom have no density of their own: rho * t and rho * A need one
    with pytest.raises(ReadError, match=r"no density for block 2 \(quad4"):
        read_meshio(path, frequencies=[3.0, 7.5], density={"block": 2700, "tet": 7800},
                    thickness=0.003)
    fe = read_meshio(path, frequencies=[3.0, 7.5],
                     density={"block": 2700, "tet": 7800, "skin": 1500, "boom": 1500},
                     thickness={"skin": 4.5 / 1500}, area={"boom": 0.8 / 1500})
    assert [str(b.sets[0]) for b in fe.blocks] == ["block", "tet", "skin", "boom"]
    reference = read_meshio(_written(tmp_path, mesh, ".vtu"), frequencies=[3.0, 7.5])
    _assert_same_modes(fe, reference, n_blocks=4)


def test_gmsh_point_without_mass_names_its_block_and_set(tmp_path):
    mesh, phi = _sample_mesh()
    path = tmp_path / "s.msh"
    _write(path, _gmsh_mesh(mesh, 5), file_format="gmsh22")
    with pytest.raises(ReadError) as e:
        read_meshio(path, frequencies=[3.0, 7.5], density=2700, thickness=0.003, area=1e-4)
    _one_line(e, "no mass", "(vertex, 1 cells)", "'pm'", str(path))


def test_gmsh_hex20_in_gmsh_node_order_is_read_in_vtk_order(tmp_path):
    # Gmsh reference manual, "Node ordering", 20-node hexahedron: mid-edge nodes
    # 8..19 on (0,1),(0,3),(0,4),(1,2),(1,5),(2,3),(2,6),(3,7),(4,5),(4,7),(5,6),(6,7).
    gmsh_edges = [(0, 1), (0, 3), (0, 4), (1, 2), (1, 5), (2, 3), (2, 6), (3, 7),
                  (4, 5), (4, 7), (5, 6), (6, 7)]
    pts = np.vstack([UNIT_HEX_CORNERS,
                     [0.5 * (UNIT_HEX_CORNERS[a] + UNIT_HEX_CORNERS[b]) for a, b in gmsh_edges]])
    lines = ["$MeshFormat", "2.2 0 8", "$EndMeshFormat", "$Nodes", "20"]
    lines += [f"{i + 1} {x:g} {y:g} {z:g}" for i, (x, y, z) in enumerate(pts)]
    lines += ["$EndNodes", "$Elements", "1", "1 17 2 1 1 " + " ".join(str(i) for i in range(1, 21)),
              "$EndElements", "$NodeData", "1", '"mode_1"', "1", "0.0", "3", "0", "3", "20"]
    lines += [f"{i + 1} 0 0 {z:g}" for i, z in enumerate(pts[:, 2])]
    lines += ["$EndNodeData"]
    path = tmp_path / "hex20.msh"
    path.write_text("\n".join(lines) + "\n")
    fe = read_meshio(path, frequencies=[1.0], density=1.0)
    conn = fe.blocks[0].connectivity[0]
    for node, (a, b) in zip(conn[8:], VTK_HEX20_EDGES):
        np.testing.assert_array_equal(fe.points[node], 0.5 * (fe.points[conn[a]] + fe.points[conn[b]]))


def test_mixed_quadratic_xdmf_error_says_what_meshio_reads(tmp_path):
    mesh, phi = _sample_mesh()
    with pytest.raises(ReadError) as e:
        read_meshio(_written(tmp_path, mesh, ".xdmf"), frequencies=[3.0, 7.5])
    _one_line(e, "meshio cannot read it", "one block per file")


def test_xdmf_single_topology_round_trip(tmp_path):
    # meshio's mixed-topology XDMF reader knows linear cells and triangle6 only,
    # so a hex20 mesh goes as one topology.
    mesh, phi = _sample_mesh()
    single = meshio.Mesh(mesh.points, mesh.cells[:1], point_data=mesh.point_data,
                         cell_data={"density": mesh.cell_data["density"][:1]})
    fe = read_meshio(_written(tmp_path, single, ".xdmf"), frequencies=[3.0, 7.5])
    reference = read_meshio(_written(tmp_path, single, ".vtu"), frequencies=[3.0, 7.5])
    _assert_same_modes(fe, reference, n_blocks=1)


@pytest.mark.parametrize("stored", ["vtk", "exodus"])
def test_exodus_hex20_is_read_in_vtk_order_whichever_order_it_was_stored_in(tmp_path, stored):
    pytest.importorskip("netCDF4")
    pts = _hex20_points()
    conn = np.arange(20)[None]
    if stored == "exodus":
        # Exodus II HEX20: mid-edge nodes 12..15 on the vertical edges, 16..19 on the top.
        conn = conn[:, [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 16, 17, 18, 19, 12, 13, 14, 15]]
    mesh = meshio.Mesh(pts, [("hexahedron20", conn)], point_data={"mode_1": pts})
    fe = read_meshio(_written(tmp_path, mesh, ".exo"), frequencies=[2.0], density=1000.0)
    np.testing.assert_array_equal(fe.blocks[0].connectivity, np.arange(20)[None])
    np.testing.assert_array_equal(fe.shapes[0], pts)


def test_med_tet4_in_med_orientation_is_turned_to_positive_vtk_volume(tmp_path):
    # MED's tetrahedron has the opposite orientation of VTK's (nodes 1 and 2 swapped).
    pts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    mesh = meshio.Mesh(pts, [("tetra", np.array([[0, 2, 1, 3]]))],
                       point_data={"mode_1": np.ones((4, 3))}, cell_data={"density": [np.ones(1)]})
    fe = read_meshio(_written(tmp_path, mesh, ".med"), frequencies=[1.0])
    np.testing.assert_array_equal(fe.blocks[0].connectivity, [[0, 1, 2, 3]])


def _written(tmp_path, mesh, suffix):
    path = tmp_path / ("m" + suffix)
    _write(path, mesh)
    return path


def _assert_same_modes(fe, reference, n_blocks=None):
    np.testing.assert_allclose(fe.points, reference.points, rtol=0, atol=0)
    np.testing.assert_array_equal(fe.shapes, reference.shapes)
    np.testing.assert_array_equal(fe.frequency, reference.frequency)
    ref_blocks = reference.blocks[:n_blocks]
    got = sorted(fe.blocks, key=lambda b: b.kind)
    want = sorted(ref_blocks, key=lambda b: b.kind)
    assert [b.kind for b in got] == [b.kind for b in want]
    for a, b in zip(got, want):
        np.testing.assert_array_equal(a.connectivity, b.connectivity)
        np.testing.assert_allclose(a.density, b.density, rtol=1e-15)


# --- naming convention and options ---------------------------------------------------------

@pytest.mark.parametrize("name, number", [
    ("mode_1", 1), ("mode_001", 1), ("Mode 12", 12), ("MODE-3", 3), ("phi_2", 2),
    ("eigenvector_4", 4), ("EigenMode7", 7), ("DISP_MODE_1", 1), ("displacement mode 5", 5),
    ("mode_shape_6", 6), ("mode_1_12.5Hz", 1), ("Mode 2 @ 3.5 Hz", 2)])
def test_mode_name_convention_recognises(name, number):
    m = MODE_NAME.match(name)
    assert m is not None and int(m["number"]) == number


@given(prefix=st.sampled_from(["mode", "Mode", "MODE", "phi", "eigenvector", "eigen_mode",
                                "DISP_MODE", "mode shape"]),
       sep=st.sampled_from(["", "_", " ", "-", "__"]), number=st.integers(0, 10**6),
       zeros=st.integers(0, 3),
       hz=st.one_of(st.none(), st.floats(1e-9, 1e9, allow_nan=False, allow_infinity=False)))
def test_mode_name_convention_reads_back_number_and_frequency(prefix, sep, number, zeros, hz):
    name = f"{prefix}{sep}{'0' * zeros}{number}" + ("" if hz is None else f"_{hz!r}Hz")
    m = MODE_NAME.match(name)
    assert m is not None and int(m["number"]) == number
    assert (m["hz"] is None) if hz is None else float(m["hz"]) == hz


@pytest.mark.parametrize("name", ["displacement", "mode", "model_1", "mode_1_x", "stress_1"])
def test_mode_name_convention_refuses(name):
    assert MODE_NAME.match(name) is None


def _tet_mesh(point_data, field_data=None, cell_data=None):
    pts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    return meshio.Mesh(pts, [("tetra", np.array([[0, 1, 2, 3]]))], point_data=point_data,
                       field_data=field_data or {},
                       cell_data=cell_data or {"density": [np.array([1000.0])]})


def _field(k):
    return np.full((4, 3), float(k))


def test_modes_are_ordered_by_number_not_by_name(tmp_path):
    pd = {"mode_10": _field(10), "mode_2": _field(2), "mode_1": _field(1), "stress": _field(0)}
    fe = read_meshio(_written(tmp_path, _tet_mesh(pd), ".vtu"), frequencies=[1, 2, 3])
    assert fe.mode_numbers.tolist() == [1, 2, 10]
    assert fe.shapes[:, 0, 0].tolist() == [1.0, 2.0, 10.0]
    assert fe.rotations is None


def test_frequencies_in_the_field_names_are_used(tmp_path):
    pd = {"mode_2_7.25Hz": _field(2), "mode_1_1.5e1Hz": _field(1)}
    fe = read_meshio(_written(tmp_path, _tet_mesh(pd), ".vtu"))
    assert fe.frequency.tolist() == [15.0, 7.25]


def test_frequency_field_data_is_indexed_by_mode_number(tmp_path):
    # meshio writes no field data; VTK's own XML writer puts it in <FieldData>
    pd = {"mode_3": _field(3), "mode_1": _field(1)}
    path = tmp_path / "m.vtu"
    _write(path, _tet_mesh(pd), binary=False)
    _add_vtu_field_data(path, "frequency", [10.0, 20.0, 30.0])
    fe = read_meshio(path)
    assert fe.frequency.tolist() == [10.0, 30.0]


def _add_vtu_field_data(path, name, values):
    """Put a field-data array into an ASCII VTU where VTK's writer puts it."""
    text = path.read_text()
    field = (f'<FieldData><DataArray type="Float64" Name="{name}" NumberOfTuples="{len(values)}" '
             f'format="ascii">{" ".join(map(repr, values))}</DataArray></FieldData>')
    path.write_text(text.replace("<UnstructuredGrid>", "<UnstructuredGrid>" + field, 1))


def test_mode_fields_option_takes_names_in_the_given_order(tmp_path):
    pd = {"a": _field(1), "b": _field(2), "mode_1": _field(9)}
    fe = read_meshio(_written(tmp_path, _tet_mesh(pd), ".vtu"), mode_fields=["b", "a"],
                     frequencies=[5, 6])
    assert fe.shapes[:, 0, 0].tolist() == [2.0, 1.0]
    assert fe.solver.mode_fields == ["b", "a"]


def test_mode_fields_glob_sorts_by_trailing_number(tmp_path):
    pd = {"U_10": _field(10), "U_9": _field(9), "V_1": _field(0)}
    fe = read_meshio(_written(tmp_path, _tet_mesh(pd), ".vtu"), mode_fields="U_*",
                     frequencies=[5, 6])
    assert fe.shapes[:, 0, 0].tolist() == [9.0, 10.0]
    assert fe.mode_numbers.tolist() == [9, 10]


def test_density_option_overrides_cell_data(tmp_path):
    fe = read_meshio(_written(tmp_path, _tet_mesh({"mode_1": _field(1)}), ".vtu"),
                     frequencies=[1], density=2700)
    assert fe.blocks[0].density.tolist() == [2700.0]


def test_shell_density_is_rho_times_thickness_and_beam_rho_times_area(tmp_path):
    pts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [3, 0, 0]], dtype=float)
    mesh = meshio.Mesh(pts, [("triangle", np.array([[0, 1, 2]])), ("line", np.array([[1, 3]]))],
                       point_data={"mode_1": np.ones((4, 3))},
                       cell_data={"thickness": [np.array([0.002]), np.array([0.0])]})
    fe = read_meshio(_written(tmp_path, mesh, ".vtu"), frequencies=[1], density=1500.0,
                     area=1e-4)
    assert fe.blocks[0].density.tolist() == [1500.0 * 0.002]
    assert fe.blocks[1].density.tolist() == [1500.0 * 1e-4]


def test_point_mass_inertia_given_as_nine_columns(tmp_path):
    pts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    inertia = np.diag([1.0, 2.0, 3.0])
    mesh = meshio.Mesh(pts, [("tetra", np.array([[0, 1, 2, 3]])), ("vertex", np.array([[3]]))],
                       point_data={"mode_1": np.ones((4, 3))},
                       cell_data={"density": [np.ones(1), np.zeros(1)],
                                  "mass": [np.zeros(1), np.array([4.0])],
                                  "inertia": [np.zeros((1, 9)), inertia.reshape(1, 9)]})
    fe = read_meshio(_written(tmp_path, mesh, ".vtu"), frequencies=[1])
    vertex = fe.blocks[1]
    assert vertex.kind == "vertex" and vertex.density.tolist() == [4.0]
    np.testing.assert_array_equal(vertex.inertia[0], inertia)


def test_every_meshio_type_maps_to_a_kind_with_the_same_node_count():
    import meshio._common as common

    for meshio_type, kind in MESHIO_TO_KIND.items():
        if meshio_type in common.num_nodes_per_cell:
            assert common.num_nodes_per_cell[meshio_type] == CELL_KINDS[kind][0], meshio_type


# --- bad inputs: one line naming the field / block and the file ------------------------------

def _one_line(exc_info, *words):
    text = str(exc_info.value)
    assert "\n" not in text
    for w in words:
        assert w in text, (w, text)


def test_missing_density_names_the_block(tmp_path):
    path = _written(tmp_path, _tet_mesh({"mode_1": _field(1)}, cell_data={"other": [np.ones(1)]}),
                    ".vtu")
    with pytest.raises(ReadError) as e:
        read_meshio(path, frequencies=[1])
    _one_line(e, str(path), "no density", "block 0 (tet4")


def test_mode_array_of_wrong_length_names_the_field(tmp_path):
    path = tmp_path / "bad.vtu"
    _write(path, _tet_mesh({"mode_1": _field(1), "mode_2": _field(2)}), binary=False)
    # drop the last tuple of mode_2 from the ASCII VTU (meshio writes a value a line)
    text = path.read_text()
    head, rest = text.split('Name="mode_2"', 1)
    body, tail = rest.split("</DataArray>", 1)
    lines = body.rstrip().split("\n")
    path.write_text(head + 'Name="mode_2"' + "\n".join(lines[:-3]) + "\n</DataArray>" + tail)
    with pytest.raises(ReadError) as e:
        read_meshio(path, frequencies=[1, 2])
    _one_line(e, "mode_2", "len(points) = 4", str(path))


def test_nan_in_a_mode_names_the_field_and_point(tmp_path):
    phi = _field(1)
    phi[2, 1] = np.nan
    path = _written(tmp_path, _tet_mesh({"mode_1": phi}), ".vtu")
    with pytest.raises(ReadError) as e:
        read_meshio(path, frequencies=[1])
    _one_line(e, "'mode_1'", "point 2", str(path))


def test_no_modes_found_lists_the_point_data(tmp_path):
    path = _written(tmp_path, _tet_mesh({"displacement": _field(1)}), ".vtu")
    with pytest.raises(ReadError) as e:
        read_meshio(path, frequencies=[1])
    _one_line(e, "no mode shapes", "'displacement'", str(path))


def test_missing_frequencies_say_how_to_give_them(tmp_path):
    path = _written(tmp_path, _tet_mesh({"mode_1": _field(1)}), ".vtu")
    with pytest.raises(ReadError) as e:
        read_meshio(path)
    _one_line(e, "no frequencies", "'frequency'", "--frequencies", str(path))


def test_unknown_cell_type_names_the_type_and_file(tmp_path):
    pts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    mesh = meshio.Mesh(pts, [("tetra", np.array([[0, 1, 2, 3]])),
                             ("polygon", np.array([[0, 1, 2, 3]]))],
                       point_data={"mode_1": np.ones((4, 3))})
    path = _written(tmp_path, mesh, ".vtu")
    with pytest.raises(ReadError) as e:
        read_meshio(path, frequencies=[1], density=1.0)
    _one_line(e, "'polygon'", str(path))


def test_unknown_set_name_in_an_option_is_refused(tmp_path):
    path = _written(tmp_path, _tet_mesh({"mode_1": _field(1)}), ".vtu")
    with pytest.raises(ParameterError) as e:      # named by its keyword: the CLI writes --density
        read_meshio(path, frequencies=[1], density={"panel": 1500})
    assert e.value.parameter == "density"
    _one_line(e, "'panel'", str(path))


def test_file_meshio_cannot_read_is_a_read_error(tmp_path):
    path = tmp_path / "junk.vtu"
    path.write_text("not xml")
    with pytest.raises(ReadError) as e:
        read_meshio(path)
    _one_line(e, "meshio cannot read it", str(path))


def test_missing_file_is_a_read_error(tmp_path):
    with pytest.raises(ReadError, match="no such file"):
        read_meshio(tmp_path / "absent.vtu")


# --- the shipped samples, converted from real ccx output --------------------------------------

SAMPLES = Path(__file__).resolve().parents[1] / "sample_meshes"
BOOM_AREA = 0.04 * 0.04  # bus.inp: *BEAM SECTION, SECTION=RECT, 0.04, 0.04
#: bus.inp's materials and sections, per element set, for the formats without cell data
BUS_OPTIONS = dict(density={"BUS": 250.0, "PANEL_TOP": 1784.0, "PANEL_BOT": 1784.0,
                            "BOOM": 2700.0},
                   thickness=0.01, area=BOOM_AREA)


@pytest.fixture(scope="module")
def ccx():
    from fe2flex.readers.calculix import read_calculix

    return {name: read_calculix(SAMPLES / "calculix" / f"{name}.frd") for name in ("bus", "beam_hex20r")}


@pytest.mark.parametrize("name, source, options, drop_vertex", [
    ("bus.vtu", "bus", {}, False),
    ("bus.med", "bus", {}, False),
    ("bus.msh", "bus", BUS_OPTIONS, True),
    ("beam.xdmf", "beam_hex20r", {}, False),
    ("beam.exo", "beam_hex20r", {"density": 7850.0}, False),
])
def test_sample_reads_back_as_the_ccx_modes_it_was_made_from(ccx, name, source, options, drop_vertex):
    if name.endswith(".exo"):
        pytest.importorskip("netCDF4")
    fe = read_meshio(SAMPLES / "meshio" / name, **options)
    want = ccx[source]
    np.testing.assert_array_equal(fe.points, want.points)
    np.testing.assert_array_equal(fe.shapes, want.shapes)
    np.testing.assert_array_equal(fe.frequency, want.frequency)
    np.testing.assert_array_equal(fe.mode_numbers, want.mode_numbers)
    blocks = [b for b in want.blocks if not (drop_vertex and b.kind == "vertex")]
    got = {b.kind: b for b in fe.blocks}
    assert sorted(got) == sorted(b.kind for b in blocks)
    for b in blocks:
        np.testing.assert_array_equal(got[b.kind].connectivity, b.connectivity)
        np.testing.assert_allclose(got[b.kind].density, b.density, rtol=1e-14)


def test_bus_vtu_carries_ccx_eigenvalues_as_field_data(ccx):
    fe = read_meshio(SAMPLES / "meshio" / "bus.vtu")
    np.testing.assert_array_equal(fe.eigenvalue, ccx["bus"].eigenvalue)


def test_bus_vtu_gives_the_same_mass_L_and_S_as_the_frd(ccx):
    invariants = pytest.importorskip("fe2flex.invariants")
    fe = read_meshio(SAMPLES / "meshio" / "bus.vtu")
    a, b = invariants.integrate(fe), invariants.integrate(ccx["bus"])
    assert a.mass == pytest.approx(b.mass, rel=1e-14)
    np.testing.assert_allclose(a.L, b.L, rtol=0, atol=1e-12 * b.mass)
    np.testing.assert_allclose(a.S, b.S, rtol=0, atol=1e-12 * b.mass)


def test_extracting_bus_vtu_gives_the_model_of_the_frd(ccx):
    extract = pytest.importorskip("fe2flex.extraction")
    a, _ = extract.extract(SAMPLES / "meshio" / "bus.vtu", origin="fe")
    b, _ = extract.extract(SAMPLES / "calculix" / "bus.frd", origin="fe")
    assert a.mass == pytest.approx(b.mass, rel=1e-14)
    np.testing.assert_array_equal(a.frequency, b.frequency)
    np.testing.assert_allclose(a.L, b.L, rtol=0, atol=1e-12 * b.mass)
    np.testing.assert_allclose(a.S, b.S, rtol=0, atol=1e-12 * b.mass)
