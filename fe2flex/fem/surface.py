"""The outer surface of a mesh, for pictures (the model file's /mesh/surface)."""
from __future__ import annotations

import numpy as np

from ..model import SurfaceMesh
from .mesh import FEModes

#: faces of each solid kind by corner positions in VTK order (outward normals)
_FACES = {
    "tet": [(0, 2, 1), (0, 1, 3), (1, 2, 3), (0, 3, 2)],
    "hex": [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)],
    "wedge": [(0, 2, 1), (3, 4, 5), (0, 1, 4, 3), (1, 2, 5, 4), (2, 0, 3, 5)],
    "pyramid": [(0, 3, 2, 1), (0, 1, 4), (1, 2, 4), (2, 3, 4), (3, 0, 4)],
}


def surface_mesh(fe: FEModes) -> SurfaceMesh:
    """Outer surface triangles: faces of solids used by one element only, and the
    shells' own cells (quads split in two); beams and point masses are left out.
    Points and shapes in fe's coordinates (corner nodes only)."""
    count: dict = {}
    tris = []
    for b in fe.blocks:
        fam = b.kind.rstrip("0123456789")
        if fam in _FACES:
            for face in _FACES[fam]:
                f = b.connectivity[:, face]
                for row in f:
                    key = tuple(sorted(row))
                    count[key] = (count.get(key, (0, row))[0] + 1, row)
        elif b.kind in ("tri3", "tri6"):
            tris.append(b.connectivity[:, :3])
        elif b.kind in ("quad4", "quad8", "quad9"):
            q = b.connectivity[:, :4]
            tris += [q[:, [0, 1, 2]], q[:, [0, 2, 3]]]
    for c, row in count.values():
        if c == 1:
            row = np.asarray(row)
            tris.append(row[[0, 1, 2]][None] if len(row) == 3 else np.array([row[[0, 1, 2]], row[[0, 2, 3]]]))
    if not tris:
        return SurfaceMesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=int), np.zeros((fe.n_modes, 0, 3)))
    T = np.concatenate(tris).astype(np.int64)
    used, inv = np.unique(T, return_inverse=True)
    return SurfaceMesh(fe.points[used], inv.reshape(T.shape), fe.shapes[:, used, :])


