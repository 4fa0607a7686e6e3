"""Apply element mass matrices to nodal data: Y += sum_e scatter(Me Z[conn_e]).

This is the product Ms Z of the consistent scalar mass matrix with a node-major
nodal matrix Z (n, m) without assembling Ms: ``apply_mass`` for any elements,
``apply_mass_affine`` for elements whose Me is a multiple of one reference matrix
(batched into large BLAS products). ``number_chunk`` and ``fill_rows`` gather the
rows of a chunk's nodes from the mode shapes in their own (N, n, 3) layout. The
numba kernels split the columns between threads, so no two threads write the
same entry; ``apply_mass_scipy`` assembles the sparse Ms and is the reference
the kernels are tested against.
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
    def _apply_mass_affine_numba(conn, scale, Mref, Z, Y, nblk, G):  # pragma: no cover
        ne, nn = conn.shape
        m = Z.shape[1]
        for blk in numba.prange(nblk):
            c0 = blk * m // nblk
            c1 = (blk + 1) * m // nblk
            w = c1 - c0
            Zb = np.zeros((nn, G * w))
            Yb = np.empty((nn, G * w))
            for g0 in range(0, ne, G):
                gn = min(G, ne - g0)
                if gn < G:
                    Zb[:, :] = 0.0
                for g in range(gn):
                    e = g0 + g
                    sc = scale[e]
                    base = g * w
                    for b in range(nn):
                        zr = Z[conn[e, b], c0:c1]
                        for c in range(w):
                            Zb[b, base + c] = sc * zr[c]
                np.dot(Mref, Zb, Yb)
                for g in range(gn):
                    e = g0 + g
                    base = g * w
                    for a in range(nn):
                        ya = Y[conn[e, a], c0:c1]
                        for c in range(w):
                            ya[c] += Yb[a, base + c]

    @numba.njit(cache=True)
    def _number_chunk_numba(conn, mark):  # pragma: no cover
        ne, nn = conn.shape
        U = np.empty(ne * nn, dtype=np.int64)
        local = np.empty((ne, nn), dtype=np.int64)
        k = 0
        for e in range(ne):
            for a in range(nn):
                node = conn[e, a]
                if mark[node] < 0:
                    mark[node] = k
                    U[k] = node
                    k += 1
                local[e, a] = mark[node]
        for r in range(k):
            mark[U[r]] = -1                      # leave the marker clean for the next chunk
        return U[:k].copy(), local

    @numba.njit(cache=True)
    def _fill_rows_numba(U, Zr, shapes, Z):  # pragma: no cover
        k = U.shape[0]
        N = shapes.shape[0]
        nr = Zr.shape[1]
        for r in range(k):
            for c in range(nr):
                Z[r, c] = Zr[U[r], c]
        for i in range(N):                       # mode by mode: each mode's slice is contiguous
            for r in range(k):
                node = U[r]
                Z[r, nr + 3 * i] = shapes[i, node, 0]
                Z[r, nr + 3 * i + 1] = shapes[i, node, 1]
                Z[r, nr + 3 * i + 2] = shapes[i, node, 2]


def number_chunk(conn: np.ndarray, mark: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The distinct nodes U (k,) of a chunk of elements in order of first use, and its
    connectivity renumbered into U (ne, nn). ``mark`` (n,) int64 all -1: scratch, left as found."""
    if numba is None:
        U, inv = np.unique(conn, return_inverse=True)
        return U, inv.reshape(conn.shape)
    return _number_chunk_numba(np.ascontiguousarray(conn, dtype=np.int64), mark)


def fill_rows(U: np.ndarray, Zr: np.ndarray, shapes: np.ndarray, Z: np.ndarray) -> None:
    """Z[:k] = [Zr[U], shapes[:, U, :] mode-major] (node-major rows, k = len(U))."""
    if numba is None:
        k = len(U)
        Z[:k, :Zr.shape[1]] = Zr[U]
        Z[:k, Zr.shape[1]:] = shapes[:, U, :].transpose(1, 0, 2).reshape(k, -1)
        return
    _fill_rows_numba(U, Zr, shapes, Z)


def apply_mass_affine(conn: np.ndarray, scale: np.ndarray, Mref: np.ndarray, Z: np.ndarray,
                      Y: np.ndarray, group: int = 32) -> None:
    """As apply_mass for elements whose mass matrices are scale_e Mref (affine elements:
    det J constant), ``group`` elements batched into one BLAS product."""
    if numba is None:
        apply_mass(conn, scale[:, None, None] * Mref, Z, Y)
        return
    _apply_mass_affine_numba(np.ascontiguousarray(conn, dtype=np.int64), np.ascontiguousarray(scale, dtype=float),
                             np.ascontiguousarray(Mref), Z, Y, _threads(Z.shape[1]), group)


def _threads(width: int) -> int:
    return max(1, min(width, numba.get_num_threads()))


def apply_mass(conn: np.ndarray, Me: np.ndarray, Z: np.ndarray, Y: np.ndarray) -> None:
    """Y += Ms Z (in place) where Ms = sum_e scatter(Me_e) on conn; Z, Y (n, m) C-contiguous float64."""
    if numba is None:
        apply_mass_scipy(conn, Me, Z, Y)
        return
    _apply_mass_numba(np.ascontiguousarray(conn, dtype=np.int64), np.ascontiguousarray(Me), Z, Y,
                      _threads(Z.shape[1]))
