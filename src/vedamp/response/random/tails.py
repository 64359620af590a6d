"""The spectral moments' tails beyond the last frequency integrated: their estimate from the local decay, and
the integration pushed out a decade at a time until every tail is settled (both moment methods use them); or,
when no moment diverges, the whole tail integrated at once in the inverse frequency (:func:`inverse_tail`)."""

from __future__ import annotations

import numpy as np

from .quadrature import GAUSS, KRONROD, NODES, integrate

#: Nodes of the inverse tail's first rule: Gauss–Kronrod (15 points) on ``t ∈ [0, 1]``, ``ω = Ω/t``.
TAIL_NODES = 0.5 + 0.5 * NODES
#: Most points the inverse tail evaluates before the decade-by-decade integration takes over.
TAIL_POINTS = 1_500


def inverse_tail_points(top):
    """The frequencies of :func:`inverse_tail`'s first rule, rad/s (descending), shape (15,)."""
    return top / TAIL_NODES


def inverse_tail(fn, top, C, atol, first=None):
    """``∫_Ω^∞ ω^k f dω`` of every moment at once, as ``∫_0^1 f(Ω/t) Ω/t² dt``, by adaptive Gauss–Kronrod.

    Beyond the highest key frequency the integrand is a smooth function of ``t = Ω/ω`` on ``[0, 1]``: a power
    ``ω^(−p)`` with ``p ≥ k + 2`` (every moment finite) becomes ``t^(p − k − 2)``, the corrections of a rational
    ``f`` powers of ``t²`` (of a fractional one powers of ``t^α``, which the bisection near ``t = 0`` resolves), and
    every singularity of ``f`` below Ω lies beyond ``t = 1``.  One rule of 15 points usually settles the whole
    tail, where the decades of :func:`extend_to_tail` take 63 each.

    Parameters
    ----------
    fn : callable
        The plain integrand beyond Ω, ``ω -> (len(ω), 3C)`` (``[f, ω f, ω² f]``).
    top : float
        Ω, rad/s.
    C : int
    atol : ndarray, shape (3C,)
        Absolute tolerance of each moment's tail.
    first : ndarray, shape (15, 3C), optional
        ``fn`` at :func:`inverse_tail_points` (evaluated by the caller with other points).

    Returns
    -------
    (ndarray, int)
        The tails (shape (3, C)) and the points evaluated.

    Raises
    ------
    ConvergenceError
        Not within ``atol`` in :data:`TAIL_POINTS` points (a moment whose tail diverges or decays too slowly).
    """
    def g(t):
        return fn(top / t) * (top / (t * t))[:, None]

    start = None
    if first is not None:
        values = np.asarray(first, dtype=float) * (top / TAIL_NODES ** 2)[:, None]
        K = 0.5 * (KRONROD @ values)
        E = np.abs(K - 0.5 * (GAUSS @ values))
        start = (K[None, :], E[None, :], TAIL_NODES[None, :])
    quad = integrate(g, [0.0, 1.0], atol=atol, start=start, max_points=TAIL_POINTS, width=3 * C)
    return quad.value.reshape(3, C), quad.evaluations


def tail_integrals(fn, top, C, total, rtol):
    """The tails ``∫_Ω^∞ ω^k f`` at ``Ω = top`` (shape (3, C)), which diverge, and whether all are settled.

    With ``p1 = log2(f(Ω/4)/f(Ω/2))`` and ``p2 = log2(f(Ω/2)/f(Ω))`` (the local decay
    exponent twice) and ``q = p2 − k − 1``, the tail is ``Ω^(k+1) f(Ω)/q``.  It is
    settled when its uncertainty — the difference to the tail with the smaller
    exponent ``min(p1, p2)``, plus ``tail·|p2 − p1|/q`` — is below a
    tenth of the tolerance ``rtol·|total|``; a moment diverges when ``q ≤ 0.05`` and
    the exponent is steady (``|p2 − p1| < 0.02``).  Far out, a drift's ``H_j − H_i``
    cancels to rounding noise ``eps·|H|`` whose local exponents mean nothing; such a
    tail is settled when its local mass ``ω^(k+1) f(ω)`` at ``Ω/4, Ω/2, Ω`` is below
    ``1e-3·rtol·|total|`` (a divergent moment's local mass is never that small: it
    grows like, or is a fraction of, the integral up to ``Ω``).
    """
    f = fn(np.array([top / 4.0, top / 2.0, top]))[:, :C]
    with np.errstate(divide="ignore", invalid="ignore"):
        p1 = np.log2(f[0] / f[1])
        p2 = np.log2(f[1] / f[2])
    dp = np.where(np.isfinite(p1) & np.isfinite(p2), np.abs(p2 - p1), np.inf)
    zero = f[2] == 0
    tail = np.zeros((3, C))
    diverge = np.zeros((3, C), dtype=bool)
    done = np.ones((3, C), dtype=bool)
    for k in range(3):
        q = p2 - k - 1.0
        q_lo = np.minimum(p1, p2) - k - 1.0
        ok = ~zero & (q > 0.05)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            scale = top ** (k + 1) * f[2]
            tail[k] = np.where(ok, scale / np.where(ok, q, 1.0), 0.0)
            bound = np.where(q_lo > 0.05, scale / np.where(q_lo > 0.05, q_lo, 1.0), np.inf)
            unsure = np.abs(bound - tail[k]) + tail[k] * dp / np.where(ok, q, 1.0)
            mass = np.max(f * (top / np.array([4.0, 2.0, 1.0]))[:, None] ** (k + 1), axis=0)
        negligible = ~zero & (mass <= 1e-3 * rtol * np.abs(total[k]))
        tail[k] = np.where(negligible, np.minimum(tail[k], scale), tail[k])
        diverge[k] = ~zero & ~ok & ~negligible
        done[k] = (zero | negligible | (ok & (unsure <= 0.1 * rtol * np.abs(total[k])))
                   | (diverge[k] & (dp < 0.02)))
    return tail, diverge, bool(np.all(done))


def extend_to_tail(fn, tail_fn, top, C, total, rtol, max_growth, plain_beyond: bool = False):
    """Integrate ``fn`` on from ``top`` a decade at a time until :func:`tail_integrals` of ``tail_fn`` settles.

    Parameters
    ----------
    fn : callable
        The integrand of the quadrature (``ω -> (len(ω), 3C)``).
    tail_fn : callable
        The integrand whose local decay estimates the tails (``fn`` itself, or its plain form).
    top : float
        ``Ω`` so far, rad/s.
    C : int
        Outputs.
    total : ndarray, shape (3, C)
        The moments' integrals up to ``top`` (updated in place).
    rtol : float
    max_growth : float
        The largest factor ``Ω`` may grow by.
    plain_beyond : bool
        ``fn`` and ``tail_fn`` agree beyond ``top`` (also when ``tail_fn is fn``): the next decade's tail points
        are then evaluated in the integration's first call of ``fn`` (one call, one batch of point solves,
        fewer per decade).

    Returns
    -------
    (ndarray, ndarray, ndarray, float, int)
        ``total`` up to the final ``Ω``, the tails beyond it, which diverge, that ``Ω`` and the evaluations.
    """
    grown, evaluations = 1.0, 0
    fused = plain_beyond or tail_fn is fn
    ahead: dict = {}  # the tail points of the next decade, evaluated ahead: their values

    def tail_at(w):
        got = ahead.pop("values", None)
        return got if got is not None and np.array_equal(ahead.pop("points"), w) else tail_fn(w)

    def integrand(w):
        if "points" in ahead or not fused:
            return fn(w)
        nxt = 10.0 * top
        ahead["points"] = np.array([nxt / 4.0, nxt / 2.0, nxt])  # as tail_integrals forms them
        out = fn(np.concatenate([w, ahead["points"]]))
        ahead["values"] = out[len(w):]
        return out[:len(w)]

    while True:
        tail, diverge, settled = tail_integrals(tail_at, top, C, total, rtol)
        evaluations += 3
        if settled or grown >= max_growth:
            return total, tail, diverge, top, evaluations
        ahead.clear()
        more = integrate(integrand, np.geomspace(top, 10.0 * top, 5),
                         atol=np.maximum(0.5 * rtol * np.abs(total).ravel(), np.finfo(float).tiny), width=3 * C)
        total += more.value.reshape(3, C)
        evaluations += more.evaluations
        top *= 10.0
        grown *= 10.0
