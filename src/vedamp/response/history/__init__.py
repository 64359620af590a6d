"""Earthquake response: ground-motion records, time histories and random vibration.

Start with :func:`time_history`::

    import vedamp
    model = vedamp.load_model("paper.toml")
    record = vedamp.read_record("RSN6_IMPVALL.I_I-ELC180.AT2")       # units from the header (g)
    result = vedamp.time_history(model, record, temperature=30.0)
    result.peaks["drift"], result.to_dict(), result.plot("history.png")

Modules
-------
raw
    :class:`RawHistory`, the arrays every time-history method returns.
records
    :class:`GroundMotion` and :func:`read_record` (PEER ``.AT2``, CSV, arrays).
frequency_domain
    The ``"fft"`` method: exponentially windowed FFT of the piecewise-linear
    record times ``H(s) = −D(s)⁻¹ M r``, oversampled for the peaks.
result
    :class:`HistoryResult` (drifts, absolute accelerations, base shear, peaks,
    JSON, CSV, figures).
newmark
    The ``"newmark"`` method (time stepping).
loads
    :class:`Load`: a ground acceleration or forces on DOFs (harmonic, wind), what both methods take.
wind
    Along-wind floor forces from a turbulence spectrum (:func:`~vedamp.response.history.wind.wind_load`).
heating
    Self-heating of the pads (``self_heating=True``): their temperatures integrated with the structure,
    the springpots in reduced time (the physics); built on ``thermal`` (the pads' heat balance),
    ``reduced_time`` (the springpot as a sum of exponentials) and ``steady_heating`` (equilibrium
    temperatures under harmonic or stationary random loading, the loss of damping).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import ConvergenceError, InputError
from .raw import RawHistory
from ...io.records import GroundMotion, check_extend, read_record
from .result import HistoryResult
from .loads import Load, harmonic_load

__all__ = ["RawHistory", "GroundMotion", "read_record", "time_history", "HistoryResult", "METHODS", "Load",
           "harmonic_load"]

#: The time-history methods :func:`time_history` knows.
METHODS = ("fft", "newmark")

#: Relative accuracy of the peaks of the ``"newmark"`` method (substeps are added until it holds).
NEWMARK_PEAK_RTOL = 1e-3


def _damper_labels(model) -> tuple:
    out = []
    for g, group in enumerate(model.dampers):
        for i, j in group.placements:
            out.append(f"dampers[{g + 1}] {i}-{j}")
    return tuple(out)


@dataclass(frozen=True)
class NewmarkInfo:
    """How a Newmark history was computed (its diagnostics, as a solver's result keeps them).

    Attributes
    ----------
    substeps : int
        Steps per record sample.
    step : float
        The time step, s.
    peak_error : float
        The Richardson estimate of the peaks' relative error (0 for one run of the user's step: not estimated).
    adaptive : bool
        Whether the substeps were chosen by the estimate (``substeps`` not given).
    """

    substeps: int
    step: float
    peak_error: float
    adaptive: bool

    #: The method's name (as ``time_history(method=...)``).
    method = "newmark"


def time_history(model, record, temperature=None, method: str = "fft", extend: float = 0.0,
                 oversample: int | None = None, n_steps: int | None = None,
                 substeps: int | None = None, elements: bool = False, self_heating: bool = False) -> HistoryResult:
    """Response of ``model`` from rest to a ground-motion ``record`` or a :class:`Load` (forces on DOFs).

    Parameters
    ----------
    model : Model
        Any model (shear frame or matrices with ``influence`` and ``drifts``;
        any damper network and fractional order; dense or sparse).
    record : GroundMotion or Load
        From :func:`read_record` or :meth:`GroundMotion.from_array`; or a :class:`Load`
        (:func:`harmonic_load`, :func:`vedamp.response.history.wind.wind_load`, :meth:`Load.forces`).  Under
        forces the ground is at rest: the absolute accelerations are the relative ones, the base shear is
        ``rᵀ p − (M r)ᵀ q̈`` and the energy input ``∫ pᵀ q̇ dt``.
    temperature : float, optional
        °C; the model's default if omitted.
    method : {"fft", "newmark"}
        ``"fft"``: frequency domain (:mod:`vedamp.response.history.frequency_domain`);
        ``"newmark"``: time stepping (:mod:`vedamp.response.history.newmark`).
    extend : float
        Seconds of quiet after the record included in the output and the peaks.
    oversample : int, optional
        ``"fft"`` only: output step ``dt/oversample`` (chosen for 0.05 % peaks by default).
    n_steps : int, optional
        ``"newmark"`` only: number of time steps (the record's step by default).
    substeps : int, optional
        ``"newmark"`` only: Newmark steps per sample interval, one run (no error estimate); by
        default they are added until a Richardson estimate puts the peaks within 0.1 %.
    elements : bool
        ``"fft"`` only: also the history of every element of every damper (``raw.elements``: VE pad and
        inerter strokes, the stored and dissipated parts of the energy balance).
    self_heating : bool
        ``"newmark"`` only: integrate the dampers' pad temperatures with the structure (every group needs
        ``area``, ``thickness`` and a material with ``density`` and ``specific_heat``; see
        :mod:`vedamp.response.history.heating`).  The result is the heated response, with
        ``result.self_heating`` (:class:`~vedamp.response.history.heating.SelfHeating`: the temperatures and
        the isothermal run of the same step); ``temperature`` is the pads' initial temperature.

    Returns
    -------
    HistoryResult
        Peaks over ``0 … duration + extend``.

    Raises
    ------
    InputError
        An unknown method, a bad ``extend``, an option of the other method.
    ConvergenceError
        ``"newmark"``: the peaks not within 0.1 % at the most substeps, or a step the method cannot take.
    """
    from .loads import as_load

    load = as_load(record)
    record = load.record if load.is_ground else load
    if method not in METHODS:
        raise InputError("method", f"unknown method {method!r}; expected one of {', '.join(METHODS)}")
    extend = check_extend(extend)
    record.steps_with(extend)  # the length refused before any work
    T = model.resolve_temperature(temperature)
    pads = None
    if self_heating:
        if method != "newmark":
            raise InputError("self_heating", "needs method newmark: the FFT method holds every pad at one "
                                             "temperature (a time-invariant system)")
        from .heating import thermal_pads

        pads = thermal_pads(model, T)  # the missing fields refused before any work
    info = None
    if method == "fft":
        if n_steps is not None:
            raise InputError("n_steps", "is for method newmark")
        if substeps is not None:
            raise InputError("substeps", "is for method newmark")
        from .frequency_domain import fft_response

        raw, info = fft_response(model, record, T, extend=extend, oversample=oversample, elements=elements)
    else:
        if oversample is not None:
            raise InputError("oversample", "is for method fft")
        if elements:
            raise InputError("elements", "is for method fft")
        from .newmark import adaptive_newmark_response

        a = record.acceleration if load.is_ground else load.values
        if extend > 0:
            a = np.concatenate([a, np.zeros((int(np.ceil(extend / record.dt - 1e-9)),) + a.shape[1:])])
        forces = {} if load.is_ground else {"load_matrix": load.matrix(model)}
        # substeps doubled until the peaks are converged to 0.1 % (Richardson estimate of the second-order
        # scheme): the record's own step alone gives about 0.2 % on El Centro
        try:
            if substeps is not None:  # the user's step: one run
                from .newmark import newmark_response

                raw = newmark_response(model, a, record.dt, temperature=T, n_steps=n_steps, substeps=substeps,
                                       **forces)
                estimate, adaptive = 0.0, False
            else:
                adaptive = True
                raw, substeps, estimate = adaptive_newmark_response(model, a, record.dt, temperature=T,
                                                                    n_steps=n_steps, rtol=NEWMARK_PEAK_RTOL,
                                                                    **forces)
        except MemoryError:
            raise MemoryError(f"the Newmark time stepping of {len(a)} samples of this model does not fit: shorten "
                              f"the record or --extend, give fewer --substeps, or use --method fft") from None
        if not estimate <= NEWMARK_PEAK_RTOL:
            if np.isfinite(estimate):
                why = (f"did not converge to {100 * NEWMARK_PEAK_RTOL:g} % with {substeps} substeps per sample "
                       f"(estimated error {100 * estimate:.3g} %; more substeps reach 64 or the memory budget)")
            else:  # no second run to compare with
                why = (f"cannot be checked to {100 * NEWMARK_PEAK_RTOL:g} %: a run with more than {substeps} "
                       f"substeps per sample exceeds the memory budget")
            raise ConvergenceError(f"newmark: the peaks {why}; use the frequency-domain method (--method fft), or "
                                   f"--substeps for one run of your step")
        info = NewmarkInfo(int(substeps), record.dt / int(substeps), float(estimate), adaptive)
    st = model.structure
    r = st.ground_influence
    location = (np.column_stack([np.asarray(g.location(model.n), dtype=float) for g in model.dampers])
                if model.dampers else None)
    if model.layers:  # their forces are not in the history: no balance
        mass = stiffness = damping = None
    else:
        mass, stiffness, damping = st.mass, st.stiffness, st.damping
    pga = record.pga if load.is_ground else 0.0
    result = HistoryResult(raw, None if T is None else float(T), record.name, record.dt, record.npts, pga,
                           st.drift_pairs, r, np.asarray(st.mass @ r, dtype=float), record.duration + extend, info,
                           _damper_labels(model), mass=mass, stiffness=stiffness, damping=damping,
                           damper_location=location, heights=st.heights, load=load,
                           load_matrix=None if load.is_ground else load.matrix(model))
    if pads is None:
        return result
    import dataclasses

    from .heating import SelfHeating, coupled_newmark_response, damping_at

    if load.is_ground:
        ground, floor = a, None
    else:  # forces on DOFs, the ground at rest: f = P g(t) as floor forces (N, n)
        ground, floor = np.zeros(len(a)), np.asarray(a, dtype=float).reshape(len(a), -1) @ load.matrix(model).T
    try:
        heated, temperatures = coupled_newmark_response(model, ground, record.dt, temperature=T, n_steps=n_steps,
                                                        substeps=int(substeps), pads=pads, forces=floor)
    except MemoryError:
        raise MemoryError(f"the self-heating time stepping of {len(a)} samples of this model does not fit: "
                          f"shorten the record or give fewer --substeps") from None
    return dataclasses.replace(result, raw=heated, temperature=temperatures.initial,
                               self_heating=SelfHeating(temperatures, result,
                                                        damping_at(model, np.full(len(pads), temperatures.initial), pads),
                                                        damping_at(model, temperatures.final, pads)))
