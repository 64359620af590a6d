"""Design objectives from the earthquake response: ``rms_drift`` and the record objectives.

They need more than the model — a ground-acceleration spectrum or records —
so they are built with it (:func:`response_objective`) rather than looked up
by name alone:

``rms_drift`` (m)
    ``max_i σ_Δi``: the largest RMS drift (storey drifts, or the model's drift
    pairs) of the stationary response to a ground-acceleration PSD ``S``,
    ``σ_Δi² = ∫_{−∞}^{∞} |ΔH_i(ω)|² S(ω) dω`` (:func:`vedamp.response.random.random_response`).
``peak_drift_history`` (m), ``peak_acceleration_history`` (m/s²), ``peak_damper_force_history`` (N)
    The largest peak drift, absolute floor acceleration or damper force of the
    response from rest to each record of a suite, over its duration plus
    ``extend`` seconds, summarised over the suite as ASCE 7 says (the mean for
    7 or more records, the largest for fewer; :func:`suite_rule`).

The record objectives do not integrate in time: each record's transform is
prepared once (:func:`vedamp.response.history.frequency_domain.prepare_record`,
what ``fft_response`` itself uses), and each design costs one batched solve of
``H(s)`` at the transform's frequencies per temperature, shared by the records
whose grids agree, and one inverse FFT per record (:func:`record_peaks`).

They are classes, not closures, so that ``--workers`` can send them to other
processes (the prepared transforms are remade there).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .objectives import Objective

__all__ = ["RmsDrift", "PeakDriftHistory", "RecordObjective", "PreparedSuite", "record_peaks", "suite_rule",
           "response_objective", "RESPONSE_OBJECTIVES", "RECORD_OBJECTIVES", "SUITE_MEAN_FROM"]

#: The objectives this module builds.
RESPONSE_OBJECTIVES = ("rms_drift", "peak_drift_history", "peak_acceleration_history", "peak_damper_force_history")


@dataclass(frozen=True, eq=False)
class RmsDrift:
    """``max_i σ_Δi`` (m) under a ground-acceleration PSD.

    Parameters
    ----------
    spectrum : vedamp.response.random.GroundSpectrum
    """

    spectrum: object

    def __call__(self, model, temperature=None) -> float:
        from ..response.random import random_response

        return float(np.max(random_response(model, self.spectrum, temperature).rms["drift"]))


#: The record objectives: name -> (the quantity of :func:`record_peaks`, units, what it is).
RECORD_OBJECTIVES = {
    "peak_drift_history": ("drift", "m", "peak drift"),
    "peak_acceleration_history": ("absolute_acceleration", "m/s^2", "peak absolute floor acceleration"),
    "peak_damper_force_history": ("damper_force", "N", "peak damper force"),
}

#: A suite of at least this many records is summarised by the mean of the records' peaks, a smaller one by
#: their maximum (ASCE 7-22 §16.1.4 and §18.2.4.3: seven or more ground motions, the mean; fewer, the largest).
SUITE_MEAN_FROM = 7


def suite_rule(count: int) -> str:
    """``"mean"`` for :data:`SUITE_MEAN_FROM` or more records, else ``"max"`` (ASCE 7)."""
    return "mean" if int(count) >= SUITE_MEAN_FROM else "max"


def _oversampling_for(quantity: str, model, record, padded: int) -> int:
    """Output step ``dt/R`` of a design objective: drifts are refined between samples by a parabola (R = 1:
    5e-5 on the paper's frame), accelerations and forces keep their largest sample (R chosen as
    :func:`~vedamp.response.history.frequency_domain.oversampling` does, for 0.05 %)."""
    if quantity in _DRIFTS:
        return 1
    from ..response.history.frequency_domain import oversampling

    return oversampling(model, record.dt, padded, interpolated=True)[0]


#: The quantities of :func:`record_peaks` formed from the storey drifts (refined between samples).
_DRIFTS = ("drift", "drift_ratio")

#: Records are padded to this many times their window, as ``fft_response`` pads them.  Less padding solves fewer
#: frequencies but raises σ, and what the transform leaves out (above the record's Nyquist frequency, above the
#: drifts' band) comes back multiplied by ``e^{σt}`` at the window's end: on the paper's frame (KsB, c0 = 1e3 at
#: 40 °C, 8 s of El Centro) the peak drift was 6e-5 off at 2, 3e-4 at 1.5, 1.6e-4 at 1.25 (6 s, α = 0.5).
DESIGN_PADDING = 2.0


class PreparedSuite:
    """Records prepared once for many models: the transform of each on a frequency grid shared by records of
    one time step (padded to the longest of them), so that a model is solved once per grid and temperature.

    Parameters
    ----------
    records : sequence of GroundMotion
    extend : float
        Seconds of quiet after each record, s.
    model : Model
        Chooses the output step of accelerations and forces (its highest natural frequency).
    quantities : sequence of str
        Of :func:`record_peaks`.
    """

    def __init__(self, records, extend, model, quantities, drift_band: float | None = None):
        from ..response.history.frequency_domain import padded_length, prepare_record

        self.records = tuple(records)
        self.drift_band = drift_band
        least = [padded_length(rec.steps_with(extend), DESIGN_PADDING) for rec in self.records]
        # one period T_p for every record when their steps allow it (then every grid is a prefix of the finest)
        period = max(n * rec.dt for n, rec in zip(least, self.records))
        padded = []
        for n, rec in zip(least, self.records):
            m = int(round(period / rec.dt))
            padded.append(m if m >= n and abs(m * rec.dt - period) <= 1e-9 * period else None)
        if any(m is None for m in padded):  # else records of one step share the longest's length
            by_dt: dict = {}
            for n, rec in zip(least, self.records):
                by_dt[rec.dt] = max(by_dt.get(rec.dt, 0), n)
            padded = [by_dt[rec.dt] for rec in self.records]
        self.prepared: dict = {}  # (quantity, record index) -> PreparedRecord
        for q in quantities:
            for k, rec in enumerate(self.records):
                R = _oversampling_for(q, model, rec, padded[k])
                self.prepared[(q, k)] = prepare_record(rec, R, extend, padded[k])
        self.quantities = tuple(quantities)

    def grids(self, quantity: str):
        """``{key: [record indices]}``: the records of ``quantity`` whose frequencies are prefixes of one grid
        (the same period ``T_p``, hence the same σ and spacing), the longest first."""
        out: dict = {}
        for k in range(len(self.records)):
            p = self.prepared[(quantity, k)]
            out.setdefault(round(p.padded * p.record.dt / p.oversampling, 9) if quantity in _DRIFTS else p.key,
                           []).append(k)
        for members in out.values():
            members.sort(key=lambda k: -self.prepared[(quantity, k)].frequencies)
        return out


def record_peaks(model, suite: PreparedSuite, temperatures, quantities=None) -> dict:
    """The peaks of the response of ``model`` from rest to every record of ``suite``, at each temperature.

    Per temperature and frequency grid, ``H(s) = −D(s)⁻¹ M r`` solved through the point-solve kernel below twice
    the highest undamped frequency and interpolated above it where that equals the solves to rounding
    (:func:`~vedamp.response.history.frequency_domain.grid_transfer`, as ``fft_response`` does), then per record and output the inverse transform of ``T(s) U(s)``
    (:meth:`~vedamp.response.history.frequency_domain.PreparedRecord.response`): the same computation as
    :func:`~vedamp.response.history.frequency_domain.fft_response`, restricted to the outputs asked.

    Parameters
    ----------
    model : Model
    suite : PreparedSuite
    temperatures : sequence of float or None
        °C.
    quantities : sequence of str, optional
        ``"drift"`` (largest ``|q_j − q_i|`` over the drift pairs and the window, m, refined between
        samples), ``"drift_ratio"`` (the same of each drift over its storey height, ``structure.heights``,
        dimensionless), ``"absolute_acceleration"`` (largest absolute floor acceleration, m/s²),
        ``"damper_force"`` (largest damper force, N); by default the suite's.

    Returns
    -------
    dict
        ``{quantity: ndarray (T, records)}``.
    """
    from ..response.history.frequency_domain import damper_parts, grid_transfer, shared_networks
    from ..response.history.result import refined_peak

    quantities = suite.quantities if quantities is None else tuple(quantities)
    temps = list(temperatures)
    st = model.structure
    r = st.ground_influence
    out = {q: np.zeros((len(temps), len(suite.records))) for q in quantities}
    for i, T in enumerate(temps):
        T = model.resolve_temperature(T)
        solved: dict = {}
        parts = None
        for q in quantities:
            for key, members in suite.grids(q).items():
                s = suite.prepared[(q, members[0])].s
                F = len(s)
                if q == "drift" and suite.drift_band is not None:  # drifts above the band: below rounding
                    F = min(F, max(2, int(np.searchsorted(s.imag, suite.drift_band, side="right"))))
                if solved.get(key, (0, None))[0] < F:
                    solved[key] = (F, grid_transfer(model, s[:F], T))
                H = solved[key][1]
                if q in _DRIFTS:
                    if q == "drift_ratio" and st.heights is None:
                        raise InputError("constraint", "drift_ratio needs the storey heights: give "
                                                       "structure.heights (m, one per storey)")
                    D = st.signed_drifts_of(H[:, :F].T).T  # (P, F)
                    for k in members:  # each record's frequencies are a prefix of the grid's
                        prep = suite.prepared[(q, k)]
                        Fk = min(F, prep.frequencies)
                        y, _ = prep.band_limited(D[:, :Fk] * prep.U[None, :Fk], Fk)
                        peaks = refined_peak(y, True)[0]  # per drift pair, m
                        if q == "drift_ratio":
                            peaks = st.drift_ratios_of(peaks)
                        out[q][i, k] = float(np.max(peaks))
                    continue
                elif q == "absolute_acceleration":
                    Tr, feed, smooth = H * (s**2)[None, :] + r[:, None], True, False
                elif q == "damper_deformation":
                    if parts is None:
                        parts = damper_parts(model, T)
                    if not parts:
                        raise InputError("constraint", "stroke: the model has no dampers")
                    Tr, feed, smooth = np.array([e @ H for _, _, e in parts]), False, True
                elif q == "damper_force":
                    if parts is None:
                        parts = damper_parts(model, T)
                    if not parts:
                        raise InputError("objective", "peak_damper_force_history: the model has no dampers")
                    Tr = np.empty((len(parts), len(s)), dtype=complex)
                    for net, shift, cols in shared_networks(parts):  # a group's B(s) evaluated once
                        Tr[cols] = (np.array([parts[j][2] for j in cols]) @ H) * net(s, shift)[None, :]
                    feed, smooth = True, False
                else:
                    raise InputError("quantity", f"unknown quantity {q!r}")
                for k in members:
                    y = suite.prepared[(q, k)].response(Tr, feedthrough=feed)
                    out[q][i, k] = float(np.max(refined_peak(y, smooth)[0]))
    return out


#: The drifts' band is :data:`DRIFT_BAND_FACTOR` times the highest undamped natural frequency of the structure
#: (drift transfers fall like ω⁻⁴ above it: the drifts of a rigid-body motion are zero).  On the paper's frame
#: under El Centro the band moves the peak drifts by at most 6e-5 at 3 (8e-4 for a lightly damped design,
#: c0 = 1e3 at 40 °C, under its first 8 s), 9e-7 at 4 (k0 5e4…5e6 N/m, c0 1e3…2e5 N·s/m).
DRIFT_BAND_FACTOR = 4.0
#: Largest relative change of a peak drift the band may make, measured on the first design.
DRIFT_BAND_TOLERANCE = 1e-5


def drift_band(model, suite: PreparedSuite, temperatures):
    """The frequency above which the drifts' transfer is not solved (rad/s), or None (every frequency).

    :data:`DRIFT_BAND_FACTOR` × the highest undamped frequency, kept only when on ``model`` (the first design)
    it changes no record's peak drift at ``temperatures`` by more than :data:`DRIFT_BAND_TOLERANCE`.
    """
    from ..response.history.frequency_domain import highest_frequency

    band = DRIFT_BAND_FACTOR * highest_frequency(model)
    if all(band >= suite.prepared[("drift", k)].s[-1].imag for k in range(len(suite.records))):
        return None
    temps = list(temperatures)
    full = record_peaks(model, suite, temps, ("drift",))["drift"]
    suite.drift_band = band
    try:
        cut = record_peaks(model, suite, temps, ("drift",))["drift"]
    finally:
        suite.drift_band = None
    with np.errstate(all="ignore"):
        change = np.abs(cut / full - 1.0)
    return band if np.all(np.isfinite(change)) and np.max(change) <= DRIFT_BAND_TOLERANCE else None


class RecordObjective:
    """The peak of one output under a suite of records, summarised over the suite (ASCE 7: the mean of 7 or
    more records, else the largest), at each temperature.

    ``fft`` (the default) prepares each record's transform once (on the first call, in the process that
    calls it) and per model solves ``H(s)`` at the transform's frequencies; ``newmark`` integrates each
    record in time (:func:`vedamp.time_history`), slowly, as a check.

    Parameters
    ----------
    records : sequence of GroundMotion
    quantity : str
        ``"drift"`` (m), ``"absolute_acceleration"`` (m/s²) or ``"damper_force"`` (N).
    method : {"fft", "newmark"}
    extend : float
        Seconds of quiet after each record, s.
    """

    def __init__(self, records, quantity: str = "drift", method: str = "fft", extend: float = 0.0):
        self.records = tuple(records)
        self.quantity = quantity
        self.method = method
        self.extend = float(extend)
        self.rule = suite_rule(len(self.records))
        self._suite = None

    def __getstate__(self):  # the prepared transforms are remade where the objective is used
        state = dict(self.__dict__)
        state["_suite"] = None
        return state

    def suite(self, model, temperatures=(None,)) -> PreparedSuite:
        """The prepared records (made on first use, with ``model`` choosing the output step and the drifts'
        band, see :func:`drift_band`)."""
        if self._suite is None:
            suite = PreparedSuite(self.records, self.extend, model, (self.quantity,))
            if self.quantity == "drift":
                suite.drift_band = drift_band(model, suite, temperatures)
            self._suite = suite
        return self._suite

    def per_record(self, model, temperatures) -> np.ndarray:
        """The peak under each record at each temperature, shape (T, records)."""
        if self.method == "fft":
            temps = list(temperatures)
            return record_peaks(model, self.suite(model, temps), temps, (self.quantity,))[self.quantity]
        from ..response.history import time_history

        out = np.zeros((len(list(temperatures)), len(self.records)))
        for i, T in enumerate(temperatures):
            for k, rec in enumerate(self.records):
                peaks = time_history(model, rec, T, method=self.method, extend=self.extend).peaks
                out[i, k] = float(np.max(peaks[self.quantity]))
        return out

    def batched(self, model, temperatures) -> np.ndarray:
        """The suite's summary (mean or max over the records) at each temperature, shape (T,)."""
        values = self.per_record(model, temperatures)
        return values.mean(axis=1) if self.rule == "mean" else values.max(axis=1)

    def __call__(self, model, temperature=None) -> float:
        return float(self.batched(model, [temperature])[0])


class PeakDriftHistory(RecordObjective):
    """``max_i max_t |Δ_i(t)|`` (m) under a ground-motion record (a suite of one).

    Parameters
    ----------
    record : vedamp.response.history.GroundMotion
    method : {"fft", "newmark"}
    extend : float
        Seconds of quiet after the record, s.
    """

    def __init__(self, record, method: str = "fft", extend: float = 0.0):
        super().__init__((record,), "drift", method, extend)
        self.record = record


def response_objective(name: str, *, spectrum=None, record=None, records=None, method: str = "fft",
                       extend: float = 0.0, field: str = "objective") -> Objective:
    """The objective ``name`` (one of :data:`RESPONSE_OBJECTIVES`) with its spectrum or records.

    Parameters
    ----------
    name : str
    spectrum : GroundSpectrum, optional
        Of ``rms_drift``.
    record : GroundMotion, optional
        One record (a suite of one).
    records : sequence of GroundMotion, optional
        A suite: each objective of :data:`RECORD_OBJECTIVES` is the mean of its records' peaks for seven or
        more records, their maximum for fewer (:func:`suite_rule`).
    method : {"fft", "newmark"}
    extend : float
        s.

    Raises
    ------
    InputError
        ``rms_drift`` without a spectrum, a record objective without a record.
    """
    if name == "rms_drift":
        if spectrum is None:
            raise InputError(field, "rms_drift needs a ground-acceleration spectrum (--spectrum kanai-tajimi|"
                                    "clough-penzien with --omega-g, --zeta-g and --S0)")
        fn = RmsDrift(spectrum)
        return Objective(name, fn, "m", f"max_i RMS drift under {spectrum.describe()} (m)")
    if name in RECORD_OBJECTIVES:
        suite = list(records or ()) + ([record] if record is not None else [])
        if not suite:
            raise InputError(field, f"{name} needs a ground-motion record (--record FILE, repeatable)")
        quantity, units, what = RECORD_OBJECTIVES[name]
        fn = (PeakDriftHistory(suite[0], method, float(extend)) if len(suite) == 1 and quantity == "drift"
              else RecordObjective(suite, quantity, method, float(extend)))
        names = suite[0].name if len(suite) == 1 else f"{len(suite)} records ({fn.rule} over them)"
        return Objective(name, fn, units, f"{what} under {names} ({method}) ({units})", fn.batched)
    raise InputError(field, f"{name!r} is not a response objective; expected one of {', '.join(RESPONSE_OBJECTIVES)}")
