"""``vedamp history`` against OpenSeesPy, whole processes, interleaved (issue 22, item 4).

Uniform shear frames of the paper's storeys (5000 kg, 2.6e6 N/m, no inherent damping) with α = 1 KsB dampers
(k0 = 4e5 N/m, c0 = 4e4 N·s/m at 12 °C, Deltane 350's WLF, b1 = 3000 kg) in the lowest five storeys, at
20 °C, under El Centro 1940 (PEER RSN6, 5372 samples at 0.01 s, ``src/vedamp/data/ground_motions``):

- ``vedamp history MODEL --record AT2 --format json`` (FFT, the default) and ``--method newmark --substeps 1``
  (one Newmark pass at the record's step), on model files as a user writes them (``type = "shear_frame"``);
- an OpenSeesPy script doing the same analysis as a user of OpenSees would write it (as
  ``validation/opensees_six_models.py`` builds the frame: ``zeroLength`` springs and dashpots, the
  ``inerter`` element, a massless internal node per series damper; ``UniformExcitation``, ``Newmark``
  γ = 1/2, β = 1/4 at the record's step over the record's duration, ``Linear -factorOnce`` with a banded
  solver) recording every storey's drift at every step and printing the peaks.

Each side is a whole process (interpreter start with byte-compiled modules, imports, reading the record, building the model, the
analysis, the peaks), run alternately ``--repeat`` times (default 3); medians and their ratios are printed
(wall time, and on the next row the processes' CPU time, user + system, which a loaded machine moves less),
with the largest relative difference of the peak drifts (Newmark against OpenSees: the same discrete method,
they differ only by the start, 1e-5; FFT is the continuous response, a few per cent).

OpenSeesPy runs in a separate interpreter (``--opensees-python``, default ``/work/venv-ops/bin/python``; it
needs only ``openseespy`` and ``numpy``; not a project dependency).

Run: ``python benchmarks/bench_opensees_history.py [--sizes 100,1000] [--repeat 3]``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
RECORD = HERE.parent / "src" / "vedamp" / "data" / "ground_motions" / "RSN6_IMPVALL.I_I-ELC180.AT2"
VEDAMP = [sys.executable, "-c", "from vedamp.cli import main; main()"]

OPENSEES_SCRIPT = r'''
import json, re, sys
import numpy as np
import openseespy.opensees as ops

n, record, T = int(sys.argv[1]), sys.argv[2], float(sys.argv[3])
lines = open(record).read().splitlines()
head = next(i for i, line in enumerate(lines) if "NPTS" in line.upper())
dt = float(re.search(r"DT\s*=\s*([0-9.Ee+-]+)", lines[head], re.I).group(1))
ag = np.array(" ".join(lines[head + 1:]).split(), dtype=float) * 9.80665  # units of g
mass, k, k0, c0, b1, dampers = 5000.0, 2.6e6, 4.0e5, 4.0e4, 3000.0, 5
c0 *= 10.0 ** (-6.71 * (T - 12.0) / (135.0 + T - 12.0))  # WLF shift, alpha = 1: c0 a_T
ops.wipe()
ops.model("basic", "-ndm", 1, "-ndf", 1)
ops.node(0, 0.0)
ops.fix(0, 1)
for i in range(1, n + 1):
    ops.node(i, 0.0)
    ops.mass(i, mass)
ops.uniaxialMaterial("Elastic", 1, k)
ops.uniaxialMaterial("Elastic", 2, k0)
ops.uniaxialMaterial("Viscous", 3, c0, 1.0)
ele = 0
for s in range(1, n + 1):
    ele += 1
    ops.element("zeroLength", ele, s - 1, s, "-mat", 1, "-dir", 1)
    if s <= dampers:  # KsB: (k0 || c0) to a massless internal node, the inerter from it to the upper floor
        inner = n + s
        ops.node(inner, 0.0)
        ops.element("zeroLength", ele + 1, s - 1, inner, "-mat", 2, "-dir", 1)
        ops.element("zeroLength", ele + 2, s - 1, inner, "-mat", 3, "-dir", 1)
        ops.element("inerter", ele + 3, inner, s, "-dir", 1, "-inertance", b1)
        ele += 3
ops.timeSeries("Path", 1, "-dt", dt, "-values", *map(float, ag))
ops.pattern("UniformExcitation", 1, 1, "-accel", 1)
ops.constraints("Plain")
ops.numberer("RCM")
ops.system("BandGeneral")
ops.algorithm("Linear", "-factorOnce")
ops.integrator("Newmark", 0.5, 0.25)
ops.analysis("Transient")
peak = np.zeros(n)
history = np.zeros((len(ag), n)) if len(sys.argv) > 4 else None  # every drift at every step, to a .npy file
for step in range(1, len(ag)):
    if ops.analyze(1, dt) != 0:
        raise SystemExit(f"OpenSees failed at step {step}")
    u = np.array([ops.nodeDisp(i, 1) for i in range(1, n + 1)])
    drift = np.diff(u, prepend=0.0)
    np.maximum(peak, np.abs(drift), out=peak)
    if history is not None:
        history[step] = drift
if history is not None:
    np.save(sys.argv[4], history)
print(json.dumps({"drift": peak.tolist()}))
'''


def model_text(n: int) -> str:
    """A user's model file: ``n`` uniform storeys, KsB (α = 1) in the lowest five, 20 °C."""
    masses = ", ".join(["5000.0"] * n)
    stiffs = ", ".join(["2.6e6"] * n)
    return f"""[structure]
type = "shear_frame"
masses = [{masses}]
stiffnesses = [{stiffs}]

[materials.deltane350]
reference_temperature = 12.0
wlf = {{ C1 = 6.71, C2 = 135.0 }}

[[dampers]]
model = "KsB"
k0 = 4.0e5
c0 = 4.0e4
alpha = 1.0
b1 = 3000.0
material = "deltane350"
storeys = [1, 2, 3, 4, 5]

[analysis]
temperature = 20.0
"""


def run(cmd, env=None):
    """(wall time [s], CPU time [s], the peak drifts) of one whole process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    took = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(map(str, cmd[:4]))} ... failed: {proc.stderr[-2000:]}")
    out = json.loads(proc.stdout)
    return took, cpu, out["peak"]["drift"] if "peak" in out else out["drift"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="100,1000")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--opensees-python", default="/work/venv-ops/bin/python")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        # byte-compiled modules, as an installed package has them (PYTHONDONTWRITEBYTECODE would make every
        # vedamp process compile its modules from source): written to a cache outside the tree, one warm-up
        # run of each command before the timings
        env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
        env["PYTHONPYCACHEPREFIX"] = str(Path(tmp) / "pycache")
        script = Path(tmp) / "opensees_frame.py"
        script.write_text(OPENSEES_SCRIPT)
        print(f"{'storeys':>8} {'FFT [s]':>8} {'Newmark [s]':>12} {'OpenSees [s]':>13} {'FFT/OS':>7} {'NM/OS':>6} "
              f"{'peak drift diff NM/FFT vs OS':>29}")
        sizes = [int(v) for v in args.sizes.split(",")]
        first = sizes[0]
        for n in sizes:
            path = Path(tmp) / f"frame{n}.toml"
            path.write_text(model_text(n))
            common = ["history", str(path), "--record", str(RECORD), "--format", "json", "-q"]
            sides = {"fft": VEDAMP + common,
                     "newmark": VEDAMP + common + ["--method", "newmark", "--substeps", "1"],
                     "opensees": [args.opensees_python, str(script), str(n), str(RECORD), "20.0"]}
            times = {key: [] for key in sides}
            cpus = {key: [] for key in sides}
            peaks = {}
            if n == first:
                for cmd in sides.values():
                    run(cmd, env)
            for _ in range(args.repeat):  # interleaved: one of each in turn
                for key, cmd in sides.items():
                    took, cpu, peaks[key] = run(cmd, env)
                    times[key].append(took)
                    cpus[key].append(cpu)
            med = {key: statistics.median(v) for key, v in times.items()}
            cmed = {key: statistics.median(v) for key, v in cpus.items()}
            os_peak = peaks["opensees"]

            def diff(key):
                return max(abs(a - b) / abs(b) for a, b in zip(peaks[key], os_peak))

            print(f"{n:>8} {med['fft']:>8.3f} {med['newmark']:>12.3f} {med['opensees']:>13.3f} "
                  f"{med['fft'] / med['opensees']:>7.2f} {med['newmark'] / med['opensees']:>6.2f} "
                  f"{diff('newmark'):>14.1e} {diff('fft'):>14.1e}", flush=True)
            print(f"{'CPU':>8} {cmed['fft']:>8.3f} {cmed['newmark']:>12.3f} {cmed['opensees']:>13.3f} "
                  f"{cmed['fft'] / cmed['opensees']:>7.2f} {cmed['newmark'] / cmed['opensees']:>6.2f}", flush=True)
            print("         all wall times [s]: " + "; ".join(f"{k} " + ", ".join(f"{t:.2f}" for t in v)
                                                  for k, v in times.items()), flush=True)


if __name__ == "__main__":
    main()
