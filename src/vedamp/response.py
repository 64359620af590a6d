"""Frequency response to harmonic ground acceleration (eqs. 14–17).

For a unit ground acceleration ``a_g = e^{iωt}`` the steady-state displacements
relative to the ground are::

    H(ω) = −D(iω)⁻¹ M r_p

with the allocation vector ``r_p`` (ones for a shear frame; the structure's
``influence`` otherwise).  The drift of storey ``i`` is ``ΔH_i = |H_i − H_{i−1}|``
with ``H_0 = 0``, and the sum of drifts ``S_m(ω) = Σ_i ΔH_i``; a structure
given by matrices may name its own drift pairs ``|H_j − H_i|`` instead
(:attr:`~vedamp.structure.Structure.drifts`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import InputError
from .results import Result
from .structure import drifts_between, storey_pairs

__all__ = ["FrequencyResponse", "frequency_response", "sum_of_drifts", "sum_of_drifts_at"]


@dataclass(frozen=True, repr=False)
class FrequencyResponse(Result):
    """Displacement response to unit harmonic ground acceleration.

    Attributes
    ----------
    omega : ndarray, shape (W,)
        Excitation frequencies, rad/s.
    displacement : ndarray of complex, shape (W, n)
        ``H_i(ω)``, m per m/s² of ground acceleration (i.e. s²).
    temperature : float or None
        °C.
    drift_pairs : ndarray of int, shape (P, 2), optional
        DOF pairs ``(i, j)`` (1-based, 0 the ground) of the drifts; the
        consecutive DOFs (storeys) by default.
    """

    omega: np.ndarray
    displacement: np.ndarray
    temperature: float | None = None
    drift_pairs: np.ndarray | None = None

    @property
    def drift(self) -> np.ndarray:
        """``ΔH = |H_j − H_i|`` per drift pair (``H_0 = 0``; storeys ``|H_i − H_{i−1}|`` by default),
        shape (W, P), s²."""
        H = self.displacement
        return drifts_between(H, storey_pairs(H.shape[1]) if self.drift_pairs is None else self.drift_pairs)

    @property
    def sum_of_drifts(self) -> np.ndarray:
        """``S_m(ω) = Σ_i ΔH_i``, shape (W,), s²."""
        return self.drift.sum(axis=1)

    def columns(self) -> list[str]:
        """CSV column names: ``omega, displacement_1..n, drift_1..P, sum_of_drifts`` (``P = n`` storeys by
        default)."""
        n = self.displacement.shape[1]
        P = n if self.drift_pairs is None else len(self.drift_pairs)
        return (["omega"] + [f"displacement_{i}" for i in range(1, n + 1)]
                + [f"drift_{i}" for i in range(1, P + 1)] + ["sum_of_drifts"])

    def to_array(self) -> np.ndarray:
        """The CSV table as a float array, shape (W, n + P + 2)."""
        return np.column_stack([self.omega, np.abs(self.displacement), self.drift, self.sum_of_drifts])

    def table_columns(self) -> list[str]:
        """The CSV header, :meth:`columns`."""
        return self.columns()

    def table_rows(self):
        """One row per frequency: ``ω, |H_i|, ΔH_i, S_m``."""
        return self.to_array()

    def summary(self) -> str:
        """``20 °C: 500 frequencies 1 … 60 rad/s, 5 DOFs, peak S_m = 12.3 s^2 at 6.28 rad/s``."""
        temp = "reference temperature" if self.temperature is None else f"{self.temperature:g} °C"
        sm = self.sum_of_drifts
        k = int(np.nanargmax(sm)) if np.any(np.isfinite(sm)) else 0
        return (f"{temp}: {len(self.omega)} frequencies {self.omega[0]:g} … {self.omega[-1]:g} rad/s, "
                f"{self.displacement.shape[1]} DOFs, peak S_m = {sm[k]:.4g} s^2 at {self.omega[k]:.4g} rad/s")

    def plot(self, path=None, title=None):
        """The drift FRFs and their sum against ω; see :func:`vedamp.plotting.plot_frf`."""
        from .plotting import plot_frf

        return plot_frf([self], path=path, title=title)


def frequency_response(model, omega, temperature=None, influence=None) -> FrequencyResponse:
    """Displacements ``H(ω)`` for unit harmonic ground acceleration (eq. 16).

    Parameters
    ----------
    model : Model
    omega : array_like, shape (W,)
        Excitation frequencies, rad/s (non-negative).
    temperature : float, optional
        °C; the model's default if omitted.
    influence : array_like, shape (n,), optional
        Allocation vector ``r_p``; the structure's
        :attr:`~vedamp.structure.Structure.ground_influence` by default.

    Returns
    -------
    FrequencyResponse
    """
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    if not np.all(np.isfinite(w)) or np.any(w < 0):
        raise InputError("omega", "frequencies must be finite and not negative")
    n = model.n
    r = _influence(model, influence)
    pairs = model.structure.drift_pairs
    T = model.resolve_temperature(temperature)
    if model.sparse:
        return FrequencyResponse(w, _sparse_response(model, w, T, r), T, pairs)
    D = model.dynamic_stiffness(1j * w, T)
    rhs = -(model.structure.mass @ r)
    try:
        H = np.linalg.solve(D, np.broadcast_to(rhs.astype(complex), (len(w), n))[..., None])[..., 0]
    except np.linalg.LinAlgError:
        raise InputError("omega", "D(iω) is singular at one of the frequencies (an undamped resonance)") from None
    return FrequencyResponse(w, H, T, pairs)


def _influence(model, influence):
    if influence is None:
        return model.structure.ground_influence
    r = np.asarray(influence, dtype=float)
    if r.shape != (model.n,):
        raise InputError("influence", f"must have {model.n} entries")
    return r


def sum_of_drifts(model, omega, temperature=None, influence=None) -> float:
    """``S_m(ω)`` of eq. 17 at a single frequency ``omega`` (rad/s)."""
    return float(frequency_response(model, [omega], temperature, influence).sum_of_drifts[0])


def sum_of_drifts_at(model, omega, temperature=None, influence=None) -> np.ndarray:
    """``S_m`` at pairs of frequency and temperature, solved as one batch.

    Parameters
    ----------
    model : Model
    omega : array_like, shape (W,)
        Frequencies, rad/s.
    temperature : float, array_like of shape (W,), or None
        °C, one for all or one per frequency.
    influence : array_like, shape (n,), optional
        Allocation vector ``r_p``; the structure's by default.

    Returns
    -------
    ndarray, shape (W,)
        Sum of drifts, s².
    """
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    n = model.n
    r = _influence(model, influence)
    T = model.resolve_temperature(temperature)
    if model.sparse:
        H = _sparse_response(model, w, T, r)
    else:
        D = model.dynamic_stiffness(1j * w, T)
        rhs = np.broadcast_to(-(model.structure.mass @ r).astype(complex), (len(w), n))
        H = np.linalg.solve(D, rhs[..., None])[..., 0]
    return model.structure.drifts_of(H).sum(axis=1)


def _sparse_response(model, omega, temperature, influence):
    """``H(ω)`` of a sparse model, one sparse LU per frequency; shape (W, n)."""
    import scipy.sparse.linalg as spla

    temps = np.broadcast_to(np.asarray(np.nan if temperature is None else temperature, dtype=float), omega.shape)
    rhs = -(model.structure.mass @ influence).astype(complex)
    H = np.zeros((len(omega), model.n), dtype=complex)
    for i, (w, T) in enumerate(zip(omega, temps)):
        D = model.dynamic_stiffness_sparse(1j * w, None if temperature is None else T)
        try:
            H[i] = spla.splu(D).solve(rhs)
        except RuntimeError:
            raise InputError("omega", f"D(iω) is singular at ω = {w:g} rad/s (an undamped resonance)") from None
    return H
