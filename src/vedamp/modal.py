"""Modal characteristics of a damped structure (eq. 10, 11).

Mode ``i`` is the branch of the eigenproblem ``D(s) q = 0`` continued from the
``i``-th undamped mode (ascending frequency); the modes of a repeated undamped
frequency start from the combinations of its eigenspace that the damping
continues, least damped first (:mod:`vedamp.nep.continuation`).  For an eigenvalue
``s = μ + iη``::

    ω = |s|,      γ = −μ / |s|

An *overdamped* mode has met its conjugate on the real axis and split into two
real roots ``r1, r2``; for it vedamp reports the root of smaller magnitude as
its eigenvalue and, continuing eq. 11 through the meeting point (where
``|s|² = s s̄`` and ``2μ = s + s̄``), ``ω = √(r1 r2)`` and
``γ = −(r1 + r2) / (2√(r1 r2)) ≥ 1``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

from .errors import ConvergenceError, InputError
from .nep.continuation import BRANCH_CUT, CONVERGED, FAILED, OVERDAMPED, ContinuationOptions, continuation
from .response import sum_of_drifts_at

__all__ = ["Mode", "ModalResult", "modes", "modes_at"]


@dataclass(frozen=True)
class Mode:
    """One mode of the damped structure.

    Attributes
    ----------
    number : int
        1-based; the undamped mode it is continued from.
    eigenvalue : complex
        ``s_i``, 1/s (for an overdamped mode, its real root of smaller magnitude).
    vector : ndarray of complex, shape (n,)
        Mode shape on the structural degrees of freedom, largest entry 1.
    omega : float
        Natural frequency ``ω_i``, rad/s.
    damping_ratio : float
        ``γ_i`` (dimensionless).
    overdamped : bool
        The pair reached the real axis (or, for α < 1, the branch cut).
    residual : float or None
        Relative residual of eq. 10, ``‖D(s)q‖ / (Σ|coefficient|·‖matrix‖·‖q‖)``;
        None when no eigenvalue was reached (branch cut).
    real_roots : tuple of float
        Both real roots of an overdamped pair, smaller magnitude first.
    reason : str
        Why the mode is flagged, empty otherwise.
    undamped_omega : float
        ``ω`` of the undamped mode it started from, rad/s.
    """

    number: int
    eigenvalue: complex
    vector: np.ndarray
    omega: float
    damping_ratio: float
    overdamped: bool
    residual: float | None
    real_roots: tuple = ()
    reason: str = ""
    undamped_omega: float = math.nan

    def to_dict(self) -> dict:
        """JSON-ready dictionary (the ``modes`` entries of ``vedamp modes --format json``)."""
        out = {
            "mode": self.number,
            "eigenvalue": [float(self.eigenvalue.real), float(self.eigenvalue.imag)],
            "omega": float(self.omega),
            "damping_ratio": float(self.damping_ratio),
            "overdamped": bool(self.overdamped),
            "residual": None if self.residual is None else float(self.residual),
        }
        if self.real_roots:
            out["real_roots"] = [float(r) for r in self.real_roots]
        if self.reason:
            out["reason"] = self.reason
        return out


@dataclass(frozen=True)
class ModalResult:
    """All ``n`` modes of a model at one temperature.

    Attributes
    ----------
    temperature : float or None
        °C (None: every material at its reference temperature).
    modes : tuple of Mode
        Mode 1 first.
    sum_of_drifts : float
        ``S_m(ω_1)`` of eq. 17, s² (m per m/s² of ground acceleration).
    """

    temperature: float | None
    modes: tuple
    sum_of_drifts: float

    @property
    def eigenvalues(self) -> np.ndarray:
        """``s_i``, shape (n,)."""
        return np.array([m.eigenvalue for m in self.modes])

    @property
    def omega(self) -> np.ndarray:
        """``ω_i`` in rad/s, shape (n,)."""
        return np.array([m.omega for m in self.modes])

    @property
    def damping_ratio(self) -> np.ndarray:
        """``γ_i``, shape (n,)."""
        return np.array([m.damping_ratio for m in self.modes])

    @property
    def overdamped(self) -> np.ndarray:
        """Boolean flags, shape (n,)."""
        return np.array([m.overdamped for m in self.modes])

    @property
    def vectors(self) -> np.ndarray:
        """Mode shapes as columns, shape (n, n)."""
        return np.column_stack([m.vector for m in self.modes])

    def to_dict(self) -> dict:
        """JSON-ready dictionary (the output of ``vedamp modes --format json``)."""
        return {
            "temperature": self.temperature,
            "modes": [m.to_dict() for m in self.modes],
            "sum_of_drifts": float(self.sum_of_drifts),
        }

    def to_json(self, **kwargs) -> str:
        """The dictionary of :meth:`to_dict` as JSON text."""
        return json.dumps(self.to_dict(), **kwargs)

    def table(self) -> str:
        """A table for people."""
        temp = "reference temperature of each material" if self.temperature is None else f"{self.temperature:g} °C"
        lines = [f"Temperature: {temp}",
                 f"{'mode':>4}  {'Re s [1/s]':>13}  {'Im s [1/s]':>13}  {'omega [rad/s]':>13}  "
                 f"{'f [Hz]':>9}  {'damping ratio':>13}  {'residual':>9}  note"]
        for m in self.modes:
            res = "-" if m.residual is None else f"{m.residual:.1e}"
            note = ""
            if m.overdamped:
                note = "overdamped" + (f", real roots {m.real_roots[0]:.6g}, {m.real_roots[1]:.6g}"
                                       if m.real_roots else " (branch cut)")
            lines.append(f"{m.number:>4}  {m.eigenvalue.real:>13.6g}  {m.eigenvalue.imag:>13.6g}  "
                         f"{m.omega:>13.6g}  {m.omega / (2 * math.pi):>9.4g}  {m.damping_ratio:>13.6g}  "
                         f"{res:>9}  {note}")
        lines.append(f"Sum of drifts S_m(omega_1) = {self.sum_of_drifts:.6g} s^2 "
                     f"(per unit ground acceleration, at omega_1 = {self.modes[0].omega:.6g} rad/s)")
        return "\n".join(lines)

    def __str__(self):
        return self.table()


def _normalised(v):
    k = int(np.argmax(np.abs(v)))
    return v / v[k] if v[k] != 0 else v


def residual_scaling(model) -> np.ndarray:
    """Diagonal scaling ``d = 1/√diag(K)`` under which residuals are measured.

    The degrees of freedom of a finite-element model have different units
    (translations and rotations): the residual of ``S D(s) S`` with
    ``S = diag(d)`` does not depend on them.  For a shear frame ``d`` is
    nearly constant and changes little.
    """
    from .structure import is_sparse

    K = model.structure.stiffness
    diag = K.diagonal() if is_sparse(K) else np.diag(K)
    return 1.0 / np.sqrt(np.abs(diag))


def reduced_residuals(model, s, Q, temperature):
    """Relative residuals of eq. 10 for structural eigenpairs, after diagonal scaling.

    Parameters
    ----------
    model : Model
    s : ndarray of complex, shape (B,)
    Q : ndarray of complex, shape (B, n)
        Structural parts of the eigenvectors.
    temperature : float, array_like of shape (B,), or None
        °C, one for all pairs or one per pair.

    Returns
    -------
    ndarray, shape (B,)
        With ``S = diag(d)`` of :func:`residual_scaling` and ``y = S⁻¹q``:
        ``‖S D(s) q‖ / ((|s|²‖SMS‖ + |s|‖SCS‖ + ‖SKS‖ + Σ_g |B_g(s)| ‖S E_g E_gᵀ S‖
        + Σ_l |B_l(s)| ‖S A_l S‖) ‖y‖)`` (Frobenius norms; ``l`` runs over the layers).
    """
    from .model import _outer
    from .structure import matrix_norm

    st = model.structure
    s = np.atleast_1d(np.asarray(s, dtype=complex))
    d = residual_scaling(model)
    sparse = model.sparse

    def scaled_norm(A):
        if sparse:
            import scipy.sparse as sp

            S = sp.diags(d)
            return matrix_norm(S @ sp.csr_matrix(A) @ S)
        A = np.asarray(A)
        return float(np.linalg.norm(d[:, None] * A * d[None, :]))

    scale = np.abs(s) ** 2 * scaled_norm(st.mass) + scaled_norm(st.stiffness)
    if st.damping is not None:
        scale = scale + np.abs(s) * scaled_norm(st.damping)
    if temperature is None:
        shifts = np.ones((len(model.dampers) + len(model.layers), len(s)))
    else:
        shifts = model.shift_factors(np.broadcast_to(np.asarray(temperature, dtype=float), s.shape))
    for group, a in zip(model.dampers, shifts):
        scale = scale + np.abs(group.network(s, a)) * scaled_norm(_outer(group.location(model.n), sparse))
    for layer, a in zip(model.layers, shifts[len(model.dampers):]):
        scale = scale + np.abs(layer.network(s, a)) * scaled_norm(layer.matrix)
    if sparse:
        temps = np.broadcast_to(np.asarray(np.nan if temperature is None else temperature, dtype=float), s.shape)
        r = np.array([np.linalg.norm(d * (model.dynamic_stiffness_sparse(sb, None if temperature is None else tb) @ q))
                      for sb, tb, q in zip(s, temps, Q)])
    else:
        D = model.dynamic_stiffness(s, temperature)
        r = np.linalg.norm(d[None, :] * np.einsum("bij,bj->bi", D, Q), axis=1)
    return r / (scale * np.linalg.norm(Q / d[None, :], axis=1))


def _mode(number, br, n, residual, omega0):
    """One Mode from the end of its continuation branch."""
    q = _normalised(br.vector[:n])
    if br.status == OVERDAMPED:
        r1, r2 = br.real_roots
        omega = math.sqrt(r1 * r2)
        return Mode(number, complex(r1), q, omega, -(r1 + r2) / (2.0 * omega), True, residual, (r1, r2),
                    br.message, omega0)
    if br.status == BRANCH_CUT:
        s = complex(br.eigenvalue.real, 0.0)
        return Mode(number, s, q, abs(s), 1.0, True, None, (), br.message, omega0)
    s = complex(br.eigenvalue)
    return Mode(number, s, q, abs(s), -s.real / abs(s), False, residual, (), "", omega0)


#: Above this many degrees of freedom a sparse model needs ``lowest``.
ALL_MODES_LIMIT = 500


def mode_count(model, lowest: int | None = None) -> int:
    """How many modes :func:`modes_at` computes with ``lowest``: ``lowest`` checked, or all ``n``.

    Raises
    ------
    InputError
        ``--lowest`` out of ``1..n``, or missing for a sparse model above
        :data:`ALL_MODES_LIMIT` degrees of freedom.
    """
    n = model.n
    if lowest is None:
        if model.sparse and n > ALL_MODES_LIMIT:
            raise InputError("--lowest", f"the model has {n} degrees of freedom: say how many of the lowest "
                                         "modes to compute")
        return n
    if isinstance(lowest, bool) or not isinstance(lowest, (int, np.integer)) or not 1 <= lowest <= n:
        raise InputError("--lowest", f"must lie in 1..{n}, got {lowest}")
    return int(lowest)


def modes_at(model, temperatures, options: ContinuationOptions | None = None,
             lowest: int | None = None) -> list[ModalResult]:
    """Modes of ``model`` at several temperatures, solved as one batch.

    Parameters
    ----------
    model : Model
    temperatures : sequence of float or None
        °C.  ``[None]`` means every material at its reference temperature.
    options : ContinuationOptions, optional
    lowest : int, optional
        Continue only the branches of the ``lowest`` lowest undamped modes
        (all ``n`` by default; required for sparse models with more than
        :data:`ALL_MODES_LIMIT` degrees of freedom).

    Returns
    -------
    list of ModalResult
        One per temperature, in order.

    Raises
    ------
    ConvergenceError
        When a branch fails; the message names the mode.
    InputError
        A temperature at or below a material's WLF asymptote.
    """
    temps = list(temperatures)
    if any(t is None for t in temps):
        if not all(t is None for t in temps):
            raise ValueError("temperatures must be all numbers or all None")
        op_temps = None
        n_problems = 1
    else:
        op_temps = np.asarray(temps, dtype=float)
        n_problems = len(temps)
    count = mode_count(model, lowest)
    lowest = None if lowest is None else count
    mop = model.operator(op_temps)
    omega0, phi = model.undamped_modes(lowest)
    n_dof, N = model.n, mop.split.size
    n = len(omega0)  # modes per problem
    start_q = np.zeros((n, N), dtype=complex)
    start_q[:, :n_dof] = phi.T
    P = n_problems
    s0 = np.tile(1j * omega0, P)
    q0 = np.tile(start_q, (P, 1))
    p = np.repeat(np.arange(P), n)
    branches = continuation(mop.split, s0, q0, p, options)
    for b, br in enumerate(branches):
        if br.status == FAILED:
            where = "" if temps[b // n] is None else f" at {temps[b // n]:g} °C"
            raise ConvergenceError(f"mode {b % n + 1}{where}: {br.message}", mode=b % n + 1, last=br)
    # residuals of every eigenpair (both roots of an overdamped pair) in one batch
    points, vectors, owner, point_temps = [], [], [], []
    for b, br in enumerate(branches):
        pairs = (zip(br.real_roots, br.real_vectors) if br.status == OVERDAMPED
                 else [(br.eigenvalue, br.vector)] if br.status == CONVERGED else [])
        for root, vec in pairs:
            points.append(complex(root))
            vectors.append(vec[:n_dof])
            owner.append(b)
            point_temps.append(temps[b // n])
    residual = [None] * len(branches)
    if points:
        T_arg = None if op_temps is None else np.array(point_temps, dtype=float)
        for b, r in zip(owner, reduced_residuals(model, np.array(points), np.array(vectors), T_arg)):
            residual[b] = max(residual[b] or 0.0, float(r))
    all_modes = [_mode(b % n + 1, br, n_dof, residual[b], float(omega0[b % n])) for b, br in enumerate(branches)]
    omega1 = np.array([all_modes[k * n].omega for k in range(len(temps))])
    sm = sum_of_drifts_at(model, omega1, op_temps)
    return [ModalResult(None if temps[k] is None else float(temps[k]), tuple(all_modes[k * n:(k + 1) * n]),
                        float(sm[k])) for k in range(len(temps))]


def modes(model, temperature=None, options: ContinuationOptions | None = None,
          lowest: int | None = None) -> ModalResult:
    """Natural frequencies, damping ratios and mode shapes at one temperature.

    Parameters
    ----------
    model : Model
    temperature : float, optional
        °C; the model's default if omitted.
    options : ContinuationOptions, optional
    lowest : int, optional
        Only the modes continued from the ``lowest`` lowest undamped modes.

    Returns
    -------
    ModalResult
    """
    return modes_at(model, [model.resolve_temperature(temperature)], options, lowest)[0]
