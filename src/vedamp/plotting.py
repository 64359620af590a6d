"""Figures of sweeps and studies (matplotlib, imported only when a figure is made)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_sweep", "save_figure", "LABELS"]

#: Axis labels with units for the columns of a sweep table.
LABELS = {
    "temperature": "temperature T [°C]",
    "omega_1": r"natural frequency $\omega_1$ [rad/s]",
    "omega_2": r"natural frequency $\omega_2$ [rad/s]",
    "damping_ratio_1": r"damping ratio $\gamma_1$ [–]",
    "damping_ratio_2": r"damping ratio $\gamma_2$ [–]",
    "sum_of_drifts": r"sum of drifts $S_m(\omega_1)$ [s²]",
    "dampers[1].b1": r"inertance $b_1$ [kg]",
    "b1": r"inertance $b_1$ [kg]",
    "dampers[1].alpha": r"fractional order $\alpha$ [–]",
    "alpha": r"fractional order $\alpha$ [–]",
    "dampers[1].c0": r"damping parameter $c_0$ [N·s$^\alpha$/m]",
    "c0": r"damping parameter $c_0$ [N·s$^\alpha$/m]",
    "dampers[1].k0": r"stiffness $k_0$ [N/m]",
    "k0": r"stiffness $k_0$ [N/m]",
}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def label(name: str) -> str:
    """Axis label of a column (its name when no unit is known)."""
    return LABELS.get(name, name)


def save_figure(fig, path) -> list[Path]:
    """Save ``fig`` to ``path``; a path without a suffix gets both ``.png`` and ``.svg``.

    Returns
    -------
    list of Path
        The files written.
    """
    path = Path(path)
    targets = [path] if path.suffix else [path.with_suffix(".png"), path.with_suffix(".svg")]
    for target in targets:
        fig.savefig(target, dpi=150, bbox_inches="tight")
    return targets


def plot_sweep(result, path=None, x=None, quantities=("omega_1", "sum_of_drifts", "damping_ratio_1",
                                                         "damping_ratio_2"), title=None):
    """Plot columns of a sweep table against one of its parameters.

    Parameters
    ----------
    result : SweepResult
    path : str or Path, optional
        Where to save the figure (``.png``, ``.svg``, ``.pdf`` …).
    x : str, optional
        The column on the horizontal axis; by default the parameter (or
        temperature) with the most distinct values.  Every combination of the
        other parameters gets its own line.
    quantities : sequence of str
        Columns to plot, one panel each (those missing are skipped).
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _pyplot()
    keys = [*result.parameters, "temperature"]
    if x is None:
        x = max(keys, key=lambda k: len(np.unique(result.column(k))))
    others = [k for k in keys if k != x and len(np.unique(result.column(k))) > 1]
    quantities = [q for q in quantities if q in result.columns]
    ncols = 2 if len(quantities) > 1 else 1
    nrows = int(np.ceil(len(quantities) / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(6.0 * ncols, 3.6 * nrows), squeeze=False)
    groups = {}
    if others:
        key_cols = np.column_stack([result.column(k) for k in others])
        for i, row in enumerate(key_cols):
            groups.setdefault(tuple(row), []).append(i)
    else:
        groups[()] = list(range(len(result)))
    xs = result.column(x)
    for ax, q in zip(axes.flat, quantities):
        ys = result.column(q)
        for key, rows in groups.items():
            rows = np.array(rows)
            order = np.argsort(xs[rows])
            name = ", ".join(f"{k} = {v:g}" for k, v in zip(others, key)) or None
            ax.plot(xs[rows][order], ys[rows][order], marker="." if len(rows) < 30 else None, label=name)
        ax.set_xlabel(label(x))
        ax.set_ylabel(label(q))
        if q.startswith("damping_ratio") or q == "sum_of_drifts":
            if np.all(ys > 0):
                ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
        if others and len(groups) <= 12:
            ax.legend(fontsize="small")
    for ax in list(axes.flat)[len(quantities):]:
        ax.set_visible(False)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    if path is not None:
        save_figure(fig, path)
    return fig
