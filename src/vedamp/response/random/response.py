"""Stationary response of a model to random ground acceleration, for any α.

For a unit harmonic ground acceleration the transfer functions of the outputs are

- relative displacements ``H(ω) = −D(iω)⁻¹ M r`` (:func:`vedamp.response.displacements`,
  batched dense solves, or sparse LU for sparse models);
- drifts ``H_j − H_i`` of the model's drift pairs (storeys by default);
- absolute accelerations ``−ω² H(ω) + r`` (relative acceleration plus the ground's);
- damper forces ``B_g(iω; T) e_rᵀ H(ω)`` for every damper ``r`` of every group ``g``
  (order: the model's damper groups, then their placements),

and the spectral moments of an output ``y`` with transfer function ``G_y`` are::

    λ_k = ∫_{−∞}^{∞} |ω|^k |G_y(ω)|² S(ω) dω = 2 ∫_0^∞ ω^k |G_y(ω)|² S(ω) dω,   σ_y = √λ0

(two-sided ground PSD ``S``, :mod:`.spectra`).  They are computed by adaptive
Gauss–Kronrod quadrature (:mod:`.quadrature`) on ``[0, Ω]``, its initial
partition split at the damped modes ``ω_k (1 + jγ_k)`` (``vedamp.modes``:
``j = 0, ±2, ±8``, :data:`SPLITS`), at the undamped modes, at the spectrum's ``ω_g``,
``ω_f`` and at the corner frequencies of the dampers, plus a log-spaced grid;
and analytically beyond ``Ω``: there the integrand decays like a power
``A ω^(−p)`` (``p`` fitted from ``f(Ω/4), f(Ω/2), f(Ω)``), whose tail is
``∫_Ω^∞ ω^k f = Ω^(k+1) f(Ω)/(p − k − 1)``.  ``Ω`` starts at twenty times the
highest key frequency and grows tenfold (integrating each new decade) until
the two fitted exponents agree and the tail's uncertainty
``tail · |Δp|/(p − k − 1)`` is below a tenth of the tolerance.  A moment
whose integrand decays like ``ω^(−1)`` or slower is infinite (λ2 of an
absolute acceleration the inerters pass on from a Kanai–Tajimi ground, whose
``S ~ ω^(−2)``): the result says so and gives no expected peak there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ...errors import ConvergenceError, InputError
from ...results import Result
from .peaks import DEFAULT_DURATION, PEAK_FACTORS, bandwidth, crossing_rate, peak_factor
from .quadrature import integrate
from .spectra import GroundSpectrum
from .tails import extend_to_tail

__all__ = ["QUANTITIES", "UNITS", "RandomResponse", "random_response", "transfer_functions", "resolve_peak_method",
           "check_size", "check_model", "MAX_DOFS"]

#: The response quantities, in the order of the JSON and the table.
QUANTITIES = ("displacement", "drift", "absolute_acceleration", "damper_force")
#: SI unit of each quantity.
UNITS = {"displacement": "m", "drift": "m", "absolute_acceleration": "m/s^2", "damper_force": "N"}
#: Relative tolerance of the spectral moments.
RTOL = 1e-9
#: Break points ``ω_k (1 + j γ_k)`` of the initial partition at each damped mode (adaptivity refines them).
SPLITS = (-8.0, -2.0, 0.0, 2.0, 8.0)
#: Largest factor the integration's upper limit Ω grows by (beyond, the tail is taken as it is).
MAX_TAIL_GROWTH = 1e8
#: Most degrees of freedom a random-vibration analysis takes (the residue method, :mod:`.residues`): its cost
#: grows like n² (about n/4 windows of 15 frequencies, each an O(n) solve with O(n) outputs, plus some 10 solves
#: per mode for the poles and residues) plus one dense eigensolve of ``(K, M)``, its memory like n² too
#: (:func:`.residues.memory_need`, checked before any work); measured on uniform KsB shear frames
#: (benchmarks/bench_random.py): 500 storeys in about 1.1 s, 2000 storeys in 18–42 s of CPU (as the shared machine's
#: load goes).
MAX_DOFS = 2000
#: Most degrees of freedom of the adaptive method (``method="adaptive"``: break points at every damped mode of
#: ``vedamp.modes``, every peak resolved by refinement): beyond about 30 lightly damped modes its refinement
#: does not converge (a 40-storey KsB frame failed after 730 410 frequencies).
MAX_ADAPTIVE_DOFS = 30
#: The spectral-moment methods: ``"residues"`` (the default, :mod:`.residues`) and ``"adaptive"``.
METHODS = ("residues", "adaptive")
#: Largest ratio of a spectrum's frequency (ω_g, ω_f) to the model's highest natural frequency: beyond it the
#: ground is white noise in the structure's band (the paper frame's RMS displacement at ω_g = 1e5 rad/s is within
#: 4e-9 of the white-noise limit, at 1e7 within 4e-13), while integrating out to it leaves the floating-point
#: range of ``D(iω)`` (ω_g = 1e100 rad/s).
MAX_SPECTRUM_RATIO = 1e6


def resolve_peak_method(peak_method, duration):
    """The peak-factor method and duration: Vanmarcke when a duration is given, Davenport over
    :data:`~.peaks.DEFAULT_DURATION` otherwise (unless ``peak_method`` names one).

    Raises
    ------
    InputError
        ``peak_factor`` unknown, ``duration`` not a positive finite number of seconds.
    """
    if peak_method is None:
        peak_method = "davenport" if duration is None else "vanmarcke"
    if peak_method not in PEAK_FACTORS:
        raise InputError("peak_factor", f"must be one of {', '.join(PEAK_FACTORS)}, got {peak_method!r}")
    if duration is None:
        duration = DEFAULT_DURATION
    try:
        duration = float(duration)
    except (TypeError, ValueError):
        raise InputError("duration", f"must be a number of seconds, got {duration!r}") from None
    if not math.isfinite(duration) or duration <= 0 or duration > 1e9:
        raise InputError("duration", f"must be positive and finite (seconds, at most 1e9), got {duration!r}")
    return peak_method, duration


def _solve(model, w, T, r):
    """``H = −D(iω)⁻¹ M r`` and the absolute acceleration ``A = D(iω)⁻¹ R(iω) r``, shape (W, n) each.

    At real ``ω`` (rad/s); :func:`_solve_s` at any points ``s``.
    """
    return _solve_s(model, 1j * np.asarray(w, dtype=float), T, r, real=True)


@dataclass(frozen=True)
class _Prepared:
    """What the point solves of :func:`_solve_s` share at one temperature: the operator, the terms other
    than the mass term and their products with ``r`` (``A_k r``), and ``M r``."""

    op: object
    others: list
    Ar: np.ndarray
    Mr: np.ndarray
    problems: np.ndarray | None = None


def _prepare(model, T, r, s=None) -> _Prepared:
    """The operator of ``model`` at ``T`` (°C or None) and the products with ``r`` :func:`_solve_s` needs: once
    for all the calls of an analysis at one temperature (the operator's banded form is then found once too).
    With points ``s``, ``T`` may also give one temperature per point (:attr:`_Prepared.problems`)."""
    from ...operators.assembly import Role, point_operator

    op, p = point_operator(model, np.zeros(1, dtype=complex) if s is None else s, T)
    (mass,) = op.terms_of(Role.MASS)
    others = [k for k in range(len(op.terms)) if k != mass]
    n = model.n
    Ar = np.array([np.asarray(op.terms[k].matrix @ r).ravel() for k in others]).reshape(len(others), n)
    return _Prepared(op, others, Ar, np.asarray(model.structure.mass @ r).ravel(), None if s is None else p)


def _solve_s(model, s, T, r, real=False, prepared=None):
    """``H = −D(s)⁻¹ M r`` and ``A = D(s)⁻¹ R(s) r`` at points ``s`` (1/s), shape (W, n) each.

    ``R(s) = D(s) − s²M = sC + K + Σ B L`` is formed from the operator's terms
    without the mass term: ``A = −ω²H + r`` computed as written would cancel to
    rounding at high frequency (``ω²H → −r`` without inerters), and its
    rounding noise would make the absolute acceleration's spectral moments
    look divergent.  Both right-hand sides are solved together by the
    point-solve kernel (:func:`vedamp.operators.kernel.solve_operator`).
    ``prepared``: :func:`_prepare` of the same ``model``, ``T`` and ``r``, if the caller keeps it.
    """
    from ...io.files import MEMORY_BUDGET_BYTES, human_bytes
    from ...operators.kernel import TRIDIAGONAL_DIRECT, solve_operator

    s = np.atleast_1d(np.asarray(s, dtype=complex))
    W, n = len(s), model.n
    if 32 * W * n > MEMORY_BUDGET_BYTES:
        raise InputError("omega", f"{W} frequencies x {n} DOFs need {human_bytes(32 * W * n)}")
    if prepared is None:
        prepared = _prepare(model, T, r, s)
    op = prepared.op
    p = np.zeros(W, dtype=int) if prepared.problems is None else prepared.problems
    f = op.coefficient_values(s, p)
    rhs = np.empty((W, n, 2), dtype=complex)
    rhs[:, :, 0] = -prepared.Mr
    rhs[:, :, 1] = f[:, prepared.others] @ prepared.Ar
    # few points (the eigenpairs' residues, a refinement round) by LAPACK each: random vibration loads
    # scipy.linalg anyway, and no batch of it needs the numbers of another batch size
    solution = solve_operator(op, s, p, rhs, per_point=True, coefficients=f, tridiagonal_direct=TRIDIAGONAL_DIRECT)
    X, singular = solution.x, solution.singular
    if singular.any():
        where = s[np.argmax(singular)]
        raise InputError("model", (f"D(iω) is singular at ω = {where.imag:g} rad/s" if real else
                                   f"D(s) is singular at s = {where:g}") + " (an undamped "
                                  "resonance): the stationary response is unbounded")
    return X[:, :, 0], X[:, :, 1]


def transfer_functions(model, omega, temperature=None) -> dict:
    """The outputs' transfer functions for unit harmonic ground acceleration.

    Parameters
    ----------
    model : Model
    omega : array_like, shape (W,)
        rad/s.
    temperature : float, optional
        °C; the model's default if omitted.

    Returns
    -------
    dict of str to ndarray of complex, shape (W, m)
        :data:`QUANTITIES`: displacement ``H`` (s²), drift ``H_j − H_i`` (s²),
        absolute acceleration ``−ω²H + r`` (dimensionless), damper force
        ``B(iω) e_rᵀ H`` (N per m/s²).

    Raises
    ------
    InputError
        ``D(iω)`` is singular at some ``ω`` (an undamped resonance).
    """
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    T = model.resolve_temperature(temperature)
    H, acc = _solve(model, w, T, model.structure.ground_influence)
    return _outputs(model, 1j * w, H, acc, T)


def _outputs(model, s, H, acc, T) -> dict:
    """The outputs of :data:`QUANTITIES` from displacements ``H`` (W, n) and accelerations ``acc`` at ``s``.

    Also the residues of the outputs from a residue ``H`` of the displacements (with ``acc = s² H``).
    """
    drift = model.structure.signed_drifts_of(H)
    shifts = model.shift_factors(T)[:len(model.dampers), 0]
    forces = [group.network(s, shift)[:, None] * (H @ group.location(model.n))
              for group, shift in zip(model.dampers, shifts)]
    force = np.concatenate(forces, axis=1) if forces else np.zeros((len(s), 0), dtype=complex)
    return {"displacement": H, "drift": drift, "absolute_acceleration": acc, "damper_force": force}


def _corners(network, shift) -> list[float]:
    """Frequencies where two terms of a damper's ``N(s)`` or ``D(s)`` are equal in magnitude, rad/s."""
    try:
        parts = network.shifted(float(shift)).coefficients()
    except (NotImplementedError, TypeError, ValueError):
        return []
    out = []
    for poly in parts:
        terms = [(float(e), abs(complex(c))) for e, c in poly.items()]
        for i, (e1, c1) in enumerate(terms):
            for e2, c2 in terms[i + 1:]:
                if e1 != e2 and c1 > 0 and c2 > 0:
                    with np.errstate(over="ignore", divide="ignore"):
                        w = (c1 / c2) ** (1.0 / (e2 - e1))
                    if np.isfinite(w) and w > 0:
                        out.append(float(w))
    return out


def _peaks(model, temperature, modes=None):
    """``(ω, γ)`` of the damped modes (``vedamp.modes``, or ``modes`` when they are given) and other key
    frequencies of the model (rad/s).

    Raises
    ------
    InputError
        A mode without damping: its stationary response is unbounded.
    """
    from ... import limits
    from ...modal.api import modes_at

    n = model.n
    lowest = None if n <= limits.ALL_MODES_LIMIT else min(n, 20)
    peaks, others = [], []
    result = modes if modes is not None and len(modes.modes) >= (n if lowest is None else lowest) else None
    if result is None:
        try:
            result = modes_at(model, [temperature], lowest=lowest)[0]
        except ConvergenceError:
            result = None
    if result is not None:
        for mode in result.modes:
            if mode.overdamped:
                others.extend(abs(x) for x in mode.real_roots if np.isfinite(x))
                continue
            w, g = abs(mode.eigenvalue), float(mode.damping_ratio)
            if not (np.isfinite(w) and np.isfinite(g)):
                continue
            if g <= 1e-10:
                where = "the reference temperature" if temperature is None else f"{temperature:g} °C"
                raise InputError("model", f"mode {mode.number} has no damping at {where} (damping ratio {g:.2g}): "
                                          "its stationary response to random ground motion is unbounded")
            peaks.append((w, g))
    omega0 = model.undamped_modes(None if not model.structure.sparse else min(n, 20))[0]
    if result is None:  # the modes' solver failed: the undamped ones, with a small assumed damping
        peaks = [(float(w), 0.01) for w in omega0]
    others.extend(float(w) for w in omega0)
    if model.structure.sparse and n > 21:  # the highest undamped mode too: the tail starts beyond it
        others.append(_highest_frequency(model))
    modal = [w for w, _ in peaks] + [float(w) for w in omega0]
    lo, hi = min(modal) * 1e-3, max(modal) * 1e3  # a corner far from every mode shapes nothing that matters
    for group, shift in zip(model.dampers, model.shift_factors(temperature)[:len(model.dampers), 0]):
        others.extend(w for w in _corners(group.network, shift) if lo <= w <= hi)
    return peaks, others


def _highest_frequency(model) -> float:
    """The highest undamped frequency of a sparse structure, rad/s (Lanczos on ``K φ = ω² M φ``, largest)."""
    import scipy.sparse.linalg as spla

    st = model.structure
    v0 = np.random.default_rng(0).standard_normal(model.n)
    try:
        lam = spla.eigsh(st.stiffness.tocsc(), k=1, M=st.mass.tocsc(), which="LM", v0=v0, tol=1e-3,
                         return_eigenvectors=False)
        return float(np.sqrt(np.max(lam)))
    except (spla.ArpackNoConvergence, ValueError, RuntimeError):
        return float("nan")


def _outputs_count(model) -> int:
    return 2 * model.n + len(model.structure.drift_pairs) + sum(len(g.placements) for g in model.dampers)


def check_size(model, method: str = "residues") -> None:
    """Refuse, before any work, a model larger than the random-vibration analysis takes.

    :data:`MAX_DOFS` degrees of freedom (:data:`MAX_ADAPTIVE_DOFS` with ``method="adaptive"``), and the memory
    the method needs (:func:`.residues.memory_need`, the adaptive quadrature's some thousand intervals) within
    :data:`vedamp.limits.MEMORY_BUDGET_BYTES`.

    Raises
    ------
    InputError
        (field ``model``) too many degrees of freedom or too much memory; (field ``method``) unknown method.
    """
    from ...io.files import MEMORY_BUDGET_BYTES, human_bytes
    from .residues import memory_need

    if method not in METHODS:
        raise InputError("method", f"must be one of {', '.join(METHODS)}, got {method!r}")
    cap = MAX_DOFS if method == "residues" else MAX_ADAPTIVE_DOFS
    if model.n > cap:
        why = ("its cost grows like n^2 and a dense eigensolve of (K, M)" if method == "residues" else
               "the adaptive method resolves every mode, and beyond about 30 modes it runs for minutes without "
               "converging")
        raise InputError("model", f"has {model.n} degrees of freedom; random vibration takes at most {cap} "
                                  f"({why}): use vedamp history with a record, or frf")
    C = _outputs_count(model)
    need = memory_need(model.n, C) if method == "residues" else 16 * 3 * C * 4000
    if need > MEMORY_BUDGET_BYTES:
        raise InputError("model", f"{C} outputs need about {human_bytes(need)} for the spectral integration "
                                  f"(at most {human_bytes(MEMORY_BUDGET_BYTES)})")


def check_model(model, spectrum, method: str = "residues") -> None:
    """Refuse, before any work, what the random-vibration analysis cannot take.

    A model above :data:`MAX_DOFS` degrees of freedom (:func:`check_size`), or a spectrum frequency (ω_g, ω_f)
    beyond :data:`MAX_SPECTRUM_RATIO` times the model's highest undamped natural frequency.

    Raises
    ------
    InputError
        Named ``model``, ``omega_g`` or ``omega_f``.
    """
    check_size(model, method)
    params = spectrum.to_dict()
    given = [(name, params[name]) for name in ("omega_g", "omega_f") if params.get(name) is not None]
    if not given:
        return
    if model.structure.sparse:
        omega = np.array([_highest_frequency(model)])
    else:
        omega = np.asarray(model.undamped_modes(None)[0], dtype=float)
    omega = omega[np.isfinite(omega) & (omega > 0)]
    if not omega.size:
        return
    top = float(omega.max())
    for name, value in given:
        if value > MAX_SPECTRUM_RATIO * top:
            raise InputError(name, f"{value:g} rad/s is more than {MAX_SPECTRUM_RATIO:g} times the model's highest "
                                   f"natural frequency ({top:.4g} rad/s): the ground is white noise for this "
                                   f"structure long before; give at most {MAX_SPECTRUM_RATIO * top:.3g} rad/s (the "
                                   "result does not change)")


def _edges(peaks, others, spectrum) -> np.ndarray:
    """The initial partition of ``[0, Ω]``: the resonances and key frequencies, and a log-spaced grid."""
    keys = [w for w, _ in peaks] + [w for w in others if np.isfinite(w) and w > 0] + list(spectrum.key_frequencies())
    low, high = min(keys), max(keys)
    keys = [w for w in keys if low <= w <= high]
    points = [0.0]
    for w, g in peaks:
        g = min(max(g, 1e-7), 1.0)
        points.extend(w * (1.0 + j * g) for j in SPLITS
                      if 1.0 + j * g > 0)
    points.extend(keys)
    lo, top = low / 100.0, 20.0 * high
    points.extend(np.geomspace(lo, top, int(math.ceil(math.log(top / lo) / math.log(1.5))) + 1))
    edges = np.unique(np.clip(points, 0.0, top))
    keep = np.concatenate([[True], np.diff(edges) > 1e-12 * edges[1:]])
    return edges[keep]


def _moments_integrand(model, spectrum, temperature, sizes):
    """``fn(ω) -> (W, 3C)``: ``[f, ω f, ω² f]`` with ``f = |G_c|² S`` for every output ``c``."""

    def fn(w):
        G = transfer_functions(model, w, temperature)
        g2 = np.concatenate([np.abs(G[q]) ** 2 for q in QUANTITIES], axis=1) * spectrum(w)[:, None]
        return np.concatenate([g2, w[:, None] * g2, (w * w)[:, None] * g2], axis=1)

    return fn




def _spectral_moments(model, spectrum, temperature, rtol, sizes, keep, modes=None):
    """``λ0, λ1, λ2`` of every output (shape (3, C)), the quadrature of ``[0, Ω]``, the evaluations and ``Ω``."""
    C = sum(sizes)
    fn = _moments_integrand(model, spectrum, temperature, sizes)
    peaks, others = _peaks(model, temperature, modes)
    edges = _edges(peaks, others, spectrum)
    groups = np.concatenate([np.full(m, i) for i, m in enumerate(sizes)])
    groups = np.concatenate([groups + k * len(sizes) for k in range(3)])
    quad = integrate(fn, edges, rtol=rtol, groups=groups, keep=keep, width=3 * C)
    total = quad.value.reshape(3, C).copy()
    total, tail, diverge, top, more = extend_to_tail(fn, fn, float(edges[-1]), C, total, rtol, MAX_TAIL_GROWTH)
    evaluations = quad.evaluations + more
    moments = 2.0 * (total + tail)
    moments[diverge] = np.inf
    return moments, quad, evaluations, top


def _split(values, sizes) -> dict:
    out, start = {}, 0
    for q, m in zip(QUANTITIES, sizes):
        out[q] = values[..., start:start + m]
        start += m
    return out


@dataclass(frozen=True, repr=False)
class RandomResponse(Result):
    """Stationary response of a model to a random ground acceleration.

    Attributes
    ----------
    temperature : float or None
        °C.
    spectrum : GroundSpectrum
        The ground acceleration's PSD (two-sided).
    moments : dict of str to ndarray, shape (3, m)
        ``λ0, λ1, λ2`` of every output of each quantity of :data:`QUANTITIES`
        (units: the quantity's squared, times (rad/s)^k); ``inf`` where
        the integral diverges.
    peak_method : str
        ``"davenport"`` or ``"vanmarcke"`` (:mod:`.peaks`).
    duration : float
        ``T`` of the expected peaks, s.
    drift_pairs : ndarray of int, shape (P, 2)
        The drifts' DOF pairs (1-based, 0 the ground).
    omega : ndarray, shape (W,)
        Frequencies the response PSDs were evaluated at (the quadrature's nodes), rad/s.
    drift_psd : ndarray, shape (W, P)
        Two-sided PSD ``|ΔH|² S`` of each drift there, m²·s/rad.
    evaluations : int
        Frequencies ``D(iω)`` was solved at.
    upper : float
        Upper limit Ω of the integration in ω, rad/s (the tail beyond is integrated in Ω/ω, or analytic where
        a moment diverges).
    accuracy : float or None
        The relative accuracy of the moments where the refinement stopped short of the requested one (the
        integrand's rounding: an ill-conditioned ``D(iω)``), at most :data:`.residues.ACCEPTED_RTOL`; None when
        the requested accuracy was met (a note says so).
    """

    temperature: float | None
    spectrum: GroundSpectrum
    moments: dict
    peak_method: str
    duration: float
    drift_pairs: np.ndarray
    omega: np.ndarray = field(default_factory=lambda: np.zeros(0))
    drift_psd: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    evaluations: int = 0
    upper: float = math.nan
    accuracy: float | None = None

    # -- derived quantities
    @property
    def rms(self) -> dict:
        """``σ = √λ0`` per quantity, in its unit (inf where the variance is infinite)."""
        return {q: np.sqrt(m[0]) for q, m in self.moments.items()}

    @property
    def crossing_rate(self) -> dict:
        """``ν = (1/π)√(λ2/λ0)`` per quantity (zero crossings per second, both directions), Hz."""
        return {q: crossing_rate(m) for q, m in self.moments.items()}

    @property
    def bandwidth(self) -> dict:
        """Vanmarcke's ``δ = √(1 − λ1²/(λ0λ2))`` per quantity."""
        return {q: bandwidth(m) for q, m in self.moments.items()}

    @property
    def peak_factor(self) -> dict:
        """The peak factor ``p`` per quantity (NaN where λ2 is infinite)."""
        return {q: peak_factor(m, self.duration, self.peak_method) for q, m in self.moments.items()}

    @property
    def expected_peak(self) -> dict:
        """``p σ``: the expected largest ``|y(t)|`` over :attr:`duration` (NaN where no peak factor exists)."""
        pf, rms = self.peak_factor, self.rms
        return {q: np.where(rms[q] == 0, 0.0, pf[q] * rms[q]) for q in self.moments}

    def notes(self) -> list[str]:
        """What has no finite value, and why; an accuracy short of the requested one."""
        out = []
        if self.accuracy is not None:
            out.append(f"spectral moments accurate to about {self.accuracy:.1g} (relative), short of the requested "
                       "tolerance: rounding in the solves of D(i omega) (an ill-conditioned model) limits the "
                       "quadrature")
        for q, m in self.moments.items():
            if not m.size:
                continue
            if np.any(~np.isfinite(m[0])):
                out.append(f"{q}: infinite variance (|G|^2 S decays like 1/omega or slower)")
            elif np.any(~np.isfinite(m[2])):
                out.append(f"{q}: lambda_2 is infinite (|G|^2 S decays like 1/omega^3 or slower; the "
                           f"{self.spectrum.name} PSD decays like 1/omega^{self.spectrum.decay():g}): "
                           "no zero-crossing rate, no expected peak")
            elif self.peak_method == "vanmarcke" and np.any(~np.isfinite(m[1])):
                out.append(f"{q}: lambda_1 is infinite: no Vanmarcke bandwidth, no expected peak")
        nu = [v * self.duration for v in self.crossing_rate.values() if v.size]
        if nu and np.any(np.concatenate(nu) < math.e):
            out.append("fewer than e zero crossings in the duration for some outputs: the peak factor is "
                       "evaluated at nu*T = e")
        return out

    def to_dict(self) -> dict:
        """The JSON of ``vedamp random``: ``temperature``, ``rms``, ``expected_peak`` (lists per quantity,
        SI units), and ``spectrum``, ``peak_factor`` (method, duration, the factors),
        ``zero_crossing_rate`` (Hz), ``bandwidth``, ``notes``."""
        rms, peak, pf = self.rms, self.expected_peak, self.peak_factor
        rate, band = self.crossing_rate, self.bandwidth
        return {"temperature": self.temperature,
                "rms": {q: rms[q].tolist() for q in QUANTITIES},
                "expected_peak": {q: peak[q].tolist() for q in QUANTITIES},
                "spectrum": self.spectrum.to_dict(),
                "peak_factor": {"method": self.peak_method, "duration": self.duration,
                                **{q: pf[q].tolist() for q in QUANTITIES}},
                "zero_crossing_rate": {q: rate[q].tolist() for q in QUANTITIES},
                "bandwidth": {q: band[q].tolist() for q in QUANTITIES},
                "units": dict(UNITS),
                "notes": self.notes()}

    # -- the Result interface
    def table_columns(self) -> list[str]:
        """``quantity, index, unit, rms, expected_peak, peak_factor, zero_crossing_rate, bandwidth, lambda_0..2``."""
        return ["quantity", "index", "unit", "rms", "expected_peak", "peak_factor", "zero_crossing_rate", "bandwidth",
                "lambda_0", "lambda_1", "lambda_2"]

    def table_rows(self) -> list:
        """One row per output: each DOF, drift pair, floor and damper (1-based ``index``)."""
        rms, peak, pf = self.rms, self.expected_peak, self.peak_factor
        rate, band = self.crossing_rate, self.bandwidth
        rows = []
        for q in QUANTITIES:
            for i in range(self.moments[q].shape[1]):
                lam = self.moments[q][:, i]
                rows.append([q, i + 1, UNITS[q], *(_finite(v) for v in (rms[q][i], peak[q][i], pf[q][i], rate[q][i],
                                                                        band[q][i], *lam))])
        return rows

    def summary(self) -> str:
        """``20 °C, Kanai-Tajimi …: largest RMS drift 3.1e-03 m (drift 1), expected peak 9.2e-03 m (davenport, T = 30 s)``."""
        temp = "reference temperature" if self.temperature is None else f"{self.temperature:g} °C"
        d = self.rms["drift"]
        k = int(np.nanargmax(d)) if d.size and np.any(np.isfinite(d)) else 0
        peak = self.expected_peak["drift"]
        return (f"{temp}, {self.spectrum.describe()}: largest RMS drift {d[k]:.4g} m (drift {k + 1}), expected peak "
                f"{peak[k]:.4g} m ({self.peak_method}, T = {self.duration:g} s)")

    def table(self) -> str:
        """A table for people: per DOF/drift/floor the RMS values and expected peaks, then the dampers."""
        rms, peak = self.rms, self.expected_peak
        temp = "reference temperature" if self.temperature is None else f"T = {self.temperature:g} °C"
        lines = [f"{temp}: {self.spectrum.describe()}",
                 f"expected peaks: {self.peak_method} peak factor, duration {self.duration:g} s"]
        heads = ["", "RMS disp [m]", "RMS drift [m]", "peak drift [m]", "RMS abs acc [m/s^2]", "peak abs acc [m/s^2]"]
        widths = [max(8, len(h)) for h in heads]
        lines.append("  ".join(f"{h:>{w}}" for h, w in zip(heads, widths)))
        n, P = self.moments["displacement"].shape[1], self.moments["drift"].shape[1]
        for i in range(max(n, P)):
            cells = [f"{i + 1:>{widths[0]}}"]
            for col, (q, arr) in enumerate((("displacement", rms), ("drift", rms), ("drift", peak),
                                            ("absolute_acceleration", rms), ("absolute_acceleration", peak))):
                v = arr[q][i] if i < arr[q].size else math.nan
                cells.append(f"{v:>{widths[col + 1]}.5g}" if np.isfinite(v) else f"{'-':>{widths[col + 1]}}")
            lines.append("  ".join(cells))
        F = rms["damper_force"]
        if F.size:
            lines.append("")
            lines.append(f"{'damper':>8}  {'RMS force [N]':>14}  {'peak force [N]':>14}")
            for i, (f, p) in enumerate(zip(F, peak["damper_force"])):
                lines.append(f"{i + 1:>8}  " + "  ".join(f"{v:>14.5g}" if np.isfinite(v) else f"{'-':>14}"
                                                         for v in (f, p)))
        lines.extend(f"note: {note}" for note in self.notes())
        return "\n".join(lines)

    def plot(self, path=None, title=None):
        """RMS drift and expected peak drift per storey (over height), and the drifts' PSDs against ω."""
        from .plots import plot_random

        return plot_random([self], path=path, title=title)


def _finite(v):
    v = float(v)
    return v if math.isfinite(v) else None


def random_response(model, spectrum: GroundSpectrum, temperature=None, duration=None, peak_factor=None,
                    rtol: float = RTOL, modes=None, method: str = "residues") -> RandomResponse:
    """Stationary random response of ``model`` to the ground acceleration ``spectrum``.

    Parameters
    ----------
    model : Model
        Any model (shear frame or matrices, with layers, series dampers,
        dense or sparse).
    spectrum : GroundSpectrum
        :class:`~.spectra.KanaiTajimi`, :class:`~.spectra.CloughPenzien` or
        :class:`~.spectra.WhiteNoise` (two-sided PSD, m²/s³).
    temperature : float, optional
        °C; the model's default if omitted.
    duration : float, optional
        ``T`` of the expected peaks, s (:data:`~.peaks.DEFAULT_DURATION` if omitted).
    peak_factor : {"davenport", "vanmarcke"}, optional
        Vanmarcke when ``duration`` is given, Davenport otherwise.
    rtol : float
        Relative tolerance of the spectral moments.
    modes : ModalResult, optional
        The model's modes at ``temperature``, if already solved (a sweep's): with ``method="adaptive"`` they
        place the quadrature's break points, instead of solving them again (the residue method does not need
        them).
    method : {"residues", "adaptive"}
        ``"residues"`` (default): the damped modes' resonances integrated in closed form from their residues,
        the smooth remainder by quadrature (:mod:`.residues`), up to :data:`MAX_DOFS` DOFs;
        ``"adaptive"``: adaptive quadrature with break points at every damped mode (the former method, up to
        :data:`MAX_ADAPTIVE_DOFS` DOFs).

    Returns
    -------
    RandomResponse

    Raises
    ------
    InputError
        Bad spectrum, duration or peak factor; a mode without damping (the
        variance would be infinite); too many outputs for the memory budget.
    ConvergenceError
        The spectral integration did not converge.
    """
    if not isinstance(spectrum, GroundSpectrum):
        raise InputError("spectrum", f"must be a ground-acceleration spectrum (KanaiTajimi, ...), got {spectrum!r}")
    check_model(model, spectrum, method)
    peak_method, duration = resolve_peak_method(peak_factor, duration)
    T = model.resolve_temperature(temperature)
    if T is not None:
        T = float(T)
        if not math.isfinite(T):
            raise InputError("temperature", "must be finite")
        model.shift_factors([T])  # a temperature below a WLF asymptote is named here
    sizes = [model.n, len(model.structure.drift_pairs), model.n, sum(len(g.placements) for g in model.dampers)]
    P = sizes[1]
    keep = np.arange(sizes[0], sizes[0] + P)
    if method == "adaptive":
        moments, quad, evaluations, top = _spectral_moments(model, spectrum, T, rtol, sizes, keep, modes)
        omega, psd = quad.nodes, quad.values
    else:
        from .residues import modal_moments

        r = model.structure.ground_influence
        prepared = _prepare(model, T, r)

        def transfer(s):
            H, acc = _solve_s(model, s, T, r, prepared=prepared)
            out = _outputs(model, s, H, acc, T)  # once: it evaluates every damper's B(s)
            return np.concatenate([out[q] for q in QUANTITIES], axis=1)

        def outputs(s, h):
            out = _outputs(model, s, h, (s * s)[:, None] * h, T)
            return np.concatenate([out[q] for q in QUANTITIES], axis=1)

        moments, diverge, omega, psd, evaluations, top, reached = modal_moments(
            model, spectrum, T, rtol, sizes, keep, outputs, transfer, _corners, MAX_TAIL_GROWTH)
        moments[diverge] = np.inf
    return RandomResponse(T, spectrum, _split(moments, sizes), peak_method, duration, model.structure.drift_pairs,
                          omega, psd, evaluations, top, reached if method != "adaptive" else None)
