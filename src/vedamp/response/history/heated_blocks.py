"""The coupled self-heating steps of a dense model without springpot modes, in blocks (issue 23).

When every viscoelastic element is a dashpot (α = 1: the reference paper's frame) the coupled Newmark step of
:func:`~vedamp.response.history.heating.coupled_newmark_response` is, while the shift ratios stay, a linear map of
the state ``z = (x, ẋ, ẍ)``::

    z_{k+1} = Φ z_k + Γ f_{k+1},     Φ = A_z + b A⁻¹ (S_z + Rᵀ Λ R [(2/h) I, I, 0]),   Γ = b A⁻¹

(``A = K̄ + Rᵀ diag(κ) R`` the step matrix, ``Λ`` the dashpots' coefficients ``a_T c0``, ``f`` the step's load;
``A_z``, ``b`` as in :func:`~vedamp.response.history.newmark._dense_steps`): one product per step instead of
the loop's few dozen small operations.  The steps go in blocks of :data:`BLOCK`; ``Φ`` and ``Γ`` are built again
at a block's start only when a pad's shift factor has moved by
:data:`~vedamp.response.history.thermal.SHIFT_RTOL` since the last build, and the block's powers and
temperatures are computed for all its steps at once.  The shift ratios of a block are those
of the pads' temperatures predicted at the block's middle (``T + (B h / 2) Ṫ``), and a block is shortened (to
one step) so that no pad's shift factor moves over it by more than twice that tolerance; the temperatures then follow the
trapezoidal heat balance step by step from the block's dissipated powers (``a_T c0 δ̇²``), as in the step-by-step
loop.  The same method as the loop while the ratios stay (to rounding; at a constant temperature the ordinary
history); it differs from it only in where in time the ratios are sampled (a block of ``B h`` instead of one
step: within the refresh tolerance, as the loop).
"""

from __future__ import annotations

import numpy as np

from ...errors import ConvergenceError

#: Steps per block.
BLOCK = 32


def block_coupled_steps(sys, Kb, Sz, Rd, lumped_unit, owners, thermal, load, ag, floor, h, acc0):
    """The coupled steps of a dense model whose viscoelastic elements are all dashpots, in blocks.

    Parameters
    ----------
    sys : TimeDomainSystem
        Dense.
    Kb : ndarray, shape (size, size)
        ``K + (2/h) C + (4/h²) M``.
    Sz : ndarray, shape (size, 3 size)
        The step's right-hand side of the state.
    Rd : ndarray, shape (m, size)
        The dashpots' deformation rows.
    lumped_unit : ndarray, shape (m,)
        Their coefficients at the initial temperature (N s/m); at shift ratios φ: ``φ`` times these.
    owners : ndarray of int, shape (m,)
        Each dashpot's damper.
    thermal : _Thermal
        The pads' temperatures (stepped in place).
    load : ndarray, shape (size,)
        The ground acceleration's load vector.
    ag : ndarray, shape (N,)
        m/s² at the steps.
    floor : ndarray, shape (N, size), optional
        Floor forces at the steps, N.
    h : float
        Step, s.
    acc0 : ndarray, shape (size,)
        The initial accelerations.

    Returns
    -------
    (ndarray, ndarray, ndarray, ndarray, ndarray)
        Displacements and accelerations of every DOF (N, size), dashpot forces (N, m), pad temperatures and
        powers (N, p).
    """
    s = sys.size
    N = len(ag)
    m = Rd.shape[0]
    p = len(thermal.pads)
    c0, c2 = 4.0 / h**2, 2.0 / h
    I = np.eye(s)
    Z = np.zeros((s, s))
    Az = np.block([[Z, Z, Z], [-c2 * I, -I, Z], [-c0 * I, -(4.0 / h) * I, -I]])
    b = np.vstack([I, c2 * I, c0 * I])
    O = np.zeros((m, p))
    O[np.arange(m), owners] = 1.0
    B = BLOCK
    out_x, out_a = np.zeros((N, s)), np.zeros((N, s))
    out_F, out_T, out_P = np.zeros((N, m)), np.zeros((N, p)), np.zeros((N, p))
    out_a[0] = acc0
    out_T[0] = thermal.T
    z = np.zeros(3 * s)
    z[2 * s:] = acc0
    Pd = np.zeros(p)
    c1, cc2, c3 = thermal._c
    closed = bool(np.all(c1 >= 0.9))  # c1^B stays far from underflow: the block's temperatures in closed form
    used, tol = None, None
    Phi = Gam = lam = None
    k = 1
    while k < N:
        rows = min(B, N - k)
        if thermal.live or used is None:
            rate = thermal.rate(Pd) if thermal.live else np.zeros(p)
            if tol is not None:  # a block over which no pad's shift factor moves by more than twice the tolerance
                moving = np.abs(rate) * h
                fast = float(np.max(moving / (2.0 * tol), initial=0.0))
                if fast * rows > 1.0:
                    rows = max(1, min(rows, int(1.0 / fast)))
            T_mid = thermal.T + (0.5 * rows * h) * rate
            if used is None or float((np.abs(T_mid - used) - tol).max()) > 0.0:
                phi = thermal.ratios(T_mid)
                used = T_mid
                tol = thermal.tolerance(T_mid) if thermal.live else np.full(p, np.inf)
                lam = lumped_unit * phi[owners]
                Phi, Gam = _step_map(Az, b, Kb, Sz, Rd, lam, h, s)
        f = load[None, :] * ag[k:k + rows, None]
        if floor is not None:
            f = f + floor[k:k + rows]
        gf = f @ Gam.T
        Zb = np.empty((rows, 3 * s))
        for r in range(rows):  # one product per step
            z = Phi @ z
            z += gf[r]
            Zb[r] = z
        if not np.all(np.isfinite(Zb)):
            raise ConvergenceError("the self-heating response is not finite (a runaway?): use a shorter step "
                                   "(--substeps)")
        out_x[k:k + rows] = Zb[:, :s]
        out_a[k:k + rows] = Zb[:, 2 * s:]
        dv = Zb[:, s:2 * s] @ Rd.T
        out_F[k:k + rows] = dv * lam
        P = (dv * dv * lam) @ O
        out_P[k:k + rows] = P
        if thermal.live:
            # T_{r+1} = c1 T_r + c2 (P_r + P_{r+1}) + c3 over the block's steps
            prev = np.vstack([Pd[None, :], P[:-1]])
            u = cc2 * (prev + P) + c3
            if closed:  # at once: T_r = c1^r (T_0 + Σ_{j ≤ r} u_j / c1^j)
                powers = c1[None, :] ** np.arange(1, rows + 1)[:, None]
                T = powers * (thermal.T[None, :] + np.cumsum(u / powers, axis=0))
            else:  # a pad held at ambient, or one that loses its heat within a few steps
                T = np.empty((rows, p))
                Tr = thermal.T
                for r in range(rows):
                    Tr = c1 * Tr + u[r]
                    T[r] = Tr
            thermal.T = T[-1].copy()
            out_T[k:k + rows] = T
        else:
            out_T[k:k + rows] = thermal.T
        Pd = P[-1]
        k += rows
    return out_x, out_a, out_F, out_T, out_P


def _step_map(Az, b, Kb, Sz, Rd, lam, h, s):
    """``Φ`` (3s, 3s) and ``Γ`` (3s, s) of one step at the dashpot coefficients ``lam``."""
    RL = Rd.T * lam
    RLR = RL @ Rd
    A = Kb + (2.0 / h) * RLR
    rhs = np.hstack([np.asarray(Sz) + np.hstack([(2.0 / h) * RLR, RLR, np.zeros((s, s))]), np.eye(s)])
    from .newmark import step_solver

    try:
        X = step_solver(A, False)(rhs)
    except np.linalg.LinAlgError:
        raise ConvergenceError("the matrix of the self-heating step is singular (a mechanism)") from None
    return Az + b @ X[:, :3 * s], b @ X[:, 3 * s:]
