"""Spectral moments with the resonances of the damped modes integrated in closed form (modal residues).

The integrand of a spectral moment, ``ω^m f_c(ω)`` with ``f_c = |G_c(ω)|² S(ω)``, continued off the real
axis as ``G_c(ω) Ḡ_c(ω) S(ω)`` (``Ḡ(ω) = conj G(conj ω)``, ``S`` rational), has a simple pole at
``z_k = −iλ_k = ω_k + i|σ_k|`` for every damped eigenvalue ``λ_k = σ_k + iω_k`` of ``D(s)`` and one at
``z̄_k``.  With the eigenvector ``q_k`` of the complex-symmetric ``D`` (``D(λ_k) q_k = 0``)::

    D(s)⁻¹ ≈ q_k q_kᵀ / ((s − λ_k) q_kᵀ D'(λ_k) q_k),   H(s) = −D(s)⁻¹ M r ≈ h_k / (s − λ_k),
    h_k = −q_k (q_kᵀ M r) / (q_kᵀ D'(λ_k) q_k),

every output's residue ``a_kc`` follows from ``h_k`` (drifts: the drift operator on ``h_k``; absolute
accelerations ``λ_k² h_k``; damper forces ``B(λ_k)`` times the damper's drift of ``h_k``), and the pole
part of ``ω^m f_c`` at ``z_k`` is ``p_kmc(ω) = 2 Re[A_kc z_k^m / (ω − z_k)]`` (real ``ω``) with
``A_kc = −i a_kc · conj G_c(z̄_k) · S(z_k)`` (``G_c(z̄_k)``: one solve of ``D`` at ``s = −λ̄_k``).  As ``f`` is
even, it has poles at ``−z_k`` (residue ``−A_kc``) and ``−z̄_k`` too: near the origin they are subtracted as well.

``[0, Ω]`` is cut into windows of :data:`GROUP` consecutive modes (edges halfway between modes; below and above
the modes, the intervals of a log-spaced grid).  In a window the pole parts of its own modes, of
:data:`NEIGHBOURS` modes on either side and of every mode within :data:`HALO` window lengths (and, near the
origin, the mirror poles) are subtracted from the integrand and their integrals over the window,
``2 Re[A z^m (log(b − z) − log(a − z))]``, added exactly:
``∫ f = ∫ (f − Σ p) + Σ ∫ p`` holds for any choice, so this is an identity, and what the quadrature is
left with is analytic across the window (its nearest singularities lie beyond the neighbours), however
lightly damped the modes are.  The remainder is integrated by Gauss–Kronrod (15 points) on the windows
(split further at ``ω_g``, ``ω_f`` and the dampers' corners), evaluated in blocks whose values fit
:data:`BLOCK_BYTES`; then the intervals carrying the error are bisected (:func:`.quadrature.integrate`,
``greedy``) until every moment is within ``rtol`` of its value (moments whose tail diverges excepted).  Near a
very light pole ``G(z̄_k)`` is the pole term plus the mean of the regular part over :data:`CIRCLE` points on a
circle about ``z̄_k`` (a direct solve there returns mostly the pole, whose position is known only to about
``ε (ω_max/ω)² ω``).  Beyond ``Ω`` the whole tail is integrated at once in ``t = Ω/ω`` on ``[0, 1]``
(:func:`.tails.inverse_tail`: its first rule evaluated with the tail points of ``Ω``), unless a moment diverges
there or that quadrature does not settle: then decade by decade with the analytic tail as before.

The eigenpairs come cheaply: the undamped modes from one symmetric eigensolve of ``(K, M)`` (and, for the
dampers' own modes, the roots of each damper's denominator with its location vector), each refined on
the full ``D`` — first the scalar modal equation ``φᵀ D(s) φ = 0`` by Newton's method, then the
Rayleigh-functional iteration ``u = D(λ)⁻¹ D'(λ) q``, ``λ ← λ − qᵀD(λ)q / qᵀD'(λ)q`` (cubically
convergent for complex-symmetric ``D``), all modes together through the point-solve kernel.  A mode whose
iteration does not converge to a residual of :data:`RESIDUAL` is not subtracted: its undamped frequency is a
break point and the adaptive quadrature takes its (then broad, or isolated) peak.
"""

from __future__ import annotations

import math

import numpy as np

from ...errors import ConvergenceError, InputError
from .quadrature import _rules, integrate
from .tails import extend_to_tail, inverse_tail, inverse_tail_points, tail_integrals

__all__ = ["modal_moments", "undamped_all", "damped_poles", "GROUP", "NEIGHBOURS", "BLOCK_BYTES", "memory_need"]

#: Modes per window.
GROUP = 4
#: Modes on either side of a window whose pole parts are subtracted there too.
NEIGHBOURS = 4
#: Modes within this many window lengths of a window are subtracted there too.
HALO = 0.5
#: Bytes of integrand values one block of evaluations takes at most (the quadrature's blocks, and the residues'
#: chunks; each block's temporaries — the solutions, the outputs, the subtracted pole parts — are some twenty
#: arrays of this size).
BLOCK_BYTES = 16 * 2**20
#: Relative residual ``‖D(λ)q‖ / (Σ_k |f_k(λ)| ‖A_k‖_F ‖q‖)`` an eigenpair must reach to be subtracted.
RESIDUAL = 1e-11
#: Largest damping ratio of a subtracted mode (a more heavily damped one is broad: the quadrature takes it).
MAX_SUBTRACTED_DAMPING = 0.5
#: Most Rayleigh-functional iterations.
ITERATIONS = 10
#: Points on the circle about ``z̄_k`` whose mean gives the regular part of ``G`` there (very light modes).
CIRCLE = 8
#: Most points the refinement evaluates, in multiples of the first pass's (an integrand that needs more is not
#: smooth after the subtraction: a pole the eigensolves missed, or rounding noise; the result is then a
#: :class:`~vedamp.errors.ConvergenceError`).
REFINEMENT = 20
#: Loosest relative accuracy of the moments returned when the refinement stops at :data:`REFINEMENT` short of
#: ``rtol`` (RMS values to half of it): the integrand's rounding (the solves of an ill-conditioned ``D(iω)``)
#: then sets the accuracy, and the result says which it reached (:attr:`RandomResponse.accuracy`); beyond it the
#: refinement's failure is a :class:`ConvergenceError`.  The NLEVP sandwich beam (``D(iω)`` conditioned about
#: 1e9) stalls at 4e-9 with 168 DOFs and at 6e-6 with 840, against the default 1e-9.
ACCEPTED_RTOL = 1e-5
#: A moment's accuracy is measured against itself or this fraction of the largest moment of its kind, whichever
#: is larger, when the refinement stops short (a moment far below its kind's largest carries their rounding).
ACCEPTED_FLOOR = 1e-6
#: Most points solved at once while refining the eigenpairs.
POINT_BATCH = 256


def memory_need(n: int, outputs: int) -> int:
    """Bytes the residue method needs at most for ``n`` DOFs and ``outputs`` outputs ``C`` (an upper estimate).

    The dense eigensolve of ``(K, M)`` and the eigenvectors (``64 n²``), the residues of every mode and output
    (``16 n C``), the K15 sums and error estimates of every interval, kept and refined (``64 · 3C · J`` with
    ``J = n/GROUP + 128`` intervals), twenty arrays of one block of evaluations (:data:`BLOCK_BYTES`) and
    256 MiB for the interpreter and its libraries.  The ``n²`` part counts twelve arrays of ``n²`` doubles
    (``96 n²``): ``K``, ``M`` and LAPACK's copies of them in the eigensolve, the shapes, the complex
    eigenvectors and the residues of every mode (two each), and the refinement's products.  Measured: 1.30 GiB
    peak resident (the whole process) for 2000 storeys with five dampers (6005 outputs), where this gives
    1.77 GiB (before the quadrature stopped keeping every block alive through an empty view, 2.0–2.4 GiB).
    """
    intervals = n // GROUP + 128
    return 96 * n * n + 16 * n * outputs + 64 * 3 * outputs * intervals + 20 * BLOCK_BYTES + 256 * 2**20


def undamped_all(model):
    """Every undamped natural frequency (rad/s, ascending) and mass-normalised shape, shape (n,), (n, n).

    One symmetric generalised eigensolve of ``(K, M)`` (dense, also for sparse structures).
    """
    st = model.structure
    if not st.sparse:
        return model.undamped_modes(None)
    import scipy.linalg  # only here: scipy.linalg takes a tenth of a second to import

    K = st.stiffness.toarray()
    M = st.mass.toarray()
    lam, phi = scipy.linalg.eigh(K, M, check_finite=False)
    return np.sqrt(np.maximum(lam, 0.0)), phi


def _apply(op, Q, bands=None):
    """``A_k Q`` for every term ``k`` of ``op``: shape (terms, n, M).

    ``bands``: the terms' tridiagonal bands (the point-solve kernel's banded form, shape (terms, 3, n), LAPACK's
    ``ab`` storage), if they are tridiagonal: then three products over ``(n, M)`` per term instead of a dense
    ``n × n`` product (a shear frame's matrices held dense).
    """
    if bands is None:
        return np.array([np.asarray(term.matrix @ Q) for term in op.terms])
    Q = np.asarray(Q)
    out = bands[:, 1, :, None] * Q[None]
    out[:, :-1] += bands[:, 0, 1:, None] * Q[None, 1:]  # the super-diagonal A[i, i + 1] = ab[0, i + 1]
    out[:, 1:] += bands[:, 2, :-1, None] * Q[None, :-1]  # the sub-diagonal A[i, i − 1] = ab[2, i − 1]
    return out


def _tridiagonal_bands(op):
    """The terms' bands (terms, 3, n) when every term of ``op`` is tridiagonal, else None."""
    from ...operators.kernel import _Banded

    banded = _Banded.of(op)
    if banded is None or banded.lower != 1 or banded.upper != 1:
        return None
    return banded.term_bands


def damped_poles(model, temperature, omega, phi):
    """The damped eigenpairs continued from the undamped modes, refined on the full ``D(s)``.

    Parameters
    ----------
    model : Model
    temperature : float or None
        °C.
    omega : ndarray, shape (M,)
        Undamped frequencies, rad/s (complex ones: the start ``s = iω``).
    phi : ndarray, shape (n, M)
        Their mass-normalised shapes.

    Returns
    -------
    lam : ndarray of complex, shape (M,)
        Eigenvalues, 1/s.
    q : ndarray of complex, shape (n, M)
        Right (= left, ``D`` complex symmetric) eigenvectors.
    dq : ndarray of complex, shape (M,)
        ``qᵀ D'(λ) q``.
    ok : ndarray of bool, shape (M,)
        Converged to :data:`RESIDUAL`.
    """
    from ...operators.assembly import point_operator
    from ...operators.kernel import TRIDIAGONAL_DIRECT, solve_operator

    M = len(omega)
    op, _ = point_operator(model, np.zeros(1, dtype=complex), temperature)
    p = np.zeros(M, dtype=int)
    norms = np.asarray(op.norms, dtype=float)
    bands = _tridiagonal_bands(op)
    # the scalar modal equation g(s) = Σ f_k(s) φᵀA_kφ = 0, from s = iω
    diag = np.concatenate([np.einsum("tnm,nm->tm", _apply(op, phi[:, lo:lo + POINT_BATCH], bands), phi[:, lo:lo + POINT_BATCH])
                           for lo in range(0, M, POINT_BATCH)], axis=1) if M else np.zeros((len(op.terms), 0))
    s = 1j * np.asarray(omega, dtype=complex)
    for _ in range(30):
        f, df = op.coefficients(s, p)
        g = np.einsum("mt,tm->m", f, diag)
        dg = np.einsum("mt,tm->m", df, diag)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(dg != 0, g / dg, 0.0)
        step = np.where(np.isfinite(step), step, 0.0)
        s = s - step
        if np.all(np.abs(step) <= 1e-15 * np.abs(s)):
            break
    lam = s
    q = phi.astype(complex)
    ok = np.zeros(M, dtype=bool)
    active = np.ones(M, dtype=bool)
    previous = np.full(M, np.inf)
    # the products A_k q of the last iteration's batch, when it was the only one: the next iteration's (a subset,
    # as the active modes only shrink) are among them
    carried = None
    # the coefficients at the current λ of each mode (those of the last residual), and qᵀD'(λ)q there
    F = np.empty((M, len(op.terms)), dtype=complex)
    DF = np.empty_like(F)
    have = np.zeros(M, dtype=bool)
    dq = np.zeros(M, dtype=complex)
    for _ in range(ITERATIONS):
        idx = np.flatnonzero(active)
        if not idx.size:
            break
        for lo in range(0, idx.size, POINT_BATCH):
            sel = idx[lo:lo + POINT_BATCH]
            f, df = (F[sel], DF[sel]) if have[sel].all() else op.coefficients(lam[sel], p[sel])
            if carried is not None and idx.size <= POINT_BATCH:
                AQ = carried[1][:, :, np.searchsorted(carried[0], sel)]
            else:
                AQ = _apply(op, q[:, sel], bands)
            dQ = np.einsum("mt,tnm->mn", df, AQ)
            sol = solve_operator(op, lam[sel], p[sel], dQ, per_point=True, coefficients=f,
                                 tridiagonal_direct=TRIDIAGONAL_DIRECT)
            u = sol.x.T
            good = ~sol.singular & np.all(np.isfinite(u), axis=0)
            # normalise to the undamped shape's component (q stays near φ)
            scale = np.einsum("nm,nm->m", phi[:, sel], np.asarray(model.structure.mass @ u))
            scale = np.where(good & (scale != 0), scale, 1.0)
            qn = np.where(good[None, :], u / scale[None, :], q[:, sel])
            AQ = _apply(op, qn, bands)  # f, df: still those at lam[sel]
            carried = (sel, AQ) if idx.size <= POINT_BATCH else None
            Dq = np.einsum("mt,tnm->nm", f, AQ)
            dDq = np.einsum("mt,tnm->nm", df, AQ)
            num = np.einsum("nm,nm->m", qn, Dq)
            den = np.einsum("nm,nm->m", qn, dDq)
            with np.errstate(divide="ignore", invalid="ignore"):
                step = np.where(den != 0, num / den, 0.0)
            step = np.where(np.isfinite(step), step, 0.0)
            new = lam[sel] - step
            q[:, sel] = qn
            lam[sel] = new
            # residual at the new λ (and its coefficients, the next iteration's; qᵀD'q there, the result's)
            f, df = op.coefficients(new, p[sel])
            F[sel], DF[sel], have[sel] = f, df, True
            dq[sel] = np.einsum("nm,nm->m", qn, np.einsum("mt,tnm->nm", df, AQ))
            Dq = np.einsum("mt,tnm->nm", f, AQ)
            size = (np.abs(f) * norms[None, :]).sum(axis=1) * np.linalg.norm(qn, axis=0)
            with np.errstate(divide="ignore", invalid="ignore"):
                res = np.linalg.norm(Dq, axis=0) / size
            # converged: the residual is small and the step is at rounding level or no longer shrinks
            small = np.abs(step) <= 1e-15 * np.abs(new)
            stalled = np.abs(step) >= 0.5 * previous[sel]
            done = np.isfinite(res) & (res <= RESIDUAL) & (small | stalled)
            previous[sel] = np.abs(step)
            ok[sel] = np.isfinite(res) & (res <= RESIDUAL)
            active[sel[done]] = False
    ok &= np.isfinite(lam) & np.isfinite(dq) & (dq != 0)
    return lam, q, dq, ok


def _damper_starts(model, temperature):
    """Starting points for the dampers' own modes (a series damper's internal node): the roots ``r`` of each
    damper's denominator polynomial (integer powers only), as frequencies ``|r|`` (rad/s), with the damper's
    location vector (mass-normalised) as shape.  Shapes (n, S), frequencies (S,)."""
    st = model.structure
    freqs, vecs = [], []
    for group, shift in zip(model.dampers, model.shift_factors(temperature)[:len(model.dampers), 0]):
        try:
            _, den = group.network.shifted(float(shift)).coefficients()
        except (NotImplementedError, TypeError, ValueError):
            continue
        powers = {float(e): complex(c) for e, c in den.items()}
        if len(powers) < 2 or any(e != int(e) or e < 0 for e in powers):
            continue
        coeffs = np.zeros(int(max(powers)) + 1, dtype=complex)
        for e, c in powers.items():
            coeffs[int(e)] += c
        roots = np.roots(coeffs[::-1])
        roots = roots[(roots.imag > 0) & np.isfinite(roots)]
        E = group.location(model.n)
        for r in roots:
            for col in range(E.shape[1]):
                v = np.asarray(E[:, col], dtype=float)
                norm = math.sqrt(abs(float(v @ np.asarray(st.mass @ v).ravel())))
                if norm > 0:
                    freqs.append(abs(r))  # from s = i|r| (from r itself the iteration stays at B's pole)
                    vecs.append(v / norm)
    if not freqs:
        return np.zeros(0, dtype=complex), np.zeros((model.n, 0))
    return np.array(freqs, dtype=complex), np.column_stack(vecs)


def _select(model, temperature, lam, q, dq, ok, omega):
    """The modes to subtract (underdamped, converged, distinct), sorted by damped frequency."""
    wd = lam.imag
    zeta = -lam.real / np.maximum(np.abs(lam), np.finfo(float).tiny)
    keep = ok & (wd > 0) & (zeta <= MAX_SUBTRACTED_DAMPING)
    for k in np.flatnonzero(ok & (wd > 0)):
        if zeta[k] <= 1e-10:
            where = "the reference temperature" if temperature is None else f"{temperature:g} °C"
            raise InputError("model", f"mode {k + 1} has no damping at {where} (damping ratio {zeta[k]:.2g}): "
                                      "its stationary response to random ground motion is unbounded")
    idx = np.flatnonzero(keep)
    idx = idx[np.argsort(wd[idx], kind="stable")]
    # two iterations that found the same eigenpair: keep one (a repeated eigenvalue keeps both vectors only
    # when they are D'-orthogonal)
    out = []
    for k in idx:
        dup = False
        for j in out[-8:]:
            if abs(lam[k] - lam[j]) <= 1e-8 * abs(lam[k]):
                c = abs(np.vdot(q[:, k], q[:, j])) / (np.linalg.norm(q[:, k]) * np.linalg.norm(q[:, j]))
                if c > 0.99:
                    dup = True
                    break
        if not dup:
            out.append(k)
    return np.array(out, dtype=int)


def modal_moments(model, spectrum, temperature, rtol, sizes, keep_drift, outputs, transfer, corners,
                  max_growth):
    """``λ0, λ1, λ2`` of every output by the residue method (module notes).

    Parameters
    ----------
    model : Model
    spectrum : GroundSpectrum
    temperature : float or None
        °C.
    rtol : float
        Relative tolerance of the moments.
    sizes : list of int
        Outputs per quantity.
    keep_drift : slice
        The drift columns (their PSDs are kept for plots).
    outputs : callable
        ``outputs(s, H) -> (M, C)`` complex: the residues of every output from those of ``H`` at ``s``.
    transfer : callable
        ``transfer(s) -> (W, C)`` complex: every output's transfer function at complex points ``s``.
    corners : callable
        ``corners(network, shift) -> list of float``: a damper's corner frequencies, rad/s.
    max_growth : float
        Largest factor the upper limit Ω grows by while the tail settles.

    Returns
    -------
    moments : ndarray, shape (3, C)
        ``2 ∫_0^∞`` (before the tail's divergence flags are applied).
    diverge : ndarray of bool, shape (3, C)
    omega, psd : ndarray
        Nodes of the first pass and the drifts' PSDs there (thinned to at most ``2e6`` values).
    evaluations : int
    top : float
        Ω, rad/s.
    reached : float or None
        The relative accuracy the moments reached when the refinement stopped short of ``rtol`` (at most
        :data:`ACCEPTED_RTOL`); None when ``rtol`` was met.
    """
    C = int(sum(sizes))
    omega0, phi = undamped_all(model)
    w_start, v_start = _damper_starts(model, temperature)
    lam, q, dq, ok = damped_poles(model, temperature, np.concatenate([omega0, w_start]),
                                  np.hstack([phi, v_start]) if len(w_start) else phi)
    sel = _select(model, temperature, lam, q, dq, ok, omega0)
    evaluations = len(lam) * 2
    z = -1j * lam[sel]  # poles in ω, upper half plane
    wd = z.real
    Mr = np.asarray(model.structure.mass @ model.structure.ground_influence).ravel()
    h = -(q[:, sel] * ((q[:, sel].T @ Mr) / dq[sel])[None, :]).T  # (K, n), residues of H in s

    # windows: GROUP modes each, edges halfway (geometric) between modes
    others = [float(w) for w in np.asarray(omega0)[~np.isin(np.arange(len(omega0)), sel)] if w > 0]
    omega0 = np.asarray(omega0)
    shifts = model.shift_factors(temperature)[:len(model.dampers), 0]
    keys = [w for w in list(spectrum.key_frequencies()) + others if np.isfinite(w) and w > 0]
    allw = [float(w) for w in omega0 if w > 0] + list(wd)
    lo_w, hi_w = (min(allw), max(allw)) if allw else (min(keys), max(keys))
    for group, shift in zip(model.dampers, shifts):
        keys.extend(w for w in corners(group.network, shift) if 1e-3 * lo_w <= w <= 1e3 * hi_w)
    high = max([hi_w] + keys)
    low = min([lo_w] + keys)
    top = 20.0 * high
    K = len(sel)
    lo_g = low / 100.0
    grid = np.geomspace(lo_g, top, int(math.ceil(math.log(top / lo_g) / math.log(1.5))) + 1)
    if K:  # between the modes the windows are the partition; outside them the grid's intervals are windows
        grid = grid[(grid < 0.5 * wd[0]) | (grid > 1.1 * wd[-1])]
    window_edges = [0.0]
    for g in range(GROUP, K, GROUP):
        window_edges.append(math.sqrt(wd[g - 1] * wd[g]))
    window_edges = np.unique(np.concatenate([window_edges, grid, [top]]))
    nw = len(window_edges) - 1
    # the modes subtracted in a window: its own, NEIGHBOURS on either side, and every mode within HALO window
    # lengths of it (the remainder's nearest singularity then lies at least that far away)
    length = np.diff(window_edges)
    own_lo = np.searchsorted(wd, window_edges[:-1], side="left")
    own_hi = np.searchsorted(wd, window_edges[1:], side="left")
    near_lo = np.searchsorted(wd, window_edges[:-1] - HALO * length, side="left")
    near_hi = np.searchsorted(wd, window_edges[1:] + HALO * length, side="right")
    first = np.clip(np.minimum(own_lo - NEIGHBOURS, near_lo), 0, K)
    # near the origin the mirror poles −z, −z̄ (f is even) are as close as the poles: subtracted too
    mirror = window_edges[:-1] < 2.0 * length
    last = np.clip(np.maximum(own_hi + NEIGHBOURS, near_hi), 0, K)
    # the partition: the windows and the keys (the remainder is analytic across each window)
    points = list(window_edges) + keys
    edges = np.unique(np.clip(np.asarray(points, dtype=float), 0.0, top))
    edges = edges[np.concatenate([[True], np.diff(edges) > 1e-12 * edges[1:]])]
    sz = np.array([spectrum.continued(v) for v in z]) if K else np.zeros(0, dtype=complex)

    # the radius of the circle about z̄_k on which the regular part of G is averaged (Cauchy): an eighth of the
    # distance to the nearest other known singularity
    if K:
        # G's singularities in ω: the poles z_j = −iλ_j and their mirrors −z̄_j (the conjugate eigenvalues)
        near = np.concatenate([-1j * lam[ok], -1j * np.conj(lam[ok]), np.asarray(others, dtype=complex)])
        # the nearest other one (those within 1e-8 |z_k|: z_k itself), in chunks of POINT_BATCH modes
        gap = np.empty(K)
        for lo in range(0, K, POINT_BATCH):
            v = z[lo:lo + POINT_BATCH]
            dist = np.abs(near[None, :] - v[:, None])
            dist[dist <= 1e-8 * np.abs(v)[:, None]] = np.inf
            gap[lo:lo + POINT_BATCH] = np.minimum(dist.min(axis=1, initial=np.inf), np.abs(v))
        gap = np.minimum(gap, np.abs(z))
        radius = gap / 8.0
        circle = 2.0 * z.imag < radius / 4.0
    else:
        radius = np.zeros(0)
        circle = np.zeros(0, dtype=bool)
    theta = np.exp(1j * (2.0 * np.pi * (np.arange(CIRCLE) + 0.5) / CIRCLE))

    # the residues A of every subtracted mode and output, in chunks of modes (their solves batched), held as
    # A2[k] = (2 Re A_k, −2 Im A_k): the pole parts 2 Re[P A] (P = z^m/(ω − z) and its mirrors) are then one real
    # product P.view(float) @ A2 of the interleaved (Re P, Im P) columns, and so are their exact integrals
    top_w = float(np.max(omega0)) if len(omega0) else 1.0
    A2 = np.zeros((K, 2, C))
    chunk = max(1, int(BLOCK_BYTES // (16 * C * (CIRCLE + 3))))
    for k0 in range(0, K, chunk):
        k1 = min(K, k0 + chunk)
        s = lam[sel[k0:k1]]
        rho = -1j * outputs(s, h[k0:k1])  # residues in ω (those in s times −i)
        zk = z[k0:k1]
        # close to a very light pole the solve at z̄ is dominated by the pole, and the pole's position is
        # known only to about ε (ω_max/ω)² ω: there G(z̄) = ρ/(z̄ − z) + the mean of G − ρ/(ω − z) over a
        # circle about z̄ (the regular part, insensitive to where exactly the pole is)
        zeta_k = zk.imag / np.abs(zk)
        doubtful = np.finfo(float).eps * (top_w / zk.real) ** 2 / (2.0 * zeta_k) > 1e-12
        use = np.flatnonzero(circle[k0:k1] & doubtful)
        pts = (np.conj(zk[use])[:, None] + radius[k0:k1][use, None] * theta[None, :]).ravel()
        # G at z̄ (s = i z̄ = −λ̄) and on the circles: one call (one batch of point solves)
        both = transfer(np.concatenate([-np.conj(s), 1j * pts]))
        Gbar = both[:k1 - k0]
        if use.size:
            Gc = both[k1 - k0:].reshape(use.size, CIRCLE, C)
            reg = Gc - rho[use, None, :] / (pts.reshape(use.size, CIRCLE) - zk[use, None])[:, :, None]
            Gbar[use] = rho[use] / (np.conj(zk[use]) - zk[use])[:, None] + reg.mean(axis=1)
            evaluations += pts.size
        evaluations += k1 - k0
        A = rho * np.conj(Gbar) * sz[k0:k1, None]
        A2[k0:k1, 0], A2[k0:k1, 1] = 2.0 * A.real, -2.0 * A.imag

    def residues2(k0, k1):
        """``A2`` of the modes ``k0 … k1 − 1`` as rows of (2 Re A, −2 Im A), shape (2 (k1 − k0), C)."""
        return A2[k0:k1].reshape(2 * (k1 - k0), C)

    powers = np.stack([z ** m for m in range(3)]) if K else np.zeros((3, 0), dtype=complex)
    mirror_powers = np.stack([(-z) ** m for m in range(3)]) if K else np.zeros((3, 0), dtype=complex)

    def fn_real(w, raw=None, subtract=True):
        G = transfer(1j * w)
        g2 = (G.real ** 2 + G.imag ** 2) * spectrum(w)[:, None]
        if raw is not None:
            raw.append(g2[:, keep_drift].copy())
        out = np.concatenate([g2, w[:, None] * g2, (w * w)[:, None] * g2], axis=1)
        if not K or not subtract:
            return out
        win = np.searchsorted(window_edges, w, side="right") - 1
        order = np.argsort(win, kind="stable")
        present, starts = np.unique(win[order], return_index=True)
        stops = np.append(starts[1:], len(w))
        by_moment = out.reshape(len(w), 3, C)
        for j, lo, hi in zip(present, starts, stops):
            if j < 0 or j >= nw:
                continue
            k0, k1 = int(first[j]), int(last[j])
            if k1 <= k0:
                continue
            rows = order[lo:hi]
            if rows[-1] - rows[0] == hi - lo - 1:  # contiguous (a first pass): a view
                rows = slice(int(rows[0]), int(rows[-1]) + 1)
            wr = w[rows, None]
            R = 1.0 / (wr - z[None, k0:k1])
            P = R[None] * powers[:, None, k0:k1]  # (3, rows, modes)
            if mirror[j]:  # f is even: poles at −z (residue −A) and −z̄ too
                P += (-1.0 / (wr + z[None, k0:k1]))[None] * mirror_powers[:, None, k0:k1]
            r = P.shape[1]
            parts = P.reshape(3 * r, k1 - k0).view(float) @ residues2(k0, k1)
            by_moment[rows] -= parts.reshape(3, r, C).transpose(1, 0, 2)
        return out

    # the exact integrals of the subtracted pole parts over their windows
    exact = np.zeros((3, C))
    for j in range(nw):
        k0, k1 = int(first[j]), int(last[j])
        if k1 <= k0:
            continue
        a, b = window_edges[j], window_edges[j + 1]
        zk = z[k0:k1]
        L = np.log(b - zk) - np.log(a - zk)
        Lbar = -(np.log(b + zk) - np.log(a + zk))
        weights = np.empty((3, k1 - k0), dtype=complex)
        for m in range(3):
            weights[m] = L * zk ** m + (Lbar * (-zk) ** m if mirror[j] else 0.0)
        exact += weights.view(float) @ residues2(k0, k1)  # 2 Re[weights @ A]
    # the first pass: K15 and |K15 − G7| of every interval (evaluated in blocks of BLOCK_BYTES), the drifts'
    # PSDs at (a thinned set of) its nodes
    raw = []
    budget = max(1, 2_000_000 // max(1, sizes[1]))
    stride = max(1, int(math.ceil(15 * (len(edges) - 1) / budget)))

    def first_pass(w):
        got = []
        out = fn_real(w, got)
        raw.append(got[0][::stride].copy())  # the thinned rows only (a view keeps the block's)
        return out

    Ks, Es, X, _ = _rules(first_pass, edges[:-1], edges[1:], slice(0, 0), BLOCK_BYTES, 3 * C)
    evaluations += X.size
    nodes = X.ravel()
    groups = np.concatenate([np.full(m, i) for i, m in enumerate(sizes)])
    groups = np.concatenate([groups + k * len(sizes) for k in range(3)])
    total = Ks.sum(axis=0) + exact.ravel()
    scale = np.abs(total)
    topg = np.zeros(int(groups.max()) + 1)
    np.maximum.at(topg, groups, scale)
    tol = np.maximum(rtol * np.maximum(scale, 1e-8 * topg[groups]), np.finfo(float).tiny)
    # a moment whose tail diverges (λ2 of an absolute acceleration behind inerters) needs no accuracy here
    seen: dict = {}  # the plain integrand at the tail points of Ω: extend_to_tail asks for them again

    def plain(w):
        key = w.tobytes()
        if key not in seen:
            seen.clear()
            seen[key] = fn_real(w, subtract=False)
        return seen[key]

    # the tail points of Ω and the inverse tail's first rule in one call
    tail_points = np.array([top / 4.0, top / 2.0, top])
    both = fn_real(np.concatenate([tail_points, inverse_tail_points(top)]), subtract=False)
    seen[tail_points.tobytes()] = both[:3]
    _, diverging, _ = tail_integrals(plain, top, C, total.reshape(3, C), rtol)
    evaluations += len(both)
    tol = np.where(diverging.ravel(), np.inf, tol)
    reached = None
    if np.any(Es.sum(axis=0) > tol):  # refine the intervals that need it (adaptive bisection)
        try:
            quad = integrate(fn_real, edges, atol=tol, start=(Ks, Es, X), max_points=X.size * (1 + REFINEMENT),
                             greedy=True, block_bytes=BLOCK_BYTES, width=3 * C)
            Ks = quad.value[None, :]
            evaluations += quad.evaluations - X.size
        except ConvergenceError as exc:  # rounding noise in the integrand: accept a looser accuracy, said so
            value, err = exc.last
            # relative to the moment, or to ACCEPTED_FLOOR of the largest of its kind (a moment of 1e-8 of its
            # kind's largest carries the rounding of the large ones)
            looser = np.maximum(scale, ACCEPTED_FLOOR * topg[groups])
            relative = np.where(np.isfinite(tol), err / np.maximum(looser, np.finfo(float).tiny), 0.0)
            worst = float(np.max(relative))
            if not worst <= ACCEPTED_RTOL:
                raise ConvergenceError(f"{exc} (relative error {worst:.2g}, requested {rtol:g}; at most "
                                       f"{ACCEPTED_RTOL:g} is accepted)", last=exc.last) from None
            reached = max(worst, rtol)
            Ks = value[None, :]
            evaluations += X.size * REFINEMENT
    total = (Ks.sum(axis=0) + exact.ravel()).reshape(3, C)
    tail = None
    if not diverging.any():  # every moment finite: the whole tail at once, in t = Ω/ω
        try:
            tail, more = inverse_tail(lambda w: fn_real(w, subtract=False), top, C, 0.5 * tol, first=both[3:])
            diverge = np.zeros((3, C), dtype=bool)
            evaluations += more - len(both) + 3
        except ConvergenceError:  # a tail too slow for it: decade by decade
            tail = None
    if tail is None:
        # beyond Ω no window subtracts a pole: fn_real is the plain integrand there
        total, tail, diverge, top, more = extend_to_tail(fn_real, plain, top, C, total, rtol, max_growth,
                                                         plain_beyond=True)
        evaluations += more
    moments = 2.0 * (total + tail)
    omega = nodes[::stride] if len(raw) == 1 else np.concatenate(
        [part[::stride] for part in np.split(nodes, np.cumsum([len(r) * stride for r in raw])[:-1])])
    psd = np.concatenate(raw) if raw else np.zeros((0, sizes[1]))
    order = np.argsort(omega, kind="stable")
    return moments, diverge, omega[order], psd[order], evaluations, top, reached
