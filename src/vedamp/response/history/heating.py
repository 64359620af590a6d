"""Self-heating of viscoelastic pads: the damper temperatures that follow the energy they dissipate.

The thermal state
-----------------
Each damper's pad has one temperature ``T_d(t)`` (lumped: the pad is thin and conducts well compared with
the surface loss), a heat capacity ``C_d = ρ c A h`` (J/K: the material's ``density`` ρ, kg/m³, and
``specific_heat`` c, J/(kg K), the group's pad ``area`` A, m², and ``thickness`` h, m) and a heat-loss
coefficient to ambient ``G_d`` (``heat_transfer``, W/K; 0 = adiabatic)::

    C_d dT_d/dt = P_d(t) − G_d (T_d − T_amb)

``P_d`` is the power the damper's viscoelastic elements dissipate (springpots and dashpots; an inerter
stores kinetic energy and a spring strain energy, neither heats).

How the temperature enters the fractional memory (reduced time)
---------------------------------------------------------------
A thermorheologically simple material at a varying temperature obeys its isothermal law in the
*reduced time* ``ξ(t) = ∫_0^t dt'/a_T(T(t'))`` (Morland and Lee 1960; Schapery): a springpot's force is::

    F(t) = c0 ∫_0^t K(ξ(t) − ξ(t')) dδ(t'),      K(ξ) = ξ^(−α)/Γ(1 − α)

At a constant temperature ``ξ = t/a_T`` and this is ``a_T^α c0 D^α δ``, the isothermal springpot.  The
material's molecular clock runs at the local temperature at every instant: a relaxation that has half
happened at a cold instant does not restart at the hot one.  The form ``c(t) D^α δ`` with
``c(t) = a_T(T(t))^α c0`` outside the convolution instead re-weights the *whole past* with today's
temperature; it agrees with the reduced-time form only while ``a_T`` changes little over the memory that
matters (``1/ω`` of the motion: a few seconds, over which a pad warms by a fraction of a kelvin), and it is
not a material law (a past loading would relax faster the moment the pad warms, as if it had happened at
today's temperature).  This module integrates the reduced-time form.

The kernel is a superposition of exponentials (the diffusive representation of the springpot)::

    s^α = ∫_0^∞ μ(r) s/(s + r) dr,     μ(r) = sin(απ)/π · r^(α−1)

a continuum of Maxwell elements (spring ``c0 μ dr``, relaxation rate ``r`` in reduced time).  In real
time the rate of each is ``r / a_T(T(t))``: ``ż_r = −(r/a_T) z_r + δ̇``, ``F = c0 ∫ μ(r) z_r dr``.
:func:`springpot_modes` discretises ``μ`` by the trapezoidal rule in ``ln r`` (error ``exp(−π²/Δ)``
on the imaginary axis; ``Δ = 0.35``) over rates from ``1e−13/longest`` to ``1e13/shortest`` time scale
(the record's length and step: about 200 modes), the modes below lumped into a spring (``z = δ``), those above into a dashpot
(``c0 b_∞ a_T δ̇``): ``|s^α|`` is reproduced to ~1e−12 (α ≤ 0.5) to ~1e−9 relative over the whole band.
The power the springpot dissipates is then exact and never negative,
``P = c0 Σ_k b_k (r_k/a_T) z_k² + c0 b_∞ a_T δ̇²`` (each Maxwell element's dashpot); the instantaneous
``F δ̇`` differs from it by the rate of the energy held in the memory (equal on average over a cycle).
A dashpot (α = 1) is ``F = a_T c0 δ̇``, ``P = F δ̇``.  Cost: a few hundred modes per springpot, updated
in ``O(1)`` per step each: time linear in the steps, memory independent of them.

Time stepping
-------------
Newmark's average acceleration (γ = 1/2, β = 1/4) as the isothermal method
(:mod:`vedamp.response.history.newmark`), and the trapezoidal rule for every mode: at a constant
temperature the modes are exactly the trapezoidal convolution quadrature of ``Σ_k b_k s/(s + r_k)``,
so the coupled run equals :func:`~vedamp.response.history.newmark.newmark_response` to the accuracy
of the exponential sum (measured 6e−13; tests: 1e−10).  The temperature of step ``n + 1`` is predicted
(``T_n + h Ṫ_n``), sets the rates ``r/a_T`` and the dashpot coefficients of the step, and is then
corrected by the trapezoidal rule of the heat balance with the dissipated power at both ends (second
order: tests).  The shift ratios, the modes' rates and the step's matrix are refreshed when a pad's shift
factor has moved by :data:`SHIFT_RTOL` (1e−4, relative) since the last refresh, and the matrix is then
factorised again.  Glassy elements are not set apart as in the isothermal mixed form.  Floor forces
(``forces=``) join the ground acceleration's load.  A dense model whose viscoelastic elements are all dashpots
(α = 1) is stepped in blocks by :mod:`~vedamp.response.history.heated_blocks` (the same step as one matrix
product; :data:`BLOCKS`).

Steady state (harmonic and stationary random loading: :mod:`vedamp.response.history.steady_heating`)
---------------------------------------------------------------------------------------------------
Under a harmonic deformation ``δ_e = Re(Δ_e e^{iωt})`` a viscoelastic element of transfer function
``B_e`` dissipates on average ``½ ω Im B_e(iω) |Δ_e|²`` (``π c ω^α sin(απ/2) |Δ|² · ω/2π`` for a springpot);
:func:`steady_heating` finds the temperatures at which it equals the loss, ``P_d(T) = G_d (T_d − T_amb)``,
from the frequency response of the structure (the damper deformations through the point-solve kernel,
every element's deformation by :func:`~vedamp.response.history.energy.element_transfers`), and the
initial adiabatic growth rate ``P_d(T_0)/C_d``.  Under a stationary random ground acceleration of two-sided
PSD ``S`` (:func:`steady_random_heating`) the mean power is ``2 ∫_0^∞ ω Im B_e(iω) |δ_e(iω)|² S(ω) dω``.
The loss of damping (:func:`damping_at`) is the damping ratios of the lowest modes with every pad at its own
temperature (each damper its own group, its network at its shift factor).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ... import limits
from ...errors import ConvergenceError, InputError
from .reduced_time import DiffusiveModes, _Viscous, springpot_modes
from .steady_heating import (SteadyHeating, cycle_power, damping_at, steady_heating, steady_random_heating,
                             steady_temperatures)
from .thermal import SHIFT_RTOL, ThermalPad, _Thermal, thermal_pads

__all__ = ["ThermalPad", "thermal_pads", "DiffusiveModes", "springpot_modes", "PadTemperatures",
           "coupled_newmark_response", "pad_history", "PadHistory", "cycle_power", "steady_temperatures",
           "steady_heating", "steady_random_heating", "damping_at", "SteadyHeating", "SelfHeating", "SHIFT_RTOL",
           "SERVICE_LIMIT"]


#: Whether a dense model whose viscoelastic elements are all dashpots is stepped in blocks
#: (:mod:`vedamp.response.history.heated_blocks`; False: the step-by-step loop, the same method).
BLOCKS = True


@dataclass(frozen=True)
class PadTemperatures:
    """Temperatures and dissipated power of every damper's pad over a time history.

    Attributes
    ----------
    time : ndarray, shape (N,)
        s.
    temperature : ndarray, shape (N, p)
        °C.
    power : ndarray, shape (N, p)
        Power dissipated in each pad, W.
    heat : ndarray, shape (N, p)
        ``∫ P dt``, J.
    pads : tuple of ThermalPad
    initial : float
        The analysis temperature, °C.
    """

    time: np.ndarray
    temperature: np.ndarray
    power: np.ndarray
    heat: np.ndarray
    pads: tuple
    initial: float

    @property
    def peak_rise(self) -> np.ndarray:
        """Largest ``T_d − T_0`` per damper, K."""
        return np.max(self.temperature - self.initial, axis=0)

    @property
    def final(self) -> np.ndarray:
        """``T_d`` at the end, °C."""
        return self.temperature[-1]


def _cumtrapz(y, t):
    out = np.zeros_like(y)
    if len(t) > 1:
        out[1:] = np.cumsum(0.5 * np.diff(t)[:, None] * (y[1:] + y[:-1]), axis=0)
    return out


def coupled_newmark_response(model, ground_acceleration, dt, temperature=None, n_steps=None, *,
                             substeps: int = 1, pads=None, forces=None):
    """The structure and its pads' temperatures integrated together (Newmark; reduced-time springpots).

    Parameters
    ----------
    model : Model
        Damper groups with pads (:func:`thermal_pads`); no layers.
    ground_acceleration : array_like, shape (N,)
        m/s², at ``k dt``.
    dt : float
        s.
    temperature : float, optional
        The initial temperature of the pads (and the ambient by default), °C.
    n_steps, substeps
        As :func:`~vedamp.response.history.newmark.newmark_response`.
    pads : tuple of ThermalPad, optional
        :func:`thermal_pads` of the model by default (give others to change capacities or losses).
    forces : array_like, shape (N, n), optional
        Forces on the structure's DOFs at the sample instants, N (floor forces: harmonic, wind), added
        to the ground acceleration's ``−M r a_g`` (piecewise linear between samples, as the record).

    Returns
    -------
    (RawHistory, PadTemperatures)
        ``method = "newmark"``.

    Raises
    ------
    InputError
        As :func:`thermal_pads`; a pad beyond its shift law's range.
    ConvergenceError
        A non-finite response.
    """
    from .newmark import _Dense, _Sparse, _ground, _initial_acceleration, time_domain_system

    ag, h = _ground(ground_acceleration, dt, n_steps, substeps)
    T0 = model.resolve_temperature(temperature)
    pads = thermal_pads(model, T0) if pads is None else tuple(pads)
    if T0 is None:
        T0 = pads[0].ambient
    sys = time_domain_system(model, T0)
    N = len(ag)
    size, n = sys.size, sys.n
    p = sys.deformation.shape[0]
    el = sys.elements
    ve = np.flatnonzero((el["kind"] == "springpot") | (el["kind"] == "dashpot"))
    need = _memory_need(N, size, n, p, len(ve), len(model.structure.drift_pairs), forces is not None)
    if need > limits.MEMORY_BUDGET_BYTES:
        raise InputError("n_steps", f"{N} steps of this model with self-heating need {need / 2**30:.1f} GiB for the "
                                    f"histories, more than the budget of {limits.MEMORY_BUDGET_BYTES / 2**30:.0f} GiB: "
                                    f"shorten the record or the load, or take fewer substeps")
    sparse = sys.sparse
    mk = _Sparse() if sparse else _Dense()
    st = model.structure
    Cb = mk.padded(st.damping, size) if st.damping is not None else mk.padded(np.zeros((0, 0)), size)
    Cb = mk.final(Cb)
    L = el["rows"]
    R = mk.final(L[ve]) if len(ve) else mk.final(mk.triplets([], [], [], (0, size)))
    Rd = R.toarray() if sparse else np.asarray(R)
    owners = el["owner"][ve]
    S = mk.triplets(el["at_j"][ve].astype(float), owners, np.arange(len(ve)), (p, len(ve)))
    S = np.asarray(S.toarray() if sparse else S)
    # the shift ratio of every element is its damper's
    visc = _Viscous(el["value"][ve], el["alpha"][ve], h, max(N * h, h))
    thermal = _Thermal(pads, T0, h)
    Fx, _, Fa, _ = sys.force
    Fx = np.asarray(Fx.toarray() if sparse else Fx)
    Fa = np.asarray(Fa.toarray() if sparse else Fa)
    c0, c2 = 4.0 / h**2, 2.0 / h
    Kb = sys.K + c2 * Cb + c0 * sys.M
    M, load = sys.M, sys.load
    x, v = np.zeros(size), np.zeros(size)
    acc = np.zeros(size)
    floor = _floor_force_array(forces, N, n, size, substeps)
    extra = None if floor is None else (lambda k: floor[k])
    f0 = load * ag[0] + (extra(0) if extra is not None else 0.0)
    if np.any(f0 != 0.0):
        from types import SimpleNamespace

        acc, _ = _initial_acceleration(sys, SimpleNamespace(A=np.zeros((size, 0)), stiff_rows=[], sigma=1.0), f0)
    out_f = np.zeros((N, p))
    out_T, out_P = np.zeros((N, p)), np.zeros((N, p))
    out_T[0] = thermal.T
    phi = thermal.ratios(thermal.T)
    Pd = np.zeros(p)
    d, dv = np.zeros(len(ve)), np.zeros(len(ve))
    if p:
        out_f[0] = Fx @ x + Fa @ acc
    solve, key = None, None
    RT = R.T
    Sz = _hstack([c0 * M + c2 * Cb, (4.0 / h) * M + Cb, M], sparse)
    if BLOCKS and not sparse and visc.weights.shape[1] == 0 and not np.any(visc.spring):  # dashpots: in blocks
        from .heated_blocks import block_coupled_steps

        out_x, out_xa, F_el, out_T, out_P = block_coupled_steps(
            sys, np.asarray(Kb), np.asarray(Sz), Rd, visc.values * visc.dashpot, owners, thermal, load, ag, floor,
            h, acc)
        return _finish(sys, ag, h, out_x, out_xa, F_el, out_T, out_P, Fx, Fa, S, n, p, pads, T0)
    F_el = np.zeros((N, len(ve)))
    out_x, out_xa = np.zeros((N, size)), np.zeros((N, size))
    out_xa[0] = acc
    live = thermal.live
    last = None
    for k in range(1, N):
        if live:
            phi = thermal.predict(Pd, phi)
        if phi is not last:
            visc.begin(phi[owners])
            last = phi
        kappa = visc.kappa
        g = visc.offset(d, dv)
        rhs = Sz @ np.concatenate((x, v, acc))
        rhs -= RT @ g
        rhs += load * ag[k]
        if extra is not None:
            rhs += extra(k)
        if key is not kappa:
            solve = _solver(mk.final(Kb + RT @ mk.diag(kappa) @ R), sparse)
            key = kappa
        x_new = solve(rhs)
        a_new = c0 * (x_new - x)
        a_new -= (4.0 / h) * v
        a_new -= acc
        v = v + (0.5 * h) * (acc + a_new)
        x, acc = x_new, a_new
        d_new = Rd @ x
        visc.advance(d, d_new)
        d, dv = d_new, Rd @ v
        out_x[k] = x
        out_xa[k] = acc
        F_el[k] = kappa * d + g
        if p:
            P_new = np.bincount(owners, weights=visc.power(dv), minlength=p)
            if live:
                thermal.correct(Pd, P_new)
            Pd = P_new
            out_T[k] = thermal.T
            out_P[k] = Pd
    return _finish(sys, ag, h, out_x, out_xa, F_el, out_T, out_P, Fx, Fa, S, n, p, pads, T0)


def _finish(sys, ag, h, out_x, out_xa, F_el, out_T, out_P, Fx, Fa, S, n, p, pads, T0):
    """The raw history and the pads' temperatures from the states of every step."""
    from .newmark import _checked, _raw

    out_f = np.zeros((len(ag), p))
    out_q, out_a = out_x[:, :n], out_xa[:, :n]
    if p:
        out_f[0] = Fx @ out_x[0] + Fa @ out_xa[0]
        out_f[1:] = (out_x[1:] @ Fx.T + out_xa[1:] @ Fa.T + F_el[1:] @ S.T)
    raw = _checked(_raw(sys, ag, h, out_q, out_a, out_f))
    if not np.all(np.isfinite(out_T)):
        raise ConvergenceError("the pad temperatures overflowed: use a shorter step (--substeps)")
    time = raw.time
    return raw, PadTemperatures(time, out_T, out_P, _cumtrapz(out_P, time), pads, float(T0))


def _memory_need(N: int, size: int, n: int, p: int, m: int, drifts: int, forces: bool) -> int:
    """Bytes of ``N`` coupled steps: the states (displacements and accelerations of every DOF), the element
    forces, the damper histories (deformation, force, temperature, power, heat), the raw history and what
    the result derives (drifts, absolute accelerations), the floor forces.  The state of the modes
    (elements × a few hundred) does not grow with ``N``."""
    return 8 * N * (2 * size + m + 5 * p + 3 * n + drifts + 4 + (size if forces else 0))


def _floor_force_array(forces, N, n, size, substeps):
    """The force vectors at every step, shape (N, size), N, or None without forces."""
    if forces is None:
        return None
    try:
        F = np.asarray(forces, dtype=float)
    except (TypeError, ValueError):
        raise InputError("forces", "must be numbers") from None
    if F.ndim != 2 or F.shape[1] != n:
        raise InputError("forces", f"must have shape (samples, {n}), got {F.shape}")
    if not np.all(np.isfinite(F)):
        raise InputError("forces", "has a NaN or infinite value")
    samples = (N - 1) // int(substeps) + 1
    coarse = np.zeros((samples, n))
    coarse[: min(samples, len(F))] = F[:samples]
    fine = np.arange(N) / int(substeps)
    full = np.zeros((N, size))
    for i in range(n):
        full[:, i] = np.interp(fine, np.arange(samples), coarse[:, i])
    return full


def _hstack(blocks, sparse):
    if sparse:
        import scipy.sparse as sp

        return sp.csr_matrix(sp.hstack(blocks))
    return np.hstack([np.asarray(b) for b in blocks])


def _solver(A, sparse):
    """:func:`.newmark.step_solver` of ``A``, a singular ``A`` named as the self-heating step's."""
    from .newmark import step_solver

    try:
        return step_solver(A, sparse)
    except (RuntimeError, np.linalg.LinAlgError) as err:
        raise ConvergenceError(f"the matrix of the self-heating step is singular ({err}): a mechanism") from None


# -- one pad under an imposed deformation --------------------------------------------------------------------
@dataclass(frozen=True)
class PadHistory:
    """One damper under an imposed deformation: its force, temperature and dissipated power.

    Attributes
    ----------
    time : ndarray, shape (N,)
        s.
    deformation : ndarray, shape (N,)
        m.
    force : ndarray, shape (N,)
        N.
    temperature : ndarray, shape (N,)
        °C.
    power : ndarray, shape (N,)
        W.
    """

    time: np.ndarray
    deformation: np.ndarray
    force: np.ndarray
    temperature: np.ndarray
    power: np.ndarray


def pad_history(network, deformation, dt, pad: ThermalPad, temperature: float, rate=None) -> PadHistory:
    """A damper of ``network`` (parallel elements only) driven by an imposed ``deformation`` (m, at ``k dt``).

    The same reduced-time modes and heat balance as :func:`coupled_newmark_response`, without a structure
    (the driver of the single-damper checks).  ``network`` is at the material's reference temperature.
    ``rate`` (m/s, at ``k dt``) is the deformation's rate; by default the trapezoidal rule's from rest
    (which oscillates about the true rate when the motion does not start from rest: give it then).

    Raises
    ------
    InputError
        ``network``: a series link (internal nodes need a structure: use a model).
    """
    from .newmark import expand_network

    elements, nodes = expand_network(network)
    if nodes > 2:
        raise InputError("network", "pad_history takes parallel networks (no internal nodes)")
    u = np.asarray(deformation, dtype=float)
    h = float(dt)
    N = len(u)
    T0 = float(temperature)
    a0 = float(pad.material.shift_factor(T0)) if pad.material is not None else 1.0
    ve = [e for e in elements if e.kind in ("springpot", "dashpot")]
    springs = sum(e.value for e in elements if e.kind == "spring")
    visc = _Viscous([e.value * a0**e.alpha for e in ve], [e.alpha for e in ve], h, max(N * h, h))
    thermal = _Thermal((pad,), T0, h)
    force, temp, power = np.zeros(N), np.zeros(N), np.zeros(N)
    temp[0] = T0
    force[0] = springs * u[0]
    phi = thermal.ratios(thermal.T)
    P = np.zeros(1)
    ones = np.ones(len(ve))
    rates = None if rate is None else np.asarray(rate, dtype=float)
    d = np.full(len(ve), u[0])
    dv = np.zeros(len(ve)) if rates is None else np.full(len(ve), rates[0])
    for k in range(1, N):
        if thermal.live:
            phi = thermal.predict(P, phi)
        visc.begin(phi[0] * ones)
        d_new = np.full(len(ve), u[k])
        visc.advance(d, d_new)
        dv = (2.0 / h) * (d_new - d) - dv if rates is None else np.full(len(ve), rates[k])
        d = d_new
        force[k] = springs * u[k] + float(np.sum(visc.force(d, dv)))
        P_new = np.array([float(np.sum(visc.power(dv)))])
        if thermal.live:
            thermal.correct(P, P_new)
        P = P_new
        temp[k], power[k] = thermal.T[0], P[0]
    return PadHistory(np.arange(N) * h, u, force, temp, power)


# -- the self-heating part of a history result ---------------------------------------------------------------
#: °C: a pad above it gets a warning (a plausible upper service temperature of VE damping polymers, whose
#: shift laws are fitted over about −20 … 60 °C and which soften, creep and age fast well above it).
SERVICE_LIMIT = 100.0
#: The figure's pad temperatures are drawn at about this many points (every k-th sample).
PLOT_POINTS = 5000
#: s: the figure's hysteresis loops span the first and the last tenth of the record, at most this long.
HYSTERESIS_SPAN = 10.0

@dataclass(frozen=True)
class SelfHeating:
    """What self-heating changed: the pads' temperatures and the peaks with and without heating.

    Attributes
    ----------
    pads : PadTemperatures
    without : HistoryResult
        The ordinary (isothermal) history of the same record and step.
    damping_initial, damping_final : ndarray, optional
        Damping ratios of the lowest modes (:data:`DAMPING_MODES`) with the pads at the initial and at their
        final temperatures (:func:`damping_at`): the loss of damping.
    """

    pads: PadTemperatures
    without: object
    damping_initial: np.ndarray | None = None
    damping_final: np.ndarray | None = None

    @property
    def warnings(self) -> list:
        """One line per damper whose pad passed a plausible service limit of a VE polymer: above
        :data:`SERVICE_LIMIT` (°C), or outside a ``calibrated_range`` (lo, hi), °C, where its shift law carries
        one (the fitted data's range); the lumped pad and the law are then extrapolated."""
        out = []
        pt = self.pads
        peak = np.max(pt.temperature, axis=0)
        low = np.min(pt.temperature, axis=0)
        for d, pd in enumerate(pt.pads):
            reasons = []
            if peak[d] > SERVICE_LIMIT:
                reasons.append(f"above {SERVICE_LIMIT:g} °C, a typical service limit of VE damping polymers")
            law = getattr(pd.material, "shift_law", None)
            rng = getattr(law, "calibrated_range", None)
            if rng is not None:
                lo, hi = rng
                if peak[d] > hi or low[d] < lo:
                    reasons.append(f"outside the range its shift law was fitted on ({lo:g} … {hi:g} °C)")
            if reasons:
                out.append(f"the pad of {pd.label} reaches {peak[d]:.4g} °C (rise {peak[d] - pt.initial:.3g} K), "
                           + " and ".join(reasons) + ": the result is an extrapolation (more heat transfer, a "
                           "larger pad or a shorter load)")
        return out

    def to_dict(self, heated) -> dict:
        """``{"initial_temperature", "dampers": [{"damper", "peak_rise", "final_temperature", "heat",
        "heat_capacity", "heat_transfer", "ambient_temperature"}], "damping_ratio": {"initial", "final"} (lowest
        modes), "peak_with_heating", "peak_without_heating", "change": {"drift", "damper_force"} (ratios − 1)}``
        (°C, K, J, J/K, W/K, m, N)."""
        pk, p0 = heated.peaks, self.without.peaks
        pt = self.pads

        def peaks(pkd):
            return {"drift": pkd["drift"].tolist(), "displacement": pkd["displacement"].tolist(),
                    "absolute_acceleration": pkd["absolute_acceleration"].tolist(),
                    "base_shear": float(pkd["base_shear"]), "damper_force": pkd["damper_force"].tolist(),
                    "damper_deformation": pkd["damper_deformation"].tolist()}

        def num(x):
            return float(x) if np.isfinite(x) else None

        def change(a, b):
            return np.where(b > 0, a / np.where(b > 0, b, 1.0) - 1.0, 0.0).tolist()

        return {
            "initial_temperature": pt.initial,
            "warnings": self.warnings,
            "dampers": [{"damper": pd.label, "peak_rise": float(r), "final_temperature": float(Tf),
                         "heat": float(q), "heat_capacity": num(pd.capacity), "heat_transfer": num(pd.heat_transfer),
                         "ambient_temperature": pd.ambient}
                        for pd, r, Tf, q in zip(pt.pads, pt.peak_rise, pt.final, pt.heat[-1])],
            "damping_ratio": {"initial": None if self.damping_initial is None else self.damping_initial.tolist(),
                              "final": None if self.damping_final is None else self.damping_final.tolist()},
            "peak_with_heating": peaks(pk), "peak_without_heating": peaks(p0),
            "change": {"drift": change(pk["drift"], p0["drift"]),
                       "damper_force": change(pk["damper_force"], p0["damper_force"])},
        }

    def table_lines(self, heated) -> list:
        """The table's self-heating section."""
        pt = self.pads
        lines = [f"Self-heating from {pt.initial:g} °C (reduced-time springpots):",
                 f"{'damper':>16}  {'peak rise [K]':>13}  {'final [°C]':>10}  {'heat [J]':>10}  "
                 f"{'force [N]':>11}  {'no heating':>11}"]
        pk, p0 = heated.peaks, self.without.peaks
        for d, pd in enumerate(pt.pads):
            lines.append(f"{pd.label:>16}  {pt.peak_rise[d]:>13.4g}  {pt.final[d]:>10.4g}  {pt.heat[-1, d]:>10.4g}  "
                         f"{pk['damper_force'][d]:>11.5g}  {p0['damper_force'][d]:>11.5g}")
        if self.damping_initial is not None and self.damping_final is not None:
            lines.append("Damping ratios of the lowest modes: " + ", ".join(
                f"{100 * a:.3g} % → {100 * b:.3g} %" for a, b in zip(self.damping_initial, self.damping_final))
                + " (pads at the initial → final temperatures)")
        lines.append(f"{'drift':>6}  {'with heating [m]':>16}  {'without [m]':>12}  {'change':>8}")
        for i, (a, b) in enumerate(zip(pk["drift"], p0["drift"])):
            lines.append(f"{i + 1:>6}  {a:>16.6g}  {b:>12.6g}  {100 * (a / b - 1) if b else 0.0:>7.3g}%")
        return lines

    def plot(self, heated, path=None, title=None):
        """Pad temperature against time per damper, the hysteresis loop of the hottest damper at the start and
        the end (the first and last tenth of the record, at most :data:`HYSTERESIS_SPAN` each), and the drift
        envelope with and without heating."""
        from ...plotting import finish_figure, pyplot

        plt = pyplot()
        fig, (ax_t, ax_h, ax_e) = plt.subplots(1, 3, figsize=(15, 4.6))
        pt = self.pads
        every = max(1, len(pt.time) // PLOT_POINTS)  # the temperatures are smooth: a few thousand points
        for d, pd in enumerate(pt.pads):
            ax_t.plot(pt.time[::every], pt.temperature[::every, d], lw=1.2, label=pd.label)
        ax_t.set_xlabel("time [s]")
        ax_t.set_ylabel("pad temperature [°C]")
        ax_t.set_title("Pad temperatures")
        ax_t.grid(True, alpha=0.3)
        ax_t.legend(fontsize=7, loc="upper left")
        d = int(np.argmax(pt.peak_rise))
        t = heated.time
        w = heated._in_window()
        defo, force = heated.damper_deformation[:, d], heated.damper_force[:, d]
        span = max(min(t[w][-1] * 0.1, HYSTERESIS_SPAN), t[1] - t[0] if len(t) > 1 else 0.0)
        first = w & (t <= t[0] + span)
        last = w & (t >= t[w][-1] - span)
        ax_h.plot(1e3 * defo[first], 1e-3 * force[first], lw=1.0, label=f"first {span:.3g} s")
        ax_h.plot(1e3 * defo[last], 1e-3 * force[last], lw=1.0, label=f"last {span:.3g} s")
        ax_h.set_xlabel("damper deformation [mm]")
        ax_h.set_ylabel("damper force [kN]")
        ax_h.set_title(f"Hysteresis of {pt.pads[d].label}")
        ax_h.grid(True, alpha=0.3)
        ax_h.legend(fontsize=8, loc="upper left")
        storeys = np.arange(1, len(heated.peaks["drift"]) + 1)
        ax_e.plot(1e3 * self.without.peaks["drift"], storeys, "o-", label=f"isothermal {pt.initial:g} °C")
        ax_e.plot(1e3 * heated.peaks["drift"], storeys, "s--", label="with self-heating")
        ax_e.set_xlabel("peak drift [mm]")
        ax_e.set_ylabel("storey (drift pair)")
        ax_e.set_yticks(storeys)
        ax_e.set_title("Drift envelope")
        ax_e.grid(True, alpha=0.3)
        ax_e.legend(fontsize=8, loc="lower left")
        fig.suptitle(title or f"Self-heating under {heated.record_name}")
        return finish_figure(fig, path)
