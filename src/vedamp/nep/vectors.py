"""Eigenvector comparisons shared by the solvers: the modal assurance criterion and Newton's normalisation."""

from __future__ import annotations

import numpy as np

__all__ = ["mac", "mac_matrix", "normaliser"]


def mac(a, b) -> np.ndarray:
    """Modal assurance criterion ``|aᴴb|² / (|a|²|b|²)`` of matching rows (batched), in [0, 1].

    Parameters
    ----------
    a, b : ndarray, shape (B, N) or (N,)

    Returns
    -------
    ndarray, shape (B,) (a float for 1-D input)
    """
    a2, b2 = np.atleast_2d(a), np.atleast_2d(b)
    num = np.abs(np.einsum("bi,bi->b", np.conj(a2), b2)) ** 2
    den = np.einsum("bi,bi->b", np.conj(a2), a2).real * np.einsum("bi,bi->b", np.conj(b2), b2).real
    out = num / np.maximum(den, 1e-300)
    return float(out[0]) if np.ndim(a) == 1 and np.ndim(b) == 1 else out


def mac_matrix(A, B) -> np.ndarray:
    """MAC of every row of ``A`` (P, N) with every row of ``B`` (Q, N), shape (P, Q)."""
    A, B = np.atleast_2d(A), np.atleast_2d(B)
    num = np.abs(A.conj() @ B.T) ** 2
    den = np.outer(np.einsum("ij,ij->i", A.conj(), A).real, np.einsum("ij,ij->i", B.conj(), B).real)
    return num / np.maximum(den, 1e-300)


def normaliser(q) -> np.ndarray:
    """``c = q / (qᴴq)`` per row, so that ``cᴴq = 1`` (the bordered Newton system's normalisation)."""
    return q / np.einsum("bi,bi->b", np.conj(q), q)[:, None]
