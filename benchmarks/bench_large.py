"""Benchmark: large sparse models, the ten lowest modes, whole-process time and peak memory.

Models from vedamp.generators (a plane frame of beam-column elements by default, about
10, 10^3, 10^4, 10^5 degrees of freedom) with ten dampers (Kelvin model, k0 = 400 kN/m,
c0 = 40 kN·s/m, α = 1) in the lowest storeys.  Each run is a separate process that builds
the model, solves, and reports its own wall time and peak resident memory:

- vedamp: ``vedamp.modes(model, lowest=10)`` — sparse shift-invert Lanczos for the undamped
  start, then continuation with sparse LU factorisations (any α);
- baseline (α = 1 only): the linearised problem ``(A − sB) x = 0`` with
  ``A = [[0, I], [−K, −C]]``, ``B = [[I, 0], [0, M]]`` (K and C including the dampers),
  ``scipy.sparse.linalg.eigs`` in shift-invert mode about σ = 0, the ten lowest eigenvalues
  of the upper half plane.

Run:  python benchmarks/bench_large.py [--kind plane_frame|shear_frame] [--sizes 10 1000 10000 100000]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time

T_START = time.perf_counter()

LOWEST = 10
DAMPERS = 10


def build(n_dof: int, kind: str):
    from vedamp.generators import benchmark_model
    from vedamp.rheology import K

    return benchmark_model(n_dof, kind, n_dampers=DAMPERS, network=K(4.0e5, 4.0e4, 1.0))


def child_vedamp(n_dof, kind):
    import vedamp

    model = build(n_dof, kind)
    res = vedamp.modes(model, lowest=LOWEST)
    return model.n, [[m.eigenvalue.real, m.eigenvalue.imag] for m in res.modes], max(m.residual for m in res.modes)


def child_baseline(n_dof, kind):
    import numpy as np
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    model = build(n_dof, kind)
    n = model.n
    st = model.structure
    Kt = sp.csr_matrix(st.stiffness)
    Ct = sp.csr_matrix((n, n)) if st.damping is None else sp.csr_matrix(st.damping)
    for group in model.dampers:  # K model: k0 + c0 s (alpha = 1)
        spring, pot = group.network.children
        E = sp.csr_matrix(group.location(n))
        L = E @ E.T
        Kt = Kt + spring.k * L
        Ct = Ct + pot.c * L
    Z = sp.csr_matrix((n, n))
    I = sp.identity(n, format="csr")
    A = sp.bmat([[Z, I], [-Kt, -Ct]], format="csc")
    B = sp.bmat([[I, Z], [Z, sp.csr_matrix(st.mass)]], format="csc")
    w = spla.eigs(A, k=2 * LOWEST + 2, M=B, sigma=0.0, which="LM", return_eigenvectors=False)
    w = w[w.imag > 0]
    w = w[np.argsort(np.abs(w))][:LOWEST]
    return n, [[z.real, z.imag] for z in w], None


def run_child(which, n_dof, kind):
    cmd = [sys.executable, __file__, "--child", which, str(n_dof), "--kind", kind]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kind", default="plane_frame", choices=["plane_frame", "shear_frame"])
    parser.add_argument("--sizes", type=int, nargs="+", default=[10, 1000, 10000, 100000])
    parser.add_argument("--child", nargs=2, metavar=("WHICH", "N"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        which, n_dof = args.child[0], int(args.child[1])
        n, eig, residual = (child_vedamp if which == "vedamp" else child_baseline)(n_dof, args.kind)
        peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
        print(json.dumps({"n": n, "time": time.perf_counter() - T_START, "peak_mb": peak_mb,
                          "eigenvalues": eig, "residual": residual}))
        return
    print(f"{args.kind}, {DAMPERS} dampers, the {LOWEST} lowest modes; whole processes")
    print(f"{'DOF':>8} {'baseline [s]':>13} {'vedamp [s]':>11} {'ratio':>6} {'baseline [MB]':>14} "
          f"{'vedamp [MB]':>12} {'max |Δs|/|s|':>13} {'max residual':>13}")
    for size in args.sizes:
        base = run_child("baseline", size, args.kind)
        ved = run_child("vedamp", size, args.kind)
        import numpy as np

        sv = np.array([complex(*z) for z in ved["eigenvalues"]])
        sb = np.array([complex(*z) for z in base["eigenvalues"]])
        diff = max(float(np.min(np.abs(sb - z)) / abs(z)) for z in sv)
        print(f"{ved['n']:>8} {base['time']:>13.2f} {ved['time']:>11.2f} {ved['time'] / base['time']:>6.2f} "
              f"{base['peak_mb']:>14.0f} {ved['peak_mb']:>12.0f} {diff:>13.1e} {ved['residual']:>13.1e}")
    print("ratio = vedamp / baseline; Δs: distance of each vedamp eigenvalue from the nearest baseline one")


if __name__ == "__main__":
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    main()
