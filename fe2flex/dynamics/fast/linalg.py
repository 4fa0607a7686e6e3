"""3x3 algebra for the compiled kernels: at this size a loop beats a BLAS call.
Kernels (jit.py): results go into arrays the caller gives (``out`` must not
alias an operand)."""
from __future__ import annotations

import numpy as np

from .jit import kernel

#: the six components of a symmetric 3x3 block, in the packed order of model.py
SYM = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))


def pack_symmetric(X: np.ndarray) -> np.ndarray:
    """(..., 3, 3) symmetric -> (6, ...) components (00, 11, 22, 01, 02, 12)."""
    return np.stack([X[..., a, b] for a, b in SYM])


@kernel
def inv3(A, out):
    """out = A^-1 for a 3x3 A (cofactors)."""
    c00 = A[1, 1] * A[2, 2] - A[1, 2] * A[2, 1]
    c01 = A[1, 2] * A[2, 0] - A[1, 0] * A[2, 2]
    c02 = A[1, 0] * A[2, 1] - A[1, 1] * A[2, 0]
    det = A[0, 0] * c00 + A[0, 1] * c01 + A[0, 2] * c02
    r = 1.0 / det
    out[0, 0] = c00 * r
    out[1, 0] = c01 * r
    out[2, 0] = c02 * r
    out[0, 1] = (A[0, 2] * A[2, 1] - A[0, 1] * A[2, 2]) * r
    out[1, 1] = (A[0, 0] * A[2, 2] - A[0, 2] * A[2, 0]) * r
    out[2, 1] = (A[0, 1] * A[2, 0] - A[0, 0] * A[2, 1]) * r
    out[0, 2] = (A[0, 1] * A[1, 2] - A[0, 2] * A[1, 1]) * r
    out[1, 2] = (A[0, 2] * A[1, 0] - A[0, 0] * A[1, 2]) * r
    out[2, 2] = (A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]) * r


@kernel
def mv3_into(A, x, out):
    """out = A x for a 3x3 A."""
    for a in range(3):
        out[a] = A[a, 0] * x[0] + A[a, 1] * x[1] + A[a, 2] * x[2]


@kernel
def mm3_into(A, B, out):
    """out = A B for 3x3 A, B."""
    for a in range(3):
        for b in range(3):
            out[a, b] = A[a, 0] * B[0, b] + A[a, 1] * B[1, b] + A[a, 2] * B[2, b]


@kernel
def mmt3_into(A, B, out):
    """out = A B^T for 3x3 A, B."""
    for a in range(3):
        for b in range(3):
            out[a, b] = A[a, 0] * B[b, 0] + A[a, 1] * B[b, 1] + A[a, 2] * B[b, 2]


@kernel
def set_symmetric(X, k6, v):
    """X[a, b] = X[b, a] = v for the packed component k6 of SYM (00, 11, 22, 01, 02, 12)."""
    a, b = SYM[k6]
    X[a, b] = v
    X[b, a] = v


@kernel
def cross_into(a, b, out):
    """out = a x b (out must not alias a or b)."""
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]
