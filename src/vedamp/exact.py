"""Every eigenvalue of a model with rational fractional orders, exactly.

When every exponent of the dampers is rational, ``α = p/q``, the substitution
``z = s^(1/q)`` turns ``D(s)`` into a rational matrix function of ``z``; with
one internal degree of freedom per damper of a series network it becomes the
matrix polynomial::

    [ z^{2q}M + z^q C + K + Σ_par N_g(z) E_g E_gᵀ      E_g      ] [q]
    [ −N_g(z) E_gᵀ                                     D_g(z) I ] [y] = 0

whose companion linearisation (:mod:`vedamp.nep.linearization`) gives all its
eigenvalues at once.

A viscoelastic layer ``B_l(z) A_l`` whose network has no poles (``D_l = 1``)
adds ``N_l(z) A_l`` to the polynomial.  One with poles cannot be multiplied
through by ``D_l(z)`` without adding ``D_l``'s roots as spurious eigenvalues
(of multiplicity ``n − rank A_l``), so it gets internal degrees of freedom like
a damper group, one per nonzero eigenvalue of ``A_l``: with
``A_l = U S Uᵀ`` (``U = V |Λ|^½`` from its eigenvalues ``Λ``,
``S = sign Λ``) and ``y = B_l S Uᵀ q`` the rows are ``[ … U ; −N_l S Uᵀ  D_l I ]``,
whose determinant is ``D_l^r det(D(s))`` with no new roots (``r = rank A_l``).
Layers are densified (this is a check for small models).  The eigenvalues of the principal sheet are the roots
with ``|arg z| < π/q`` (all roots when ``q = 1``), mapped back by ``s = z^q``.
This is independent of the continuation solver and serves to check it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .assembly import model_terms
from .nep.linearization import polynomial_eigenvalues
from .structure import as_dense

__all__ = ["ExactSpectrum", "exact_eigenvalues"]


@dataclass(frozen=True)
class ExactSpectrum:
    """All finite eigenvalues of the principal sheet.

    Attributes
    ----------
    eigenvalues : ndarray of complex
        ``s``, 1/s, sorted by imaginary part then real part.
    vectors : ndarray of complex, shape (n, count)
        Structural parts of the eigenvectors.
    q : int
        Denominator of the substitution ``z = s^(1/q)``.
    """

    eigenvalues: np.ndarray
    vectors: np.ndarray
    q: int

    def upper(self, tol: float = 1e-9) -> np.ndarray:
        """Eigenvalues with ``Im s ≥ 0`` (real ones included)."""
        s = self.eigenvalues
        return s[s.imag >= -tol * np.abs(s)]


def _strip_common_power(num, den):
    """Remove a common factor ``z^k`` of numerator and denominator (e.g. VsB's ``s^α``)."""
    nz = lambda c: next((i for i, v in enumerate(c) if v != 0), len(c))
    k = min(nz(num), nz(den))
    return num[k:], den[k:]


def _common_q(model, max_denominator=24):
    q = 1
    for group in model.dampers + model.layers:
        d = group.network.common_denominator(max_denominator)
        q = q * d // math.gcd(q, d)
    return q


def exact_eigenvalues(model, temperature=None, q: int | None = None) -> ExactSpectrum:
    """All eigenvalues of ``model`` on the principal sheet, by linearisation.

    Parameters
    ----------
    model : Model
    temperature : float, optional
        °C; the model's default if omitted.
    q : int, optional
        Denominator of the fractional orders; found from the networks if
        omitted (a ValueError if some order is not rational with a
        denominator of at most 24).

    Returns
    -------
    ExactSpectrum
    """
    T = model.resolve_temperature(temperature)
    q = _common_q(model) if q is None else int(q)
    n = model.n
    shifts = model.shift_factors(None if T is None else [T])[:, 0]
    terms = model_terms(model, sparse=False)
    polys = []
    for term in terms:
        num, den = term.network.shifted(shifts[term.row]).polynomial(q)
        num, den = np.asarray(num, float), np.asarray(den, float)
        if term.network.has_poles:
            num, den = _strip_common_power(num, den)
        polys.append((num, den))
    # internal variables: one per damper of a series group, one per nonzero
    # eigenvalue of the matrix of a layer with poles
    blocks = []  # (index into terms, U (n x r), S U^T (r x n))
    for k, term in enumerate(terms):
        if not term.network.has_poles:
            continue
        if term.kind == "damper":
            blocks.append((k, term.location, term.location.T))
        else:
            lam, V = np.linalg.eigh(as_dense(term.matrix))
            keep = np.abs(lam) > 1e-12 * max(np.max(np.abs(lam)), 1e-300)
            U = V[:, keep] * np.sqrt(np.abs(lam[keep]))
            blocks.append((k, U, np.sign(lam[keep])[:, None] * U.T))
    N = n + sum(U.shape[1] for _, U, _ in blocks)
    degree = max([2 * q] + [max(len(nm), len(dn)) - 1 for nm, dn in polys])
    A = [np.zeros((N, N)) for _ in range(degree + 1)]
    st = model.structure
    A[2 * q][:n, :n] += as_dense(st.mass)
    A[0][:n, :n] += as_dense(st.stiffness)
    if st.damping is not None:
        A[q][:n, :n] += as_dense(st.damping)
    # balance: z = rho * zeta with rho = omega_ref^(1/q); internal rows and
    # variables scaled by the size of N and D at s = i omega_ref
    omega_ref = float(model.undamped_modes()[0][0])
    rho = omega_ref ** (1.0 / q)
    zref = np.exp(1j * math.pi / (2 * q)) * rho
    row = n
    with_block = {k for k, _, _ in blocks}
    for k, U, SUt in blocks:
        num, den = polys[k]
        m = U.shape[1]
        n_ref = abs(np.polyval(num[::-1], zref)) or 1.0
        d_ref = abs(np.polyval(den[::-1], zref)) or 1.0
        A[0][:n, row:row + m] += (n_ref / d_ref) * U
        for j, c in enumerate(num):
            A[j][row:row + m, :n] -= (c / n_ref) * SUt
        for j, c in enumerate(den):
            A[j][row:row + m, row:row + m] += (c / d_ref) * np.eye(m)
        row += m
    for k, term in enumerate(terms):
        if k in with_block:
            continue
        num, den = polys[k]
        for j, c in enumerate(num / den[0]):  # networks without poles have D = 1
            A[j][:n, :n] += c * as_dense(term.matrix)
    zeta, V = polynomial_eigenvalues([a * rho**k for k, a in enumerate(A)], vectors=True)
    z = rho * zeta
    scale = max(np.max(np.abs(z)), 1.0) if len(z) else 1.0
    keep = np.abs(z) > 1e-10 * scale
    if q > 1:
        keep &= np.abs(np.angle(z)) < math.pi / q * (1 - 1e-12)
    z, V = z[keep], V[:, keep]
    s = z**q
    order = np.lexsort((s.real, np.round(s.imag, 12)))
    return ExactSpectrum(s[order], V[:n, order], q)
