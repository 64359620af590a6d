"""Time history from rest by the frequency domain: the record's transform times ``H(s)``.

For a structure at rest at ``t = 0`` under the ground acceleration ``u(t)`` the
relative displacements have the Laplace transform ``X(s) = H(s) U(s)`` with
``H(s) = −D(s)⁻¹ M r`` (``D(s) = s²M + sC + K + Σ_g B_g(s; T) E_g E_gᵀ + Σ_l B_l(s; T) A_l``,
any fractional order, dense or sparse).  :func:`fft_response` inverts it
numerically on the line ``s = σ + iω``::

    y(t) = e^{σt} (1/2π) ∫ Y(σ + iω) e^{iωt} dω

by a discrete Fourier sum — an exponentially windowed FFT.

The input
---------
The record is piecewise linear between its samples (first-order hold): from
rest at ``t = 0`` (the acceleration may start at ``a_0 ≠ 0``), through
``(k dt, a_k)``, and back to 0 one step after the last sample.  Its transform is
exact::

    U(s) = Ĥ(s) Σ_k a_k e^{−s k dt} − a_0 L̂(s),
    Ĥ(s) = dt (2 sinh(z/2)/z)²,  L̂(s) = dt (e^z − 1 − z)/z²,  z = s dt,

(``Ĥ`` the transform of one hat function — the "sinc²" factor —, ``L̂`` the
half hat before ``t = 0`` that the first sample must not have); the sum is the
FFT of ``a_k e^{−σ k dt}``, periodic in ω with period ``2π/dt``.  So the
response computed is that of the continuous piecewise-linear input, not of a
band-limited one.

Padding and the exponential window (the wrap-around error)
-----------------------------------------------------------
Sampling the ω-integral at spacing ``Δω = 2π/T_p`` turns the response into
its periodic sum ``Σ_k y(t + k T_p) e^{−σ k T_p}`` (Poisson summation).  The
output window is ``[0, T_out]`` (record plus ``extend``); the period is
``T_p ≥ 4 T_out`` (:data:`PERIODS`: the record zero-padded to at least four
times the window, to a fast FFT length) and ``σ = ln(1/ε)/T_p`` with
``ε =`` :data:`WRAP_EPSILON` (1e-10).  The wrap-around error at every ``t`` in
the window is then::

    |error| ≤ ε/(1 − ε) · sup_{t' ≥ T_p} |y(t')|

whatever the decay of the structure: a lightly damped mode, the algebraic tail
``t^{−1−α}`` of a fractional damper, even an undamped structure (whose
response stays bounded) need no longer padding.  The price is the factor
``e^{σt} ≤ e^{σ T_out} ≤ ε^{−1/4} ≈ 316`` by which the window's errors grow
towards its end: not only rounding but the truncation of the frequency sum at
``Rπ/dt`` (next sections), which is about 1e-10 of the peak at ``R = 1`` for a
step.  With the former padding to twice the window (``ε^{−1/2} = 1e5``) the
step response of ``x'' + 0.5 D^½ x + x`` was off by 3e-6 of its peak at
``t = 18`` of a 20 s window; now 6e-8 there, and 5e-7 at most (at the input's
kinks, ``t = 0`` and the record's end).  ``tests/test_history_fft.py``
checks both: an undamped oscillator against Duhamel's closed form (with a
coarse ε = 1e-4 or 1e-6 its error is ε·sup|y| to 0.1 %: the bound is met and
tight), and a lightly damped fractional oscillator with a longer window.

Oversampling and peaks between samples
--------------------------------------
``H`` is evaluated on ``R`` Nyquist bands (``|ω| < Rπ/dt``) and inverted on
the fine grid ``dt/R``.  This samples the continuous response (each record
sample is on the grid, and the transform of the input beyond the record's
Nyquist frequency is the exact one, so the aliasing of a coarse grid is
gone), and it finds the peaks between samples: a harmonic component of
frequency ω sampled at step ``h`` has its largest sample within
``(ωh)²/8`` of its peak.  ``R`` is the smallest integer with
``(ω_top dt/R)²/8 ≤`` :data:`PEAK_TOLERANCE` (5e-4, half the 0.1 % asked),
``ω_top = min(1.25 ω_max, π/dt)`` with ``ω_max`` the highest undamped frequency
(above it the response has hardly any content, except the input fed
through, whose peaks are at samples).  ``R`` is capped so that ``H`` on the
grid fits in :data:`H_BUDGET_BYTES` and its solves take about
:data:`SOLVE_BUDGET_SECONDS` at most (a cost model from the sizes; only the frequencies solved exactly
count, see "Cost" below); the result says when the cap was hit
(:attr:`FFTInfo.peak_error`).  Displacements, drifts and damper deformations
(smooth in time) have their peaks refined further by the parabola through the
largest grid value and its neighbours (:meth:`HistoryResult._peak
<vedamp.response.history.result.HistoryResult._peak>`: error below ``(ωh)⁴/40``; the
tests measure 4e-8 at the default ``R`` and 5e-5 from the record's own samples,
``R = 1``, on the paper's frame).

Accuracy of the samples
-----------------------
What the grid drops is the response's content beyond ``Rπ/dt``; that error is uniform in the windowed
signal and grows like ``e^{σt}`` (at most ``ε^{−1/4}``) towards the window's end.  Measured against
independent references (``tests/test_history_fft.py``: the exact state space, and for α = 1/2 residues
at the exact roots plus the branch-cut integral, over the whole window up to its last sample):
displacements and drifts 1e-6 of their peak or better,
absolute accelerations and damper forces up to 2.4e-5 (the paper's frame under El Centro), falling
like ``R^-3`` for a step (4.5e-5 at R = 1, 7e-7 at R = 4).  A record that starts with a jump
(``a_0 ≠ 0``) rings at its first samples in proportion to ``a_0``.

Feed-through
------------
An inerter in parallel between the ground and a floor passes part of the
ground acceleration straight to the floor's absolute acceleration and to
the damper's force (their transfers tend to a constant).  For those outputs
``y = c u(t) + e^{σt} IFFT[(T(s) − c) U(s)]`` with ``c = Re T`` at the top
frequency of the grid: an identity for any ``c``, which leaves a remainder
that decays, so that truncating it at ``Rπ/dt`` costs nothing; ``c u(t)`` is
added exactly.

Cost
----
``R N_p/2 + 1`` frequencies: dense models are solved in batches (one LU per
frequency, ``numpy.linalg.solve``), sparse ones with one sparse LU
(``scipy.sparse.linalg.splu``) per frequency, on the assembled operator (a
tridiagonal one by the elimination vectorised over the frequencies).  Above
twice the highest undamped frequency ``H`` is smooth in ω: there it is
interpolated between exact solves at Chebyshev nodes, panel by panel, where the
nodes' Chebyshev coefficients show convergence to rounding
(:mod:`vedamp.response.history.smooth_band`; :attr:`FFTInfo.interpolated`):
on the 1000-storey frame under El Centro 29 265 of 32 401 frequencies, equal to
the exact solves to 1e-15.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass

import numpy as np

from ... import limits
from ...errors import ConvergenceError, InputError
from .raw import RawHistory
from ...io.records import check_extend

__all__ = ["fft_response", "force_fft_response", "FFTInfo", "PreparedRecord", "prepare_record", "transfer", "transfer_rhs",
           "padded_length", "grid_transfer", "damper_parts", "shared_networks", "highest_frequency", "WRAP_EPSILON", "PEAK_TOLERANCE", "H_BUDGET_BYTES", "oversampling"]

#: Weight ``e^{−σ T_p}`` of the first wrapped-around period (see the module notes).
WRAP_EPSILON = 1e-10
#: The DFT period as a multiple of the output window (at least): ``T_p ≥ PERIODS · T_out``, so that the factor
#: ``e^{σ t} ≤ ε^{−1/PERIODS}`` by which the window's truncation and rounding errors grow towards its end is 316.
PERIODS = 4
#: Largest relative error of a peak read off the fine grid, for a harmonic at ``ω_top``.
PEAK_TOLERANCE = 5e-4
#: Most memory ``H`` on the whole frequency grid may take (bytes): caps the oversampling.
H_BUDGET_BYTES = 512 * 2**20
#: Most memory the spectra and histories of one history may take (bytes), checked before computing.
MEMORY_LIMIT_BYTES = 2 * limits.MEMORY_BUDGET_BYTES
#: Solve time the oversampling may take, by :func:`_seconds_per_solve` (s): caps ``R`` for large dense models.
SOLVE_BUDGET_SECONDS = 10.0
#: Most oversampling ever used.
MAX_OVERSAMPLING = 64


@dataclass(frozen=True)
class FFTInfo:
    """How a frequency-domain history was computed.

    Attributes
    ----------
    oversampling : int
        ``R``: grid step ``dt/R``, ``H`` on ``R`` Nyquist bands.
    padded : int
        ``N_p``: the record's length after zero padding (samples of ``dt``).
    sigma : float
        Exponential window ``σ``, 1/s.
    frequencies : int
        Number of frequencies of the grid (``H`` solved or interpolated there).
    omega_top : float
        Highest frequency resolved to the peak tolerance, rad/s.
    peak_error : float
        Bound ``(ω_top dt/R)²/8`` of the relative error of peaks read off the grid.
    solve_seconds : float
        Time spent assembling and solving ``D(s) H = −M r``.
    sparse : bool
        Whether sparse LU solves were used.
    interpolated : int
        Of the ``frequencies``, those where ``H`` was interpolated between exact solves (above twice the
        highest undamped frequency, :mod:`vedamp.response.history.smooth_band`); the others were solved.
    """

    oversampling: int
    padded: int
    sigma: float
    frequencies: int
    omega_top: float
    peak_error: float
    solve_seconds: float
    sparse: bool
    interpolated: int = 0

    #: The method's name (as ``time_history(method=...)``).
    method = "fft"


def _fast_length(n: int) -> int:
    """The smallest even 5-smooth number ``2^a 3^b 5^c ≥ n`` (numpy's FFT is fast there; no scipy.fft import,
    which alone takes most of a second)."""
    n = max(2, int(n))
    best = None
    p5 = 1
    while p5 < 2 * n:
        p35 = p5
        while p35 < 2 * n:
            m = 2 * p35  # even
            while m < n:
                m *= 2
            if best is None or m < best:
                best = m
            p35 *= 3
        p5 *= 5
    return best


def _highest_frequency(model) -> float:
    """Highest undamped natural frequency, rad/s (an upper bound for sparse models)."""
    st = model.structure
    if not model.sparse:
        return float(model.undamped_modes()[0][-1])
    # Gershgorin bound of M⁻¹K for a (block-)diagonal dominant M: max_i Σ_j |K_ij| / M_ii (at most π/dt is used)
    K = st.stiffness.tocsr()
    rows = np.asarray(abs(K).sum(axis=1)).ravel()
    diag = st.mass.diagonal()
    return float(np.sqrt(np.max(rows / np.where(diag > 0, diag, np.inf))))


def oversampling(model, dt: float, padded: int, requested: int | None = None, interpolated: bool = False):
    """``(R, ω_top, peak error bound)`` for a record of step ``dt`` padded to ``padded`` samples.

    With ``interpolated`` (as :func:`fft_response` solves, :mod:`~vedamp.response.history.smooth_band`) the
    solve-time cap counts only the frequencies solved exactly: those below ``START · ω_max`` and the panels'
    node and check solves, whatever ``R``; else every frequency of the ``R`` bands (as ``transfer`` solves).
    """
    highest = _highest_frequency(model)
    omega_top = min(1.25 * highest, math.pi / dt)
    need = max(1, math.ceil(omega_top * dt / math.sqrt(8.0 * PEAK_TOLERANCE)))
    if requested is not None:
        R = int(requested)
        if not 1 <= R <= MAX_OVERSAMPLING:
            raise InputError("oversample", f"must be an integer 1..{MAX_OVERSAMPLING}, got {requested!r}")
    else:
        per_band = 16 * (padded // 2 + 1) * model.n
        per_solve = max(_seconds_per_solve(model), 1e-300)
        if interpolated:
            from .smooth_band import solved_estimate

            by_time = next((R for R in range(MAX_OVERSAMPLING, 0, -1)
                            if solved_estimate(R * (padded // 2) + 1, 2 * math.pi / (padded * dt), highest)
                            * per_solve <= SOLVE_BUDGET_SECONDS), 1)
        else:
            by_time = int(SOLVE_BUDGET_SECONDS // ((padded // 2 + 1) * per_solve))
        R = max(1, min(need, MAX_OVERSAMPLING, H_BUDGET_BYTES // max(per_band, 1), by_time))
    return R, omega_top, (omega_top * dt / R) ** 2 / 8.0


def _seconds_per_solve(model) -> float:
    """A model of the time one frequency's solve takes (s), from the sizes alone (deterministic).

    Dense: an LU of n × n complex (8n³/3 flops at 2 GFlop/s) in a batch.  Sparse: a banded LU of
    bandwidth ``b`` (8 n b² flops) plus the per-frequency overhead of assembling it (60 µs + 30 ns a DOF);
    the bandwidth is that of ``K`` widened by the damper placements.
    """
    n = model.n
    if not model.sparse:
        return 8.0 * n**3 / 3.0 / 2e9 + 2e-6
    K = model.structure.stiffness.tocoo()
    band = int(np.max(np.abs(K.row - K.col))) if K.nnz else 0
    for group in model.dampers:
        for i, j in group.placements:
            if i and j:
                band = max(band, abs(i - j))
    width = 2 * band + 1
    return 8.0 * n * width**2 / 2e9 + 6e-5 + 3e-8 * n


def _hat(z):
    """``(2 sinh(z/2)/z)²`` (the hat's transform over dt), by its series near 0."""
    out = np.empty_like(z)
    small = np.abs(z) < 1e-3
    zs = z[small]
    out[small] = 1.0 + zs**2 / 12.0 + zs**4 / 360.0
    zb = z[~small]
    out[~small] = (2.0 * np.sinh(zb / 2.0) / zb) ** 2
    return out


def _half_hat(z):
    """``(e^z − 1 − z)/z²`` (the half hat before 0 over dt), by its series near 0."""
    out = np.empty_like(z)
    small = np.abs(z) < 1e-3
    zs = z[small]
    out[small] = 0.5 + zs / 6.0 + zs**2 / 24.0 + zs**3 / 120.0
    zb = z[~small]
    out[~small] = (np.expm1(zb) - zb) / zb**2
    return out


def input_transform(acceleration, dt: float, s, padded: int) -> np.ndarray:
    """``U(s)`` of the piecewise-linear record at ``s = σ + iω_m``, ``ω_m = 2πm/(N_p dt)``.

    Parameters
    ----------
    acceleration : ndarray, shape (N,) or (q, N)
        Samples ``a_k``, m/s² (or q signals, e.g. forces in N: one row each, the factors of ``s`` formed once).
    dt : float
        s.
    s : ndarray of complex, shape (F,)
        The points, all with the same real part σ and ``Im s = ω_m``, m = 0, 1, ….
    padded : int
        ``N_p ≥ N``: the DFT length (the sum over the samples is periodic in m).

    Returns
    -------
    ndarray of complex, shape (F,) or (q, F)
        m/s (the transform of an acceleration).
    """
    a = np.asarray(acceleration, dtype=float)
    rows = np.atleast_2d(a)
    sigma = float(s[0].real)
    m = np.arange(len(s)) % padded
    z = s * dt
    hat, half = _hat(z), _half_hat(z)
    out = np.empty((rows.shape[0], len(s)), dtype=complex)
    for j, row in enumerate(rows):
        windowed = row * np.exp(-sigma * dt * np.arange(row.size))
        spectrum = np.fft.rfft(windowed, padded)  # m = 0 .. N_p/2
        full = np.concatenate([spectrum, np.conj(spectrum[-2 + (padded % 2):0:-1])])  # m = 0 .. N_p − 1
        out[j] = dt * (hat * full[m] - row[0] * half)
    return out[0] if a.ndim == 1 else out


def _solve_H(model, s, temperature, rhs, per_point: bool = False):
    """``H(s) = D(s)⁻¹ rhs`` at every point, shape (n, F) (a DOF's spectrum contiguous), by the point-solve
    kernel (:func:`vedamp.operators.kernel.solve_points`), and whether the operator is sparse.  With
    ``per_point`` ``rhs`` is (F, n), one right-hand side per point (a force load's ``P G(s)``)."""
    from ...operators.kernel import solve_points

    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is found and named just below
        solution = solve_points(model, s, temperature, rhs, dofs_first=True, per_point=per_point)
    bad = solution.first_singular(s)
    if bad is not None:
        if not _operator_finite(model, bad, temperature):
            raise _overflow(model, temperature, bad)
        raise InputError("model", f"D(s) is singular at s = {bad:.6g}")
    return solution.x, solution.method != "dense"


def _operator_finite(model, point, temperature) -> bool:
    """Whether the terms of ``D(s)`` at ``point`` are finite numbers (a singular point may be an overflow)."""
    from ...operators.assembly import point_operator

    s = np.array([point], dtype=complex)
    with np.errstate(over="ignore", invalid="ignore"):
        op, p = point_operator(model, s, temperature)
        f, _ = op.coefficients(s, p)
    return bool(np.all(np.isfinite(f)))


def _overflow(model, temperature, point) -> ConvergenceError:
    """The solver failure of a ``D(s)`` whose damper terms overflow double precision at ``point``.

    Not the user's mistake: the temperature is above every WLF asymptote (checked before), and ``D(s)``
    is not singular there (a damper whose springpot is shifted towards infinity is a rigid link); the
    arithmetic of ``B(s)`` at this shift factor and ``|s|`` leaves the floating-point range.
    """
    shifts = model.shift_factors(None if temperature is None else [temperature])
    where = "" if temperature is None else f" at {temperature:g} °C"
    largest = float(np.max(shifts)) if shifts.size else 1.0
    return ConvergenceError(f"D(s) cannot be evaluated at s = {point:.6g}: the dampers' B(s) overflows double "
                            f"precision{where} (largest shift factor a_T = {largest:.3g}); the frequency-domain "
                            "solution needs B(s) up to the record's Nyquist frequency")


def _damper_parts(model, temperature):
    """Per damper (group order, then placements): its group's network, shift factor and location vector."""
    n = model.n
    shifts = model.shift_factors(temperature)
    out = []
    for g, group in enumerate(model.dampers):
        E = group.location(n)
        for j in range(E.shape[1]):
            out.append((group.network, float(shifts[g, 0]), E[:, j]))  # E is n x p: columns are cheap views
    return out


def padded_length(n_out: int, factor: float = PERIODS) -> int:
    """``N_p``: the DFT length of a record whose output window has ``n_out`` samples: the smallest fast length
    of at least ``factor`` times it (:data:`PERIODS` in :func:`fft_response`)."""
    return _fast_length(max(int(math.ceil(factor * int(n_out))), 16))


def transfer_rhs(model) -> np.ndarray:
    """``−M r`` (kg), the right-hand side of ``D(s) H = −M r`` (relative displacements per unit ground
    acceleration)."""
    return -(model.structure.mass @ model.structure.ground_influence).astype(complex)


def transfer(model, s, temperature=None) -> np.ndarray:
    """``H(s) = −D(s)⁻¹ M r`` at the points ``s``, shape (n, F) (m per m/s² of ground acceleration, s²).

    By the point-solve kernel, one batch; a singular point is an :class:`~vedamp.errors.InputError`, a
    damper term overflowing double precision a :class:`~vedamp.errors.ConvergenceError`.
    """
    return _solve_H(model, np.asarray(s, dtype=complex), model.resolve_temperature(temperature),
                    transfer_rhs(model))[0]


def grid_transfer(model, s, temperature=None) -> np.ndarray:
    """``H(s) = −D(s)⁻¹ M r`` on a frequency grid ``s = σ + iω_m`` (one σ, ω ascending), shape (n, F), s².

    As :func:`fft_response` solves it (:func:`vedamp.response.history.smooth_band.solve_on_grid`): exactly
    below twice the highest undamped frequency, and above it interpolated between exact solves on each panel
    whose Chebyshev coefficients and check solves show it equals them to rounding (else solved exactly at
    every grid frequency).  For the design objectives under records, which take ``H`` whole.
    """
    from .smooth_band import solve_on_grid

    T = model.resolve_temperature(temperature)
    rhs = transfer_rhs(model)
    H, _ = solve_on_grid(lambda points: _solve_H(model, points, T, rhs), np.asarray(s, dtype=complex), model.n,
                         _highest_frequency(model))
    return H.rows(0, model.n)


class PreparedRecord:
    """The record-dependent part of :func:`fft_response`: the window, the frequency grid and ``U(s)``.

    Made once per record (:func:`prepare_record`); a response is then
    ``e^{σt} IFFT[T(s) U(s)]`` for any transfer ``T`` on :attr:`s`
    (:meth:`response`), so that a design evaluating many models under the same
    record solves only ``H(s)`` at :attr:`s` per model.

    Attributes
    ----------
    record : GroundMotion
    extend : float
        Seconds of quiet after the record in the window, s.
    oversampling : int
        ``R``: the output step is ``dt/R``.
    padded : int
        ``N_p``: the record's DFT length (samples of ``dt``).
    sigma : float
        The exponential window ``σ = ln(1/ε)/T_p``, 1/s.
    s : ndarray of complex, shape (F,)
        ``σ + iω_m``, ``ω_m = 2πm/T_p``, m = 0 … ``R N_p/2``, 1/s.
    U : ndarray of complex, shape (F,)
        The exact transform of the piecewise-linear record there, m/s (formed when first read).
    time : ndarray, shape (n_fine,)
        The output instants ``j dt/R`` of the window, s.
    ground : ndarray, shape (n_fine,)
        The ground acceleration there, m/s².
    """

    def __init__(self, record, oversampling: int, extend: float, padded: int):
        dt = record.dt
        n_out = record.steps_with(extend)
        R = int(oversampling)
        self.record, self.extend, self.oversampling, self.padded = record, float(extend), R, int(padded)
        self.n_fine = R * (n_out - 1) + 1
        Tp = padded * dt
        self.sigma = math.log(1.0 / WRAP_EPSILON) / Tp
        self.length = R * padded  # fine-grid DFT length
        self.frequencies = self.length // 2 + 1
        omega = 2.0 * math.pi * np.arange(self.frequencies) / Tp
        self.s = self.sigma + 1j * omega
        self._U = None
        self.time = np.arange(self.n_fine) * (dt / R)
        self.ground = record.at(self.time)
        self._factor = (self.length / Tp) * np.exp(self.sigma * self.time)  # (Δω/2π) · L for irfft's 1/L

    @property
    def U(self) -> np.ndarray:
        if self._U is None:
            self._U = input_transform(self.record.acceleration, self.record.dt, self.s, self.padded)
        return self._U

    def band_limited(self, Y, count: int):
        """``e^{σt} IFFT[Y]`` of spectra that vanish above the first ``count`` frequencies, on a coarser grid.

        A spectrum zero above ``ω_{count−1}`` is the transform of a band-limited function, which a DFT of
        length ``L' ≥ 2(count − 1)`` samples exactly at the step ``T_p/L'``: the same function as
        :meth:`invert` samples, at fewer instants when the band is below ``Rπ/dt`` (never coarser than the
        record's own step ``dt``, so that peaks refined between samples keep their accuracy).

        Parameters
        ----------
        Y : ndarray of complex, shape (k, count)
        count : int

        Returns
        -------
        (ndarray, float)
            The samples on the window, shape (n, k), and their step, s.
        """
        key = int(count)
        if getattr(self, "_band", (None,))[0] != key:
            Tp = self.padded * self.record.dt
            L = min(max(_fast_length(2 * (key - 1)), self.padded), self.length)
            h = Tp / L
            window = (self.n_fine - 1) * self.record.dt / self.oversampling
            n = int(math.floor(window / h + 1e-9)) + 1
            t = np.arange(n) * h
            self._band = (key, L, n, h, (L / Tp) * np.exp(self.sigma * t))
        _, L, n, h, factor = self._band
        y = np.fft.irfft(Y[:, :key], L, axis=1)[:, :n]
        y *= factor[None, :]
        return y.T, h

    @property
    def key(self) -> tuple:
        """``(dt, N_p, R)``: records with the same key share the frequency grid :attr:`s`."""
        return (self.record.dt, self.padded, self.oversampling)

    def invert(self, Y, c=None, out=None, work=None) -> np.ndarray:
        """``e^{σt} IFFT[Y]`` on the window, shape (n_fine, k), for spectra ``Y`` of shape (k, F); with ``c``
        (shape (k,)) the feed-through ``c u(t)`` is added.  With ``out`` (a float64 array of shape
        (n_fine, k), e.g. columns of a column-major history) the window is written there, scaled on the way
        (no intermediate copy), and ``out`` returned; ``work`` (float64, C-contiguous, shape (k, L), L the
        fine-grid DFT length) holds the inverse transform (a buffer reused over chunks: no fresh pages)."""
        y = np.fft.irfft(Y, self.length, axis=1, out=work)[:, :self.n_fine]
        if out is None:
            y *= self._factor[None, :]
        else:
            np.multiply(y, self._factor[None, :], out=out.T)
            y = out.T
        if c is not None:
            y += c[:, None] * self.ground[None, :]
        return y.T

    def response(self, transfer, feedthrough: bool = False) -> np.ndarray:
        """The history of outputs whose transfers (per unit ground acceleration) are ``transfer`` (k, F).

        With ``feedthrough`` the constant ``c = Re T`` at the top frequency is taken out of the transform and
        ``c u(t)`` added exactly (an inerter's direct path, see the module notes).

        Returns
        -------
        ndarray, shape (n_fine, k)
            In the transfer's unit times m/s².
        """
        T = np.asarray(transfer)
        if not feedthrough:
            return self.invert(T * self.U[None, :])
        c = T[:, -1].real.copy()
        return self.invert((T - c[:, None]) * self.U[None, :], c)


def prepare_record(record, oversampling: int = 1, extend: float = 0.0, padded: int | None = None) -> PreparedRecord:
    """The :class:`PreparedRecord` of ``record`` with output step ``dt/oversampling``.

    Parameters
    ----------
    record : GroundMotion
    oversampling : int
        ``R`` (1: the record's own samples).
    extend : float
        Seconds of quiet after the record, s.
    padded : int, optional
        The DFT length ``N_p``; :func:`padded_length` of the window by default (:data:`PERIODS` times it,
        as :func:`fft_response`).  Any ``N_p`` above the window's samples ``n`` keeps the wrap-around error at
        ``ε = 1e-10`` of the response (σ follows the period); the window's rounding errors grow by
        ``e^{σ T_out} = ε^{−n/N_p}`` (1e5 at twice the window, 1e8 at 1.25 times).  Records with one period
        ``N_p dt`` share their frequency grid.
    """
    extend = check_extend(extend)
    n = record.steps_with(extend)
    padded = padded_length(n) if padded is None else int(padded)
    if padded < n + 1:
        raise InputError("padded", f"must be above the window's {n} samples, got {padded}")
    if not 1 <= int(oversampling) <= MAX_OVERSAMPLING:
        raise InputError("oversample", f"must be an integer 1..{MAX_OVERSAMPLING}, got {oversampling!r}")
    return PreparedRecord(record, int(oversampling), extend, padded)


def fft_response(model, record, temperature=None, extend: float = 0.0, oversample: int | None = None,
                 elements: bool = False):
    """Response from rest to ``record`` by the frequency domain.

    Parameters
    ----------
    model : Model
        Any model: shear frame or matrices (``influence``), dampers of any
        network and fractional order, series dampers, layers; dense or sparse.
    record : GroundMotion
    temperature : float, optional
        °C; the model's default if omitted.
    extend : float
        Seconds of quiet after the record to include in the output window.
    oversample : int, optional
        ``R``: output step ``dt/R``; chosen for the peak tolerance by default
        (see the module notes).
    elements : bool
        Also the velocities (one inverse transform of ``s H(s) U(s)`` per DOF) and the deformation and
        deformation rate of every element of every damper's network (one inverse transform each of
        ``T_e(s) Eᵀ H(s) U(s)``, ``T_e = δ_e/δ`` from :func:`vedamp.response.history.energy.element_transfers`):
        what the energy balance and the damper specification need.

    Returns
    -------
    (RawHistory, FFTInfo)
        The history at ``t = j dt/R`` for ``0 ≤ t ≤ T_out = (N − 1) dt + extend``.

    A :class:`~vedamp.response.history.loads.Load` of forces in place of ``record`` is solved by
    :func:`force_fft_response`.
    """
    from .loads import Load

    if isinstance(record, Load):
        if not record.is_ground:
            return force_fft_response(model, record, temperature, extend, oversample, elements)
        record = record.record
    start = _time.perf_counter()
    extend = check_extend(extend)
    T = model.resolve_temperature(temperature)
    dt = record.dt
    n_out = record.steps_with(extend)  # samples of dt in [0, T_out]
    padded = padded_length(n_out)
    R, omega_top, peak_error = oversampling(model, dt, padded, oversample, interpolated=True)
    n_fine = R * (n_out - 1) + 1
    p = sum(len(g.placements) for g in model.dampers)
    need = 16 * model.n * (R * padded // 2 + 1) + 8 * n_fine * (3 * model.n + 2 * p)
    if need > MEMORY_LIMIT_BYTES:
        from ...io.files import human_bytes

        raise InputError("record", f"{record.npts} samples x {model.n} DOFs (grid dt/{R}) need about "
                                   f"{human_bytes(need)} for the spectra and histories (at most "
                                   f"{human_bytes(MEMORY_LIMIT_BYTES)}): use a shorter record or a smaller model")
    prep = prepare_record(record, R, extend, padded)
    s, U, F, sigma = prep.s, prep.U, prep.frequencies, prep.sigma
    r = model.structure.ground_influence
    from .smooth_band import solve_on_grid

    rhs = transfer_rhs(model)
    # H(s) on the grid (a GridTransfer: taken by blocks of DOFs or projected, never formed whole)
    H, sparse = solve_on_grid(lambda points: _solve_H(model, points, T, rhs), s, model.n, _highest_frequency(model))
    solve_seconds = _time.perf_counter() - start
    t, u_t, invert = prep.time, prep.ground, prep.invert

    n = model.n
    # column-major: each DOF's history is contiguous, as the inverse FFTs produce it and as peaks read it
    displacement = np.empty((n_fine, n), order="F")
    velocity = np.empty((n_fine, n), order="F") if elements else None  # exact velocities for the energy balance
    acceleration = np.empty((n_fine, n), order="F")
    # The relative acceleration's spectrum is (T_a − c) U with T_a = s² H + r (the absolute acceleration per
    # unit ground acceleration) and c = Re T_a(s_top) its feed-through (PreparedRecord.response): by linearity
    # its history is e^{σt} IFFT[s² H U] + (r − c) (e^{σt} IFFT[U] − u(t)), the second term one transform for
    # every DOF.  Each spectrum is formed once, in place, and each window written straight into its column.
    s2 = s**2
    g = invert(U[None, :])[:, 0] - u_t  # the window's reproduction of the ground acceleration, less it, m/s²
    chunk = max(1, (64 * 2**20) // (16 * F))
    spectra = np.empty((min(chunk, n), F), dtype=complex)  # buffers reused by every chunk
    work = np.empty((min(chunk, n), prep.length))
    for lo in range(0, n, chunk):
        hi = min(n, lo + chunk)
        X = H.rows(lo, hi, out=spectra[:hi - lo])
        c = (X[:, -1] * s2[-1]).real + r[lo:hi]
        X *= U[None, :]
        invert(X, out=displacement[:, lo:hi], work=work[:hi - lo])
        if velocity is not None:
            invert(X * s[None, :], out=velocity[:, lo:hi], work=work[:hi - lo])
        X *= s2[None, :]
        a = invert(X, out=acceleration[:, lo:hi], work=work[:hi - lo])
        a += g[:, None] * (r[lo:hi] - c)[None, :]
    del spectra, work
    parts = _damper_parts(model, T)
    p = len(parts)
    deformation = np.empty((n_fine, p), order="F")
    force = np.empty((n_fine, p), order="F")
    if p:
        if model.sparse or n * p > 10**7:
            import scipy.sparse as sp

            rows, cols, vals = [], [], []
            for j, (_, _, e) in enumerate(parts):
                nz = np.flatnonzero(e)
                rows.extend(nz)
                cols.extend([j] * len(nz))
                vals.extend(e[nz])
            E = sp.csc_matrix((vals, (rows, cols)), shape=(n, p))
        else:
            E = np.column_stack([e for _, _, e in parts])
        deformation[:] = (E.T @ displacement.T).T
        for net, shift, cols in shared_networks(parts):
            B = net(s, shift)  # (F,)
            for lo in range(0, len(cols), chunk):
                idx = cols[lo:lo + chunk]
                Tf = H.left(E[:, idx].T) * B[None, :]  # force per unit ground acceleration, (k, F)
                force[:, idx] = prep.response(Tf, feedthrough=True)
    histories = None
    if elements:
        from .energy import ElementHistory, element_transfers

        histories = []
        for j, (net, shift, _) in enumerate(parts):
            labels, members, transfers = element_transfers(net, s, shift)
            Xd = H.left(E[:, [j]].T)[0] * U  # the damper's deformation spectrum
            Y = np.array([Te * Xd for Te in transfers])
            histories.append(ElementHistory(labels, members, invert(Y), invert(Y * s[None, :])))
        histories = tuple(histories)
    raw = RawHistory(t, displacement, acceleration, u_t, deformation, force, "fft", velocity, histories)
    info = FFTInfo(R, padded, sigma, F, omega_top, peak_error, solve_seconds, sparse, H.band.interpolated)
    return raw, info


def damper_parts(model, temperature):
    """Per damper (group order, then placements): ``(network, shift factor, location vector (n,))``.

    ``temperature`` in °C (None: every material at its reference temperature); the damper's force per unit
    ground acceleration is ``B(s; a_T) eᵀ H(s)``.
    """
    return _damper_parts(model, temperature)


def shared_networks(parts) -> list:
    """``[(network, shift factor, [indices into parts])]``: the dampers of :func:`damper_parts` that share one
    ``B(s; a_T)`` (a group's network at its shift factor), so that it is evaluated once for all of them."""
    groups: dict = {}
    for j, (net, shift, _) in enumerate(parts):
        groups.setdefault((id(net), shift), (net, shift, []))[2].append(j)
    return list(groups.values())


def highest_frequency(model) -> float:
    """The highest undamped natural frequency of the structure, rad/s (an upper bound for sparse models)."""
    return _highest_frequency(model)


class _Column:
    """One column of a force load as :class:`PreparedRecord` reads a record (its grid, window and hold)."""

    def __init__(self, load, j: int = 0):
        self.load, self.dt, self.acceleration, self.name = load, load.dt, load.values[:, j], load.name
        self._j = j

    @property
    def npts(self) -> int:
        return self.load.npts

    def steps_with(self, extend: float) -> int:
        return self.load.steps_with(extend)

    def at(self, t) -> np.ndarray:
        return self.load.at(t)[:, self._j]


def force_fft_response(model, load, temperature=None, extend: float = 0.0, oversample: int | None = None,
                       elements: bool = False):
    """Response from rest to forces on DOFs (a force :class:`~vedamp.response.history.loads.Load`) by the
    frequency domain.

    The same window, grid and oversampling as :func:`fft_response`, with the input ``P G(s)`` (``G`` the exact
    transform of each piecewise-linear force column, N·s) solved per point, ``X(s) = D(s)⁻¹ P G(s)``: one
    solve per frequency whatever the number of loaded DOFs.  Outputs whose transfers tend to a constant (the
    accelerations of DOFs that carry mass, ``M⁻¹ P``; a damper's force through an inerter) take the constant
    ``c = Re T(s_top)`` out of the transform and add ``c g(t)`` exactly (see the module notes).  The ground is
    at rest: the accelerations are absolute, and ``RawHistory.ground_acceleration`` is zero.

    Returns
    -------
    (RawHistory, FFTInfo)
    """
    from ...operators.kernel import solve_points

    start = _time.perf_counter()
    extend = check_extend(extend)
    T = model.resolve_temperature(temperature)
    dt = load.dt
    n_out = load.steps_with(extend)
    padded = padded_length(n_out)
    R, omega_top, peak_error = oversampling(model, dt, padded, oversample)
    n_fine = R * (n_out - 1) + 1
    p = sum(len(g.placements) for g in model.dampers)
    q = load.values.shape[1]
    n = model.n
    need = 16 * (2 * n + q) * (R * padded // 2 + 1) + 8 * n_fine * (3 * n + 2 * p + q)
    if need > MEMORY_LIMIT_BYTES:
        from ...io.files import human_bytes

        raise InputError("load", f"{load.npts} samples x {n} DOFs (grid dt/{R}) need about {human_bytes(need)} "
                                 f"for the spectra and histories (at most {human_bytes(MEMORY_LIMIT_BYTES)}): use "
                                 f"a shorter load or a smaller model")
    prep = prepare_record(_Column(load), R, extend, padded)
    s, F, sigma = prep.s, prep.frequencies, prep.sigma
    P = load.matrix(model)
    G = input_transform(load.values.T, dt, s, padded)  # (q, F), N·s
    rhs = (P.astype(complex) @ G).T  # (F, n)
    X, sparse = _solve_H(model, s, T, rhs, per_point=True)  # (n, F), m·s
    del rhs
    with np.errstate(over="ignore", invalid="ignore"):
        top = solve_points(model, s[-1:], T, P.astype(complex)).x[0]  # D(s_top)⁻¹ P, (n, q)
    solve_seconds = _time.perf_counter() - start
    t, invert = prep.time, prep.invert
    g_t = load.at(t)  # (n_fine, q)

    def with_feedthrough(Y, c):
        """``c g(t) + e^{σt} IFFT[Y − c G]`` for spectra ``Y`` (k, F) and constants ``c`` (k, q)."""
        c = np.where(np.isfinite(c), c, 0.0)
        return invert(Y - c @ G) + g_t @ c.T

    displacement = np.empty((n_fine, n), order="F")
    velocity = np.empty((n_fine, n), order="F") if elements else None
    acceleration = np.empty((n_fine, n), order="F")
    s2 = s**2
    c_acc = (s2[-1] * top).real  # (n, q)
    chunk = max(1, (64 * 2**20) // (16 * F))
    for lo in range(0, n, chunk):
        hi = min(n, lo + chunk)
        displacement[:, lo:hi] = invert(X[lo:hi])
        if velocity is not None:
            velocity[:, lo:hi] = invert(X[lo:hi] * s[None, :])
        acceleration[:, lo:hi] = with_feedthrough(X[lo:hi] * s2[None, :], c_acc[lo:hi])
    parts = _damper_parts(model, T)
    deformation = np.empty((n_fine, p), order="F")
    force = np.empty((n_fine, p), order="F")
    E = np.column_stack([e for _, _, e in parts]) if p else np.zeros((n, 0))
    if p:
        deformation[:] = displacement @ E
        for net, shift, cols in shared_networks(parts):
            B = net(s, shift)  # (F,)
            for lo in range(0, len(cols), chunk):
                idx = cols[lo:lo + chunk]
                Tf = (E[:, idx].T @ X) * B[None, :]  # (k, F)
                c_f = (B[-1] * (E[:, idx].T @ top)).real  # (k, q)
                force[:, idx] = with_feedthrough(Tf, c_f)
    histories = None
    if elements:
        from .energy import ElementHistory, element_transfers

        histories = []
        for j, (net, shift, _) in enumerate(parts):
            labels, members, transfers = element_transfers(net, s, shift)
            Xd = (E[:, [j]].T @ X)[0]
            Y = np.array([Te * Xd for Te in transfers])
            histories.append(ElementHistory(labels, members, invert(Y), invert(Y * s[None, :])))
        histories = tuple(histories)
    raw = RawHistory(t, displacement, acceleration, np.zeros(len(t)), deformation, force, "fft", velocity, histories)
    info = FFTInfo(R, padded, sigma, F, omega_top, peak_error, solve_seconds, sparse)
    return raw, info
