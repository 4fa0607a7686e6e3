"""Apply element mass matrices to nodal data: Y += sum_e scatter(Me Z[conn_e]).

This is the product Ms Z of the consistent scalar mass matrix with a nodal matrix
Z without assembling Ms. Two layouts of Z: a node-major (n, m) matrix
(``apply_mass``), or the Gram layout of fe2flex.invariants, Z = [Zr, phi] with
Zr (n, 4) and the mode shapes in their own (N, n, 3) array, read in place
(``apply_mass_modes``: no node-major copy of the mode data is made). The numba
kernels split the columns between threads, so no two threads write the same
entry; ``apply_mass_scipy`` assembles the sparse Ms and is the reference the
kernels are tested against.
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
            w = c1 - c0
            acc = np.empty(w)
            for e in range(ne):
                for a in range(nn):
                    acc[:] = 0.0
                    for b in range(nn):
                        s = Me[e, a, b]
                        zb = Z[conn[e, b], c0:c1]
                        for c in range(w):
                            acc[c] += s * zb[c]
                    ya = Y[conn[e, a], c0:c1]
                    for c in range(w):
                        ya[c] += acc[c]

    @numba.njit(parallel=True, fastmath=True, cache=True)
    def _apply_mass_modes_numba(conn, Me, Zr, shapes, Y, nblk):  # pragma: no cover - compiled
        ne, nn = conn.shape
        N = shapes.shape[0]
        nr = Zr.shape[1]
        for blk in numba.prange(nblk):
            # block 0 also takes the Zr columns; modes i0..i1 go to this block
            i0 = blk * N // nblk
            i1 = (blk + 1) * N // nblk
            off = nr if blk == 0 else 0
            w = off + 3 * (i1 - i0)
            c0 = nr + 3 * i0 - off
            Ze = np.empty((nn, w))
            Ye = np.empty((nn, w))
            for e in range(ne):
                for b in range(nn):
                    node = conn[e, b]
                    zb = Ze[b]
                    for c in range(off):
                        zb[c] = Zr[node, c]
                    for i in range(i0, i1):
                        k = off + 3 * (i - i0)
                        zb[k] = shapes[i, node, 0]
                        zb[k + 1] = shapes[i, node, 1]
                        zb[k + 2] = shapes[i, node, 2]
                # the element product through BLAS: ~1.7x the hand loop (measured)
                np.dot(Me[e], Ze, Ye)
                for a in range(nn):
                    ya = Y[conn[e, a], c0:c0 + w]
                    yr = Ye[a]
                    for c in range(w):
                        ya[c] += yr[c]


def _threads(width: int) -> int:
    return max(1, min(width, numba.get_num_threads()))


def apply_mass(conn: np.ndarray, Me: np.ndarray, Z: np.ndarray, Y: np.ndarray) -> None:
    """Y += Ms Z (in place) where Ms = sum_e scatter(Me_e) on conn; Z, Y (n, m) C-contiguous float64."""
    if numba is None:
        apply_mass_scipy(conn, Me, Z, Y)
        return
    _apply_mass_numba(np.ascontiguousarray(conn, dtype=np.int64), np.ascontiguousarray(Me), Z, Y,
                      _threads(Z.shape[1]))


def apply_mass_modes(conn: np.ndarray, Me: np.ndarray, Zr: np.ndarray, shapes: np.ndarray,
                     Y: np.ndarray) -> None:
    """Y += Ms [Zr, phi] (in place) for Zr (n, r), shapes (N, n, 3) and Y (n, r + 3N),
    column r + 3 i + a of the second factor being shapes[i, :, a]."""
    if numba is None:
        n, N = Zr.shape[0], shapes.shape[0]
        Z = np.concatenate([Zr, shapes.transpose(1, 0, 2).reshape(n, 3 * N)], axis=1)
        apply_mass_scipy(conn, Me, Z, Y)
        return
    _apply_mass_modes_numba(np.ascontiguousarray(conn, dtype=np.int64), np.ascontiguousarray(Me),
                            np.ascontiguousarray(Zr), np.ascontiguousarray(shapes), Y,
                            _threads(max(1, shapes.shape[0])))
