"""Exact eigenvalues of matrix polynomials by companion linearisation.

``P(z) = Σ_{k=0}^{d} z^k A_k`` has the same finite eigenvalues as the
``dN × dN`` pencil ``𝒜 x = z ℬ x`` with ``x = (v, z v, …, z^{d−1} v)``::

    𝒜 = [  0    I    0  …   0      ]     ℬ = diag(I, …, I, A_d)
        [  ⋮              ⋱         ]
        [ −A_0 −A_1  …  −A_{d−1}    ]

solved by the QZ algorithm (``scipy.linalg.eig``), which returns the
eigenvalues at infinity of a singular ``A_d`` as infinities; they are dropped.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

__all__ = ["companion_pencil", "polynomial_eigenvalues"]


def companion_pencil(coefficients):
    """The first companion pencil ``(𝒜, ℬ)`` of a matrix polynomial.

    Parameters
    ----------
    coefficients : sequence of ndarray, each (N, N)
        ``A_0, A_1, …, A_d`` (lowest power first), d ≥ 1.
    """
    A = [np.asarray(a, dtype=complex) for a in coefficients]
    d = len(A) - 1
    if d < 1:
        raise ValueError("a matrix polynomial of degree at least 1 is needed")
    N = A[0].shape[0]
    big_a = np.zeros((d * N, d * N), dtype=complex)
    big_b = np.eye(d * N, dtype=complex)
    for k in range(d - 1):
        big_a[k * N:(k + 1) * N, (k + 1) * N:(k + 2) * N] = np.eye(N)
    for k in range(d):
        big_a[(d - 1) * N:, k * N:(k + 1) * N] = -A[k]
    big_b[(d - 1) * N:, (d - 1) * N:] = A[d]
    return big_a, big_b


def polynomial_eigenvalues(coefficients, vectors: bool = False):
    """All finite eigenvalues (and optionally eigenvectors) of ``Σ z^k A_k``.

    Parameters
    ----------
    coefficients : sequence of ndarray, each (N, N)
        Lowest power first.
    vectors : bool
        Also return the eigenvectors ``v`` (columns, shape (N, count)).

    Returns
    -------
    ndarray of complex
        Finite eigenvalues ``z``; with ``vectors``, a pair ``(z, V)``.
    """
    A = [np.asarray(a, dtype=complex) for a in coefficients]
    while len(A) > 2 and not np.any(A[-1]):
        A.pop()
    N = A[0].shape[0]
    big_a, big_b = companion_pencil(A)
    if vectors:
        w, vr = scipy.linalg.eig(big_a, big_b, right=True)
    else:
        w = scipy.linalg.eig(big_a, big_b, right=False)
    finite = np.isfinite(w) & (np.abs(w) < 1e250)
    if not vectors:
        return w[finite]
    return w[finite], vr[:N, finite]
