"""Benchmark: `vedamp fit` on the pyvisco DMA set (210 points, 21 temperatures), whole process as a user runs it.

Each command is run as a fresh process (best of --repeats); the baseline in the same run is the
start of a `vedamp --version` process (Python, numpy and click loaded), so the ratio says how many
process starts a fit costs on this machine.  Targets of issue 12: `--branches 2` under 5 s,
`--select` (K, FZ, 1-4 branches) under 30 s.

Run:  python benchmarks/bench_fit.py [--data FILE] [--repeats 3]
"""

from __future__ import annotations

import argparse
from pathlib import Path
import json
import subprocess
import sys
import time

DEFAULT = str(Path(__file__).resolve().parents[1] / "tests" / "data" / "dma" / "freq_user_raw.csv")
VEDAMP = [sys.executable, "-c", "from vedamp.cli import main; main()"]


def timed(args, repeats):
    best, out = float("inf"), ""
    for _ in range(repeats):
        t = time.perf_counter()
        proc = subprocess.run(VEDAMP + args, capture_output=True, text=True, check=True)
        best = min(best, time.perf_counter() - t)
        out = proc.stdout
    return best, out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=DEFAULT)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    base, _ = timed(["--version"], a.repeats)
    print(f"baseline `vedamp --version` process: {base:.2f} s")
    print(f"{'command':<44} {'seconds':>8} {'x baseline':>11} {'target':>7}  result")
    for label, args, target in (("fit --branches 2", ["--branches", "2"], 5.0),
                                ("fit --branches 2 --shift free", ["--branches", "2", "--shift", "free"], 5.0),
                                ("fit --select", ["--select"], 30.0)):
        t, out = timed(["fit", a.data, *args, "--format", "json"], a.repeats)
        obj = json.loads(out)
        print(f"{label:<44} {t:>8.2f} {t / base:>11.1f} {target:>6.0f}s  {obj['model']}, rms log10 "
              f"{obj['rms_log10']['total']:.4f}{'' if t < target else '  (over target)'}")


if __name__ == "__main__":
    main()
