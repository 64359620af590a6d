"""A transfer function on the FFT grid's upper frequencies by Chebyshev interpolation between exact solves.

The FFT history (:mod:`vedamp.response.history.frequency_domain`) needs ``H(s) = D(s)⁻¹ b`` at every point
``s = σ + iω_m`` of a uniform grid up to ``Rπ/dt``, far above the structure's frequencies: on the 1000-storey
frame under El Centro 29 000 of its 32 400 frequencies lie above twice the highest undamped frequency
``ω_max``.  There ``H`` is an analytic function of ω whose singularities (the damped poles, below about
``ω_max``) are far away, so a polynomial in ω reproduces it to rounding from a few exact solves.

The band ``[2 ω_max, ω_top]`` is cut into panels ``[a, √2 a]`` (the last one shorter); on each, ``H`` is
solved at the ``N + 1`` Chebyshev points of the second kind, ``N =`` :data:`NODES` (then twice and four
times as many, the former ones reused, if that is not enough), and evaluated at the grid's frequencies by the barycentric formula
(one real matrix product per panel).  A panel is accepted when the last three Chebyshev coefficients of the
node values are below :data:`TOLERANCE` times the largest (over the DOFs) — for an analytic function the
coefficients fall geometrically and bound the interpolation error — and when the interpolant equals the
exact solves at :data:`CHECKS` grid frequencies between the nodes to :data:`CHECK_TOLERANCE`.  A panel whose values do not converge (a
damper's own resonance there, a stiff damper lifting the frequencies above ``ω_max``) is solved exactly at
every grid frequency, as are the frequencies below the band and panels with few grid points.

On the 1000-storey frame the interpolated ``H`` equals the exact solve at every grid frequency to 1e-15 of
its size (17 nodes on every panel but the lowest, which takes 33).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

__all__ = ["SmoothBand", "GridTransfer", "solve_on_grid", "solved_estimate", "NODES", "TOLERANCE", "START"]

#: Chebyshev degree tried first on every panel (then doubled up to :data:`MOST_NODES`).
NODES = 16
#: Highest Chebyshev degree tried.
MOST_NODES = 64
#: Largest relative size of the last three Chebyshev coefficients of an accepted panel.
TOLERANCE = 1e-13
#: The interpolated band starts at this multiple of the highest undamped frequency.
START = 2.0
#: Each panel ``[a, RATIO · a]`` (√2: 17 nodes suffice on all but the lowest panel, against 33 on ``[a, 2a]``;
#: the products that evaluate the interpolant cost in proportion to the nodes).
RATIO = math.sqrt(2.0)
#: Grid frequencies of each panel solved exactly as well, to check the interpolant.
CHECKS = 3
#: Largest difference between the interpolant and the exact solves there, relative to their size.
CHECK_TOLERANCE = 1e-11


@dataclass(frozen=True)
class SmoothBand:
    """How the grid's transfer function was obtained.

    Attributes
    ----------
    solved : int
        Grid frequencies solved exactly.
    interpolated : int
        Grid frequencies interpolated between exact solves.
    nodes : int
        The exact solves for the interpolation: at Chebyshev nodes and at the check frequencies.
    """

    solved: int
    interpolated: int
    nodes: int


def _panels(omega: np.ndarray, start: float):
    """``[(lo, hi, first, stop)]``: panels ``[a, RATIO a]`` from ``start`` to the grid's top and the grid indices
    ``first:stop`` inside each (the grid ascending)."""
    top = float(omega[-1])
    out = []
    a = float(start)
    while a < top:
        b = min(RATIO * a, top)
        first, stop = np.searchsorted(omega, [a, b], side="left")
        stop = len(omega) if b >= top else int(stop)
        out.append((a, b, int(first), stop))
        a = b
    return out


def _nodes(lo: float, hi: float, N: int) -> np.ndarray:
    """The ``N + 1`` Chebyshev points of the second kind on ``[lo, hi]`` (descending)."""
    return 0.5 * (hi + lo) + 0.5 * (hi - lo) * np.cos(np.pi * np.arange(N + 1) / N)


def _converged(V: np.ndarray) -> bool:
    """Whether node values ``V`` (n, N + 1) have Chebyshev coefficients falling below :data:`TOLERANCE`."""
    N = V.shape[1] - 1
    c = np.abs(np.fft.fft(np.concatenate([V, V[:, -2:0:-1]], axis=1), axis=1)[:, :N + 1]).max(axis=0)
    top = c.max()
    return bool(np.all(np.isfinite(c))) and (top == 0 or c[-3:].max() <= TOLERANCE * top)


def solved_estimate(frequencies: int, step: float, omega_max: float) -> int:
    """How many exact solves :func:`solve_on_grid` takes on a grid of ``frequencies`` points ``m · step``
    (rad/s) when every panel converges at the first nodes: the frequencies below ``START · omega_max`` and
    the nodes and checks of each panel (the panels' count is about ``log2`` of the band's ratio)."""
    top = (frequencies - 1) * step
    start = START * omega_max
    if top <= start:
        return int(frequencies)
    below = int(start // step) + 1
    panels = math.ceil(math.log(top / start) / math.log(RATIO))
    return min(int(frequencies), below + panels * (NODES + 1 + CHECKS))


def _check_points(omega: np.ndarray, lo: float, hi: float, first: int, stop: int) -> np.ndarray:
    """Grid indices of :data:`CHECKS` frequencies of a panel between its Chebyshev nodes (at angles a third of
    a step off the first nodes, where no doubled nodes sit either)."""
    angles = np.pi * (np.arange(1, CHECKS + 1) * NODES // (CHECKS + 1) + 1.0 / 3.0) / NODES
    at = np.searchsorted(omega[first:stop], 0.5 * (hi + lo) + 0.5 * (hi - lo) * np.cos(angles))
    return first + np.clip(at, 0, stop - first - 1)


def _matches(interpolated: np.ndarray, exact: np.ndarray) -> bool:
    """Whether the interpolant equals the exact solves at the check points to :data:`CHECK_TOLERANCE`."""
    scale = np.abs(exact).max()
    return bool(np.all(np.isfinite(interpolated))) and np.abs(interpolated - exact).max() <= CHECK_TOLERANCE * scale


def _barycentric(x: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    """The (len(x), N + 1) real matrix of the barycentric interpolation at ``x`` from the Chebyshev points
    ``nodes`` of the second kind (weights ``(−1)^j``, halved at the ends)."""
    N = len(nodes) - 1
    w = (-1.0) ** np.arange(N + 1)
    w[0] *= 0.5
    w[-1] *= 0.5
    diff = x[:, None] - nodes[None, :]
    exact = diff == 0
    with np.errstate(divide="ignore", invalid="ignore"):
        C = w[None, :] / diff
    rows = exact.any(axis=1)
    C[rows] = exact[rows].astype(float)
    return C / C.sum(axis=1, keepdims=True)


@functools.lru_cache(maxsize=32)
def _panel_weights(frequencies: bytes, nodes: bytes) -> np.ndarray:
    """``_barycentric(ω, nodes).T``, (N + 1, len(ω)) C-contiguous and read-only, for the grid frequencies and
    nodes given as float64 bytes: kept for the next call, since a design solves model after model on one record's
    grid, whose panels and nodes are the same for every model of one structure (a few MB a grid at most)."""
    W = np.ascontiguousarray(_barycentric(np.frombuffer(frequencies), np.frombuffer(nodes)).T)
    W.flags.writeable = False
    return W


class GridTransfer:
    """``H`` (n, F) on the grid, held as segments of grid frequencies: solved ones (their values) and
    interpolated ones (the node values and the barycentric matrix), never formed whole: the FFT history
    takes it a block of DOFs at a time (:meth:`rows`) or projected (:meth:`left`).

    Attributes
    ----------
    n, frequencies : int
        The shape ``(n, F)``.
    band : SmoothBand
    """

    def __init__(self, n: int, frequencies: int, segments, band: SmoothBand):
        self.n, self.frequencies, self.band = int(n), int(frequencies), band
        self._segments = segments  # [(first, stop, values (n, stop − first)) or (first, stop, (V, Wt))]
        self._buffer = np.empty(0)

    def _scratch(self, size: int) -> np.ndarray:
        """A real buffer of at least ``size`` values, reused by every call (no fresh pages per block)."""
        if self._buffer.size < size:
            self._buffer = np.empty(size)
        return self._buffer[:size]

    def rows(self, lo: int, hi: int, out=None) -> np.ndarray:
        """``H[lo:hi]``, shape (hi − lo, F), written into ``out`` (complex, C-contiguous) if given."""
        k = hi - lo
        if out is None:
            out = np.empty((k, self.frequencies), dtype=complex)
        for first, stop, data in self._segments:
            if isinstance(data, tuple):
                V, Wt = data
                parts = np.concatenate([V[lo:hi].real, V[lo:hi].imag])  # (2k, K): one real product
                tmp = self._scratch(2 * k * (stop - first)).reshape(2 * k, stop - first)
                np.matmul(parts, Wt, out=tmp)
                out[:, first:stop].real = tmp[:k]
                out[:, first:stop].imag = tmp[k:]
            else:
                out[:, first:stop] = data[lo:hi]
        return out

    def left(self, A) -> np.ndarray:
        """``A H`` for a (k, n) matrix ``A`` (dense or scipy.sparse), shape (k, F) complex."""
        k = A.shape[0]
        out = np.empty((k, self.frequencies), dtype=complex)
        for first, stop, data in self._segments:
            if isinstance(data, tuple):
                V, Wt = data
                out[:, first:stop] = np.asarray(A @ V) @ Wt
            else:
                out[:, first:stop] = np.asarray(A @ data)
        return out


def solve_on_grid(solve, s: np.ndarray, n: int, omega_max: float):
    """``H`` at the grid points ``s``, exact below ``START · omega_max`` and interpolated above.

    Parameters
    ----------
    solve : callable
        ``solve(points) -> (H (n, len(points)) complex, flag)`` (the point-solve kernel; ``flag`` passed on).
    s : ndarray of complex, shape (F,)
        ``σ + iω_m``, one σ, ω ascending, 1/s.
    n : int
        Unknowns.
    omega_max : float
        The highest undamped frequency (or an upper bound), rad/s.

    Returns
    -------
    (GridTransfer, flag)
    """
    s = np.asarray(s, dtype=complex)
    omega, sigma = s.imag, float(s[0].real)
    F = len(s)
    panels = [p for p in _panels(omega, START * omega_max) if p[3] - p[2] > 2 * (MOST_NODES + 1)]
    accepted = []
    node_count = 0
    flag = None
    if panels:  # every panel's first nodes and checks in one call, then the doubled nodes where needed
        first = [_nodes(lo, hi, NODES) for lo, hi, _, _ in panels]
        checks = [_check_points(omega, *panel) for panel in panels]
        V, flag = solve(sigma + 1j * np.concatenate(first + [omega[c] for c in checks]))
        node_count += V.shape[1]
        values = np.split(V[:, :len(panels) * (NODES + 1)], len(panels), axis=1)
        checked = np.split(V[:, len(panels) * (NODES + 1):], len(panels), axis=1)

        def good(i, nodes, v):
            return _converged(v) and _matches(_barycentric(omega[checks[i]], nodes) @ v.T, checked[i].T)

        retry = [i for i, v in enumerate(values) if not good(i, first[i], v)]
        accepted = [(panels[i], first[i], values[i]) for i in range(len(panels)) if i not in retry]
        N = NODES
        while retry and N < MOST_NODES:  # the nodes doubled, the former ones reused (every other node)
            odd = [_nodes(panels[i][0], panels[i][1], 2 * N)[1::2] for i in retry]
            W, _ = solve(sigma + 1j * np.concatenate(odd))
            node_count += W.shape[1]
            again = []
            for i, w in zip(retry, np.split(W, len(retry), axis=1)):
                v = np.empty((n, 2 * N + 1), dtype=complex)
                v[:, ::2], v[:, 1::2] = values[i], w
                values[i] = v
                nodes = _nodes(panels[i][0], panels[i][1], 2 * N)
                if good(i, nodes, v):
                    accepted.append((panels[i], nodes, v))
                else:
                    again.append(i)
            retry, N = again, 2 * N
    exact = np.ones(F, dtype=bool)
    smooth = []
    for (_, _, first_i, stop), nodes, v in accepted:
        exact[first_i:stop] = False
        smooth.append((first_i, stop, (np.ascontiguousarray(v), _panel_weights(omega[first_i:stop].tobytes(),
                                                                                 nodes.tobytes()))))
    idx = np.flatnonzero(exact)
    segments = []
    if idx.size:
        H, flag = solve(s if idx.size == F else s[idx])
        # runs of consecutive solved frequencies, each a view of the solution's columns
        breaks = np.flatnonzero(np.diff(idx) > 1) + 1
        at = 0
        for run in np.split(idx, breaks):
            segments.append((int(run[0]), int(run[-1]) + 1, H[:, at:at + run.size]))
            at += run.size
    segments = sorted(segments + smooth, key=lambda seg: seg[0])
    return GridTransfer(n, F, segments, SmoothBand(int(idx.size), int(F - idx.size), node_count)), flag
