"""Independent references for the time-history tests: exact state space at α = 1.

Nothing here uses vedamp's operators or networks: the damped structure is built
from the paper's formulas as a second-order system in augmented coordinates
(every inerter in the mass matrix, each series damper with its internal node),
turned into a first-order state space and simulated with
``scipy.signal.lsim`` with first-order hold (``interp=True``), which is exact
for a piecewise-linear input.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
import scipy.signal


def _add(A, i, j, value):
    """Add ``value (e_j − e_i)(e_j − e_i)ᵀ`` (DOFs 1-based, 0 the ground) to A."""
    for a, sa in ((i, -1.0), (j, 1.0)):
        for b, sb in ((i, -1.0), (j, 1.0)):
            if a and b:
                A[a - 1, b - 1] += sa * sb * value


def state_space(M, C, K, r, dampers):
    """Exact first-order system of a structure with α = 1 dampers.

    Parameters
    ----------
    M, C, K : ndarray (n, n)
    r : ndarray (n,)
        Influence vector.
    dampers : list of (kind, i, j, k0, c, b)
        kind "parallel" (k0 + c s + b s²) or "series" ((k0 + c s) in series with b s²),
        between DOFs i and j (1-based, 0 ground); c already shifted to the temperature.

    Returns
    -------
    (StateSpace, n) whose outputs are: relative displacements (n), absolute
    accelerations (n), damper forces (p).
    """
    n = M.shape[0]
    nw = sum(1 for d in dampers if d[0] == "series")
    N = n + nw
    Ma, Ca, Ka = np.zeros((N, N)), np.zeros((N, N)), np.zeros((N, N))
    Ma[:n, :n] = M
    Ca[:n, :n] = 0 if C is None else C
    Ka[:n, :n] = K
    w = n
    force_rows = []  # (position weights, velocity weights, acceleration weights)
    for kind, i, j, k0, c, b in dampers:
        if kind == "parallel":
            _add(Ma, i, j, b)
            _add(Ca, i, j, c)
            _add(Ka, i, j, k0)
            e = np.zeros(N)
            if j:
                e[j - 1] += 1
            if i:
                e[i - 1] -= 1
            force_rows.append((k0 * e, c * e, b * e))
        else:
            w += 1  # internal node, 1-based DOF number w
            _add(Ma, i, w, b)          # inerter between i and the internal node
            _add(Ca, w, j, c)          # Kelvin between the internal node and j
            _add(Ka, w, j, k0)
            e = np.zeros(N)
            if j:
                e[j - 1] += 1
            e[w - 1] -= 1
            force_rows.append((k0 * e, c * e, 0 * e))
    Minv = np.linalg.inv(Ma)
    load = np.zeros(N)
    load[:n] = -(M @ r)
    A = np.block([[np.zeros((N, N)), np.eye(N)], [-Minv @ Ka, -Minv @ Ca]])
    B = np.concatenate([np.zeros(N), Minv @ load])[:, None]
    acc_x = np.hstack([-Minv @ Ka, -Minv @ Ca])  # x'' = acc_x z + (Minv load) a_g
    acc_u = Minv @ load
    rows, feed = [], []
    rows.append(np.hstack([np.eye(N)[:n], np.zeros((n, N))]))
    feed.append(np.zeros(n))
    rows.append(acc_x[:n])
    feed.append(acc_u[:n] + r)
    for kp, kv, ka in force_rows:
        rows.append((np.concatenate([kp, kv]) + ka @ acc_x)[None, :])
        feed.append(np.array([ka @ acc_u]))
    Cm = np.vstack(rows)
    Dm = np.concatenate(feed)[:, None]
    return scipy.signal.StateSpace(A, B, Cm, Dm)


def simulate(system, acceleration, dt, refine=1):
    """Outputs of ``system`` under the piecewise-linear record, on the grid dt/refine (exact, FOH)."""
    a = np.asarray(acceleration, float)
    t_coarse = np.arange(a.size) * dt
    t = np.arange((a.size - 1) * refine + 1) * (dt / refine)
    u = np.interp(t, t_coarse, a)
    _, y, _ = scipy.signal.lsim(system, u, t, interp=True)
    return t, np.atleast_2d(y.T).T
