"""Structures: mass, damping and stiffness matrices and where dampers attach.

Degrees of freedom are numbered from 1; number 0 is the ground.  In a shear
frame degree of freedom ``i`` is the horizontal displacement of floor ``i``
(floor 1 lowest) and storey ``i`` lies between floors ``i − 1`` and ``i``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import InputError

__all__ = ["Structure", "shear_frame", "location_vector"]


def _finite_positive_list(name, values):
    try:
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise InputError(name, "must be a list of numbers") from None
    if arr.ndim != 1 or arr.size == 0:
        raise InputError(name, "must be a non-empty list of numbers")
    for i, v in enumerate(arr):
        if not math.isfinite(v):
            raise InputError(f"{name}[{i + 1}]", f"must be finite, got {v}")
        if v <= 0:
            raise InputError(f"{name}[{i + 1}]", f"must be positive, got {v:g}")
    return arr


def _square(name, value, n=None):
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(name, "must be a square matrix of numbers") from None
    if a.ndim != 2 or a.shape[0] != a.shape[1] or a.shape[0] == 0:
        raise InputError(name, f"must be a square matrix, got shape {a.shape}")
    if n is not None and a.shape[0] != n:
        raise InputError(name, f"must be {n}x{n} like the mass matrix, got {a.shape[0]}x{a.shape[1]}")
    if not np.all(np.isfinite(a)):
        raise InputError(name, "has entries that are not finite")
    scale = max(np.max(np.abs(a)), 1e-300)
    if np.max(np.abs(a - a.T)) > 1e-10 * scale:
        raise InputError(name, "must be symmetric")
    return 0.5 * (a + a.T)


@dataclass(frozen=True, eq=False)
class Structure:
    """Mass, damping and stiffness of a linear structure.

    Parameters
    ----------
    mass : ndarray, shape (n, n)
        Mass matrix ``M0``, kg; symmetric positive definite.
    stiffness : ndarray, shape (n, n)
        Stiffness matrix ``K0``, N/m; symmetric positive definite.
    damping : ndarray, shape (n, n), optional
        Inherent damping ``C0``, N·s/m; symmetric.  Zero by default.
    kind : str
        ``"shear_frame"`` or ``"matrices"``; a shear frame knows its storeys.
    """

    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray | None = None
    kind: str = "matrices"

    def __post_init__(self):
        m = _square("structure.mass", self.mass)
        n = m.shape[0]
        k = _square("structure.stiffness", self.stiffness, n)
        c = None if self.damping is None else _square("structure.damping", self.damping, n)
        if c is not None and not np.any(c):
            c = None
        try:
            np.linalg.cholesky(m)
        except np.linalg.LinAlgError:
            raise InputError("structure.mass", "must be positive definite") from None
        try:
            np.linalg.cholesky(k)
        except np.linalg.LinAlgError:
            raise InputError("structure.stiffness", "must be positive definite") from None
        object.__setattr__(self, "mass", m)
        object.__setattr__(self, "stiffness", k)
        object.__setattr__(self, "damping", c)

    @property
    def n(self) -> int:
        """Number of degrees of freedom."""
        return self.mass.shape[0]

    def storey(self, i: int, field: str = "storeys") -> tuple[int, int]:
        """Degrees of freedom ``(i − 1, i)`` bounding storey ``i`` of a shear frame."""
        if self.kind != "shear_frame":
            raise InputError(field, "storeys exist only in a shear frame; use 'between' for matrices")
        if isinstance(i, bool) or not isinstance(i, (int, np.integer)):
            raise InputError(field, f"storey numbers must be integers, got {i!r}")
        if not 1 <= i <= self.n:
            raise InputError(field, f"storey {i} is out of range 1..{self.n}")
        return (int(i) - 1, int(i))


def shear_frame(masses, stiffnesses, rayleigh=(0.0, 0.0)) -> Structure:
    """Build a shear frame from floor masses and storey stiffnesses.

    Parameters
    ----------
    masses : sequence of float
        Floor masses ``m_i``, kg, floor 1 (lowest) first.
    stiffnesses : sequence of float
        Storey stiffnesses ``k_i``, N/m, storey 1 (ground to floor 1) first.
    rayleigh : (float, float)
        Coefficients ``(a0, a1)`` of inherent damping ``C0 = a0 M + a1 K``
        (1/s and s).

    Returns
    -------
    Structure
    """
    m = _finite_positive_list("structure.masses", masses)
    k = _finite_positive_list("structure.stiffnesses", stiffnesses)
    if len(m) != len(k):
        raise InputError("structure.stiffnesses", f"has {len(k)} entries but there are {len(m)} masses")
    try:
        a0, a1 = (float(x) for x in rayleigh)
    except (TypeError, ValueError):
        raise InputError("structure.rayleigh", "must be two numbers [a0, a1]") from None
    for name, v in (("structure.rayleigh[1]", a0), ("structure.rayleigh[2]", a1)):
        if not math.isfinite(v) or v < 0:
            raise InputError(name, f"must be finite and not negative, got {v:g}")
    n = len(m)
    K = np.zeros((n, n))
    for i in range(n):
        K[i, i] += k[i]
        if i + 1 < n:
            K[i, i] += k[i + 1]
            K[i, i + 1] = K[i + 1, i] = -k[i + 1]
    M = np.diag(m)
    C = a0 * M + a1 * K
    return Structure(M, K, C, kind="shear_frame")


def location_vector(n: int, dofs: tuple[int, int], field: str = "between") -> np.ndarray:
    """Vector ``e`` with ``L = e eᵀ`` for a two-node element (eq. 9).

    Parameters
    ----------
    n : int
        Number of degrees of freedom.
    dofs : (int, int)
        The two degrees of freedom it joins, 1-based; 0 is the ground.

    Returns
    -------
    ndarray, shape (n,)
        ``+1`` at the second node, ``−1`` at the first (ground rows omitted).
    """
    try:
        i, j = dofs
    except (TypeError, ValueError):
        raise InputError(field, f"each entry must be a pair [i, j] of DOF numbers, got {dofs!r}") from None
    for d in (i, j):
        if isinstance(d, bool) or not isinstance(d, (int, np.integer)):
            raise InputError(field, f"DOF numbers must be integers, got {d!r}")
        if not 0 <= d <= n:
            raise InputError(field, f"DOF {d} is out of range 0..{n} (0 is the ground)")
    if i == j:
        raise InputError(field, f"a damper needs two different DOFs, got [{i}, {j}]")
    e = np.zeros(n)
    if j:
        e[j - 1] += 1.0
    if i:
        e[i - 1] -= 1.0
    return e
