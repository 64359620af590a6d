"""The exact response of a uniform shear frame with α = 1 KsB dampers, by hand (independent of vedamp).

The model of ``benchmarks/bench_opensees_history.py``: ``n`` storeys of mass ``m`` and stiffness ``k`` (no
inherent damping); in each of the lowest ``dampers`` storeys a KsB damper, the Kelvin part ``k0 ∥ c0 a_T``
(α = 1: a dashpot) from the lower floor to a massless internal node, the inerter ``b1`` from that node to the
upper floor.  DOFs: the ``n`` floors, then one internal node per damper, all relative to the ground; the
inerter is the mass matrix's ``b1 [[1, −1], [−1, 1]]`` on (node, floor), so ``M`` is regular and
``M ẍ + C ẋ + K x = −M_floors r a_g`` with ``M r = M_floors r`` (the inerter's rows sum to 0), i.e.
``ẍ = … − r a_g`` for every DOF.

State ``z = [x, ẋ]``, ``ż = A z + b a_g``; the record piecewise linear between its samples (first-order
hold, the acceleration ``a_0`` from ``t = 0``) is integrated exactly over each step by the exponential of the
augmented matrix ``[[A dt, b dt, 0], [0, 0, 1], [0, 0, 0]]`` (scipy.linalg.expm): no time-step error, only
rounding.  Drifts between the samples at ``τ = j dt/S`` follow from the states at the samples by the same
exact propagator over ``τ`` (one matrix product per offset).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

G = 9.80665


@dataclass(frozen=True)
class Frame:
    """The frame's data (SI units: kg, N/m, N·s/m, kg)."""

    n: int
    mass: float = 5000.0
    k: float = 2.6e6
    k0: float = 4.0e5
    c0: float = 4.0e4
    b1: float = 3000.0
    dampers: int = 5
    reference_temperature: float = 12.0
    wlf: tuple = (6.71, 135.0)

    def dashpot(self, temperature: float) -> float:
        """``c0 a_T`` (α = 1) at ``temperature`` °C by the WLF law, N·s/m."""
        c1, c2 = self.wlf
        dT = temperature - self.reference_temperature
        return self.c0 * 10.0 ** (-c1 * dT / (c2 + dT))


def matrices(frame: Frame, temperature: float):
    """``(M, C, K)`` of the floors then the internal nodes, assembled element by element."""
    n, d = frame.n, frame.dampers
    N = n + d
    M, C, K = np.zeros((N, N)), np.zeros((N, N)), np.zeros((N, N))

    def link(A, i, j, value):  # element between DOFs i, j (−1: the ground)
        for a, b, sgn in ((i, i, 1), (j, j, 1), (i, j, -1), (j, i, -1)):
            if a >= 0 and b >= 0:
                A[a, b] += sgn * value

    for s in range(n):
        M[s, s] += frame.mass
        link(K, s - 1, s, frame.k)
    c = frame.dashpot(temperature)
    for s in range(d):
        inner = n + s
        link(K, s - 1, inner, frame.k0)
        link(C, s - 1, inner, c)
        link(M, inner, s, frame.b1)
    return M, C, K


@dataclass(frozen=True)
class ExactHistory:
    """Drifts of the exact response.

    Attributes
    ----------
    drift : ndarray, shape (N, n)
        Storey drifts at the record's samples ``t_k = k dt``, m.
    peak : ndarray, shape (n,)
        Largest |drift| per storey over the samples and ``S − 1`` points between each pair, refined by the
        parabola through the largest point and its neighbours, m.
    substeps : int
        ``S``.
    """

    drift: np.ndarray
    peak: np.ndarray
    substeps: int


def exact_drifts(frame: Frame, acceleration, dt: float, temperature: float, substeps: int = 4) -> ExactHistory:
    """The exact drifts under the piecewise-linear ``acceleration`` (m/s², samples at ``k dt``)."""
    from scipy.linalg import expm

    M, C, K = matrices(frame, temperature)
    N, n = M.shape[0], frame.n
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((N, N)), np.eye(N)], [-Minv @ K, -Minv @ C]])
    b = np.concatenate([np.zeros(N), -np.ones(N)])
    D = np.zeros((n, 2 * N))  # drift of storey s: x_s − x_{s−1}
    D[np.arange(n), np.arange(n)] = 1.0
    D[np.arange(1, n), np.arange(n - 1)] = -1.0

    def propagator(tau):
        """``(Φ, Γ0, Γ1)``: z(t+τ) = Φ z(t) + Γ0 a(t) + Γ1 (a(t+dt) − a(t)), the input linear over dt."""
        m = 2 * N
        big = np.zeros((m + 2, m + 2))
        big[:m, :m] = A * dt
        big[:m, m] = b * dt
        big[m, m + 1] = 1.0
        E = expm(big * (tau / dt))
        return E[:m, :m], E[:m, m], E[:m, m + 1]

    a = np.asarray(acceleration, dtype=float)
    steps = len(a)
    Phi, g0, g1 = propagator(dt)
    Z = np.empty((steps, 2 * N))
    z = np.zeros(2 * N)
    Z[0] = z
    for k in range(steps - 1):
        z = Phi @ z + g0 * a[k] + g1 * (a[k + 1] - a[k])
        Z[k + 1] = z
    drift = Z @ D.T
    da = np.diff(a)
    grid = np.empty(((steps - 1) * substeps + 1, n))
    grid[::substeps] = drift
    for j in range(1, substeps):
        P, h0, h1 = propagator(j * dt / substeps)
        grid[j::substeps] = Z[:-1] @ (D @ P).T + np.outer(a[:-1], D @ h0) + np.outer(da, D @ h1)
    idx = np.argmax(np.abs(grid), axis=0)
    peak = np.abs(grid[idx, np.arange(n)])
    inner = (idx > 0) & (idx < len(grid) - 1)
    cols = np.flatnonzero(inner)
    y0, y1, y2 = (np.abs(grid[idx[cols] + o, cols]) for o in (-1, 0, 1))
    den = y0 - 2 * y1 + y2
    with np.errstate(divide="ignore", invalid="ignore"):
        refined = np.where(den < 0, y1 - (y2 - y0) ** 2 / (8 * den), y1)
    peak[cols] = np.maximum(peak[cols], refined)
    return ExactHistory(drift, peak, substeps)
