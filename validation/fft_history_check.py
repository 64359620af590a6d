"""Validation: which peak drifts of tall frames are right, FFT's or Newmark's? (issue 22, item 4)

The frames of ``benchmarks/bench_opensees_history.py`` (uniform storeys of 5000 kg and 2.6e6 N/m, no inherent
damping, α = 1 KsB dampers k0 = 4e5 N/m, c0 = 4e4 N·s/m at 12 °C with Deltane 350's WLF, b1 = 3000 kg in the
lowest five storeys, 20 °C) under El Centro (PEER RSN6, 5372 samples at 0.01 s).  A 1000-storey frame has a
first period of about 175 s against the 54 s record, and all but its lowest modes are almost undamped: if the
FFT method wrapped the free vibration after the record back onto its start, or Newmark's period error at the
record's step spoiled the upper modes, it shows here.

The reference is independent of vedamp: the exact state space of the same model, assembled by hand
(``validation/exact_frame.py``), the record piecewise linear between its samples, integrated exactly (matrix
exponential of the augmented system), drifts at ``dt/S`` with the peaks refined by a parabola.  Compared with
it: ``vedamp history`` by FFT (the default), by Newmark at the record's step and at ``dt/4``, ``dt/16``
(``--substeps``), and OpenSeesPy's Newmark at the record's step (the bench's script, in its own interpreter;
skipped if ``--opensees-python`` does not exist).  Printed per size: peak drifts (mm) of some storeys, the
largest relative peak difference against the exact one over all storeys, and the relative L2 difference of the
whole drift history (all storeys, at the record's samples; and the largest per storey).

Run from the repository (1000 storeys takes a few minutes, most of it the exact reference and OpenSees):

    python validation/fft_history_check.py [--sizes 100,1000] [--substeps-exact 4]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "benchmarks"))

from exact_frame import Frame, exact_drifts  # noqa: E402
from bench_opensees_history import OPENSEES_SCRIPT, RECORD, model_text  # noqa: E402

TEMPERATURE = 20.0
NEWMARK_SUBSTEPS = (1, 4, 16)


def vedamp_runs(path: Path, record):
    """``{label: (peak drifts (n,), drifts at the record's samples (N, n))}`` of vedamp's methods."""
    import vedamp
    from vedamp import limits
    from vedamp.response.history import time_history

    # Newmark at dt/16 keeps 85 937 steps of a 1000-storey frame (2.6 GiB): above the library's 2 GiB budget,
    # raised here for this one check
    limits.MEMORY_BUDGET_BYTES = max(limits.MEMORY_BUDGET_BYTES, 4 * 2**30)

    model = vedamp.load_model(str(path))
    runs = {"FFT": {"method": "fft"}}
    runs.update({("Newmark dt" if s == 1 else f"Newmark dt/{s}"): {"method": "newmark", "substeps": s}
                 for s in NEWMARK_SUBSTEPS})
    out = {}
    for label, options in runs.items():
        result = time_history(model, record, TEMPERATURE, **options)
        drift = result.drift
        step = (drift.shape[0] - 1) // (record.npts - 1)
        peak = np.asarray(result.peaks["drift"], dtype=float)
        out[label] = (peak.reshape(peak.shape[0], -1)[:, 0], drift[::step])
    return out


def opensees_run(python: str, n: int, tmp: Path):
    """OpenSees' (peak drifts, drift history) by the bench's script, or None without OpenSeesPy."""
    if not Path(python).exists():
        return None
    script = tmp / "opensees_frame.py"
    script.write_text(OPENSEES_SCRIPT)
    history = tmp / f"opensees{n}.npy"
    proc = subprocess.run([python, str(script), str(n), str(RECORD), str(TEMPERATURE), str(history)],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"OpenSees failed: {proc.stderr[-2000:]}")
    import json

    return np.asarray(json.loads(proc.stdout)["drift"]), np.load(history)


def table(n: int, exact, runs) -> str:
    """The comparison of one size as Markdown."""
    labels = list(runs)
    rel = {k: np.abs(p - exact.peak) / exact.peak for k, (p, _) in runs.items()}
    shown = {1, 5, 6, n // 4, n // 2, 3 * n // 4, n}
    shown |= {int(np.argmax(rel[k])) + 1 for k in labels}
    shown = sorted(s for s in shown if 1 <= s <= n)
    lines = [f"**{n} storeys** (exact: {exact.substeps} points per step and a parabola)", "",
             "| storey | exact [mm] | " + " | ".join(f"{k} [mm]" for k in labels) + " |",
             "|---:|---:|" + "---:|" * len(labels)]
    for s in shown:
        lines.append(f"| {s} | {1e3 * exact.peak[s - 1]:.3f} | "
                     + " | ".join(f"{1e3 * runs[k][0][s - 1]:.3f}" for k in labels) + " |")
    lines.append("| largest rel. peak diff. (storey) | – | "
                 + " | ".join(f"{rel[k].max():.1e} ({int(np.argmax(rel[k])) + 1})" for k in labels) + " |")
    ref = exact.drift
    whole = {k: np.linalg.norm(h - ref) / np.linalg.norm(ref) for k, (_, h) in runs.items()}
    per = {k: np.max(np.linalg.norm(h - ref, axis=0) / np.linalg.norm(ref, axis=0)) for k, (_, h) in runs.items()}
    lines.append("| rel. L2 diff., whole history | – | " + " | ".join(f"{whole[k]:.1e}" for k in labels) + " |")
    lines.append("| rel. L2 diff., worst storey | – | " + " | ".join(f"{per[k]:.1e}" for k in labels) + " |")
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="100,1000")
    parser.add_argument("--substeps-exact", type=int, default=4, help="points per record step of the reference")
    parser.add_argument("--opensees-python", default="/work/venv-ops/bin/python")
    args = parser.parse_args(argv)
    from vedamp.response.history import read_record

    record = read_record(str(RECORD))
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for n in (int(v) for v in args.sizes.split(",")):
            path = tmp / f"frame{n}.toml"
            path.write_text(model_text(n))
            exact = exact_drifts(Frame(n), record.acceleration, record.dt, TEMPERATURE, args.substeps_exact)
            runs = vedamp_runs(path, record)
            ops = opensees_run(args.opensees_python, n, tmp)
            if ops is not None:
                runs["OpenSees"] = ops
            print(table(n, exact, runs), end="\n\n", flush=True)


if __name__ == "__main__":
    main()
