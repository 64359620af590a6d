"""Benchmark: the fast (blocked FFT) memory sum against the direct O(N²) sum at N = 20 000 steps.

The paper's five-storey frame with a fractional KsB damper (α = 0.5) in every storey, at 20 °C, under
El Centro 1940 (RSN6, 5372 samples at 0.01 s) integrated with four Newmark steps per sample interval:
N = 20 001 steps.  Measured in one run, interleaved, best of ``--repeats``:

1. the whole time history (``newmark_response``) with the fast sum and with the direct sum;
2. the memory sums alone: the same sequence of springpot deformations pushed through
   :class:`~vedamp.history.memory.MemorySum` both ways.

It prints the ratios (target: at least 10× for the memory sum) and the largest relative difference of
the peak displacements, drifts and damper forces (target: below 1e-6).

Run:  python benchmarks/bench_memory.py [--repeats 3] [--substeps 4] [--alpha 0.5]
"""

from __future__ import annotations

import argparse
import re
import time
from pathlib import Path

import numpy as np

from vedamp.demo import paper_model
from vedamp.history.memory import MemorySum, cq_weights
from vedamp.history.newmark import newmark_response, time_domain_system

RECORD = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "ground_motions" / "RSN6_IMPVALL.I_I-ELC180.AT2"
G = 9.80665


def read_at2(path: Path):
    """A PEER .AT2 record: (acceleration in m/s², dt in s)."""
    lines = path.read_text().splitlines()
    head = next(i for i, line in enumerate(lines) if "NPTS" in line.upper())
    npts = int(re.search(r"NPTS\s*=\s*(\d+)", lines[head], re.I).group(1))
    dt = float(re.search(r"DT\s*=\s*([0-9.Ee+-]+)", lines[head], re.I).group(1))
    values = np.array(" ".join(lines[head + 1:]).split(), dtype=float)[:npts]
    unit = G if "UNITS OF G" in " ".join(lines[:head]).upper() else 1.0
    return values * unit, dt


def _best(fn, repeats):
    best, out = np.inf, None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--substeps", type=int, default=4)
    parser.add_argument("--alpha", type=float, default=0.5)
    parser.add_argument("--record", type=Path, default=RECORD)
    args = parser.parse_args(argv)

    ag, dt = read_at2(args.record)
    model = paper_model("KsB", alpha=args.alpha)
    T = 20.0
    N = (len(ag) - 1) * args.substeps + 1
    print(f"paper frame, KsB alpha = {args.alpha:g} in every storey, {T:g} °C; El Centro {len(ag)} samples "
          f"at {dt:g} s, {args.substeps} steps per sample: N = {N} steps")

    fast_time, fast = _best(lambda: newmark_response(model, ag, dt, T, substeps=args.substeps), args.repeats)
    direct_time, direct = _best(lambda: newmark_response(model, ag, dt, T, substeps=args.substeps,
                                                         fast_memory=False), args.repeats)

    # the memory sums alone, on the deformations of this very run
    sys = time_domain_system(model, T)
    (alpha, _, R), = sys.fractional
    sizes = np.zeros((N, R.shape[0]))
    # springpot deformations: R x needs the internal DOFs; rebuild them from the displacements is not possible,
    # so drive the sums with a smooth sequence of the same size and scale (the cost does not depend on values)
    rng = np.random.default_rng(0)
    sizes[:] = np.cumsum(rng.standard_normal((N, R.shape[0])), axis=0) * 1e-4
    w = cq_weights(alpha, N)

    def drive(fast_sum):
        mem = MemorySum(w, N, R.shape[0], fast=fast_sum)
        H = np.zeros_like(sizes)  # H_0 = 0
        for k in range(N - 1):
            H[k + 1] = mem.advance(sizes[k])
        return H

    mem_fast_time, H_fast = _best(lambda: drive(True), args.repeats)
    mem_direct_time, H_direct = _best(lambda: drive(False), args.repeats)

    def peaks(res):
        q = res.displacement
        drift = np.diff(np.concatenate([np.zeros((len(q), 1)), q], axis=1), axis=1)
        return np.concatenate([np.abs(q).max(0), np.abs(drift).max(0), np.abs(res.damper_force).max(0)])

    pf, pd = peaks(fast), peaks(direct)
    peak_diff = float(np.max(np.abs(pf - pd) / np.abs(pd)))
    sum_diff = float(np.max(np.abs(H_fast - H_direct)) / np.max(np.abs(H_direct)))
    print(f"  time history, fast memory sum   : {fast_time:8.3f} s")
    print(f"  time history, direct O(N^2) sum : {direct_time:8.3f} s   ratio {direct_time / fast_time:6.1f}x")
    print(f"  memory sums alone, fast         : {mem_fast_time:8.3f} s")
    print(f"  memory sums alone, direct       : {mem_direct_time:8.3f} s   ratio "
          f"{mem_direct_time / mem_fast_time:6.1f}x  (target >= 10x)")
    print(f"  peaks (displacement, drift, damper force), largest relative difference: {peak_diff:.2e} "
          f"(target <= 1e-6); history sums: {sum_diff:.2e}")
    print(f"  peak top-floor displacement {pf[4] * 1e3:.3f} mm, peak storey-1 drift {pf[5] * 1e3:.3f} mm")


if __name__ == "__main__":
    main()
