"""Apply element mass matrices to nodal data: Y += sum_e scatter(Me Z[conn_e]).

This is the product Ms Z of the consistent scalar mass matrix with a nodal matrix
Z (n, m) without assembling Ms. The numba kernel splits the m columns between
threads, so no two threads write the same entry; the scipy version assembles the
sparse Ms and is the reference the kernel is tested against.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

try:
    import numba
except ImportError:  # pragma: no cover - numba is a declared dependency; keep a slow path
    numba = None


def apply_mass_scipy(conn: np.ndarray, Me: np.ndarray, Z: np.ndarray, Y: np.ndarray) -> None:
    """Y += Ms Z with Ms assembled from Me (ne, nn, nn) on conn (ne, nn) rows of Z (n, m)."""
    ne, nn = conn.shape
    rows = np.repeat(conn, nn, axis=1).reshape(-1)
    cols = np.tile(conn, (1, nn)).reshape(-1)
    Ms = sp.csr_matrix((Me.reshape(-1), (rows, cols)), shape=(Z.shape[0], Z.shape[0]))
    Y += Ms @ Z


if numba is not None:
    @numba.njit(parallel=True, fastmath=True, cache=True)
    def _apply_mass_numba(conn, Me, Z, Y, nblk):  # pragma: no cover - compiled
        ne, nn = conn.shape
        m = Z.shape[1]
        for blk in numba.prange(nblk):
            c0 = blk * m // nblk
            c1 = (blk + 1) * m // nblk
            acc = np.empty(c1 - c0)
            for e in range(ne):
                for a in range(nn):
                    acc[:] = 0.0
                    for b in range(nn):
                        s = Me[e, a, b]
                        rb = conn[e, b]
                        for c in range(c0, c1):
                            acc[c - c0] += s * Z[rb, c]
                    ra = conn[e, a]
                    for c in range(c0, c1):
                        Y[ra, c] += acc[c - c0]


def apply_mass(conn: np.ndarray, Me: np.ndarray, Z: np.ndarray, Y: np.ndarray) -> None:
    """Y += Ms Z (in place) where Ms = sum_e scatter(Me_e) on conn; Z, Y (n, m) C-contiguous float64."""
    if numba is None:
        apply_mass_scipy(conn, Me, Z, Y)
        return
    nblk = max(1, min(Z.shape[1], numba.get_num_threads()))
    _apply_mass_numba(np.ascontiguousarray(conn, dtype=np.int64), np.ascontiguousarray(Me), Z, Y, nblk)
