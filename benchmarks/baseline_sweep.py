"""Baseline process for bench_sweep.py: a temperature sweep of the paper's frame by dense
companion linearisation, numpy only.

For each temperature the frame with one damper per storey (model given on the command line)
and, for series models, one internal degree of freedom per damper is the problem
(s²M + s^α C + K)x = 0 (the paper's eqs. 3, 4).  For α = 1 numpy.linalg.eig of its 2N companion
matrix gives every eigenvalue.  For a rational α = p/q (0.5, 0.75) it is the polynomial problem
(λ^2q M + λ^p C + K)x = 0 in λ = s^(1/q), whose 2qN companion matrix gives every λ; the roots
on the principal sheet (|arg λ| < π/q) are the eigenvalues s = λ^q.  The n with the largest
share of the structural DOFs in their eigenvector are the structural modes; S_m follows from
eq. 16 at ω1.  Prints the same CSV columns as `vedamp sweep`.

Usage: python baseline_sweep.py MODEL START STOP N [ALPHA]   (ALPHA = 1, 1/2, 3/4, …; default 1)
"""

import sys
from fractions import Fraction

import numpy as np


def matrices(name, T, n=5, m=5000.0, k=2.6e6, k0=4.0e5, c0=4.0e4, b1=3000.0, alpha=1.0):
    aT = 10.0 ** (-6.71 * (T - 12.0) / (135.0 + T - 12.0))
    c = c0 * aT ** alpha  # a springpot's c·s^α at a_T: c a_T^α s^α
    series = name in ("VsB", "KsB")
    kd = 0.0 if name.startswith("V") else k0
    bd = 0.0 if name in ("V", "K") else b1
    N = 2 * n if series else n
    M, C, K = np.zeros((N, N)), np.zeros((N, N)), np.zeros((N, N))
    for i in range(n):
        M[i, i] = m

    def link(A, i, j, v):
        for a, b, sg in ((i, i, 1), (j, j, 1), (i, j, -1), (j, i, -1)):
            if a >= 0 and b >= 0:
                A[a, b] += sg * v

    for r in range(n):
        link(K, r - 1, r, k)
        if series:
            d = n + r
            link(K, r - 1, d, kd)
            link(C, r - 1, d, c)
            link(M, d, r, bd)
        else:
            link(K, r - 1, r, kd)
            link(C, r - 1, r, c)
            link(M, r - 1, r, bd)
    return M, C, K


def eigenpairs(M, C, K, p, q):
    """Eigenvalues s (Im s ≥ 0, principal sheet) and vectors of (s²M + s^(p/q) C + K)x = 0."""
    N = len(M)
    if q == 1:  # the quadratic's 2N companion matrix
        Minv = np.linalg.inv(M)
        A = np.block([[np.zeros((N, N)), np.eye(N)], [-Minv @ K, -Minv @ C]])
        w, V = np.linalg.eig(A)
        up = w.imag >= 0
        return w[up], V[:N, up]
    # (λ^d M + λ^p C + K) x = 0, d = 2q: companion matrix on (x, λx, …, λ^(d-1) x)
    d = 2 * q
    Minv = np.linalg.inv(M)
    A = np.zeros((d * N, d * N))
    A[:-N, N:] = np.eye((d - 1) * N)
    A[-N:, :N] = -Minv @ K
    A[-N:, p * N:(p + 1) * N] -= Minv @ C
    lam, V = np.linalg.eig(A)
    keep = (np.abs(np.angle(lam)) < np.pi / q) & (lam.imag >= 0)
    return lam[keep] ** q, V[:N, keep]


def main():
    name, start, stop, count = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4])
    alpha = Fraction(sys.argv[5] if len(sys.argv) > 5 else "1").limit_denominator(16)
    p, q = alpha.numerator, alpha.denominator
    n = 5
    out = ["temperature," + ",".join(f"omega_{i}" for i in range(1, n + 1)) + ","
           + ",".join(f"damping_ratio_{i}" for i in range(1, n + 1)) + ",sum_of_drifts"]
    for T in np.linspace(start, stop, count):
        M, C, K = matrices(name, T, alpha=p / q)
        N = len(M)
        w, V = eigenpairs(M, C, K, p, q)
        share = np.linalg.norm(V[:n], axis=0) / np.linalg.norm(V, axis=0)
        pick = np.sort(np.argsort(-share)[:n])
        s = w[pick][np.argsort(np.abs(w[pick]))]
        omega = np.abs(s)
        gamma = -s.real / omega
        D = -omega[0] ** 2 * M + (1j * omega[0]) ** (p / q) * C + K
        # every DOF, the dampers' internal nodes too, moves with the ground: the load is −M·1 over all N
        H = np.linalg.solve(D, -M @ np.ones(N))[:n]
        sm = np.sum(np.abs(np.diff(H, prepend=0)))
        out.append(",".join(repr(float(v)) for v in [T, *omega, *gamma, sm]))
    sys.stdout.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
