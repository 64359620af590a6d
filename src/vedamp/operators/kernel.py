"""The one point-solve kernel: ``D(s)⁻¹ b`` at many points ``s``.

Every analysis that needs the dynamic stiffness solved at many points calls this module: the frequency
response and ``S_m`` (:mod:`vedamp.response.frequency`), random vibration, FFT time histories, the design
objectives, the tracking of modes along temperature and the drift sensitivities.  It chooses how to solve
from the operator's storage, its size and the memory budget (:mod:`vedamp.limits`):

``"dense"``
    Dense operators: batches of ``B`` points at once (``T`` assembled for the batch as one matrix product of
    the term coefficients, then one batched LAPACK ``gesv``); ``B`` is set so that a batch's matrices take at
    most :data:`vedamp.limits.DENSE_BATCH_BYTES`.
``"banded"``
    Sparse operators of small bandwidth (a shear frame's tridiagonal ``D(s)``): LAPACK's banded LU
    (``scipy.linalg.solve_banded``), the band of each point one matrix product and one scatter of the terms'
    entries, found once.
``"sparse"``
    Other sparse operators: one sparse LU (SuperLU) per point.

Singular points are reported one way, whatever the path: a boolean mask :attr:`PointSolution.singular`,
``True`` where ``D(s)`` is exactly singular in floating point or the solution is not finite, with the
solution's rows at those points set to NaN.  The callers decide what a singular point means (an undamped
resonance in an FRF is a value, in a random response an unbounded variance).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import limits
from ..nep.split import SplitOperator, batched_solve

__all__ = ["PointSolution", "solve_operator", "solve_points", "solver_kind"]

#: Largest total bandwidth ``l + u + 1`` of a sparse operator solved banded (above it, or when the band holds
#: far more entries than the matrix, one sparse LU per point).
MAX_BAND = 201

#: Dense operators from this size on whose terms are all tridiagonal (shear frames of up to
#: :data:`vedamp.limits.SPARSE_FRAME_ABOVE` storeys) are solved by the vectorised tridiagonal elimination
#: instead of batched dense LU: 20 000 points of a frame with two KsB dampers took 0.018 s against 0.030 s at
#: 8 storeys, 0.039 s against 0.114 s at 16, 0.107 s against 0.638 s at 40 (one BLAS thread).  Smaller frames
#: keep dense LU by default, so that their analyses' numbers stay as they were (a design search over a record
#: moves at rounding level with them); a caller may ask for the elimination from a smaller size
#: (``tridiagonal_from``, as the FRF design objective does): 40 000 points of a frame of three random
#: tridiagonal terms (medians of 5, the bands formed by one real product, blocks of :data:`TRIDIAGONAL_BLOCK`
#: · 100/n points below 100 DOFs) took 0.44 of the dense time at 2 DOFs, 0.54 at 3, 0.41 at 4, 0.32 at 5,
#: 0.29 at 8, 0.17 at 12.
BANDED_DENSE_ABOVE = 8

#: Largest growth of the elimination without interchanges a tridiagonal solve accepts (:func:`tridiagonal_solve`):
#: ``max_i (|l_i| |u_{i−1}| + |d_i|) / (|a_{i,i−1}| + |a_ii| + |a_{i,i+1}|)``, the factor by which ``|L||U|``
#: exceeds ``|A|`` row by row (the backward error of LU without pivoting of a tridiagonal matrix is a few ε
#: times ``|L||U|``, Higham, *Accuracy and Stability of Numerical Algorithms*, §9.6); at most this, the
#: backward error is that of partial pivoting's (whose growth is at most a few), and the systems above it
#: are solved again by LAPACK's ``gtsv`` (partial pivoting).
TRIDIAGONAL_GROWTH = 8.0

#: Most points per block of a tridiagonal solve (the rows of a block stay in cache: 6 000 points of a
#: 1 000-DOF frame took 2.55 s in blocks of 512 against 3.34 s in one block of the batch budget's 1 800 on the
#: loaded machine, 0.22 s against 0.38 s at 100 DOFs; 256 and 1 024 in between).  Below 100 DOFs a block
#: holds as many values as 512 points of 100 DOFs (``512 · 100/n`` points): at 5 DOFs blocks of 512 points
#: took twice the time of blocks of 10 240 (40 000 points, the term coefficients formed per block).  The
#: 1 000-storey FFT history (32 401 points): in one process solving repeatedly, blocks of 1 864 took a median
#: 3.41 s of CPU against 4.72 s for 512, but whole ``vedamp history`` processes 5.85 s against 5.57 s (a fresh
#: process faults in the larger blocks' temporaries).
TRIDIAGONAL_BLOCK = 512

#: Most systems a tridiagonal block solves by one LAPACK ``gtsv`` call each rather than by the vectorised
#: elimination (also at most twice the order): the elimination costs some 6 µs of array operations per row
#: whatever the number of systems, a ``gtsv`` call about 7 µs at 100 DOFs.  Measured (one BLAS thread, two
#: right-hand sides): 100 DOFs, 64 systems 0.47 ms against 1.02, 128 systems 1.07 against 1.34, 512 systems
#: 4.3 against 2.8; 10 DOFs, 8 systems 0.018 against 0.13, 128 systems 0.28 against 0.18; 1000 DOFs, 128
#: systems 10 against 23 ms.  A caller asks for it (``tridiagonal_direct``, as random vibration does): by default
#: every block takes the elimination, so that a point's solution does not depend on the points solved with it
#: (a batch of designs gives each design's numbers bit for bit), and a process that never imports
#: ``scipy.linalg`` (an FFT history, 0.15 s of import at 100 storeys) need not.
TRIDIAGONAL_DIRECT = 256

#: A solve that amplifies the right-hand side by this much relative to ``‖D‖₁`` (``ε ‖D‖₁ ‖x‖₁/‖b‖₁``) is
#: singular to rounding: less than one correct digit (:meth:`PointSolution.singular_to_rounding`).
ROUNDING_SINGULAR = 0.1

#: Points per block on the sparse paths: the term coefficients (and, banded, the band values) of a block are
#: formed at once.
SPARSE_BLOCK = 256


@dataclass(frozen=True)
class PointSolution:
    """``D(s)⁻¹ b`` at a batch of points.

    Attributes
    ----------
    x : ndarray of complex
        Shape ``(W, N)`` or ``(W, N, k)`` (points first), or ``(N, W)`` with ``dofs_first``; the units of
        ``b`` divided by N/m.  NaN at singular points.
    singular : ndarray of bool, shape (W,)
        Where ``D(s)`` is singular (or the solution not finite).
    method : str
        ``"dense"``, ``"banded"`` or ``"sparse"``: how the points were solved.
    amplification : ndarray, shape (W,), or None
        With ``measure=True``: ``ε ‖D‖₁ ‖x‖₁ / ‖b‖₁`` at each point (``‖D‖₁`` bounded by ``Σ_k |f_k| ‖A_k‖₁``,
        free from the term coefficients), about ``ε cond₁(D)`` when ``b`` excites the near-null space; at
        :data:`ROUNDING_SINGULAR` or more the solution has less than one correct digit (a rounding-level pivot,
        not an exact zero that LAPACK would flag): see :meth:`singular_to_rounding`.
    """

    x: np.ndarray
    singular: np.ndarray
    method: str
    amplification: np.ndarray | None = None

    def singular_to_rounding(self) -> np.ndarray:
        """Where ``D`` is singular or singular to working precision (needs ``measure=True``), shape (W,)."""
        if self.amplification is None:
            raise ValueError("solve with measure=True to tell points singular to rounding")
        return self.singular | ~(self.amplification < ROUNDING_SINGULAR)

    def first_singular(self, points) -> complex | None:
        """The first of ``points`` at which ``D`` is singular, or None."""
        if not self.singular.any():
            return None
        return complex(np.asarray(points)[int(np.argmax(self.singular))])


def solver_kind(op: SplitOperator) -> str:
    """``"dense"``, ``"banded"`` or ``"sparse"``: the path :func:`solve_operator` takes for ``op``."""
    if not op.sparse:
        return "dense"
    return "banded" if _Banded.of(op) is not None else "sparse"


def solve_points(model, s, temperature, rhs, *, per_point: bool = False, dofs_first: bool = False,
                 measure: bool = False) -> PointSolution:
    """``D(s)⁻¹ b`` of a model (eq. 13, no internal DOFs) at points ``s``.

    Parameters
    ----------
    model : Model
    s : array_like of complex, shape (W,)
        Points of the Laplace variable, 1/s (``iω`` for a frequency response).
    temperature : float, array_like of shape (W,), or None
        °C, one for all points or one per point (None: every material at its reference temperature).
    rhs : ndarray
        ``b``: shape ``(n,)`` or ``(n, k)``, the same at every point; with ``per_point``, ``(W, n)`` or
        ``(W, n, k)``.
    per_point : bool
        ``rhs`` holds one right-hand side (or block) per point.
    dofs_first : bool
        Return ``x`` as ``(n, W)`` (a DOF's values over the points contiguous), for one right-hand side.
    measure : bool
        Also measure each solve's amplification (:attr:`PointSolution.amplification`), to tell points that are
        singular to rounding.

    Returns
    -------
    PointSolution
    """
    from .assembly import point_operator

    s = np.atleast_1d(np.asarray(s, dtype=complex))
    op, p = point_operator(model, s, temperature)
    return solve_operator(op, s, p, rhs, per_point=per_point, dofs_first=dofs_first, measure=measure)


def solve_operator(op: SplitOperator, s, p, rhs, *, per_point: bool = False, dofs_first: bool = False,
                   measure: bool = False, coefficients=None, tridiagonal_from: int | None = None,
                   tridiagonal_direct: int = 0) -> PointSolution:
    """``T(s_b)⁻¹ b`` at ``t = 1`` for points ``s_b`` of problems ``p_b`` of a split operator.

    Parameters
    ----------
    op : SplitOperator
        Dense or sparse, with or without internal DOFs (``N = op.size`` unknowns).
    s : array_like of complex, shape (W,)
    p : array_like of int, shape (W,) or scalar
        Problem (temperature) index of each point.
    rhs, per_point, dofs_first, measure
        As in :func:`solve_points`, with ``N`` unknowns.
    coefficients : ndarray of complex, shape (W, terms), optional
        The terms' scalar functions at the points (``op.coefficients(s, p)[0]``), when the caller has them
        already (they are not evaluated again).
    tridiagonal_from : int, optional
        Smallest size of a dense tridiagonal operator solved by the vectorised elimination,
        :data:`BANDED_DENSE_ABOVE` by default.
    tridiagonal_direct : int
        A tridiagonal block of at most this many points (and at most twice the order) is solved by one LAPACK
        ``gtsv`` call per point instead of the vectorised elimination (faster for few points:
        :data:`TRIDIAGONAL_DIRECT`); 0 (default): the elimination whatever the count.

    Returns
    -------
    PointSolution
    """
    s = np.atleast_1d(np.asarray(s, dtype=complex))
    W, N = len(s), op.size
    p = np.broadcast_to(np.asarray(p, dtype=int), (W,))
    rhs = np.asarray(rhs, dtype=complex)
    single = rhs.ndim == (2 if per_point else 1)
    if per_point and rhs.shape[0] != W:
        raise ValueError(f"per-point right-hand sides: {rhs.shape[0]} for {W} points")
    if dofs_first and not single:
        raise ValueError("dofs_first needs one right-hand side per point")
    k = 1 if single else rhs.shape[-1]
    x = np.empty((N, W) if dofs_first else ((W, N) if single else (W, N, k)), dtype=complex)  # every block stored
    singular = np.zeros(W, dtype=bool)
    norm = np.zeros(W) if measure else None  # a bound of ‖D‖₁ at each point
    term_norms = _term_norms(op) if measure else None

    def coef(lo, hi, by_term=False):  # (B, terms), or (terms, B) by term
        if coefficients is not None:
            f = np.asarray(coefficients, dtype=complex)[lo:hi]
            return np.ascontiguousarray(f.T) if by_term else f
        return op.coefficient_values(s[lo:hi], p[lo:hi], by_term=by_term)

    def block_rhs(lo, hi):
        if per_point:
            return rhs[lo:hi]
        return np.broadcast_to(rhs, (hi - lo, *rhs.shape))

    def store(lo, hi, values, bad):
        if bad.any():
            values = np.where(bad.reshape(-1, *([1] * (values.ndim - 1))), np.nan, values)
        if dofs_first:
            x[:, lo:hi] = values.T
        else:
            x[lo:hi] = values
        singular[lo:hi] = bad

    banded = _Banded.of(op, tridiagonal_from)
    if banded is None and not op.sparse:
        size = max(1, limits.DENSE_BATCH_BYTES // (48 * N * N))  # T, LAPACK's copy of it, the assembly
        for lo in range(0, W, size):
            hi = min(W, lo + size)
            f = coef(lo, hi)
            T = op.assembled(f)
            if norm is not None:
                norm[lo:hi] = np.abs(f) @ term_norms
            values, ok = batched_solve(T, np.array(block_rhs(lo, hi)))
            store(lo, hi, values, ~ok)
        return PointSolution(x, singular, "dense", _amplification(norm, x, rhs, per_point, dofs_first))
    method = "sparse" if banded is None else "banded"
    block = SPARSE_BLOCK if banded is None else banded.block_size(k)
    for lo in range(0, W, block):
        hi = min(W, lo + block)
        f = coef(lo, hi, by_term=banded is not None)
        b = block_rhs(lo, hi)
        if banded is not None:
            values, ok = banded.solve_block(f, b, tridiagonal_direct)
        else:
            values, ok = _sparse_block(op, f, b)
        if norm is not None:
            norm[lo:hi] = term_norms @ np.abs(f) if banded is not None else np.abs(f) @ term_norms
        store(lo, hi, values, ~(ok & np.all(np.isfinite(values).reshape(hi - lo, -1), axis=1)))
    return PointSolution(x, singular, method, _amplification(norm, x, rhs, per_point, dofs_first))


def _term_norms(op) -> np.ndarray:
    """``‖A_k‖₁`` (the largest column sum) of each term's matrix: ``Σ_k |f_k(s)| ‖A_k‖₁ ≥ ‖D(s)‖₁``, the bound
    the amplification uses (exact up to the cancellation between terms, a factor of a few, where the test's
    threshold leaves thirteen decades of room)."""
    out = np.empty(len(op.terms))
    for k, term in enumerate(op.terms):
        A = term.matrix
        if hasattr(A, "tocsc"):
            out[k] = float(abs(A).sum(axis=0).max()) if A.nnz else 0.0
        else:
            out[k] = float(np.abs(np.asarray(A)).sum(axis=0).max()) if np.size(A) else 0.0
    return out


def _amplification(norm, x, rhs, per_point, dofs_first):
    """``ε ‖D‖₁ ‖x‖₁ / ‖b‖₁`` per point (None without ``norm``); infinite where ``x`` is not finite."""
    if norm is None:
        return None
    xs = x.T if dofs_first else x
    W = xs.shape[0]
    xn = np.abs(xs).reshape(W, -1).sum(axis=1)
    b = np.abs(rhs).reshape(W, -1).sum(axis=1) if per_point else np.full(W, float(np.abs(rhs).sum()))
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        amp = np.finfo(float).eps * norm * xn / b
    return np.where(np.isfinite(xn), np.where(b > 0, amp, 0.0), np.inf)


def _sparse_block(op, coef, rhs):
    """One SuperLU factorisation per point: ``coef`` (B, terms), ``rhs`` (B, N[, k])."""
    import scipy.sparse.linalg as spla

    out = np.zeros(rhs.shape, dtype=complex)
    ok = np.ones(len(coef), dtype=bool)
    for i in range(len(coef)):
        try:
            out[i] = spla.splu(op.sparse_matrix(coef[i])).solve(np.ascontiguousarray(rhs[i]))
        except RuntimeError:  # exactly singular
            ok[i] = False
    return out, ok


class _Banded:
    """Banded LU for an operator of small bandwidth, dense or sparse storage.

    A shear frame's ``D(s)`` is tridiagonal.  Each term's band (LAPACK's ``ab`` storage, ``ab[u + i − j, j] =
    A[i, j]``) is found once; the bands of a block of points are then one product with the term coefficients.
    A tridiagonal block is solved by :func:`tridiagonal_solve`'s elimination vectorised over the points
    (``n`` steps of array operations, not one LAPACK call per point: a 10⁴-DOF frame's FFT history has 10⁴
    points), without interchanges where its growth allows, else by LAPACK's ``gtsv``.  Wider bands take ``scipy.linalg.solve_banded`` point by point.
    """

    def __init__(self, lower, upper, term_bands):
        self.lower, self.upper = lower, upper
        self.term_bands = term_bands  # (terms, l + u + 1, n)
        self.n = term_bands.shape[2]
        self._real = not np.any(term_bands.imag)
        flat = term_bands.reshape(len(term_bands), -1)
        self._flat = np.ascontiguousarray(flat.real if self._real else flat)
        self._row_scale = None  # (n, terms): each term's row sums |A_t| (tridiagonal), formed on first use

    def row_scale(self, coef) -> np.ndarray:
        """``Σ_t |coef_t| Σ_j |A_t[i, j]|`` of a tridiagonal block (``coef`` by term, (terms, B)): shape (n, B).

        The scale at which the block's bands are formed (their rounding is ε times it), an upper bound of the
        rows' sums ``Σ_j |A[i, j]|``; one small real product.
        """
        if self._row_scale is None:
            a = np.abs(self.term_bands)  # (terms, 3, n): super, main, sub
            rows = a[:, 1].copy()
            rows[:, :-1] += a[:, 0, 1:]  # A[i, i + 1] = ab[0, i + 1]
            rows[:, 1:] += a[:, 2, :-1]  # A[i, i − 1] = ab[2, i − 1]
            self._row_scale = np.ascontiguousarray(rows.T)
        return self._row_scale @ np.abs(np.asarray(coef))

    @classmethod
    def of(cls, op, tridiagonal_from: int | None = None):
        """The banded form of ``op``, or None when its band is too wide (or, dense, the operator smaller than
        ``tridiagonal_from``, :data:`BANDED_DENSE_ABOVE` by default).

        The form is found once per operator (kept on it: its terms are fixed), so that a caller solving the
        same operator in several calls does not scan its matrices each time.
        """
        if not op.sparse and op.size < (BANDED_DENSE_ABOVE if tridiagonal_from is None else tridiagonal_from):
            return None
        cache = op.__dict__.setdefault("_banded_form", {})
        key = MAX_BAND if op.sparse else "dense"  # a sparse operator's form depends on the widest band taken
        if key not in cache:
            cache[key] = cls._of_sparse(op) if op.sparse else cls._of_dense(op)
        return cache[key]

    @classmethod
    def _of_sparse(cls, op):
        k = len(op.terms)
        A = op.sparse_matrix(np.ones(k, dtype=complex))
        n = A.shape[0]
        cols = np.repeat(np.arange(n), np.diff(A.indptr))
        rows = A.indices
        lower = int(max(0, np.max(rows - cols))) if rows.size else 0
        upper = int(max(0, np.max(cols - rows))) if rows.size else 0
        width = lower + upper + 1
        if width > MAX_BAND or width * n > 20 * max(A.nnz, 1) + 10 * n:
            return None
        bands = np.zeros((k, width, n), dtype=complex)
        for j in range(k):
            unit = np.zeros(k, dtype=complex)
            unit[j] = 1.0
            Aj = op.sparse_matrix(unit).tocoo()
            bands[j, upper + Aj.row - Aj.col, Aj.col] = Aj.data
        return cls(lower, upper, bands)

    @classmethod
    def _of_dense(cls, op):
        mats = [np.asarray(term.matrix) for term in op.terms]
        n = op.size
        nz = np.zeros((n, n), dtype=bool)
        for A in mats:
            nz |= A != 0
        rows, cols = np.nonzero(nz)
        lower = int(max(0, np.max(rows - cols))) if rows.size else 0
        upper = int(max(0, np.max(cols - rows))) if rows.size else 0
        if lower != 1 or upper != 1:  # dense storage: only the tridiagonal case beats batched LAPACK
            return None
        bands = np.zeros((len(mats), 3, n), dtype=complex)
        for j, A in enumerate(mats):
            bands[j, 0, 1:] = np.diagonal(A, 1)
            bands[j, 1, :] = np.diagonal(A)
            bands[j, 2, :-1] = np.diagonal(A, -1)
        return cls(1, 1, bands)

    def block_size(self, k: int) -> int:
        """Points per block: the block's bands, right-hand sides and workspace within the dense batch budget."""
        if self.lower == 1 and self.upper == 1:
            cached = max(TRIDIAGONAL_BLOCK, TRIDIAGONAL_BLOCK * 100 // max(self.n, 1))  # as many values as at 100 DOFs
            return max(1, min(cached, limits.DENSE_BATCH_BYTES // (16 * self.n * (7 + 2 * k))))
        return SPARSE_BLOCK

    def bands(self, coef, by_unknown: bool = False) -> np.ndarray:
        """The bands of a block of points, ``Σ_t coef[t, b] term_bands[t]`` (``coef`` by term, (terms, B)):
        shape (B, l + u + 1, n), or (l + u + 1, n, B) ``by_unknown`` (row-first: each entry's values over
        the points contiguous).

        One matrix product; with real bands (every model's) one real product of the bands with the
        coefficients' (re, im) pairs (by unknown) or two real ones (as :meth:`SplitOperator.assembled`
        forms a dense ``T``), not a complex one.
        """
        flat = self._flat
        coef = np.asarray(coef, dtype=complex)
        B = coef.shape[1]
        shape = (*self.term_bands.shape[1:], B) if by_unknown else (B, *self.term_bands.shape[1:])
        if self._real and by_unknown:
            pairs = np.ascontiguousarray(coef).view(float)  # (terms, 2B)
            return (flat.T @ pairs).view(complex).reshape(shape)
        if self._real:
            out = np.empty((B, flat.shape[1]), dtype=complex)
            out.real = np.ascontiguousarray(coef.real.T) @ flat
            out.imag = np.ascontiguousarray(coef.imag.T) @ flat
            return out.reshape(shape)
        return (flat.T @ coef if by_unknown else coef.T @ flat).reshape(shape)

    def solve_block(self, coef, rhs, direct: int = 0):
        """``D⁻¹ rhs`` at a block of points: ``coef`` by term (terms, B), ``rhs`` (B, n[, k]) -> (values, ok);
        ``direct``: as :func:`solve_operator`'s ``tridiagonal_direct``."""
        if self.lower == 1 and self.upper == 1:  # row-first bands (3, n, B): contiguous rows of points
            ab = self.bands(coef, by_unknown=True)
            x, ok = _tridiagonal_rows(ab[2, :-1], ab[1], ab[0, 1:], np.moveaxis(rhs, 1, 0),
                                      scale=self.row_scale(coef), direct=direct)
            return np.moveaxis(x, 0, 1), ok
        ab = self.bands(coef)
        import scipy.linalg

        out = np.zeros(rhs.shape, dtype=complex)
        ok = np.ones(len(ab), dtype=bool)
        for i in range(len(ab)):
            try:
                out[i] = scipy.linalg.solve_banded((self.lower, self.upper), ab[i], rhs[i], check_finite=False)
            except (np.linalg.LinAlgError, ValueError):
                ok[i] = False
        return out, ok


def tridiagonal_solve(sub, diag, sup, rhs, direct: int = 0):
    """Tridiagonal systems solved together: the elimination vectorised over the systems, with partial
    pivoting's accuracy.

    Each system is first eliminated without interchanges (row by row, every step one array operation over
    all systems); a system whose growth exceeds :data:`TRIDIAGONAL_GROWTH` (or with a zero pivot) is solved
    again by LAPACK's ``gtsv`` (Gaussian elimination with partial pivoting), one call each.

    Parameters
    ----------
    sub, diag, sup : ndarray, shapes (B, n − 1), (B, n), (B, n − 1)
        The sub-, main and super-diagonals of ``B`` matrices (not modified).
    rhs : ndarray, shape (B, n) or (B, n, k)
    direct : int
        At most this many systems (and at most twice the order ``n``) are solved by one ``gtsv`` call each
        instead of the elimination (:data:`TRIDIAGONAL_DIRECT`); 0 (default): never.

    Returns
    -------
    (ndarray, ndarray)
        The solutions (the shape of ``rhs``) and, per system, whether it was regular (no zero pivot).
    """
    x, ok = _tridiagonal_rows(np.array(np.swapaxes(sub, 0, 1), dtype=complex),
                              np.array(np.swapaxes(diag, 0, 1), dtype=complex),
                              np.array(np.swapaxes(sup, 0, 1), dtype=complex), np.moveaxis(np.asarray(rhs), 1, 0),
                              direct=direct)
    return np.ascontiguousarray(np.moveaxis(x, 0, 1)), ok


def _tridiagonal_rows(dl, d, du, rhs, scale=None, direct: int = 0):
    """:func:`tridiagonal_solve` on arrays stored row-first: ``dl, du`` (n − 1, B), ``d`` (n, B), ``rhs``
    (n, B[, k]) -> ``(x`` (n, B[, k]), ``ok`` (B,)); ``d`` is overwritten when ``rhs`` has several columns.

    ``scale`` (n, B), optional: the rows' scale the growth is measured against, at least their sums
    ``Σ_j |A[i, j]|`` — the banded path passes ``Σ_t |f_t| Σ_j |A_t[i, j]|``, the scale at which the bands were
    formed from the terms (their rounding, ε times it, is already in the data: an elimination whose
    ``|L||U|`` stays within :data:`TRIDIAGONAL_GROWTH` of it adds a backward error of the same order).  Without
    it the row sums of ``|A|`` themselves.  ``direct``: at most this many systems (and twice the order) are
    solved by one LAPACK ``gtsv`` call each instead (:data:`TRIDIAGONAL_DIRECT`).

    Row-first storage makes every step work on contiguous rows of ``B`` values.  Measured (one BLAS thread,
    in one run; 2 000 points): at 1 005 DOFs the elimination with interchanges vectorised over the points
    took 2.2 s and one LAPACK ``gtsv`` per point 0.45 s, this (its systems all within the growth bound)
    0.1 s."""
    n, B = d.shape
    vec = rhs.ndim == 3
    if 1 < n and B <= min(2 * n, direct):  # few systems, if asked: LAPACK's gtsv each
        b = np.empty(rhs.shape, dtype=complex)
        return b, _gtsv(dl, d, du, rhs, range(B), b)
    L = np.empty((max(n - 1, 0), B), dtype=complex)
    a_dl, a_du = dl, du  # the matrices, for the growth and the pivoted fallback (``a_d`` below)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        if vec:
            a_d = d.copy()
            # right-hand sides stored (n, k, B): each step's update is contiguous rows of B values (as (n, B, k)
            # it strides by k; the same operations, so the same values)
            b = np.array(np.moveaxis(rhs, 2, 1), dtype=complex, order="C")
            for i in range(n - 1):
                np.divide(dl[i], d[i], out=L[i])
                d[i + 1] -= L[i] * du[i]
                b[i + 1] -= L[i] * b[i]
            piv = d
            b /= d[:, None, :]
            e = (du / d[:-1])[:, None, :]
        else:  # one right-hand side: rows (d_i, b_i, u_i) side by side, one update of (d, b) per step
            a_d = d  # not overwritten here
            Z = np.empty((n, 3, B), dtype=complex)
            Z[:, 0], Z[:, 1], Z[:-1, 2] = d, rhs, du
            Z[-1, 2] = 0.0
            for i in range(n - 1):
                np.divide(dl[i], Z[i, 0], out=L[i])
                Z[i + 1, :2] -= L[i] * Z[i, 2:0:-1]  # d_{i+1} −= l_i u_i, b_{i+1} −= l_i b_i
            piv = Z[:, 0]
            inv = 1.0 / piv  # one division; the rest are products
            b = Z[:, 1] * inv
            e = du * inv[:-1]
        # back substitution: x_i = b_i/d_i − (u_i/d_i) x_{i+1}
        for i in range(n - 2, -1, -1):
            b[i] -= e[i] * b[i + 1]
        finite = np.all(np.isfinite(b), axis=(0, 1) if vec else 0)  # per system (on the contiguous storage)
        if vec:
            b = np.moveaxis(b, 1, 2)  # (n, B, k)
        # |z| as |Re z| + |Im z| (as LAPACK's pivoting; within √2 of the modulus, and no square roots); the
        # diagonal of |L||U| is |d_i| + |l_{i−1} u_{i−1}| (its other entries are those of |A|)
        if scale is None:
            size = _abs1(a_d)
            size[1:] += _abs1(a_dl)
            size[:-1] += _abs1(a_du)
        else:
            size = scale
        grown = _abs1(piv)
        grown[1:] += _abs1(L * du)
        growth = np.max(grown / size, axis=0) if n else np.zeros(B)
    redo = ~(growth <= TRIDIAGONAL_GROWTH) | ~finite
    ok = np.ones(B, dtype=bool)
    if redo.any():
        ok[redo] = _gtsv(a_dl, a_d, a_du, rhs, np.flatnonzero(redo), b)
    return b, ok


def _gtsv(dl, d, du, rhs, systems, out):
    """The ``systems`` (indices over the last axis of ``d``) solved by LAPACK's ``gtsv`` (partial pivoting), one
    call each, into ``out`` (the shape of ``rhs``, (n, B[, k])); whether each was regular."""
    from scipy.linalg import lapack

    gtsv = lapack.get_lapack_funcs("gtsv", dtype=complex)
    ok = np.ones(len(systems), dtype=bool)
    for i, j in enumerate(systems):
        _, _, _, xj, info = gtsv(dl[:, j], d[:, j], du[:, j], rhs[:, j], 0, 0, 0, 0)
        ok[i] = info == 0
        out[:, j] = xj if rhs.ndim == 3 else xj.ravel()
    return ok


def _abs1(z):
    """``|Re z| + |Im z|`` elementwise (real)."""
    out = np.abs(z.real)
    out += np.abs(z.imag)
    return out
