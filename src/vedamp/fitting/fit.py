"""Least-squares identification of a model family and a shift law from test data.

The unknowns are found in two stages:

1. **global**: a Latin hypercube of starting points over a box of plausible
   values (moduli spanning the data's, relaxation times beyond its frequency
   range, α in (0.1, 1], WLF constants of common polymers) is evaluated, and
2. **local**: ``scipy.optimize.least_squares`` (trust-region reflective, with
   bounds) runs from the best few of them; the best end point wins.

The residuals are ``log10(model/data)`` of the storage and of the loss
modulus at every point, weighted alike, so a fit is judged in decades.  With
``shift="free"`` the global stage fits a WLF law, whose shifts then start the
local fit of one free ``log10 a_T`` per temperature set.

Uncertainties: the covariance of the transformed unknowns is
``s² (JᵀJ)⁻¹`` with ``s² = RSS/(N − k)`` and ``J`` the Jacobian of the residuals
at the optimum (analytic, or central differences for networks), unknowns that ended on a bound
held fixed there (their uncertainty is NaN, ``null`` in JSON); it is mapped to the physical
parameters by the derivative of the transform (the delta method).  Pairs of
parameters whose correlation exceeds :data:`CORRELATION_FLAG` in magnitude are
flagged (C1 and C2 of a WLF law usually are).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ConvergenceError, InputError
from .models import Branches, NetworkFamily, family as make_family
from .shift import fit_wlf, shift_law

__all__ = ["fit", "CORRELATION_FLAG", "latin_hypercube"]

#: Correlations above this (in magnitude) are flagged.
CORRELATION_FLAG = 0.95
#: Residual given to a point where the model's storage or loss is not positive (decades).
_FLOOR = 1e-300
_LN10 = math.log(10.0)


def latin_hypercube(n: int, lo, hi, rng) -> np.ndarray:
    """``n`` points of a Latin hypercube in the box ``[lo, hi]`` (one point per stratum of each axis)."""
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    d = len(lo)
    u = (np.argsort(rng.random((d, n)), axis=1).T + rng.random((n, d))) / n
    return lo + u * (hi - lo)


class _Problem:
    """Residuals of one family and shift law on one data set."""

    def __init__(self, data, fam, law):
        self.data, self.fam, self.law = data, fam, law
        self.nm = fam.size
        self.log_storage = np.log10(data.storage)
        self.log_loss = np.log10(data.loss)
        lo_m, hi_m = fam.bounds(data)
        lo_s, hi_s = law.bounds()
        self.lo, self.hi = np.concatenate([lo_m, lo_s]), np.concatenate([hi_m, hi_s])

    @property
    def size(self):
        return self.nm + self.law.size

    def model(self, theta):
        la = self.law.log10_shift(theta[self.nm:])
        return self.fam.modulus(theta[:self.nm], self.data.omega, la)

    def residuals(self, theta):
        with np.errstate(all="ignore"):
            z = self.model(theta)
            rs = np.log10(np.maximum(z.real, _FLOOR)) - self.log_storage
            rl = np.log10(np.maximum(z.imag, _FLOOR)) - self.log_loss
        r = np.concatenate([rs, rl])
        return np.where(np.isfinite(r), r, 300.0)

    def jac(self, theta):
        """Analytic Jacobian of :meth:`residuals` (families with :attr:`~Family.analytic`)."""
        th_m, th_s = theta[:self.nm], theta[self.nm:]
        la = self.law.log10_shift(th_s)
        with np.errstate(all="ignore"):
            z, dz, dzl = self.fam.gradient(th_m, self.data.omega, la)
            full = np.concatenate([dz, dzl[:, None] * self.law.shift_gradient(th_s)], axis=1)
            re_ok, im_ok = z.real > _FLOOR, z.imag > _FLOOR
            js = np.where(re_ok[:, None], full.real / (z.real[:, None] * _LN10), 0.0)
            jl = np.where(im_ok[:, None], full.imag / (z.imag[:, None] * _LN10), 0.0)
        J = np.concatenate([js, jl])
        return np.where(np.isfinite(J), J, 0.0)

    def cost(self, theta):
        r = self.residuals(theta)
        return float(r @ r)

    def start_box(self):
        lo_m, hi_m = self.fam.start_box(self.data)
        lo_s, hi_s = self.law.start_box()
        lo, hi = np.concatenate([lo_m, lo_s]), np.concatenate([hi_m, hi_s])
        return np.maximum(lo, self.lo), np.minimum(hi, self.hi)

    def local(self, x0, max_nfev=None, tol=1e-10):
        from scipy.optimize import least_squares

        x0 = np.clip(x0, self.lo, self.hi)
        jac = self.jac if self.fam.analytic else "2-point"
        return least_squares(self.residuals, x0, jac=jac, bounds=(self.lo, self.hi), method="trf", x_scale="jac",
                             xtol=tol, ftol=tol, gtol=tol, max_nfev=max_nfev or 100 * (self.size + 1))

    def jacobian(self, theta):
        """Jacobian of the residuals: analytic, or by central differences (steps kept inside the bounds)."""
        if self.fam.analytic:
            return self.jac(theta)
        J = np.empty((2 * len(self.data), len(theta)))
        for j in range(len(theta)):
            h = 1e-6 * max(1.0, abs(theta[j]))
            up, dn = theta.copy(), theta.copy()
            up[j] = min(theta[j] + h, self.hi[j])
            dn[j] = max(theta[j] - h, self.lo[j])
            J[:, j] = (self.residuals(up) - self.residuals(dn)) / (up[j] - dn[j])
        return J

    def physical(self, theta):
        return np.concatenate([self.fam.physical(theta[:self.nm]), self.law.physical(theta[self.nm:])])


def _global(problem, rng, samples, starts, extra=()):
    """The best ``starts`` points of a Latin hypercube (and the ``extra`` points) by cost."""
    lo, hi = problem.start_box()
    pts = latin_hypercube(samples, lo, hi, rng)
    if len(extra):
        pts = np.vstack([np.clip(np.atleast_2d(extra), problem.lo, problem.hi), pts])
    costs = np.array([problem.cost(p) for p in pts])
    return pts[np.argsort(costs)[:starts]]


def _best_local(problem, points, polish=1):
    """Short local fits from every point, then the best ``polish`` of them run to convergence."""
    scouts = [problem.local(p, max_nfev=10 * (problem.size + 1), tol=1e-6) for p in points]
    scouts.sort(key=lambda r: r.cost)
    best = None
    for s in scouts[:polish]:
        r = problem.local(s.x, max_nfev=50 * (problem.size + 1), tol=1e-9)
        if best is None or r.cost < best.cost:
            best = r
    return best


def fit(data, *, model=None, branches=None, network=None, shift="wlf", reference_temperature=None, seed=0,
        samples=None, starts=6):
    """Fit a model family and a shift law to test data.

    Parameters
    ----------
    data : ModulusData
        From :func:`vedamp.fitting.read_data` (SI units).
    model : {"V", "K", "FZ"}, optional
        A named model ...
    branches : int, optional
        ... or a generalized fractional Maxwell series of that many branches ...
    network : str, optional
        ... or a network text whose element parameters are all fitted (its
        numbers are the first guess).  Exactly one of the three.
    shift : {"wlf", "free", "arrhenius", "none"}
        Shift law fitted jointly with the model (``none``: no shift, for data at one temperature).
    reference_temperature : float, optional
        ``T0``, °C; the set temperature nearest the median by default (with
        ``free`` the set nearest ``T0`` is the reference).
    seed : int
        Seed of the global stage's random numbers (results are reproducible).
    samples : int, optional
        Points of the Latin hypercube (default ``max(300, 60 k)`` for k unknowns).
    starts : int
        Local fits run from the best points.

    Returns
    -------
    FitResult

    Raises
    ------
    InputError
        A bad option, or fewer data than unknowns.
    ConvergenceError
        No local fit reached a finite cost.
    """
    from .result import FitResult

    fam = make_family(model, branches, network)
    law = shift_law(shift, data, reference_temperature)
    if isinstance(starts, bool) or not isinstance(starts, int) or starts < 1:
        raise InputError("starts", f"must be a positive whole number, got {starts!r}")
    n_res = 2 * len(data)
    k = fam.size + law.size
    if n_res <= k:
        raise InputError(data.source, f"{len(data)} points give {n_res} residuals, not more than the {k} unknowns "
                                      f"of {fam.name} with a {law.name} shift: give more data or a smaller model")
    rng = np.random.default_rng(seed)
    glaw = law if law.name != "free" else shift_law("wlf", data, law.reference_temperature)
    gprob = _Problem(data, fam, glaw)
    extra = []
    if isinstance(fam, NetworkFamily):
        lo_s, hi_s = glaw.start_box()
        extra = [np.concatenate([fam.start, 0.5 * (lo_s + hi_s)])]
    n_samples = samples if samples is not None else max(300, 60 * gprob.size)
    points = _global(gprob, rng, n_samples, starts, extra)
    best = _best_local(gprob, points)
    problem = gprob
    if law.name == "free":
        problem = _Problem(data, fam, law)
        shifts = glaw.set_shifts(best.x[fam.size:])
        x0 = np.concatenate([best.x[:fam.size], shifts[law.free_sets]])
        best = problem.local(x0)
    if not np.isfinite(best.cost):  # pragma: no cover - residuals are kept finite
        raise ConvergenceError(f"the fit of {fam.name} found no finite cost")
    theta = best.x.copy()
    if isinstance(fam, Branches):
        theta[:fam.size] = fam.order(theta[:fam.size])
    return _result(problem, theta, best.active_mask, FitResult)


def _result(problem, theta, active, FitResult):
    data, fam, law = problem.data, problem.fam, problem.law
    r = problem.residuals(theta)
    n_res, k = len(r), len(theta)
    rss = float(r @ r)
    J = problem.jacobian(theta)
    s2 = rss / (n_res - k)
    # unknowns that ended on a bound are held there: the covariance is that of the others
    bound = np.zeros(k, dtype=bool) if active is None else np.asarray(active) != 0
    # an unknown the data do not feel (its Jacobian column ~0: e.g. a k0 that ran towards its floor of
    # 1e-140 because the springpot alone fits) is held too, and reported at its bound with no uncertainty
    column = np.linalg.norm(J, axis=0)
    bound |= column <= 1e-10 * max(float(np.max(column)), 1e-300)
    free = ~bound
    cov_t = np.zeros((k, k))
    cov_t[np.ix_(free, free)] = s2 * np.linalg.pinv(J[:, free].T @ J[:, free], rcond=1e-13)
    # delta method: derivative of the physical parameters with respect to the unknowns
    p = problem.physical(theta)
    G = np.empty((len(p), k))
    for j in range(k):
        h = 1e-6 * max(1.0, abs(theta[j]))
        up, dn = theta.copy(), theta.copy()
        up[j] += h
        dn[j] -= h
        G[:, j] = (problem.physical(up) - problem.physical(dn)) / (2 * h)
    cov = G @ cov_t @ G.T
    sigma = np.sqrt(np.maximum(np.diag(cov), 0.0))
    if bound.any():
        # a physical parameter made only of bound unknowns has no uncertainty (NaN: null in JSON)
        sigma[np.all(G[:, free] == 0.0, axis=1) & np.any(G[:, bound] != 0.0, axis=1)] = np.nan
    names = list(fam.names) + list(law.names)
    with np.errstate(all="ignore"):
        corr = cov / np.outer(sigma, sigma)
    flagged = []
    for i in range(len(p)):
        for j in range(i + 1, len(p)):
            if np.isfinite(corr[i, j]) and abs(corr[i, j]) > CORRELATION_FLAG:
                flagged.append((names[i], names[j], float(corr[i, j])))
    at_bounds = [names[i] for i in np.flatnonzero(bound)]
    n = len(data)
    rms = {"storage": math.sqrt(float(r[:n] @ r[:n]) / n), "loss": math.sqrt(float(r[n:] @ r[n:]) / n),
           "total": math.sqrt(rss / n_res)}
    set_shifts = law.set_shifts(theta[fam.size:])
    t0 = law.reference_temperature
    if law.name == "wlf":
        wlf = {"C1": float(p[fam.size]), "C2": float(p[fam.size + 1]), "reference_temperature": t0,
               "source": "fitted jointly with the model"}
        wlf_sigma = {"C1": float(sigma[fam.size]), "C2": float(sigma[fam.size + 1])}
    elif law.name == "none":
        wlf, wlf_sigma = None, {}
    else:
        c1, c2, wcov, wrms = fit_wlf(data.set_temperature, set_shifts, t0)
        wlf = {"C1": c1, "C2": c2, "reference_temperature": t0,
               "source": f"fitted to the {law.name} shift factors of the sets", "rms_log10_aT": wrms}
        wlf_sigma = {"C1": float(math.sqrt(max(wcov[0, 0], 0.0))), "C2": float(math.sqrt(max(wcov[1, 1], 0.0)))}
    bic = n_res * math.log(max(rss, 1e-300) / n_res) + k * math.log(n_res)
    return FitResult(data=data, family=fam, law=law, theta=theta, names=names, values=p, sigma=sigma,
                     covariance=cov, correlations=flagged, at_bounds=at_bounds, rms=rms, residuals=r, rss=rss,
                     bic=bic, wlf=wlf, wlf_sigma=wlf_sigma, set_shifts=set_shifts)
