"""The result of a time history: :class:`HistoryResult`, and its figures.

A :class:`HistoryResult` wraps the :class:`~vedamp.response.history.raw.RawHistory` a
method returned with what is needed to interpret it (drift pairs, influence
vector, ``M r`` for the base shear, the record's name and step): drifts,
absolute accelerations, base shear, peaks and their times, the contract's
JSON and CSV, a table and the pictures an engineer looks at first.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...results import Result
from ...io.records import G
from ...model.structure import drift_ratios, signed_drifts

__all__ = ["refined_peak", "HistoryResult", "plot_histories", "plot_envelopes", "plot_load"]


@dataclass(frozen=True, repr=False)
class HistoryResult(Result):
    """Response of a model from rest to a ground-motion record at one temperature.

    Attributes
    ----------
    raw : RawHistory
        The arrays of the method (time axis first).
    temperature : float or None
        °C (None: every material at its reference temperature).
    record_name : str
    record_dt : float
        s.
    record_npts : int
    record_pga : float
        m/s².
    drift_pairs : ndarray of int, shape (P, 2)
        DOF pairs ``(i, j)`` (1-based, 0 the ground): drift ``q_j − q_i``.
    influence : ndarray, shape (n,)
        ``r``: absolute acceleration ``q̈ + r a_g``.
    mass_influence : ndarray, shape (n,)
        ``M r``: base shear ``V = −(M r)ᵀ a_abs`` (for a shear frame ``−Σ m_i a_abs,i``, the first storey's
        shear force).
    window : float
        End of the time window over which peaks are taken, s (the record's
        duration plus ``extend``).
    info : object, optional
        The method's own account (:class:`~vedamp.response.history.frequency_domain.FFTInfo`).
    damper_labels : tuple of str
        One per damper: ``dampers[g] i-j``.
    mass, stiffness, damping : ndarray or sparse, optional
        The structure's ``M``, ``K`` and ``C`` (None: undamped), for the energy balance (:attr:`energy`).
    damper_location : ndarray, shape (n, p), optional
        Location vectors of the dampers (``δ = Eᵀ u``), for the energy balance.
    heights : ndarray, shape (P,), optional
        Storey heights, m (``structure.heights``): drift ratios (:attr:`drift_ratio`).
    drift_limit : float, optional
        Limit of the drift ratio (``--drift-limit``): a pass/fail per storey (:attr:`drift_check`).
    report_energy : bool
        Whether :meth:`to_dict` and :meth:`table` include the energy balance (``history --energy``; see
        :meth:`with_energy`); :attr:`energy` is there either way.
    load : Load, optional
        The excitation (:class:`~vedamp.response.history.loads.Load`); None or a ground load: a record.
    load_matrix : ndarray, shape (n, q), optional
        A force load's ``P``: the applied forces are ``P g(t)`` (:attr:`applied_force`).
    self_heating : SelfHeating, optional
        With ``time_history(..., self_heating=True)``: the pads' temperatures and the isothermal run
        (:class:`~vedamp.response.history.heating.SelfHeating`); this result is then the heated response.
    """

    raw: object
    temperature: float | None
    record_name: str
    record_dt: float
    record_npts: int
    record_pga: float
    drift_pairs: np.ndarray
    influence: np.ndarray
    mass_influence: np.ndarray
    window: float
    info: object = None
    damper_labels: tuple = ()
    mass: object = None
    stiffness: object = None
    damping: object = None
    damper_location: np.ndarray | None = None
    heights: np.ndarray | None = None
    drift_limit: float | None = None
    report_energy: bool = False
    load: object = None
    load_matrix: np.ndarray | None = None
    self_heating: object = None
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    # -- time histories ------------------------------------------------------------------------------------
    @property
    def method(self) -> str:
        return self.raw.method

    @property
    def time(self) -> np.ndarray:
        """Output instants, s, shape (N,)."""
        return self.raw.time

    @property
    def displacement(self) -> np.ndarray:
        """Displacements relative to the ground, m, shape (N, n)."""
        return self.raw.displacement

    @property
    def drift(self) -> np.ndarray:
        """Signed drifts ``q_j − q_i`` of the drift pairs (storeys of a shear frame), m, shape (N, P)."""
        if "drift" not in self._cache:
            self._cache["drift"] = signed_drifts(self.raw.displacement, self.drift_pairs)
        return self._cache["drift"]

    @property
    def absolute_acceleration(self) -> np.ndarray:
        """``q̈ + r a_g``, m/s², shape (N, n)."""
        if "abs" not in self._cache:
            acc = self.raw.acceleration
            out = np.empty_like(acc, dtype=np.result_type(acc, float))  # its layout (column-major for FFT)
            np.multiply(self.raw.ground_acceleration[:, None], self.influence[None, :], out=out)
            out += acc
            self._cache["abs"] = out
        return self._cache["abs"]

    @property
    def forced(self) -> bool:
        """Whether the load is forces on DOFs (the ground at rest), not a ground acceleration."""
        return self.load_matrix is not None

    @property
    def applied_force(self) -> np.ndarray | None:
        """The forces ``P g(t)`` on the DOFs at the output instants, N, shape (N, n); None under a ground motion."""
        if not self.forced:
            return None
        if "applied" not in self._cache:
            self._cache["applied"] = self.load.at(self.time) @ np.asarray(self.load_matrix).T
        return self._cache["applied"]

    @property
    def base_shear(self) -> np.ndarray:
        """``V = −(M r)ᵀ a_abs``, N, shape (N,); under forces ``rᵀ p − (M r)ᵀ q̈`` (the forces less the floors'
        inertia: the shear the first storey carries to the ground)."""
        V = -(self.absolute_acceleration @ self.mass_influence)
        if self.forced:
            V = V + self.applied_force @ self.influence
        return V

    @property
    def damper_deformation(self) -> np.ndarray:
        """m, shape (N, p)."""
        return self.raw.damper_deformation

    @property
    def damper_force(self) -> np.ndarray:
        """N, shape (N, p)."""
        return self.raw.damper_force

    @property
    def top(self) -> int:
        """0-based index of the "top floor" DOF: the upper DOF of the last drift pair (DOF n of a shear frame)."""
        j = int(np.asarray(self.drift_pairs)[-1, 1])
        return j - 1 if j > 0 else self.displacement.shape[1] - 1

    # -- peaks -----------------------------------------------------------------------------------------------
    def _in_window(self) -> np.ndarray:
        return self.raw.time <= self.window * (1 + 1e-12) + 1e-12

    def _peak(self, y, when=True, smooth=False):
        """Largest ``|y|`` over the window along the time axis, and (if ``when``) its instant.

        With ``smooth`` (quantities twice continuously differentiable in time: displacements, drifts, damper
        deformations) the peak is refined between samples by the parabola through the largest sample and
        its two neighbours: for a harmonic of frequency ω at step h the error falls from ``(ωh)²/8`` (the
        largest sample) to below ``(ωh)⁴/40`` (2e-6 at ωh = 0.1, 1.4e-3 at ωh = 0.5).  Accelerations and
        forces may have kinks at the samples (an inerter feeds the piecewise-linear ground acceleration
        through) and keep their largest sample.
        """
        w = self._in_window()
        y = np.asarray(y)
        if not w.all():
            y = y[: int(np.count_nonzero(w))]  # the window is a leading run of the time axis
        if y.shape[0] == 0:
            return np.zeros(y.shape[1:]), np.zeros(y.shape[1:])
        if not (when or smooth):
            peak = np.maximum(y.max(axis=0), -y.min(axis=0))
            return peak, np.full(peak.shape, np.nan)
        t = self.raw.time
        peak, k, offset = refined_peak(y, smooth)
        step = t[1] - t[0] if t.size > 1 else 0.0
        return peak, t[k] + offset * step

    @property
    def peaks(self) -> dict:
        """Largest magnitudes over the window: ``displacement`` (n, m), ``drift`` (P, m), ``absolute_acceleration``
        (n, m/s²), ``base_shear`` (N), ``damper_force`` (p, N), ``damper_deformation`` (p, m).

        Displacements, drifts and deformations are refined between the output instants (see :meth:`_peak`);
        the others are the largest output sample."""
        if "peaks" not in self._cache:
            out, times = {}, {}
            for name, y in (("displacement", self.displacement), ("drift", self.drift),
                            ("absolute_acceleration", self.absolute_acceleration), ("base_shear", self.base_shear),
                            ("damper_force", self.damper_force), ("damper_deformation", self.damper_deformation)):
                smooth = name in ("displacement", "drift", "damper_deformation")
                out[name], times[name] = self._peak(y, when=name in ("drift", "base_shear") or y.ndim == 1
                                                    or y.shape[1] <= 1000, smooth=smooth)
            self._cache["peaks"] = out
            self._cache["times"] = times
        return self._cache["peaks"]

    @property
    def time_of_peak(self) -> dict:
        """Instants of the :attr:`peaks`, s, same keys and shapes."""
        self.peaks
        return self._cache["times"]

    @property
    def energy(self):
        """The energy balance over the window (:class:`~vedamp.response.history.energy.EnergyBalance`), or None
        without the structure's matrices."""
        if self.mass is None or self.stiffness is None:
            return None
        if "energy" not in self._cache:
            from .energy import energy_balance

            self._cache["energy"] = energy_balance(self)
        return self._cache["energy"]

    @property
    def drift_ratio(self) -> np.ndarray | None:
        """Peak drift over the storey height per drift pair (dimensionless), or None without ``heights``."""
        return drift_ratios(self.peaks["drift"], self.heights)

    @property
    def drift_check(self) -> list | None:
        """``"pass"`` / ``"fail"`` per storey: peak drift ratio ≤ :attr:`drift_limit` (None without a limit or
        heights)."""
        ratio = self.drift_ratio
        if ratio is None or self.drift_limit is None:
            return None
        return ["pass" if x <= self.drift_limit else "fail" for x in ratio]

    def with_drift_limit(self, limit: float | None) -> "HistoryResult":
        """The same result checked against a drift-ratio limit (see :func:`check_drift_limit`)."""
        import dataclasses

        return dataclasses.replace(self, drift_limit=check_drift_limit(limit, self.heights))

    def with_energy(self) -> "HistoryResult":
        """The same result with the energy balance in its JSON and table (``"energy"``)."""
        import dataclasses

        return dataclasses.replace(self, report_energy=True)

    def to_dict(self) -> dict:
        """The contract's JSON object (SI units: m, m/s², N, s).

        ``{"temperature", "record": {"name", "dt", "npts", "pga"}, "peak": {"displacement", "drift",
        "absolute_acceleration", "base_shear", "damper_force", "damper_deformation"}, "time_of_peak": {"drift"}}``;
        ``damper_deformation`` (m, one per damper as ``damper_force``) is the table's deformation column.
        Extended (with :meth:`with_energy`) by ``"energy"`` (:meth:`EnergyBalance.to_dict
        <vedamp.response.history.energy.EnergyBalance.to_dict>`, J, at the end of the window) and, with storey
        heights, ``"drift_ratio"`` (peak drift / height per storey) and, with a limit, ``"drift_limit"`` and
        ``"drift_check"`` (``"pass"``/``"fail"`` per storey).  A load other than a record (a harmonic, wind,
        forces) adds ``"load"`` (:meth:`Load.to_dict <vedamp.response.history.loads.Load.to_dict>`); under forces
        ``record.pga`` is 0 and the accelerations are absolute (the ground at rest).
        """
        pk, tp = self.peaks, self.time_of_peak
        out = {
            "temperature": self.temperature,
            "record": {"name": self.record_name, "dt": self.record_dt, "npts": self.record_npts,
                       "pga": self.record_pga},
            "peak": {"displacement": pk["displacement"].tolist(), "drift": pk["drift"].tolist(),
                     "absolute_acceleration": pk["absolute_acceleration"].tolist(),
                     "base_shear": float(pk["base_shear"]), "damper_force": pk["damper_force"].tolist(),
                     "damper_deformation": pk["damper_deformation"].tolist()},
            "time_of_peak": {"drift": tp["drift"].tolist()},
        }
        if self.load is not None and not (self.load.is_ground and self.load.info.get("kind") == "record"):
            out["load"] = self.load.to_dict()
        if self.report_energy and self.energy is not None:
            out["energy"] = self.energy.to_dict()
        if self.drift_ratio is not None:
            out["drift_ratio"] = self.drift_ratio.tolist()
            if self.drift_limit is not None:
                out["drift_limit"] = self.drift_limit
                out["drift_check"] = self.drift_check
        if self.self_heating is not None:
            out["self_heating"] = self.self_heating.to_dict(self)
        return out

    # -- the Result interface ------------------------------------------------------------------------------------
    def table_columns(self) -> list[str]:
        """``time, displacement_1..n, drift_1..P, absolute_acceleration_1..n`` (s, m, m, m/s²); with self-heating
        also ``pad_temperature_1..p`` (°C)."""
        n = self.displacement.shape[1]
        P = len(self.drift_pairs)
        heat = ([] if self.self_heating is None else
                [f"pad_temperature_{j}" for j in range(1, self.self_heating.pads.temperature.shape[1] + 1)])
        return (["time"] + [f"displacement_{i}" for i in range(1, n + 1)] + [f"drift_{i}" for i in range(1, P + 1)]
                + [f"absolute_acceleration_{i}" for i in range(1, n + 1)] + heat)

    def table_rows(self):
        """One row per output instant of the window."""
        w = self._in_window()
        heat = [] if self.self_heating is None else [self.self_heating.pads.temperature[w]]
        return np.column_stack([self.time[w], self.displacement[w], self.drift[w], self.absolute_acceleration[w]]
                               + heat)

    def summary(self) -> str:
        """``20 °C, RSN6.AT2: peak drift 1.23e-02 m (storey 1, 2.5 s), top 5.6e-02 m, base shear 1.2e+05 N``."""
        temp = "reference temperature" if self.temperature is None else f"{self.temperature:g} °C"
        pk, tp = self.peaks, self.time_of_peak
        k = int(np.argmax(pk["drift"]))
        return (f"{temp}, {self.record_name}: peak drift {pk['drift'][k]:.4g} m (drift {k + 1}, "
                f"{tp['drift'][k]:.4g} s), top displacement {pk['displacement'][self.top]:.4g} m, "
                f"base shear {float(pk['base_shear']):.4g} N ({self.method})")

    def table(self) -> str:
        """Peaks for people: one line per DOF / drift / damper."""
        pk, tp = self.peaks, self.time_of_peak
        temp = "reference temperature of each material" if self.temperature is None else f"{self.temperature:g} °C"
        if self.forced:
            peak = np.max(np.abs(self.load.values), axis=0)
            lines = [f"Temperature: {temp}; {self.record_name}: forces on DOF "
                     f"{', '.join(str(d) for d in self.load.dofs)} ({self.record_npts} samples, dt = "
                     f"{self.record_dt:g} s, largest {float(np.max(peak)):.4g} N; accelerations are absolute, the "
                     f"ground at rest); peaks over 0 … {self.window:g} s ({self.method})"]
        else:
            lines = [f"Temperature: {temp}; record {self.record_name} ({self.record_npts} samples, dt = "
                     f"{self.record_dt:g} s, PGA = {self.record_pga:.4g} m/s^2); peaks over 0 … {self.window:g} s "
                     f"({self.method})"]
        n = self.displacement.shape[1]
        P = len(self.drift_pairs)
        lines.append(f"{'#':>4}  {'displacement [m]':>16}  {'drift [m]':>12}  {'t [s]':>7}  {'abs. acc. [m/s^2]':>17}")
        for i in range(max(n, P)):
            d = f"{pk['displacement'][i]:>16.6g}" if i < n else " " * 16
            dr = f"{pk['drift'][i]:>12.6g}  {tp['drift'][i]:>7.3f}" if i < P else " " * 21
            a = f"{pk['absolute_acceleration'][i]:>17.6g}" if i < n else ""
            lines.append(f"{i + 1:>4}  {d}  {dr}  {a}")
        ratio = self.drift_ratio
        if ratio is not None:
            check = self.drift_check
            head = f"{'storey':>6}  {'height [m]':>10}  {'drift ratio':>11}"
            lines.append(head + (f"  {'limit':>7}  check" if check is not None else ""))
            for i in range(P):
                row = f"{i + 1:>6}  {self.heights[i]:>10.4g}  {ratio[i]:>11.5g}"
                lines.append(row + (f"  {self.drift_limit:>7.4g}  {check[i].upper()}" if check is not None else ""))
        lines.append(f"Base shear: {float(pk['base_shear']):.6g} N at {float(tp['base_shear']):.3f} s")
        if len(pk["damper_force"]):
            lines.append(f"{'damper':>12}  {'force [N]':>12}  {'deformation [m]':>15}")
            for j, (f, d) in enumerate(zip(pk["damper_force"], pk["damper_deformation"])):
                label = self.damper_labels[j] if j < len(self.damper_labels) else str(j + 1)
                lines.append(f"{label:>12}  {f:>12.6g}  {d:>15.6g}")
        energy = self.energy if self.report_energy else None
        if energy is not None:
            lines.append(f"Energy at {self.window:g} s [J]: input {energy.input[-1]:.6g}, kinetic {energy.kinetic[-1]:.4g}, "
                         f"strain {energy.strain[-1]:.4g}, inerters {energy.inerter_kinetic[-1]:.4g}, inherent damping "
                         f"{energy.inherent[-1]:.4g}, dampers {energy.damper_dissipated[-1].sum():.6g} "
                         f"(balance closes to {energy.closure:.1e} of the input)"
                         + ("" if energy.elements else "; the dampers' stored parts (springs, inerters) are not "
                            "separated by this method: their dissipated energy is all they absorbed"))
        if self.self_heating is not None:
            lines += self.self_heating.table_lines(self)
        info = self.info
        if info is not None and hasattr(info, "frequencies"):
            smooth = getattr(info, "interpolated", 0)
            lines.append(f"Computed by FFT on a grid of dt/{info.oversampling}: {info.frequencies} frequencies "
                         f"({'sparse' if info.sparse else 'dense'} solves, {info.solve_seconds:.3g} s"
                         + (f"; {smooth} of them interpolated between exact solves" if smooth else "") + "), "
                         f"padded to {info.padded} samples, window sigma = {info.sigma:.4g} 1/s")
        if info is not None and getattr(info, "method", "") == "newmark":
            how = ("substeps chosen by a Richardson estimate of the peaks' error, "
                   f"{100 * info.peak_error:.2g} %" if info.adaptive else "the step given, error not estimated")
            lines.append(f"Computed by Newmark's average acceleration with fractional memory: {info.substeps} substeps "
                         f"per sample (step {info.step:.4g} s; {how})")
        elif info is not None and getattr(info, "peak_error", 0) > 1e-3:
            lines.append(f"Note: peak accelerations and forces are read off a grid of dt/{info.oversampling}; for "
                         f"content at {info.omega_top:.4g} rad/s they may be low by up to "
                         f"{min(100.0, 100 * info.peak_error):.2g} % (displacements and drifts are refined)")
        return "\n".join(lines)

    def plot(self, path=None, title=None):
        """Drift envelope, top floor and worst storey histories, damper hysteresis: :func:`plot_histories`; with
        self-heating its figure (:meth:`SelfHeating.plot <vedamp.response.history.heating.SelfHeating.plot>`)."""
        if self.self_heating is not None:
            return self.self_heating.plot(self, path=path, title=title)
        return plot_histories([self], path=path, title=title)


def check_drift_limit(limit, heights=None, field: str = "drift_limit"):
    """A drift-ratio limit: None, or a finite number in (0, 1) with storey heights to check it against.

    Raises
    ------
    InputError
        Not a number, ≤ 0 or ≥ 1 (a ratio: 0.02 is 2 %), or no ``structure.heights``.
    """
    import math

    from ...errors import InputError

    if limit is None:
        return None
    try:
        value = float(limit)
    except (TypeError, ValueError):
        raise InputError(field, f"must be a drift ratio such as 0.02, got {limit!r}") from None
    if not math.isfinite(value) or value <= 0 or value >= 1:
        raise InputError(field, f"must be a drift ratio in (0, 1), such as 0.02 (2 %), got {value:g}")
    if heights is None:
        raise InputError(field, "needs storey heights: add heights = [...] (m, one per storey) to [structure]")
    return value


# -- figures -----------------------------------------------------------------------------------------------------


def _temp_label(r) -> str:
    return "reference T" if r.temperature is None else f"{r.temperature:g} °C"


def plot_histories(results, path=None, title=None):
    """Four panels for one or more temperatures (one colour each).

    (a) peak drift of every storey (drift pair) over the height;
    (b) the top floor's displacement history;
    (c) the history of the storey with the largest peak drift;
    (d) force against deformation of the damper with the largest force (hysteresis).
    """
    from ...plotting import pyplot, finish_figure

    plt = pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5))
    (ax_env, ax_top), (ax_worst, ax_hyst) = axes
    for r in results:
        lab = _temp_label(r)
        w = r._in_window()
        pk = r.peaks
        drift = pk["drift"]
        levels = np.arange(1, len(drift) + 1)
        line, = ax_env.plot(drift * 1e3, levels, "o-", ms=4, label=lab)
        ax_top.plot(r.time[w], r.displacement[w, r.top] * 1e3, lw=0.8, color=line.get_color(), label=lab)
        k = int(np.argmax(drift))
        ax_worst.plot(r.time[w], r.drift[w, k] * 1e3, lw=0.8, color=line.get_color(),
                      label=f"{lab}: drift {k + 1}")
        if r.damper_force.shape[1]:
            j = int(np.argmax(pk["damper_force"]))
            name = r.damper_labels[j] if j < len(r.damper_labels) else f"damper {j + 1}"
            ax_hyst.plot(r.damper_deformation[w, j] * 1e3, r.damper_force[w, j] / 1e3, lw=0.6,
                         color=line.get_color(), label=f"{lab}: {name}")
    ax_env.set_xlabel("peak drift [mm]")
    ax_env.set_ylabel("storey / drift pair")
    ax_env.set_title("Drift envelope")
    ax_env.set_xlim(left=0)
    ax_env.yaxis.get_major_locator().set_params(integer=True)
    ax_top.set_xlabel("time [s]")
    ax_top.set_ylabel("top floor displacement [mm]")
    ax_top.set_title(f"Top floor (DOF {results[0].top + 1}, relative to the ground)")
    ax_worst.set_xlabel("time [s]")
    ax_worst.set_ylabel("drift [mm]")
    ax_worst.set_title("Storey with the largest peak drift")
    ax_hyst.set_xlabel("damper deformation [mm]")
    ax_hyst.set_ylabel("damper force [kN]")
    ax_hyst.set_title("Damper hysteresis (largest force)")
    for ax in axes.ravel():
        ax.grid(True, alpha=0.3)
        if ax.has_data():
            ax.legend(fontsize=7, loc="best")
    r0 = results[0]
    fig.suptitle(title or (f"Response to {r0.record_name}" if r0.forced
                           else f"Response to {r0.record_name} (PGA {r0.record_pga / G:.3g} g)"))
    return finish_figure(fig, path)


def plot_load(result, path=None, title=None):
    """The load's history: the force on every loaded DOF (kN) or the ground acceleration (m/s²), over the window,
    and (forces) the mean and standard deviation of each floor's force over its height.
    """
    from ...plotting import pyplot, finish_figure

    plt = pyplot()
    load = result.load
    fig, (ax, ax_stat) = plt.subplots(1, 2, figsize=(12, 4.6), gridspec_kw={"width_ratios": [2.4, 1]})
    t = result.time[result._in_window()]
    step = max(1, len(t) // 20000)  # at most 20 000 points a curve
    g = load.at(t[::step])
    if load.is_ground:
        ax.plot(t[::step], g[:, 0], lw=0.6, color="tab:blue", label="ground acceleration")
        ax.set_ylabel("ground acceleration [m/s²]")
        ax_stat.axis("off")
    else:
        for j, d in enumerate(load.dofs):
            ax.plot(t[::step], g[:, j] / 1e3, lw=0.5, label=f"DOF {d}")
        ax.set_ylabel("force [kN]")
        levels = np.arange(1, len(load.dofs) + 1)
        mean, std = load.values.mean(axis=0) / 1e3, load.values.std(axis=0) / 1e3
        ax_stat.plot(mean, levels, "o-", label="mean")
        ax_stat.plot(std, levels, "s--", label="standard deviation")
        ax_stat.set_yticks(levels)
        ax_stat.set_yticklabels([str(d) for d in load.dofs])
        ax_stat.set_xlabel("force [kN]")
        ax_stat.set_ylabel("loaded DOF (floor)")
        ax_stat.set_title("Force statistics per floor")
        ax_stat.grid(True, alpha=0.3)
        ax_stat.legend(fontsize=8)
    ax.set_xlabel("time [s]")
    ax.set_title("Load history")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper right", ncol=2)
    fig.suptitle(title or f"Load: {load.describe()}")
    return finish_figure(fig, path)


def plot_envelopes(results_by_label: dict, path=None, title=None):
    """Drift envelopes of several models side by side, one panel per temperature.

    Parameters
    ----------
    results_by_label : dict
        ``{label: [HistoryResult, ...]}``, the same temperatures for every label.
    """
    from ...plotting import pyplot, finish_figure

    plt = pyplot()
    labels = list(results_by_label)
    temps = [r.temperature for r in results_by_label[labels[0]]]
    fig, axes = plt.subplots(1, len(temps), figsize=(4.6 * len(temps), 4.2), sharey=True, squeeze=False)
    for col, T in enumerate(temps):
        ax = axes[0, col]
        for label in labels:
            r = results_by_label[label][col]
            drift = r.peaks["drift"]
            levels = np.arange(1, len(drift) + 1)
            ax.plot(drift * 1e3, levels, "o-", ms=4, label=label)
        ax.set_title(_temp_label(results_by_label[labels[0]][col]))
        ax.set_xlabel("peak storey drift [mm]")
        ax.set_xlim(left=0)
        ax.grid(True, alpha=0.3)
    axes[0, 0].set_ylabel("storey")
    axes[0, 0].set_yticks(np.arange(1, len(results_by_label[labels[0]][0].peaks["drift"]) + 1))
    axes[0, 0].legend(fontsize=8)
    r0 = results_by_label[labels[0]][0]
    fig.suptitle(title or f"Drift envelopes under {r0.record_name}")
    return finish_figure(fig, path)


def refined_peak(y, smooth: bool = True):
    """Largest ``|y|`` along the first (time) axis, refined between samples for smooth histories.

    With ``smooth`` the peak is the vertex of the parabola through the largest sample and its two neighbours
    (error below ``(ωh)⁴/40`` for a harmonic of frequency ω at step h, against ``(ωh)²/8`` for the largest
    sample, which is what quantities with kinks at the samples keep).

    Parameters
    ----------
    y : ndarray, shape (N, ...)
        Samples at a uniform step (N ≥ 1).
    smooth : bool

    Returns
    -------
    (ndarray, ndarray, ndarray)
        The peak magnitudes, the index of the largest sample and the vertex's offset from it in steps
        (within ±0.5; 0 where not refined), each of shape ``y.shape[1:]``.
    """
    y = np.asarray(y)
    take = (lambda j: np.take_along_axis(y, np.asarray(j)[None, ...], axis=0)[0])
    if np.iscomplexobj(y):
        k = np.argmax(np.abs(y), axis=0)
    else:  # argmax |y| without forming |y|: the larger of the extremes, the earlier on a tie (and at a NaN)
        hi, lo = np.argmax(y, axis=0), np.argmin(y, axis=0)
        top, bottom = take(hi), -take(lo)
        k = np.where(top > bottom, hi, np.where(top < bottom, lo, np.minimum(hi, lo)))
    z0 = take(k)
    if not smooth or y.shape[0] < 3:
        return np.abs(z0), k, np.zeros(np.shape(z0))
    kk = np.clip(k, 1, y.shape[0] - 2)
    sign = np.where(z0 < 0, -1.0, 1.0)
    zm, zc, zp = sign * take(kk - 1), sign * take(kk), sign * take(kk + 1)
    d = 0.5 * (zp - zm)
    c = 0.5 * (zp - 2.0 * zc + zm)
    inner = (k == kk) & (c < 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        offset = np.where(inner, -d / (2.0 * c), 0.0)
        inner &= np.abs(offset) <= 0.5
        peak = np.where(inner, zc - d * d / (4.0 * c), np.abs(z0))
    return peak, k, np.where(inner, offset, 0.0)
