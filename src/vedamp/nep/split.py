"""Nonlinear eigenproblems in split form.

A split operator is a sum of constant matrices times scalar functions::

    T(s) = Σ_k f_k(s) A_k

(SLEPc's ``NEPSetSplitOperator``, NEP-PACK's ``SPMF_NEP``).  Here a batch of
problems that share the matrices but differ in the scalar functions (the same
structure at several temperatures, say) is one operator: ``f_k(s, p)`` takes
the index ``p`` of the problem.

For continuation each term is either *fixed* or *damping*; the homotopy
``T(s, t) = Σ_fixed f_k A_k + t Σ_damping f_k A_k`` switches the damping on as
``t`` goes from 0 to 1.  Nothing here knows about dampers or structures.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

__all__ = ["Term", "SplitOperator", "monomial"]

#: ``fn(s, p) -> (f, df/ds)``; ``s`` complex array (B,), ``p`` int array (B,).
ScalarFunction = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


def monomial(power: int) -> ScalarFunction:
    """The scalar function ``s**power`` (power 0, 1 or 2) and its derivative."""

    if power == 0:
        def fn(s, p):
            return np.ones_like(s), np.zeros_like(s)
    elif power == 1:
        def fn(s, p):
            return s, np.ones_like(s)
    elif power == 2:
        def fn(s, p):
            return s * s, 2.0 * s
    else:  # pragma: no cover - not used
        raise ValueError(power)
    return fn


@dataclass(frozen=True)
class Term:
    """One term ``f(s) A`` of a split operator.

    Parameters
    ----------
    matrix : ndarray, shape (N, N)
        The constant matrix ``A``.
    function : callable
        ``function(s, p) -> (f, df)`` for complex points ``s`` (B,) and problem
        indices ``p`` (B,).
    damping : bool
        True when the homotopy parameter scales this term.
    name : str
        For messages.
    """

    matrix: np.ndarray
    function: ScalarFunction
    damping: bool = False
    name: str = ""


class SplitOperator:
    """``T(s, t) = Σ_k w_k(t) f_k(s) A_k`` with ``w_k = t`` for damping terms, else 1.

    Parameters
    ----------
    terms : sequence of Term
        All matrices must be dense and of one shape ``(N, N)``.
    n_problems : int
        Number of problems in the batch (range of the index ``p``).
    real : bool
        True when every ``f_k`` is real for real ``s`` (no fractional powers);
        then a conjugate pair of eigenvalues may meet on the negative real
        axis and split into two real ones.  Otherwise that axis is a branch
        cut.
    """

    def __init__(self, terms, n_problems: int = 1, real: bool = False):
        self.terms = tuple(terms)
        if not self.terms:
            raise ValueError("a split operator needs at least one term")
        self.size = self.terms[0].matrix.shape[0]
        for term in self.terms:
            if term.matrix.shape != (self.size, self.size):
                raise ValueError(f"term {term.name!r} has shape {term.matrix.shape}")
        self.n_problems = int(n_problems)
        self.real = bool(real)
        stack = np.array([np.asarray(t.matrix) for t in self.terms])
        self._real_matrices = not np.iscomplexobj(stack)
        self._flat = stack.reshape(len(self.terms), -1)
        self._damping = np.array([t.damping for t in self.terms])
        self.norms = np.array([np.linalg.norm(np.asarray(t.matrix), "fro") for t in self.terms])

    def coefficients(self, s, p):
        """Scalar functions and their derivatives, arrays of shape (B, n_terms)."""
        s = np.asarray(s, dtype=complex)
        p = np.asarray(p, dtype=int)
        f = np.empty((s.size, len(self.terms)), dtype=complex)
        df = np.empty_like(f)
        for k, term in enumerate(self.terms):
            f[:, k], df[:, k] = term.function(s, p)
        return f, df

    def _weights(self, t):
        t = np.asarray(t, dtype=float)
        return np.where(self._damping[None, :], t[:, None], 1.0)

    def matrices(self, s, t, p, which: str = "T dT Tt"):
        """``T``, ``∂T/∂s`` and ``∂T/∂t`` at a batch of points.

        Parameters
        ----------
        s : ndarray, shape (B,)
            Complex points.
        t : ndarray, shape (B,)
            Homotopy parameters (1 for the full problem).
        p : ndarray of int, shape (B,)
            Problem index of each point.

        Returns
        -------
        T, dT_ds, dT_dt : ndarray, shape (B, N, N)
            Those named in ``which`` (a subset of ``"T dT Tt"``, in that
            order); the others are None.
        """
        f, df = self.coefficients(s, p)
        w = self._weights(t)
        n, B = self.size, len(f)
        parts = {"T": lambda: w * f, "dT": lambda: w * df, "Tt": lambda: f * self._damping[None, :]}
        names = [k for k in ("T", "dT", "Tt") if k in which.split()]
        out = self._combine(np.concatenate([parts[k]() for k in names])).reshape(len(names), B, n, n)
        got = dict(zip(names, out))
        return got.get("T"), got.get("dT"), got.get("Tt")

    def linearised(self, s, t, p, q):
        """``T`` and the products ``T q``, ``∂T/∂s q``, ``∂T/∂t q`` at a batch of points.

        Cheaper than :meth:`matrices` when only the products of the
        derivatives are needed (Newton's method): they are formed term by term
        from ``A_k q``.

        Parameters
        ----------
        s, t, p : ndarray, shape (B,)
            As for :meth:`matrices`.
        q : ndarray, shape (B, N)

        Returns
        -------
        T : ndarray, shape (B, N, N)
        Tq, dTq, Ttq : ndarray, shape (B, N)
        """
        f, df = self.coefficients(s, p)
        w = self._weights(t)
        B, n = len(f), self.size
        T = self._combine(w * f).reshape(B, n, n)
        if self._real_matrices:
            stack = self._flat.reshape(-1, n, n)
            Aq = (stack @ np.ascontiguousarray(q.real.T)) + 1j * (stack @ np.ascontiguousarray(q.imag.T))
        else:
            Aq = self._flat.reshape(-1, n, n) @ q.T
        Aq = Aq.transpose(2, 0, 1)  # (B, K, N)
        Tq = np.einsum("bk,bki->bi", w * f, Aq)
        dTq = np.einsum("bk,bki->bi", w * df, Aq)
        Ttq = np.einsum("bk,bki->bi", f * self._damping[None, :], Aq)
        return T, Tq, dTq, Ttq

    def _combine(self, coef):
        """``Σ_k coef[:, k] A_k`` as flat rows; real matrices take two real products."""
        if self._real_matrices:
            out = np.empty((coef.shape[0], self._flat.shape[1]), dtype=complex)
            # contiguous copies: matmul on strided views takes a slow path
            out.real = np.ascontiguousarray(coef.real) @ self._flat
            out.imag = np.ascontiguousarray(coef.imag) @ self._flat
            return out
        return coef @ self._flat

    def relative_residual(self, s, v, p, t=None):
        """``‖T(s) v‖ / (Σ_k |f_k(s)| ‖A_k‖_F ‖v‖)`` for a batch of pairs.

        Parameters
        ----------
        s : ndarray, shape (B,)
        v : ndarray, shape (B, N)
        p : ndarray of int, shape (B,)
        t : ndarray, shape (B,), optional
            Homotopy parameters; 1 (the full problem) by default.
        """
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        v = np.atleast_2d(v)
        t = np.ones(s.shape) if t is None else np.asarray(t, dtype=float)
        f, _ = self.coefficients(s, p)
        w = self._weights(t)
        T = self._combine(w * f).reshape(len(s), self.size, self.size)
        r = np.linalg.norm(np.einsum("bij,bj->bi", T, v), axis=1)
        scale = (np.abs(w * f) @ self.norms) * np.linalg.norm(v, axis=1)
        return r / scale
