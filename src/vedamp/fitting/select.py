"""Model selection: candidates of increasing complexity compared by the Bayesian information criterion.

``BIC = N ln(RSS/N) + k ln N`` with ``N`` the number of residuals (two per
data point: storage and loss, in log10), ``RSS`` their sum of squares and ``k``
the number of unknowns (model and shift law).  The smallest BIC wins: each
extra unknown must lower ``N ln RSS`` by more than ``ln N`` (about 6 for the
210-point DMA set) to be worth it.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..results import Result
from .fit import fit

__all__ = ["select", "SelectionResult", "CANDIDATES"]

#: The candidates, simplest first: (label, keyword arguments of :func:`~vedamp.fitting.fit`).
CANDIDATES = (("K", {"model": "K"}), ("FZ", {"model": "FZ"}),
              *((f"B{n}", {"branches": n}) for n in range(1, 5)))


@dataclass(frozen=True, repr=False, eq=False)
class SelectionResult(Result):
    """The candidates' fits and the one chosen.

    Attributes
    ----------
    fits : list of FitResult
        One per candidate, in the order of :data:`CANDIDATES`.
    chosen : FitResult
        The one with the smallest BIC (the simpler one on a tie).
    """

    fits: list
    chosen: object

    def table_columns(self):
        return ["model", "n_parameters", "rms_storage", "rms_loss", "rms_total", "bic", "delta_bic", "chosen"]

    def table_rows(self):
        best = self.chosen.bic
        return [[f.model, f.n_parameters, f.rms["storage"], f.rms["loss"], f.rms["total"], f.bic, f.bic - best,
                 f is self.chosen] for f in self.fits]

    def summary(self):
        return f"{len(self.fits)} candidates; BIC chooses {self.chosen.model} (rms log10 {self.chosen.rms['total']:.4f})"

    def table(self) -> str:
        """The comparison as text."""
        lines = ["model selection by BIC = N ln(RSS/N) + k ln N "
                 f"(N = {2 * len(self.chosen.data)} residuals, k unknowns)",
                 f"{'model':<6} {'k':>3} {'rms storage':>12} {'rms loss':>10} {'rms total':>10} {'BIC':>10} "
                 f"{'ΔBIC':>9}"]
        for row in self.table_rows():
            m, k, rs, rl, rt, b, db, chosen = row
            lines.append(f"{m:<6} {k:>3} {rs:>12.4f} {rl:>10.4f} {rt:>10.4f} {b:>10.1f} {db:>9.1f}"
                         + ("  <- chosen" if chosen else ""))
        return "\n".join(lines)

    def to_list(self) -> list:
        """The table as JSON-ready dicts."""
        return [dict(zip(self.table_columns(), row)) for row in self.table_rows()]

    def plot(self, path=None, **kwargs):
        """The chosen fit's figure (:meth:`FitResult.plot`)."""
        return self.chosen.plot(path, **kwargs)


def select(data, *, shift="wlf", reference_temperature=None, seed=0, candidates=CANDIDATES) -> SelectionResult:
    """Fit every candidate (K, FZ, 1–4 branches) and choose the smallest BIC.

    Parameters
    ----------
    data : ModulusData
    shift, reference_temperature, seed
        As for :func:`~vedamp.fitting.fit`, the same for every candidate.
    candidates : sequence of (str, dict)
        Labels and keyword arguments of :func:`~vedamp.fitting.fit`.
    """
    fits = [fit(data, shift=shift, reference_temperature=reference_temperature, seed=seed, **kw)
            for _, kw in candidates]
    chosen = min(fits, key=lambda f: f.bic)  # min keeps the first (simplest) on a tie
    return SelectionResult(fits, chosen)
