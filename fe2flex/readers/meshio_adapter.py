"""Read FE modal output in any format meshio reads (VTU/VTK, XDMF, Gmsh .msh, MED,
Exodus) into FEModes.

The only module of fe2flex that imports meshio. The conventions it reads by
(mode-field names, frequencies, densities, sets) are documented in
docs/inputs.md, section "Files meshio reads"; this docstring is the short form:

- mode shapes: point-data arrays (n,3) or (n,6) [m per unit modal coordinate, or
  kg^-1/2 if mass-normalised; columns 4-6 rotations in rad, kept in
  FEModes.rotations] whose names match MODE_NAME (``mode_1``, ``Mode 3``,
  ``phi_002``, ``eigenvector_4``, ``DISP_MODE_1``, optionally followed by the
  frequency, ``mode_1_12.5Hz``), ordered by their number; or named by the option;
- frequencies [Hz]: the option, else field data ``frequency``/``frequencies``,
  else the frequency in the field names, else field data ``eigenvalue``
  [(rad/s)^2];
- densities: the options win over cell data; cell data ``density`` [kg/m^3],
  ``thickness`` [m] (shells), ``area`` [m^2] (beams), or directly
  ``areal_density`` [kg/m^2] / ``line_density`` [kg/m]; vertex cells carry
  ``mass`` [kg] (or get it from a per-set density option) and optionally
  ``inertia`` (ne,9) or (ne,3,3) [kg m^2].

Node order: fe2flex uses meshio's (= VTK's). meshio itself permutes Gmsh's
tet10/hex20/hex27/wedge15 into it on reading (meshio/gmsh/common.py,
_gmsh_to_meshio_order), but passes Exodus and MED connectivity through as stored,
which is the format's own order when another program wrote the file and VTK's
when meshio wrote it. For those two formats the order of each block is settled
by its geometry (see _settle_node_order).
"""
from __future__ import annotations

import fnmatch
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ParameterError, ReadError
from ..fem.mesh import CELL_KINDS, CellBlock, FEModes

#: file suffixes this reader is meant for (the registry maps them to read_meshio).
SUFFIXES = (".vtu", ".vtk", ".xdmf", ".xmf", ".msh", ".med", ".exo", ".e", ".ex2")

#: meshio cell type -> fe2flex cell kind. Anything else is refused.
MESHIO_TO_KIND = {
    "tetra": "tet4", "tetra4": "tet4", "tetra10": "tet10",
    "hexahedron": "hex8", "hexahedron20": "hex20", "hexahedron27": "hex27",
    "wedge": "wedge6", "wedge15": "wedge15", "pyramid": "pyramid5",
    "triangle": "tri3", "triangle6": "tri6",
    "quad": "quad4", "quad8": "quad8", "quad9": "quad9",
    "line": "line2", "line3": "line3", "vertex": "vertex",
}

#: point-data names taken as mode shapes: a prefix, the mode number, and
#: optionally the frequency in Hz. Case-insensitive; separators space, _ or -.
MODE_NAME = re.compile(
    r"^(?:disp(?:lacement)?[ _-]*)?(?:mode|mode[ _-]*shape|eigen[ _-]*mode|eigen[ _-]*vector|phi)"
    r"[ _-]*(?P<number>\d+)"
    r"(?:[ _@-]+(?:f[ _=]*)?(?P<hz>[0-9]*\.?[0-9]+(?:e[+-]?\d+)?)[ _]*hz)?$",
    re.IGNORECASE)

_FREQUENCY_KEYS = ("frequency", "frequencies")


@dataclass(frozen=True)
class MeshioRecord:
    """What the meshio reader records of the file (FEModes.solver): mode_fields,
    the point-data names it took as the mode shapes, in mode order."""

    mode_fields: list


def read_meshio(path, mode_fields=None, frequencies=None, density=None,
                thickness=None, area=None) -> FEModes:
    """Read a mesh with mode shapes from a file meshio reads.

    mode_fields: None (the MODE_NAME convention), a list of point-data names in
    mode order, or one glob pattern string (matches ordered by their number).
    frequencies: (N,) Hz, overrides the file. density [kg/m^3], thickness [m],
    area [m^2]: a number for every cell, or {set name: value}; they override
    the cell data of the same name. Raises ReadError with a one-line message.
    """
    source = os.fspath(path)
    mesh = _read_mesh(source)
    points = np.asarray(mesh.points, dtype=float)
    if points.ndim != 2 or points.shape[1] not in (2, 3):
        raise ReadError(f"{source}: points have shape {points.shape}, expected (n, 3)")
    if points.shape[1] == 2:
        points = np.column_stack([points, np.zeros(len(points))])
    names, numbers, name_hz = _mode_names(mesh.point_data, mode_fields, source)
    shapes, rotations = _mode_arrays(mesh.point_data, names, len(points), source)
    frequency, eigenvalue = _frequencies(mesh.field_data, frequencies, name_hz, numbers, source)
    fmt = _format_of(source)
    sets = _cell_sets(mesh, source)
    _check_set_names(sets, {"density": density, "thickness": thickness, "area": area}, source)
    blocks, start = [], 1
    for index, meshio_block in enumerate(mesh.cells):
        block = _cell_block(mesh, index, meshio_block, sets, points, fmt, start,
                            density, thickness, area, source)
        blocks.append(block)
        start += len(block.connectivity)
    if not blocks:
        raise ReadError(f"{source}: the mesh has no cells")
    return FEModes(points=points, blocks=blocks, shapes=shapes, frequency=frequency,
                   eigenvalue=eigenvalue, rotations=rotations, mode_numbers=numbers,
                   source=source, solver=MeshioRecord(mode_fields=list(names)))


def _read_mesh(source):
    import meshio

    if not os.path.exists(source):
        raise ReadError(f"{source}: no such file")
    # ".msh" is both Gmsh's and ANSYS's; Gmsh's is the one that carries point data.
    fmt = "gmsh" if source.lower().endswith(".msh") else None
    try:
        return meshio.read(source, file_format=fmt)
    # meshio raises many kinds (its ReadError, KeyError, ...); its VTU reader even
    # calls sys.exit on a file that is not XML.
    except (Exception, SystemExit) as exc:
        text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        hint = ""
        if source.lower().endswith((".xdmf", ".xmf")):
            hint = (" (meshio reads mixed-topology XDMF of linear cells and triangle6 only, "
                    "without vertex cells: write one block per file)")
        raise ReadError(f"{source}: meshio cannot read it: {text}{hint}") from exc


def _format_of(source):
    suffix = os.path.splitext(source)[1].lower()
    return {".med": "med", ".exo": "exodus", ".e": "exodus", ".ex2": "exodus"}.get(suffix, "")


# --- mode shapes ---------------------------------------------------------------------

def _mode_names(point_data, mode_fields, source):
    """Names of the mode fields in mode order, their mode numbers, and the
    frequency each name states (NaN where it states none)."""
    available = list(point_data)
    if mode_fields is None:
        found = [(int(m["number"]), name, m["hz"]) for name in available
                 if (m := MODE_NAME.match(name.strip()))]
        if not found:
            raise ReadError(f"{source}: no mode shapes found: no point data named like "
                            f"'mode_1' (point data: {_listing(available)}); "
                            f"name them with mode_fields / --mode-field")
        found.sort()
        numbers = [f[0] for f in found]
        duplicated = sorted({k for k in numbers if numbers.count(k) > 1})
        if duplicated:
            clash = [f[1] for f in found if f[0] == duplicated[0]]
            raise ReadError(f"{source}: mode {duplicated[0]} is given twice ({', '.join(clash)}); "
                            f"choose with mode_fields / --mode-field")
        names = [f[1] for f in found]
        hz = [float(f[2]) if f[2] else np.nan for f in found]
        return names, np.array(numbers), np.array(hz)
    if isinstance(mode_fields, str):
        names = [n for n in available if fnmatch.fnmatchcase(n, mode_fields)]
        if not names:
            raise ReadError(f"{source}: no point data matches {mode_fields!r} "
                            f"(point data: {_listing(available)})")
        names.sort(key=lambda n: (_trailing_number(n) or 0, n))
    else:
        names = list(mode_fields)
        missing = [n for n in names if n not in point_data]
        if missing:
            raise ReadError(f"{source}: no point data named {missing[0]!r} "
                            f"(point data: {_listing(available)})")
        if not names:
            raise ReadError(f"{source}: mode_fields is empty")
    matches = [MODE_NAME.match(n.strip()) for n in names]
    numbers = [int(m["number"]) if m else _trailing_number(n) for m, n in zip(matches, names)]
    if any(k is None for k in numbers) or len(set(numbers)) != len(numbers):
        numbers = list(range(1, len(names) + 1))
    hz = [float(m["hz"]) if m and m["hz"] else np.nan for m in matches]
    return names, np.array(numbers), np.array(hz)


def _trailing_number(name):
    m = re.search(r"(\d+)\D*$", name)
    return int(m.group(1)) if m else None


def _listing(names, most=8):
    names = list(names)
    if not names:
        return "none"
    shown = ", ".join(repr(n) for n in names[:most])
    return shown + (f", ... ({len(names)} in all)" if len(names) > most else "")


def _mode_arrays(point_data, names, n_points, source):
    """(N,n,3) translations and (N,n,3) rotations (None unless every field has 6 columns)."""
    shapes, rotations = [], []
    for name in names:
        a = np.asarray(point_data[name], dtype=float)
        if a.ndim == 1 or a.shape[0] != n_points or a.shape[1:] not in ((2,), (3,), (6,)):
            raise ReadError(f"{source}: mode field {name!r} has shape {a.shape}, but the mesh "
                            f"has {n_points} points (expected ({n_points}, 3) or ({n_points}, 6))")
        bad = ~np.isfinite(a)
        if bad.any():
            point = int(np.argwhere(bad)[0][0])
            raise ReadError(f"{source}: mode field {name!r} has a non-finite value (NaN or inf) "
                            f"at point {point}")
        if a.shape[1] == 2:
            a = np.column_stack([a, np.zeros(n_points)])
        shapes.append(a[:, :3])
        rotations.append(a[:, 3:6] if a.shape[1] == 6 else None)
    rot = None if any(r is None for r in rotations) else np.stack(rotations)
    return np.stack(shapes), rot


def _frequencies(field_data, option, name_hz, numbers, source):
    """(N,) Hz and the eigenvalues (N,) (rad/s)^2 if the file gives them."""
    n = len(numbers)
    lower = {k.lower(): k for k in field_data}
    eigenvalue = None
    if "eigenvalue" in lower or "eigenvalues" in lower:
        eigenvalue = _per_mode(field_data[lower.get("eigenvalue") or lower["eigenvalues"]],
                               numbers, "eigenvalue", source)
    if option is not None:
        f = np.asarray(option, dtype=float).reshape(-1)
        if f.size != n:
            raise ReadError(f"{source}: {f.size} frequencies given for {n} modes")
        return f, eigenvalue
    for key in _FREQUENCY_KEYS:
        if key in lower:
            return _per_mode(field_data[lower[key]], numbers, "frequency", source), eigenvalue
    if np.isfinite(name_hz).all():
        return name_hz, eigenvalue
    if eigenvalue is not None:
        return np.sqrt(np.abs(eigenvalue)) / (2 * np.pi), eigenvalue
    raise ReadError(f"{source}: no frequencies for the {n} modes: give field data 'frequency' "
                    f"(Hz, one per mode), put them in the field names ('mode_1_12.5Hz'), "
                    f"or pass frequencies= / --frequencies")


def _per_mode(values, numbers, what, source):
    """Field-data values for the selected modes: one per selected mode, or one per
    mode of the file indexed by mode number."""
    v = np.asarray(values, dtype=float).reshape(-1)
    if v.size == len(numbers):
        return v
    if numbers.max() <= v.size:
        return v[numbers - 1]
    raise ReadError(f"{source}: field data {what!r} has {v.size} values for modes "
                    f"numbered up to {numbers.max()}")


# --- cells, sets, densities ------------------------------------------------------------

def _cell_sets(mesh, source):
    """{set name: [bool mask per block]} from meshio cell_sets and Gmsh physical groups."""
    sizes = [len(b.data) for b in mesh.cells]
    sets = {}
    for name, members in (mesh.cell_sets or {}).items():
        masks = []
        for size, idx in zip(sizes, members):
            m = np.zeros(size, dtype=bool)
            if idx is not None and len(idx):
                m[np.asarray(idx, dtype=np.int64)] = True
            masks.append(m)
        masks += [np.zeros(s, dtype=bool) for s in sizes[len(masks):]]
        sets[str(name)] = masks
    physical = mesh.cell_data.get("gmsh:physical")
    if physical is not None:
        for name, value in mesh.field_data.items():
            value = np.asarray(value).reshape(-1)
            if value.size != 2 or name in sets:
                continue
            tag, dim = int(value[0]), int(value[1])
            sets[str(name)] = [
                (np.asarray(tags).reshape(-1) == tag) & (_meshio_dim(block.type) == dim)
                for tags, block in zip(physical, mesh.cells)]
    return sets


def _meshio_dim(meshio_type):
    kind = MESHIO_TO_KIND.get(meshio_type)
    return CELL_KINDS[kind][1] if kind else -1


def _check_set_names(sets, options, source):
    """Every set a per-set option names is one of the mesh's (as the user typed it:
    meshio's set names keep their case), before any block asks for its value."""
    for what, option in options.items():
        if isinstance(option, Mapping):
            for name in option:
                if name not in sets:
                    raise ParameterError(what, f"no element set named {name!r} in {source} "
                                               f"(sets: {_listing(sets)})")


def _cell_block(mesh, index, meshio_block, sets, points, fmt, start,
                density, thickness, area, source):
    kind = MESHIO_TO_KIND.get(meshio_block.type)
    if kind is None:
        raise ReadError(f"{source}: cell type {meshio_block.type!r} (block {index}) is not "
                        f"supported; supported: {', '.join(sorted(set(MESHIO_TO_KIND)))}")
    conn = np.asarray(meshio_block.data, dtype=np.int64)
    ne = len(conn)
    if ne and (conn.min() < 0 or conn.max() >= len(points)):
        raise ReadError(f"{source}: block {index} ({kind}) refers to point {conn.max()}, "
                        f"but the mesh has {len(points)} points")
    conn = _settle_node_order(fmt, kind, conn, points)
    ids = np.arange(start, start + ne)
    block_sets = {name: masks[index] for name, masks in sets.items() if masks[index].any()}
    set_of = np.full(ne, "", dtype=object)
    for name, mask in reversed(list(block_sets.items())):
        set_of[mask] = name
    cell_data = {k.lower(): v[index] for k, v in mesh.cell_data.items() if index < len(v)}
    where = f"block {index} ({kind}, {ne} cells)"
    dim = CELL_KINDS[kind][1]
    inertia = None
    if dim == 0:
        # a per-set density is a point set's mass per point [kg] (CellBlock's unit for
        # a vertex); one number for all is a material density and leaves points alone
        option = density if isinstance(density, Mapping) else None
        value = _cell_value("mass", option, cell_data, block_sets, ne, ids, where, source)
        inertia = _inertia(cell_data.get("inertia"), ne, where, source)
    elif dim == 3:
        value = _cell_value("density", density, cell_data, block_sets, ne, ids, where, source)
    else:
        direct, factor = ("areal_density", "thickness") if dim == 2 else ("line_density", "area")
        option = thickness if dim == 2 else area
        if direct in cell_data and density is None and option is None:
            value = _cell_value(direct, None, cell_data, block_sets, ne, ids, where, source)
        else:
            rho = _cell_value("density", density, cell_data, block_sets, ne, ids, where, source)
            value = rho * _cell_value(factor, option, cell_data, block_sets, ne, ids, where, source)
    return CellBlock(kind=kind, connectivity=conn, density=value, ids=ids, sets=set_of,
                     inertia=inertia)


def _cell_value(name, option, cell_data, block_sets, ne, ids, where, source):
    """(ne,) values of one per-cell quantity: the option (number or {set: value}),
    falling back to the cell data of that name."""
    value = np.full(ne, np.nan)
    if isinstance(option, Mapping):
        given = np.zeros(ne, dtype=bool)
        for set_name, v in option.items():
            mask = block_sets.get(set_name)
            if mask is None:
                continue
            clash = mask & given & (value != float(v))
            if clash.any():
                raise ReadError(f"{source}: element {ids[clash][0]} is in several sets given "
                                f"different {name}s")
            value[mask] = float(v)
            given |= mask
    elif option is not None:
        value[:] = float(option)
    if np.isnan(value).any() and name in cell_data:
        data = np.asarray(cell_data[name], dtype=float).reshape(-1)
        if data.size != ne:
            raise ReadError(f"{source}: cell data {name!r} of {where} has {data.size} values")
        value = np.where(np.isnan(value), data, value)
    missing = ~np.isfinite(value)
    if missing.any():
        first = int(np.argmax(missing))
        in_set = next((s for s, m in block_sets.items() if m[first]), "")
        hint = f" in set {in_set!r}" if in_set else ""
        raise ReadError(f"{source}: no {name} for {where}, element {ids[first]}{hint}: give cell "
                        f"data {name!r} or the option (a number or per set)")
    if (value < 0).any():
        raise ReadError(f"{source}: negative {name} {value.min():g} in {where}, "
                        f"element {ids[int(np.argmin(value))]}")
    return value


def _inertia(data, ne, where, source):
    if data is None:
        return None
    a = np.asarray(data, dtype=float)
    if a.size != 9 * ne:
        raise ReadError(f"{source}: cell data 'inertia' of {where} has shape {a.shape}, "
                        f"expected ({ne}, 9) or ({ne}, 3, 3)")
    a = a.reshape(ne, 3, 3)
    if not np.isfinite(a).all():
        raise ReadError(f"{source}: cell data 'inertia' of {where} is not finite")
    return a


# --- node order of Exodus and MED blocks -------------------------------------------------

#: the format's own node order -> VTK's (vtk = native[:, perm]), for the formats
#: whose connectivity meshio passes through unchanged. Exodus II manual (Sjaardema
#: et al., SAND92-2137) figs. for HEX20/WEDGE15: vertical edges before the top ones;
#: MED (MEDCoupling's MED-to-VTK table): 3-D cells of the opposite orientation.
NATIVE_TO_VTK = {
    "exodus": {
        "hex20": [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 16, 17, 18, 19, 12, 13, 14, 15],
        "wedge15": [0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 13, 14, 9, 10, 11],
    },
    "med": {
        "tet4": [0, 2, 1, 3], "pyramid5": [0, 3, 2, 1, 4], "hex8": [0, 3, 2, 1, 4, 7, 6, 5],
        "tet10": [0, 2, 1, 3, 6, 5, 4, 7, 9, 8],
        "wedge15": [0, 2, 1, 3, 5, 4, 8, 7, 6, 11, 10, 9, 12, 14, 13],
        "hex20": [0, 3, 2, 1, 4, 7, 6, 5, 11, 10, 9, 8, 15, 14, 13, 12, 16, 19, 18, 17],
    },
}

#: VTK order: each mid-edge node of a quadratic kind and the two corners it lies between.
MIDSIDE_VTK = {
    "tet10": {4: (0, 1), 5: (1, 2), 6: (2, 0), 7: (0, 3), 8: (1, 3), 9: (2, 3)},
    "wedge15": {6: (0, 1), 7: (1, 2), 8: (2, 0), 9: (3, 4), 10: (4, 5), 11: (5, 3),
                12: (0, 3), 13: (1, 4), 14: (2, 5)},
    "hex20": {8: (0, 1), 9: (1, 2), 10: (2, 3), 11: (3, 0), 12: (4, 5), 13: (5, 6),
              14: (6, 7), 15: (7, 4), 16: (0, 4), 17: (1, 5), 18: (2, 6), 19: (3, 7)},
}

#: corners spanning a positive volume in VTK order (tet, hex, pyramid; VTK's wedge
#: is left out: its base normal points away from the top, the opposite of Gmsh's).
_POSITIVE_CORNERS_VTK = {"tet4": (0, 1, 2, 3), "hex8": (0, 1, 3, 4), "pyramid5": (0, 1, 3, 4)}


def _settle_node_order(fmt, kind, conn, points):
    """conn in VTK order. For Exodus and MED a block may be stored in the format's
    own order (written by its native tools) or in VTK's (written by meshio); keep
    whichever puts the mid-edge nodes on their edges (quadratic kinds) or gives
    positive volumes (linear solids)."""
    perm = NATIVE_TO_VTK.get(fmt, {}).get(kind)
    if perm is None or len(conn) == 0:
        return conn
    permuted = conn[:, perm]
    if kind in MIDSIDE_VTK:
        return permuted if _midside_misfit(permuted, points, kind) < _midside_misfit(
            conn, points, kind) else conn
    stored, swapped = (_positive_fraction(c, points, kind) for c in (conn, permuted))
    return permuted if swapped > stored else conn


def _midside_misfit(conn, points, kind):
    """Mean distance of the mid-edge nodes from their edge midpoints, over the mean
    edge length: ~0 in the right order, order 1 in a wrong one."""
    pairs = MIDSIDE_VTK[kind]
    mid = points[conn[:, list(pairs)]]
    a = points[conn[:, [p[0] for p in pairs.values()]]]
    b = points[conn[:, [p[1] for p in pairs.values()]]]
    length = np.linalg.norm(b - a, axis=-1).mean()
    return np.linalg.norm(mid - 0.5 * (a + b), axis=-1).mean() / max(length, 1e-300)


def _positive_fraction(conn, points, kind):
    i, j, k, m = _POSITIVE_CORNERS_VTK[kind]
    p = points[conn]
    vol = np.einsum("ij,ij->i", np.cross(p[:, j] - p[:, i], p[:, k] - p[:, i]), p[:, m] - p[:, i])
    return float((vol > 0).mean())


def input_files(path) -> list[Path]:
    """The files meshio reads besides ``path``: an XDMF's HDF5 heavy data (the
    ``file.h5`` of each ``<DataItem Format="HDF">file.h5:/data</DataItem>``)."""
    path = Path(path)
    if path.suffix.lower() not in (".xdmf", ".xmf"):
        return []
    import xml.etree.ElementTree as ET
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError):
        return []   # read_meshio names the problem
    heavy = {item.text.strip().split(":", 1)[0] for item in root.iter("DataItem")
             if item.get("Format", "").upper() == "HDF" and item.text and item.text.strip()}
    return [path.parent / h for h in sorted(heavy)]


def _register():
    from . import register

    register(SUFFIXES, read_meshio, "meshio: VTU/VTK, XDMF, Gmsh .msh, MED, Exodus", inputs=input_files)


_register()
