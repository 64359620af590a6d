"""The FFT grid's transfer function interpolated above the structure's frequencies against exact solves at every
grid frequency (:mod:`vedamp.response.history.smooth_band`)."""

import numpy as np
import pytest

import vedamp
from vedamp.io.records import read_record, record_path
from vedamp.response.history import frequency_domain as fd
from vedamp.response.history import smooth_band


def frame(n, network, storeys):
    st = vedamp.shear_frame([5000.0] * n, [2.6e6] * n)
    return vedamp.Model(st, (vedamp.DamperGroup(network, [(i, i + 1) for i in range(storeys)]),))


def grid_and_exact(model):
    rec = read_record(record_path("elcentro_chopra"))
    padded = fd.padded_length(rec.steps_with(0.0))
    R, _, _ = fd.oversampling(model, rec.dt, padded)
    s = fd.prepare_record(rec, R, 0.0, padded).s
    rhs = fd.transfer_rhs(model)

    def solve(points):
        return fd._solve_H(model, points, None, rhs)

    return s, solve, solve(s)[0]


def test_interpolated_band_is_the_exact_solve():
    model = frame(40, vedamp.KsB(4e5, 4e4, 3000.0), 5)
    s, solve, exact = grid_and_exact(model)
    grid, sparse = smooth_band.solve_on_grid(solve, s, model.n, fd.highest_frequency(model))
    band = grid.band
    H = grid.rows(0, model.n)
    assert band.interpolated > 0.8 * len(s) and band.solved + band.interpolated == len(s)
    assert band.nodes < 0.05 * len(s)
    err = np.abs(H - exact).max(axis=1) / np.abs(exact).max(axis=1)
    assert err.max() < 1e-12  # measured 1e-15
    # blocks of rows, and projections (a damper's deformation, a sum of floors), as the FFT history takes them
    np.testing.assert_array_equal(grid.rows(7, 19), H[7:19])
    A = np.zeros((2, model.n))
    A[0, 0], A[1, 3], A[1, 4] = 1.0, -1.0, 1.0
    np.testing.assert_allclose(grid.left(A), A @ exact, rtol=0, atol=1e-12 * np.abs(A @ exact).max())


def test_poles_above_the_structure_are_solved_exactly():
    """Stiff, lightly damped dampers (k0 = 40 k) lift the frame's frequencies to 6.4 times the bare frame's:
    resonances inside the band the interpolation would cover.  Those panels do not converge and are solved
    at every grid frequency; the result is the exact one all the same."""
    model = frame(5, vedamp.make_model("K", k0=40 * 2.6e6, c0=200.0, alpha=1.0), 5)
    s, solve, exact = grid_and_exact(model)
    start = smooth_band.START * fd.highest_frequency(model)
    grid, _ = smooth_band.solve_on_grid(solve, s, model.n, fd.highest_frequency(model))
    band, H = grid.band, grid.rows(0, model.n)
    assert band.solved > np.count_nonzero(s.imag < start)  # some panel above the start fell back
    err = np.abs(H - exact).max(axis=1) / np.abs(exact).max(axis=1)
    assert err.max() < 1e-12


@pytest.mark.parametrize("n", [16, 64])
def test_barycentric_weights_reproduce_polynomials(n):
    nodes = smooth_band._nodes(3.0, 7.0, n)
    x = np.linspace(3.0, 7.0, 101)
    W = smooth_band._barycentric(x, nodes)
    coef = np.random.default_rng(1).standard_normal(n + 1)
    p = np.polynomial.Chebyshev(coef, domain=[3.0, 7.0])
    np.testing.assert_allclose(W @ p(nodes), p(x), atol=1e-12 * np.abs(coef).sum())


def test_check_points_alone_refuse_an_unresolved_panel(monkeypatch):
    """The second guard: with the coefficient test switched off, the exact solves between the nodes still
    send the resonant panels to the exact solve."""
    monkeypatch.setattr(smooth_band, "_converged", lambda values: True)
    test_poles_above_the_structure_are_solved_exactly()


def test_oversampling_counts_only_the_solved_frequencies():
    """A 100-storey dense frame: solving every frequency of R bands by dense LU would exceed the solve budget
    beyond R = 1 or 2 (the peaks of accelerations then off by up to 4 %); with the band interpolated the solves
    are those below 2 ω_max whatever R, and the oversampling the peak tolerance asks for is taken."""
    model = frame(100, vedamp.KsB(4e5, 4e4, 3000.0), 5)
    assert not model.sparse
    rec = read_record(record_path("elcentro_chopra"))
    padded = fd.padded_length(rec.steps_with(0.0))
    full, _, _ = fd.oversampling(model, rec.dt, padded)
    R, omega_top, bound = fd.oversampling(model, rec.dt, padded, interpolated=True)
    assert full < R
    assert R == int(np.ceil(omega_top * rec.dt / np.sqrt(8 * fd.PEAK_TOLERANCE))) and bound <= fd.PEAK_TOLERANCE


@pytest.mark.parametrize("network", [vedamp.KsB(4e5, 4e4, 3000.0, alpha=0.5),
                                     vedamp.make_model("K", k0=40 * 2.6e6, c0=200.0, alpha=1.0)],
                         ids=["KsB-0.5", "stiff-K"])
def test_design_record_peaks_equal_those_of_exact_solves(monkeypatch, network):
    """The design objectives under records (record_peaks) take H from the interpolated grid (grid_transfer):
    their drift, acceleration and damper-force peaks equal those from exact solves at every grid frequency,
    for a fractional damper and for stiff dampers whose resonances lie in the interpolated band."""
    from vedamp.design import response_objectives as ro

    model = frame(5, network, 5)
    rec = read_record(record_path("elcentro_chopra"))
    quantities = ("drift", "absolute_acceleration", "damper_force")
    suite = ro.PreparedSuite([rec], 0.0, model, quantities)
    s = suite.prepared[("damper_force", 0)].s
    grid = smooth_band.solve_on_grid(lambda p: fd._solve_H(model, p, 0.0, fd.transfer_rhs(model)), s, model.n,
                                     fd.highest_frequency(model))[0]
    assert grid.band.interpolated > 0  # the band is used (on the stiff frame above its fallen-back panels)
    interpolated = ro.record_peaks(model, suite, [0.0, 40.0])
    monkeypatch.setattr(fd, "grid_transfer", fd.transfer)  # every grid frequency solved
    exact = ro.record_peaks(model, suite, [0.0, 40.0])
    for q in quantities:
        np.testing.assert_allclose(interpolated[q], exact[q], rtol=1e-11, atol=0)
