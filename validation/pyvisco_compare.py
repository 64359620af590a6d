"""Compare vedamp's fit of the pyvisco DMA sample set with pyvisco's Prony-series fit.

pyvisco (https://github.com/NREL/pyvisco, BSD-3) builds a master curve from free shift factors
(pairwise overlap of neighbouring sets), fits a Prony series with one term per decade
(generalized Maxwell: E_inf + sum of E_0 alpha_i (i omega tau_i)/(1 + i omega tau_i)) and fits a
WLF law to the shift factors afterwards.  Here its fitted model is recomputed at every data point
(each point's own frequency and its set's temperature), once with its free shift factors and once
with its WLF law, and scored like vedamp: rms over all points of log10(model/data), storage and
loss together (and each alone).  vedamp's fits (WLF jointly, and free shifts) are scored on the
same points.

pyvisco is not a dependency of vedamp: `pip install pyvisco` (it pulls in pandas, ipywidgets …)
into a separate environment to run this script.

Run:  python validation/pyvisco_compare.py [--data FILE] [--reference-temperature 25]
"""

from __future__ import annotations

import argparse
from pathlib import Path
import math
import time
import warnings

import numpy as np

DEFAULT = str(Path(__file__).resolve().parents[1] / "tests" / "data" / "dma" / "freq_user_raw.csv")


def rms(model_stor, model_loss, stor, loss):
    """rms of log10(model/data): (storage, loss, total)."""
    rs = np.log10(model_stor / stor)
    rl = np.log10(model_loss / loss)
    return (math.sqrt(np.mean(rs ** 2)), math.sqrt(np.mean(rl ** 2)),
            math.sqrt(np.mean(np.concatenate([rs, rl]) ** 2)))


def prony_modulus(prony, omega):
    """pyvisco's generalized Maxwell model (its calc_GMaxw formula) at angular frequencies ``omega``."""
    e0 = prony["E_0"]
    alpha = prony["df_terms"]["alpha_i"].values
    tau = prony["df_terms"]["tau_i"].values
    a = omega[None, :] * tau[:, None]
    a2 = a ** 2
    stor = e0 * (1 - alpha.sum()) + (e0 * alpha) @ (a2 / (1 + a2))
    loss = (e0 * alpha) @ (a / (1 + a2))
    return stor, loss


def run_pyvisco(path, ref_t, opt):
    from pyvisco import load, master, prony, shift

    df_raw, _, _ = load.user_raw(load.file(path), "freq", "E")
    df_aT, _ = master.get_aT(df_raw, ref_t)
    df_master = master.get_curve(df_raw, df_aT, ref_t)
    df_master = master.smooth(df_master, win=1)  # pyvisco adds its *_filt columns here (win=1: no smoothing)
    df_dis = prony.discretize(df_master)
    series, _ = prony.fit(df_dis, df_master, opt=opt)
    wlf = shift.fit_WLF(df_master.RefT, df_aT)
    c1, c2 = float(wlf["C1"].iloc[0]), float(wlf["C2"].iloc[0])
    # the model at each data point: reduced frequency f * 10^log_aT (pyvisco's get_curve convention)
    t_round = df_raw["T_round"].values
    log_free = np.array([df_aT.loc[df_aT["T"] == t, "log_aT"].values[0] for t in t_round])
    log_wlf = shift.WLF(t_round, ref_t, c1, c2)
    omega = 2 * np.pi * df_raw["f_set"].values
    stor, loss = df_raw["E_stor"].values, df_raw["E_loss"].values  # MPa, as the file
    out = {}
    for label, la in (("free", log_free), ("wlf", log_wlf)):
        ms, ml = prony_modulus(series, omega * 10.0 ** la)
        out[label] = rms(ms, ml, stor, loss)
    return out, len(series["df_terms"]), (c1, c2)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=DEFAULT)
    ap.add_argument("--reference-temperature", type=float, default=25.0,
                    help="T0 in °C (pyvisco needs one of its rounded set temperatures)")
    a = ap.parse_args()
    from vedamp.fitting import fit, read_data

    rows = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for opt in (False, True):
            t = time.perf_counter()
            scores, n_terms, (c1, c2) = run_pyvisco(a.data, a.reference_temperature, opt)
            dt = time.perf_counter() - t
            how = "least squares on the master curve (opt=True)" if opt else "collocation (opt=False)"
            tag = f"pyvisco, {n_terms}-term Prony by {how}"
            # unknowns: the n_terms weights alpha_i (tau_i fixed one per decade) and the shift law
            rows.append((f"{tag}, its free shifts", n_terms + 20, *scores["free"], dt, ""))
            rows.append((f"{tag}, its WLF fit", n_terms + 2, *scores["wlf"], dt, f"C1 {c1:.4g}, C2 {c2:.4g}"))
    d = read_data(a.data)
    for kw, label in ((dict(branches=2), "vedamp --branches 2, WLF jointly"),
                      (dict(branches=2, shift="free"), "vedamp --branches 2 --shift free"),
                      (dict(branches=3), "vedamp --branches 3, WLF jointly"),
                      (dict(branches=4), "vedamp --branches 4, WLF jointly"),
                      (dict(branches=4, shift="free"), "vedamp --branches 4 --shift free")):
        t = time.perf_counter()
        r = fit(d, reference_temperature=a.reference_temperature, **kw)
        dt = time.perf_counter() - t
        note = f"C1 {r.wlf['C1']:.4g}, C2 {r.wlf['C2']:.4g}" if r.law.name == "wlf" else ""
        rows.append((label, r.n_parameters, r.rms["storage"], r.rms["loss"], r.rms["total"], dt, note))
    print(f"data: {a.data}, {len(d)} points at {d.n_sets} temperatures, T0 = {a.reference_temperature:g} °C")
    print("rms of log10(model/data) in decades, recomputed at every data point\n")
    print("| fit | unknowns | storage | loss | total | seconds | shift law |")
    print("|---|---|---|---|---|---|---|")
    for label, k, s, l, tot, dt, note in rows:
        print(f"| {label} | {k} | {s:.3f} | {l:.3f} | {tot:.3f} | {dt:.1f} | {note} |")


if __name__ == "__main__":
    main()
