"""Homotopy continuation for nonlinear eigenproblems in split form.

Each branch starts from an eigenpair of ``T(s, 0)`` (for a structure: an
undamped mode ``s = iω_j``) and follows it as the homotopy parameter ``t``
rises from 0 to 1, switching on every damping term of the
:class:`~vedamp.nep.split.SplitOperator`.  A step is an Euler predictor along
the tangent followed by Newton's method on the bordered system::

    [ T(s,t)   T_s(s,t) q ] [Δq]     [ T(s,t) q  ]
    [ c^H      0          ] [Δs] = - [ c^H q - 1 ]

with the normalisation vector ``c`` taken from the last accepted point.  The
step length adapts to the number of Newton iterations; a step is rejected when
Newton fails, when the corrected point is far from the prediction, or when its
eigenvector is unlike the previous one (a jump to another branch).

All branches of a batch advance together in vectorised numpy arithmetic, each
with its own ``t`` and step.

When a branch of a *real* problem (integer powers of ``s`` only) reaches the
real axis, its conjugate pair has met there and split into two real roots; the
branch is then continued along the real axis, parametrised by ``s``, with
``t(s)`` from Newton's method on ``(q, t)``, until ``t = 1`` on each side of
the meeting point.  For fractional powers the negative real axis is the
branch cut of ``s^α``; a branch that runs into it is reported as such.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .split import SplitOperator

__all__ = ["ContinuationOptions", "Branch", "continuation"]

CONVERGED = "converged"
OVERDAMPED = "overdamped"
BRANCH_CUT = "branch_cut"
FAILED = "failed"


@dataclass(frozen=True)
class ContinuationOptions:
    """Settings of :func:`continuation`.

    Parameters
    ----------
    initial_step, max_step, min_step : float
        Steps in the homotopy parameter ``t`` (dimensionless).
    path_tol : float
        Relative Newton tolerance on ``s`` along the path.
    final_tol : float
        Relative Newton tolerance on ``s`` at ``t = 1``.
    max_newton : int
        Newton iterations allowed per corrector.
    max_steps : int
        Predictor–corrector steps allowed per branch.
    axis_ratio : float
        A branch whose step has collapsed while ``|Im s| / |s|`` is below
        this has reached the real axis.
    """

    initial_step: float = 0.1
    max_step: float = 0.35
    min_step: float = 1e-7
    path_tol: float = 1e-9
    final_tol: float = 1e-14
    max_newton: int = 7
    max_steps: int = 4000
    axis_ratio: float = 0.05


@dataclass
class Branch:
    """The end of one continuation branch.

    Attributes
    ----------
    status : str
        ``"converged"`` (complex eigenvalue at ``t = 1``), ``"overdamped"``
        (the pair met on the real axis: see ``real_roots``), ``"branch_cut"``
        (the pair ran into the branch cut of ``s^α``) or ``"failed"``.
    eigenvalue : complex
        Eigenvalue at ``t = 1``; for an overdamped branch the real root of
        smaller magnitude; for a branch that stopped, the last point reached.
    vector : ndarray, shape (N,)
        Eigenvector belonging to ``eigenvalue``.
    t : float
        Homotopy parameter reached (1 unless the branch stopped).
    steps : int
        Accepted predictor–corrector steps.
    real_roots : tuple of float
        For an overdamped branch, both real roots (smaller magnitude first).
    real_vectors : tuple of ndarray
        Their eigenvectors.
    message : str
        Why a branch stopped, empty otherwise.
    """

    status: str
    eigenvalue: complex
    vector: np.ndarray
    t: float
    steps: int = 0
    real_roots: tuple = ()
    real_vectors: tuple = ()
    message: str = ""
    history: list = field(default_factory=list, repr=False)


def _solve(J, rhs):
    """Batched solve with per-item failure flags instead of an exception."""
    ok = np.ones(len(J), dtype=bool)
    try:
        x = np.linalg.solve(J, rhs[..., None])[..., 0]
    except np.linalg.LinAlgError:
        x = np.zeros_like(rhs)
        for i in range(len(J)):
            try:
                x[i] = np.linalg.solve(J[i], rhs[i])
            except np.linalg.LinAlgError:
                ok[i] = False
    ok &= np.all(np.isfinite(x), axis=1)
    return x, ok


def _bordered(T, col, c):
    B, n, _ = T.shape
    J = np.empty((B, n + 1, n + 1), dtype=complex)
    J[:, :n, :n] = T
    J[:, :n, n] = col
    J[:, n, :n] = np.conj(c)
    J[:, n, n] = 0.0
    return J


def _newton(op, s, q, t, p, c, tol, max_iter):
    """Newton on ``T(s,t) q = 0, c^H q = 1`` for a batch; ``t`` fixed.

    Returns the updated ``s, q``, a convergence mask and the iteration counts.
    """
    s = s.copy()
    q = q.copy()
    B = len(s)
    done = np.zeros(B, dtype=bool)
    bad = np.zeros(B, dtype=bool)
    iters = np.zeros(B, dtype=int)
    for _ in range(max_iter):
        live = ~(done | bad)
        if not live.any():
            break
        idx = np.nonzero(live)[0]
        T, dT, _ = op.matrices(s[idx], t[idx], p[idx])
        qi = q[idx]
        r = np.einsum("bij,bj->bi", T, qi)
        g = np.einsum("bi,bi->b", np.conj(c[idx]), qi) - 1.0
        J = _bordered(T, np.einsum("bij,bj->bi", dT, qi), c[idx])
        x, ok = _solve(J, -np.concatenate([r, g[:, None]], axis=1))
        bad[idx[~ok]] = True
        idx, x = idx[ok], x[ok]
        q[idx] += x[:, :-1]
        s[idx] += x[:, -1]
        iters[idx] += 1
        step_s = np.abs(x[:, -1])
        step_q = np.linalg.norm(x[:, :-1], axis=1) / np.maximum(np.linalg.norm(q[idx], axis=1), 1e-300)
        conv = (step_s <= tol * np.maximum(np.abs(s[idx]), 1e-300)) & (step_q <= max(np.sqrt(tol), 1e3 * tol))
        done[idx[conv]] = True
        blown = ~np.isfinite(s[idx]) | (np.abs(s[idx]) > 1e150)
        bad[idx[blown]] = True
    return s, q, done & ~bad, iters


def _mac(a, b):
    """Modal assurance criterion of row vectors (batched), in [0, 1]."""
    num = np.abs(np.einsum("bi,bi->b", np.conj(a), b)) ** 2
    den = np.einsum("bi,bi->b", np.conj(a), a).real * np.einsum("bi,bi->b", np.conj(b), b).real
    return num / np.maximum(den, 1e-300)


def continuation(op: SplitOperator, s0, q0, p=None, options: ContinuationOptions | None = None):
    """Continue eigenpairs of ``T(s, 0)`` to eigenpairs of ``T(s, 1)``.

    Parameters
    ----------
    op : SplitOperator
        The problem, with its damping terms marked.
    s0 : array_like of complex, shape (B,)
        Eigenvalues of ``T(s, 0)`` to start from (upper half plane).
    q0 : array_like, shape (B, N)
        Their eigenvectors.
    p : array_like of int, shape (B,), optional
        Problem index of each branch (default 0).
    options : ContinuationOptions, optional

    Returns
    -------
    list of Branch
        One per starting pair, in order.
    """
    opt = options or ContinuationOptions()
    s = np.array(s0, dtype=complex).ravel()
    q = np.array(q0, dtype=complex).reshape(len(s), op.size)
    B = len(s)
    p = np.zeros(B, dtype=int) if p is None else np.asarray(p, dtype=int).ravel()
    c = q / np.einsum("bi,bi->b", np.conj(q), q)[:, None]
    t = np.zeros(B)
    h = np.full(B, opt.initial_step)
    steps = np.zeros(B, dtype=int)
    status = np.array([""] * B, dtype=object)
    messages = [""] * B
    active = np.ones(B, dtype=bool)

    for _ in range(opt.max_steps):
        if not active.any():
            break
        a = np.nonzero(active)[0]
        hh = np.minimum(h[a], 1.0 - t[a])
        T, dT, Tt = op.matrices(s[a], t[a], p[a])
        qa = q[a]
        J = _bordered(T, np.einsum("bij,bj->bi", dT, qa), c[a])
        rhs = np.concatenate([-np.einsum("bij,bj->bi", Tt, qa), np.zeros((len(a), 1))], axis=1)
        tangent, ok_t = _solve(J, rhs)
        s_pred = s[a] + hh * tangent[:, -1]
        q_pred = qa + hh[:, None] * tangent[:, :-1]
        t_new = t[a] + hh
        s_c, q_c, conv, iters = _newton(op, s_pred, q_pred, t_new, p[a], c[a], opt.path_tol, opt.max_newton)
        scale = np.abs(s[a])
        ok = conv & ok_t
        ok &= np.abs(s_c - s_pred) <= 0.1 * scale + 2.0 * np.abs(s_pred - s[a])
        ok &= _mac(q_c, qa) >= 0.6
        # a corrected point on or below the real axis: the pair has met there
        # (real problems) or crossed the branch cut (fractional ones)
        ok &= s_c.imag > 1e-9 * np.abs(s_c)
        acc = a[ok]
        s[acc], q[acc], t[acc] = s_c[ok], q_c[ok], t_new[ok]
        c[acc] = q[acc] / np.einsum("bi,bi->b", np.conj(q[acc]), q[acc])[:, None]
        steps[acc] += 1
        grow = np.where(iters[ok] <= 2, 2.0, np.where(iters[ok] <= 4, 1.3, 0.8))
        h[acc] = np.minimum(hh[ok] * grow, opt.max_step)
        finished = acc[t[acc] >= 1.0 - 1e-15]
        t[finished] = 1.0
        status[finished] = CONVERGED
        active[finished] = False
        rej = a[~ok]
        h[rej] = 0.4 * hh[~ok]
        for b in rej[h[rej] < opt.min_step]:
            active[b] = False
            near_axis = abs(s[b].imag) < opt.axis_ratio * abs(s[b]) and s[b].real < 0
            if near_axis and op.real:
                status[b] = OVERDAMPED
            elif near_axis:
                status[b] = BRANCH_CUT
                messages[b] = (
                    f"the pair reached the branch cut of s^alpha (negative real axis) at homotopy "
                    f"parameter t = {t[b]:.4g}; no eigenvalue of the principal sheet continues it"
                )
            else:
                status[b] = FAILED
                messages[b] = f"continuation step collapsed at homotopy parameter t = {t[b]:.4g}, s = {s[b]:.6g}"
    for b in np.nonzero(active)[0]:
        status[b] = FAILED
        messages[b] = f"no convergence after {opt.max_steps} continuation steps (t = {t[b]:.4g})"

    branches: list[Branch] = []
    done = np.nonzero(status == CONVERGED)[0]
    if len(done):
        s_f, q_f, conv, _ = _newton(op, s[done], q[done], np.ones(len(done)), p[done], c[done], opt.final_tol, 4)
        use = np.ones(len(done), dtype=bool)
        # keep the polished point unless polishing went astray
        use &= np.abs(s_f - s[done]) <= 1e-6 * np.abs(s[done])
        s[done[use]], q[done[use]] = s_f[use], q_f[use]
    for b in range(B):
        if status[b] == OVERDAMPED:
            branches.append(_real_axis(op, s[b], q[b], t[b], p[b], steps[b], opt))
        else:
            branches.append(Branch(status[b], s[b], q[b], float(t[b]), int(steps[b]), message=messages[b]))
    return branches


# -- the real axis -----------------------------------------------------------------


def _newton_t(op, s, q, t, p, c, tol=1e-12, max_iter=12):
    """Real Newton on ``(q, t)`` at fixed real ``s``: ``T(s,t) q = 0, c·q = 1``."""
    s_arr = np.array([s], dtype=complex)
    p_arr = np.array([p])
    for it in range(max_iter):
        T, _, Tt = op.matrices(s_arr, np.array([t]), p_arr)
        T, Tt = T[0].real, Tt[0].real
        n = len(q)
        J = np.zeros((n + 1, n + 1))
        J[:n, :n] = T
        J[:n, n] = Tt @ q
        J[n, :n] = c
        F = np.concatenate([T @ q, [c @ q - 1.0]])
        try:
            x = np.linalg.solve(J, -F)
        except np.linalg.LinAlgError:
            return q, t, False, it
        if not np.all(np.isfinite(x)):
            return q, t, False, it
        q = q + x[:n]
        t = t + x[n]
        if abs(x[n]) <= tol * max(1.0, abs(t)) and np.linalg.norm(x[:n]) <= 1e-8 * np.linalg.norm(q):
            return q, t, True, it + 1
    return q, t, False, max_iter


def _newton_s(op, s, q, p, c, tol=1e-15, max_iter=20):
    """Real Newton on ``(q, s)`` at ``t = 1``."""
    p_arr = np.array([p])
    n = len(q)
    for it in range(max_iter):
        T, dT, _ = op.matrices(np.array([s], dtype=complex), np.ones(1), p_arr)
        T, dT = T[0].real, dT[0].real
        J = np.zeros((n + 1, n + 1))
        J[:n, :n] = T
        J[:n, n] = dT @ q
        J[n, :n] = c
        F = np.concatenate([T @ q, [c @ q - 1.0]])
        try:
            x = np.linalg.solve(J, -F)
        except np.linalg.LinAlgError:
            return s, q, False
        if not np.all(np.isfinite(x)):
            return s, q, False
        q = q + x[:n]
        s = s + x[n]
        if abs(x[n]) <= tol * max(abs(s), 1e-300) or (it > 3 and abs(x[n]) <= 1e-12 * abs(s)):
            return s, q, True
    return s, q, abs(x[n]) <= 1e-10 * abs(s)


def _real_vector(q):
    k = int(np.argmax(np.abs(q)))
    v = q / q[k]
    return v.real.copy()


def _real_axis(op, s_b, q_b, t_b, p, steps, opt):
    """Follow a pair that met on the real axis: find both real roots at ``t = 1``."""
    q0 = _real_vector(q_b)
    c = q0 / (q0 @ q0)
    s_meet = s_b.real
    width = max(abs(s_b.imag), 1e-6 * abs(s_b))
    # locate the meeting point: the minimum of t(s) on the real branch
    samples = []
    for ds in (-width, 0.0, width):
        qq, tt, ok, _ = _newton_t(op, s_meet + ds, q0, t_b, p, c)
        if not ok:
            return Branch(FAILED, s_b, q_b, float(t_b), steps,
                          message=f"could not follow the pair onto the real axis near s = {s_meet:.6g}")
        samples.append((s_meet + ds, tt, qq))
    (s1, t1, _), (s2, t2, q2), (s3, t3, _) = samples
    curv = t1 - 2 * t2 + t3
    if curv > 0:
        s_fold = s2 - 0.5 * width * (t3 - t1) / curv
        if abs(s_fold - s2) > 3 * width:
            s_fold = s2
    else:
        s_fold = s2
    q_fold, t_fold, ok, _ = _newton_t(op, s_fold, q2, t2, p, c)
    if not ok:
        s_fold, q_fold, t_fold = s2, q2, t2
    if t_fold >= 1.0:
        # the pair is about to meet but is still complex at t = 1
        s_f, q_f, conv, _ = _newton(op, np.array([s_b]), q_b[None, :], np.ones(1), np.array([p]),
                                    (q_b / np.vdot(q_b, q_b))[None, :], 1e-12, 30)
        if conv[0] and s_f[0].imag >= 0:
            return Branch(CONVERGED, s_f[0], q_f[0], 1.0, steps)
        return Branch(FAILED, s_b, q_b, float(t_b), steps,
                      message=f"near-critically damped pair at s = {s_b:.6g} did not converge")
    roots, vectors = [], []
    for direction in (+1.0, -1.0):
        found = _follow_real(op, s_fold, q_fold, t_fold, p, c, direction, width)
        if isinstance(found, str):
            return Branch(FAILED, s_b, q_b, float(t_b), steps, message=found)
        roots.append(found[0])
        vectors.append(found[1])
    order = np.argsort(np.abs(roots))
    roots = tuple(float(roots[i]) for i in order)
    vectors = tuple(vectors[i].astype(complex) for i in order)
    return Branch(OVERDAMPED, complex(roots[0]), vectors[0], 1.0, steps,
                  real_roots=roots, real_vectors=vectors,
                  message=f"the pair met on the real axis at t = {t_fold:.4g}, s = {s_fold:.6g}")


def _follow_real(op, s, q, t, p, c, direction, width, max_steps=2000):
    """Step along the real axis from the meeting point until ``t(s)`` crosses 1."""
    ds = direction * max(width, 1e-6 * abs(s))
    prev = None
    for _ in range(max_steps):
        s_new = s + ds
        if s_new >= 0.0:
            if abs(ds) < 1e-14 * max(abs(s), 1.0):
                return f"no real root between s = {s:.6g} and 0"
            ds *= 0.5
            continue
        if prev is None:
            q_guess, t_guess = q, t
        else:
            w = ds / (s - prev[0])
            q_guess = q + w * (q - prev[2])
            t_guess = t + w * (t - prev[1])
        q_new, t_new, ok, its = _newton_t(op, s_new, q_guess, t_guess, p, c)
        if ok:
            # stay on this branch: the eigenvector must change little and
            # t must land near its prediction
            mac = (q_new @ q) ** 2 / ((q_new @ q_new) * (q @ q))
            ok = mac >= 0.95 and abs(t_new - t_guess) <= 0.25 * abs(t_guess - t) + 1e-3 * abs(t)
        if not ok:
            ds *= 0.5
            if abs(ds) < 1e-13 * abs(s):
                return f"real-axis continuation stalled at s = {s:.6g}"
            continue
        if (t - 1.0) * (t_new - 1.0) <= 0.0:
            w = (1.0 - t) / (t_new - t) if t_new != t else 0.5
            s_guess = s + w * ds
            q0 = q + w * (q_new - q)
            root, vec, conv = _newton_s(op, s_guess, q0, p, c)
            if conv and min(s, s_new) - abs(ds) <= root <= max(s, s_new) + abs(ds):
                return root, vec
            return f"real root between s = {s:.6g} and {s_new:.6g} did not converge"
        prev = (s, t, q)
        s, t, q = s_new, t_new, q_new
        c = q / (q @ q)
        if its <= 3:
            ds *= 1.6
        ds = direction * min(abs(ds), 0.2 * abs(s))
        if abs(s) > 1e12:
            return "real-axis continuation ran off to infinity"
    return "real-axis continuation took too many steps"
