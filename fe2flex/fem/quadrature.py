"""Quadrature rules on the reference cells: each function returns (points, weights).

points (q, d) reference coordinates, weights (q,) summing to the reference cell's
measure. Reference cells (the ones fe2flex/fem/elements.py uses):

- line        [-1, 1]                                    length 2
- quad        [-1, 1]^2                                  area 4
- hex         [-1, 1]^3                                  volume 8
- triangle    {x, y >= 0, x + y <= 1}                    area 1/2
- tetrahedron {x, y, z >= 0, x + y + z <= 1}             volume 1/6
- wedge       triangle x [-1, 1] (z last)                volume 1
- pyramid     collapsed cube (u, v, w) in [-1, 1]^2 x [0, 1]: the physical
              reference point is (u (1 - w), v (1 - w), w); the weights here are
              plain Gauss weights on that cube, the (1 - w)^2 of the collapse comes
              out of the element's own Jacobian (see elements.Pyramid5)

Simplex rules of any degree are collapsed (Duffy) Gauss-Jacobi tensor rules
(Karniadakis & Sherwin, Spectral/hp Element Methods, 2nd ed., section 4.1.1): the
Jacobian (1 - u)^k of the collapse is absorbed into a Gauss-Jacobi weight, so a
rule with n points per direction is exact for total degree 2 n - 1.
"""
from __future__ import annotations

import numpy as np
from scipy.special import roots_jacobi, roots_legendre


def gauss_line(n: int) -> tuple[np.ndarray, np.ndarray]:
    """n-point Gauss-Legendre on [-1, 1]: points (n, 1), weights (n,); exact to degree 2n - 1."""
    x, w = roots_legendre(n)
    return x[:, None], w


def _tensor(*rules):
    pts = np.array(np.meshgrid(*[r[0][:, 0] for r in rules], indexing="ij"))
    wts = np.array(np.meshgrid(*[r[1] for r in rules], indexing="ij")).prod(axis=0)
    return pts.reshape(len(rules), -1).T.copy(), wts.reshape(-1)


def gauss_quad(n: int) -> tuple[np.ndarray, np.ndarray]:
    """n x n Gauss-Legendre on [-1, 1]^2: points (n^2, 2), weights summing to 4."""
    return _tensor(gauss_line(n), gauss_line(n))


def gauss_hex(n: int) -> tuple[np.ndarray, np.ndarray]:
    """n x n x n Gauss-Legendre on [-1, 1]^3: points (n^3, 3), weights summing to 8."""
    return _tensor(gauss_line(n), gauss_line(n), gauss_line(n))


def _jacobi01(n: int, alpha: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Jacobi on [0, 1] for the weight (1 - u)^alpha."""
    t, w = roots_jacobi(n, alpha, 0)
    return (1.0 + t) / 2.0, w / 2.0 ** (alpha + 1)


def _n_for_degree(degree: int) -> int:
    return max(1, (degree + 2) // 2)


def triangle_rule(degree: int) -> tuple[np.ndarray, np.ndarray]:
    """A rule on the unit triangle exact for polynomials of total degree ``degree``.

    Degree <= 2: the 3-point interior rule (Strang & Fix, table 4.1), points at
    (1/6, 1/6), (2/3, 1/6), (1/6, 2/3), weights 1/6. Higher: collapsed
    Gauss-Jacobi x Gauss-Legendre with n = ceil((degree + 1) / 2) points each way,
    x = u, y = (1 - u) v.
    """
    if degree <= 1:
        return np.array([[1.0 / 3.0, 1.0 / 3.0]]), np.array([0.5])
    if degree == 2:
        p = np.array([[1 / 6, 1 / 6], [2 / 3, 1 / 6], [1 / 6, 2 / 3]])
        return p, np.full(3, 1.0 / 6.0)
    n = _n_for_degree(degree)
    u, wu = _jacobi01(n, 1)
    v, wv = _jacobi01(n, 0)
    U, V = np.meshgrid(u, v, indexing="ij")
    W = np.outer(wu, wv)
    pts = np.stack([U, (1.0 - U) * V], axis=-1).reshape(-1, 2)
    return pts, W.reshape(-1)


def tetrahedron_rule(degree: int) -> tuple[np.ndarray, np.ndarray]:
    """A rule on the unit tetrahedron exact for total degree ``degree``.

    Degree <= 2: the symmetric 4-point rule (Keast 1986, rule 2; Zienkiewicz &
    Taylor table 5.4): points a = (5 + 3 sqrt 5)/20 on one barycentric coordinate
    and b = (5 - sqrt 5)/20 on the others, weights 1/24. Higher: collapsed
    Gauss-Jacobi, x = u, y = (1 - u) v, z = (1 - u)(1 - v) w, Jacobian
    (1 - u)^2 (1 - v), n = ceil((degree + 1) / 2) points per direction.
    """
    if degree <= 1:
        return np.array([[0.25, 0.25, 0.25]]), np.array([1.0 / 6.0])
    if degree == 2:
        a, b = (5.0 + 3.0 * np.sqrt(5.0)) / 20.0, (5.0 - np.sqrt(5.0)) / 20.0
        p = np.array([[b, b, b], [a, b, b], [b, a, b], [b, b, a]])
        return p, np.full(4, 1.0 / 24.0)
    n = _n_for_degree(degree)
    u, wu = _jacobi01(n, 2)
    v, wv = _jacobi01(n, 1)
    w, ww = _jacobi01(n, 0)
    U, V, Wc = np.meshgrid(u, v, w, indexing="ij")
    wts = wu[:, None, None] * wv[None, :, None] * ww[None, None, :]
    pts = np.stack([U, (1 - U) * V, (1 - U) * (1 - V) * Wc], axis=-1).reshape(-1, 3)
    return pts, wts.reshape(-1)


def wedge_rule(tri_degree: int, n_line: int) -> tuple[np.ndarray, np.ndarray]:
    """Triangle rule of ``tri_degree`` x ``n_line``-point Gauss on [-1, 1] (z last); weights sum to 1."""
    tp, tw = triangle_rule(tri_degree)
    lp, lw = gauss_line(n_line)
    pts = np.concatenate([np.repeat(tp, len(lw), axis=0), np.tile(lp, (len(tw), 1))], axis=1)
    return pts, np.outer(tw, lw).reshape(-1)


def pyramid_rule(n_uv: int, n_w: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss on the collapsed cube (u, v) in [-1, 1]^2, w in [0, 1]: n_uv^2 n_w points.

    The weights sum to 4 (the cube's measure); with the collapsed map's Jacobian,
    which carries (1 - w)^2, the rule integrates over the pyramid. Exact when the
    integrand times that Jacobian has degree <= 2 n_uv - 1 in u and v and
    <= 2 n_w - 1 in w.
    """
    w, ww = roots_legendre(n_w)
    wline = ((1.0 + w) / 2.0)[:, None], ww / 2.0
    return _tensor(gauss_line(n_uv), gauss_line(n_uv), wline)


def point_rule() -> tuple[np.ndarray, np.ndarray]:
    """The rule of a vertex cell: one point, weight 1 (points has shape (1, 0))."""
    return np.zeros((1, 0)), np.ones(1)
