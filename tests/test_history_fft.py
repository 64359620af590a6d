"""The frequency-domain time history against independent methods.

- exact state space at α = 1 (``scipy.signal.lsim``, first-order hold; inerters in the mass
  matrix, series dampers with their internal node; built in ``history_reference.py``) for the
  paper's six models, a matrix model with its own influence vector and drift pairs, and the
  sparse storage;
- Duhamel's closed form for a single-degree-of-freedom oscillator under a step, damped and
  undamped (the exponential window needs no decay);
- α = 1/2: the inverse Laplace transform by residues at the exact roots of the polynomial in
  z = s^(1/2) plus the branch-cut integral, for a springpot (V) and a KsB damper.
"""

import math

import numpy as np
import pytest
import scipy.integrate

import vedamp
from vedamp import InputError
from vedamp.response.history import GroundMotion, time_history
from vedamp.io.records import read_record, record_path
from vedamp.model.rheology import MODELS

from history_reference import simulate, state_space

PAPER = {"k0": 4.0e5, "c0": 4.0e4, "b1": 3000.0}
C1, C2, T0 = 6.71, 135.0, 12.0  # Deltane 350


def shift(T):
    """a_T of eq. 20 (WLF), written out here."""
    return 10.0 ** (-C1 * (T - T0) / (C2 + T - T0))


@pytest.fixture(scope="module")
def chopra():
    return read_record(record_path("elcentro_chopra"))


def paper_model(name, sparse=False):
    net = vedamp.make_model(name, **{k: {**PAPER, "alpha": 1.0}[k] for k in MODELS[name]})
    if sparse:
        from vedamp.model.generators import tall_shear_frame

        st = tall_shear_frame(5)
    else:
        st = vedamp.shear_frame([5000.0] * 5, [2.6e6] * 5)
    mat = vedamp.Material("deltane", vedamp.WLF(C1, C2, T0))
    return vedamp.Model(st, (vedamp.DamperGroup(net, [(i, i + 1) for i in range(5)], mat, label=name),))


def frame_K(k, n):
    K = np.zeros((n, n))
    for i in range(n):
        K[i, i] += k
        if i:
            K[i - 1, i - 1] += k
            K[i - 1, i] -= k
            K[i, i - 1] -= k
    return K


def outputs(res):
    return np.hstack([res.displacement, res.absolute_acceleration, res.damper_force])


@pytest.mark.parametrize("T", [0.0, 30.0])
@pytest.mark.parametrize("name", ["V", "K", "VpB", "KpB", "VsB", "KsB"])
def test_six_models_against_exact_state_space(chopra, name, T):
    res = time_history(paper_model(name), chopra, T)
    k0 = PAPER["k0"] if name.startswith("K") else 0.0
    b = PAPER["b1"] if name.endswith("B") else 0.0
    kind = "series" if name.endswith("sB") else "parallel"
    system = state_space(np.eye(5) * 5000.0, None, frame_K(2.6e6, 5), np.ones(5),
                         [(kind, i, i + 1, k0, PAPER["c0"] * shift(T), b) for i in range(5)])
    R = res.info.oversampling
    t, y = simulate(system, chopra.acceleration, chopra.dt, R)  # on the same grid dt/R: exact both
    np.testing.assert_allclose(res.time, t, atol=1e-12)
    got = outputs(res)
    scale = np.abs(y).max(axis=0)
    err = np.abs(got - y) / scale
    assert np.max(err[:, :5]) < 1e-6  # displacements
    assert np.max(err) < 1e-4  # accelerations and forces: the grid's truncation at R pi/dt (measured 2.4e-5)
    np.testing.assert_allclose(np.abs(got).max(axis=0), scale, rtol=2e-5)
    # drifts and base shear from their definitions
    drift = np.diff(np.column_stack([np.zeros(len(t)), y[:, :5]]), axis=1)
    # (the peaks of drifts are refined between the grid's instants: within the grid's sampling bound)
    np.testing.assert_allclose(res.peaks["drift"], np.abs(drift).max(axis=0), rtol=res.info.peak_error)
    assert np.all(res.peaks["drift"] >= np.abs(drift).max(axis=0) * (1 - 1e-5))
    V = -(y[:, 5:10] @ (5000.0 * np.ones(5)))
    assert res.peaks["base_shear"] == pytest.approx(np.abs(V).max(), rel=1e-5)


def test_peaks_are_those_of_the_continuous_response(chopra):
    """The grid's peaks against lsim on a grid 40 times finer than the record (continuous to ~1e-6)."""
    res = time_history(paper_model("KpB"), chopra, 20.0)
    assert res.info.peak_error <= 5e-4
    system = state_space(np.eye(5) * 5000.0, None, frame_K(2.6e6, 5), np.ones(5),
                         [("parallel", i, i + 1, PAPER["k0"], PAPER["c0"] * shift(20.0), PAPER["b1"])
                          for i in range(5)])
    _, y = simulate(system, chopra.acceleration, chopra.dt, 40)
    continuous = np.abs(y).max(axis=0)
    got = np.abs(outputs(res)).max(axis=0)
    assert np.all(np.abs(got / continuous - 1) < 1e-3)
    # displacements and drifts refined between the instants: far closer.  The reference: lsim at dt/40, its
    # largest sample refined by the parabola through it and its neighbours (error ~(ωh)⁴/40 < 1e-9 here)
    def vertex(z):
        k = np.argmax(np.abs(z), axis=0)
        cols = np.arange(z.shape[1])
        sgn = np.sign(z[k, cols])
        zm, z0, zp = sgn * z[k - 1, cols], sgn * z[k, cols], sgn * z[k + 1, cols]
        return z0 - (zp - zm) ** 2 / (8 * (zp - 2 * z0 + zm))

    np.testing.assert_allclose(res.peaks["displacement"], vertex(y[:, :5]), rtol=2e-6)
    drifts = np.diff(np.column_stack([np.zeros(len(y)), y[:, :5]]), axis=1)
    np.testing.assert_allclose(res.peaks["drift"], vertex(drifts), rtol=2e-6)
    drift = vertex(drifts)
    # even from the record's own samples (oversample=1, as for a model too large to oversample): 0.1 %
    coarse_res = time_history(paper_model("KpB"), chopra, 20.0, oversample=1)
    np.testing.assert_allclose(coarse_res.peaks["drift"], drift, rtol=1e-3)
    # the record's own samples miss more than that somewhere: the oversampling is needed
    coarse = np.abs(y[::40]).max(axis=0)
    assert np.max(np.abs(coarse / continuous - 1)) > 1e-3


def test_matrix_model_with_influence_drift_pairs_and_damping():
    rng = np.random.default_rng(3)
    M = np.diag([2000.0, 1500.0, 800.0])
    K = np.array([[5e6, -2e6, 0], [-2e6, 3e6, -1e6], [0, -1e6, 1e6]])
    C = 0.02 * K / 20 + 0.3 * M
    r = np.array([1.0, 0.7, 0.0])
    st = vedamp.Structure(M, K, C, influence=r, drifts=[(0, 2), (1, 3)])
    groups = (vedamp.DamperGroup(vedamp.KpB(2e5, 3e4, 500.0), [(0, 1), (2, 3)]),
              vedamp.DamperGroup(vedamp.KsB(1e5, 2e4, 300.0), [(1, 3)]))
    model = vedamp.Model(st, groups)
    a = rng.standard_normal(600) * 0.1
    a[0] = 0.0  # a jump at t = 0 rings near t = 0 in proportion to a_0 (see the module notes)
    rec = GroundMotion.from_array(a, 0.01, units="g")
    res = time_history(model, rec)
    system = state_space(M, C, K, r, [("parallel", 0, 1, 2e5, 3e4, 500.0), ("parallel", 2, 3, 2e5, 3e4, 500.0),
                                      ("series", 1, 3, 1e5, 2e4, 300.0)])
    t, y = simulate(system, rec.acceleration, rec.dt, res.info.oversampling)
    got = outputs(res)
    scale = np.abs(y).max(axis=0)
    assert np.max(np.abs(got - y) / scale) < 1e-4
    q = np.column_stack([np.zeros(len(t)), y[:, :3]])
    np.testing.assert_allclose(res.drift, np.column_stack([q[:, 2] - q[:, 0], q[:, 3] - q[:, 1]]),
                               atol=2e-5 * np.abs(q).max())
    assert res.peaks["base_shear"] == pytest.approx(np.abs(y[:, 3:6] @ (M @ r)).max(), rel=1e-5)
    assert res.table_columns() == ["time", "displacement_1", "displacement_2", "displacement_3", "drift_1",
                                   "drift_2", "absolute_acceleration_1", "absolute_acceleration_2",
                                   "absolute_acceleration_3"]


def test_sparse_storage_gives_the_dense_answer(chopra):
    short = GroundMotion.from_array(chopra.acceleration[:400], chopra.dt)
    dense = time_history(paper_model("KsB"), short, 20.0, oversample=2)
    sparse = time_history(paper_model("KsB", sparse=True), short, 20.0, oversample=2)
    assert sparse.info.sparse and not dense.info.sparse
    np.testing.assert_allclose(outputs(sparse), outputs(dense), atol=1e-9 * np.abs(outputs(dense)).max())


def sdof_model(m, k, network=None):
    st = vedamp.Structure(np.array([[m]]), np.array([[k]]))
    return vedamp.Model(st, () if network is None else (vedamp.DamperGroup(network, [(0, 1)]),))


@pytest.mark.parametrize("R,tol", [(1, 1e-4), (4, 2e-6), (16, 1e-7)])
@pytest.mark.parametrize("zeta", [0.0, 0.05])
def test_duhamel_step(zeta, R, tol):
    """x(t) = −(a0/ω²)[1 − e^{−ζωt}(cos ω_d t + ζ/√(1−ζ²) sin ω_d t)]: undamped too (no decay, no padding issue)."""
    m, w, a0 = 2.0, 2 * math.pi * 1.5, 0.8
    c = 2 * zeta * m * w
    model = sdof_model(m, m * w**2, vedamp.Dashpot(c) if c else None)
    rec = GroundMotion.from_array(np.full(2001, a0), 0.005)  # 10 s of a step (jump at t = 0)
    res = time_history(model, rec, oversample=R)  # the truncation at R pi/dt falls like R^-3
    t = res.time
    wd = w * math.sqrt(1 - zeta**2)
    exact = -(a0 / w**2) * (1 - np.exp(-zeta * w * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta**2)
                                                         * np.sin(wd * t)))
    assert np.max(np.abs(res.displacement[:, 0] - exact)) < tol * np.abs(exact).max()
    # absolute acceleration: x'' + a0 = −(c x' + k x)/m
    xd = -(a0 / w**2) * np.exp(-zeta * w * t) * (w**2 / wd) * np.sin(wd * t)
    exact_abs = -(c * xd + m * w**2 * exact) / m
    # (the step's jump at t = 0 rings at the first samples, in proportion to a_0 and falling with R)
    late = t > 0.05
    assert np.max(np.abs(res.absolute_acceleration[late, 0] - exact_abs[late])) < 10 * tol * np.abs(exact_abs).max()


def test_window_error_estimate_with_twice_the_padding():
    """A lightly damped fractional oscillator (slow algebraic tail): longer records, same answer to ~1e-9."""
    model = sdof_model(1.0, (2 * math.pi) ** 2, vedamp.V(0.05, 0.3))
    rng = np.random.default_rng(0)
    rec = GroundMotion.from_array(rng.standard_normal(500), 0.01)
    a = time_history(model, rec, oversample=8)
    b = time_history(model, rec, oversample=8, extend=30.0)  # window and padding both longer
    n = len(a.time)
    assert np.max(np.abs(a.displacement - b.displacement[:n])) < 2e-7 * np.abs(a.displacement).max()


# -- α = 1/2: residues at the exact roots plus the branch-cut integral ----------------------------------------


def laplace_step_response(P, roots_z, a0, m, t):
    """x(t) = L⁻¹[−m a0 / (s P(s))] for P analytic off the negative axis with poles s = z² (Re z > 0).

    Residues at s = 0 and at each s_k, plus (1/π)∫_0^∞ Im F(r e^{−iπ}) e^{−rt} dr (r = u²).
    """
    def F(s):
        return -m * a0 / (s * P(s))

    out = np.full(len(t), -m * a0 / P(1e-300 + 0j).real)  # residue at s = 0: −m a0 / P(0)
    for z in roots_z:
        s = z * z
        h = 1e-6 * abs(s)
        dP = (P(s + h) - P(s - h)) / (2 * h)
        out = out + (-m * a0 / (s * dP) * np.exp(s * t)).real
    for i, ti in enumerate(t):
        def g(u):
            s = -(u * u) + 0j
            z = -1j * u  # s^(1/2) below the cut
            return 2 * u * np.imag(F_cut(s, z)) * math.exp(-u * u * ti)
        val, _ = scipy.integrate.quad(g, 0, np.inf, limit=400, epsabs=1e-13, epsrel=1e-11)
        out[i] += val / math.pi
    return out


def _run_half(name):
    m, k, a0 = 1.0, (2 * math.pi) ** 2, 1.0
    c, k0, b = 3.0, 10.0, 0.3
    if name == "V":
        def Pz(s, z):
            return m * s * s + c * z + k
        poly = [m, 0, 0, c, k]  # m z⁴ + c z + k
        network = vedamp.V(c, 0.5)
    else:
        def Pz(s, z):
            kel = k0 + c * z
            return m * s * s + k + b * s * s * kel / (kel + b * s * s)
        # (m z⁴ + k)(b z⁴ + c z + k0) + b z⁴ (c z + k0)
        poly = np.polyadd(np.polymul([m, 0, 0, 0, k], [b, 0, 0, c, k0]), np.polymul([b, 0, 0, 0, 0], [c, k0]))
        network = vedamp.KsB(k0, c, b, 0.5)
    roots = [z for z in np.roots(poly) if z.real > 1e-12]
    global F_cut

    def F_cut(s, z):
        return -m * a0 / (s * Pz(s, z))

    def P(s):
        return Pz(s, np.sqrt(s + 0j))

    t = np.linspace(0.0, 8.0, 81)
    ref = laplace_step_response(P, roots, a0, m, t)
    rec = GroundMotion.from_array(np.full(801, a0), 0.01)
    res = time_history(sdof_model(m, k, network), rec, oversample=8)
    got = np.interp(t, res.time, res.displacement[:, 0])
    return got, ref


F_cut = None


@pytest.mark.parametrize("name", ["V", "KsB"])
def test_half_order_against_residues_and_branch_cut(name):
    got, ref = _run_half(name)
    assert np.max(np.abs(got - ref)) < 2e-6 * np.abs(ref).max()  # measured 4.6e-7 (the grid truncation, R = 8)


def test_step_of_a_half_order_oscillator_to_the_end_of_its_window():
    """Issue 19.7: x'' + 0.5 D^½ x + x = −1 (m = k = 1, a unit step for 20 s), the whole window against the
    residues at the exact roots of z⁴ + 0.5 z + 1 plus the branch-cut integral.  With the record padded to
    twice the window the error grew like e^{σt} to 3e-6 of the peak at t = 18 s; the stated bound is 1e-6."""
    m, k, c, a0 = 1.0, 1.0, 0.5, 1.0
    roots = [z for z in np.roots([m, 0, 0, c, k]) if z.real > 1e-12]
    global F_cut

    def F_cut(s, z):
        return -m * a0 / (s * (m * s * s + c * z + k))

    def P(s):
        return m * s * s + c * np.sqrt(s + 0j) + k

    rec = GroundMotion.from_array(np.full(2001, a0), 0.01)
    res = time_history(sdof_model(m, k, vedamp.V(c, 0.5)), rec)  # default oversampling (R = 1 here)
    assert res.window == pytest.approx(20.0)
    t = np.concatenate([np.arange(0.5, 20.0, 0.5), [19.75, 19.9, 20.0]])
    ref = laplace_step_response(P, roots, a0, m, t)
    idx = np.rint(t / (res.time[1] - res.time[0])).astype(int)
    assert np.allclose(res.time[idx], t)
    err = np.abs(res.displacement[idx, 0] - ref) / np.abs(ref).max()
    assert err.max() < 1e-6, (t[np.argmax(err)], err.max())
    assert err[t == 18.0][0] < 3e-7  # measured 6e-8 (3e-6 before)


# -- the API ----------------------------------------------------------------------------------------------------


def test_api_errors(chopra):
    model = paper_model("KsB")
    with pytest.raises(InputError, match="unknown method"):
        time_history(model, chopra, method="euler")
    with pytest.raises(InputError, match="extend"):
        time_history(model, chopra, extend=-1)
    with pytest.raises(InputError, match="GroundMotion"):
        time_history(model, np.zeros(10))
    with pytest.raises(InputError, match="oversample"):
        time_history(model, chopra, method="newmark", oversample=2)


def test_result_interface(chopra, tmp_path):
    res = time_history(paper_model("KsB"), chopra, 20.0, extend=2.0)
    d = res.to_dict()
    assert set(d) == {"temperature", "record", "peak", "time_of_peak"}
    assert set(d["record"]) == {"name", "dt", "npts", "pga"}
    assert set(d["peak"]) == {"displacement", "drift", "absolute_acceleration", "base_shear", "damper_force",
                                "damper_deformation"}
    assert set(d["time_of_peak"]) == {"drift"} and len(d["time_of_peak"]["drift"]) == 5
    assert res.time[-1] == pytest.approx(chopra.duration + 2.0)
    text = res.to_csv()
    assert text.splitlines()[0] == ",".join(["time"] + [f"displacement_{i}" for i in range(1, 6)]
                                            + [f"drift_{i}" for i in range(1, 6)]
                                            + [f"absolute_acceleration_{i}" for i in range(1, 6)])
    assert "20 °C" in repr(res) and "Base shear" in res.table()
    fig = res.plot(tmp_path / "h.png")
    assert (tmp_path / "h.png").stat().st_size > 10_000
    import matplotlib.pyplot as plt

    plt.close(fig)
    pytest.importorskip("pandas")
    assert res.to_pandas().shape == (len(res.time), 16)


def test_newmark_dispatch(chopra, monkeypatch):
    """time_history(method="newmark") calls adaptive_newmark_response(model, a, dt, temperature=, n_steps=,
    rtol=1e-3) with the record followed by `extend` seconds of zeros, and wraps what it returns."""
    import sys
    import types

    from vedamp.response.history.raw import RawHistory

    seen = {}

    def adaptive_newmark_response(model, ground_acceleration, dt, temperature=None, n_steps=None, *, rtol):
        seen.update(n=len(ground_acceleration), dt=dt, T=temperature, tail=ground_acceleration[-3:].copy(),
                    rtol=rtol)
        N = len(ground_acceleration)
        z = np.zeros((N, model.n))
        return RawHistory(np.arange(N) * dt, z, z, np.asarray(ground_acceleration), np.zeros((N, 5)),
                          np.zeros((N, 5)), "newmark"), 1, 0.0

    fake = types.ModuleType("vedamp.response.history.newmark")
    fake.adaptive_newmark_response = adaptive_newmark_response
    monkeypatch.setitem(sys.modules, "vedamp.response.history.newmark", fake)
    res = time_history(paper_model("KsB"), chopra, 20.0, method="newmark", extend=1.0)
    assert seen["n"] == chopra.npts + 50 and seen["dt"] == chopra.dt and seen["T"] == 20.0
    assert np.all(seen["tail"] == 0) and seen["rtol"] == 1e-3
    assert res.method == "newmark" and res.window == pytest.approx(chopra.duration + 1.0)
    assert res.peaks["absolute_acceleration"][0] == pytest.approx(chopra.pga)


@pytest.mark.parametrize("eps", [1e-4, 1e-6])
def test_wrap_error_estimate_is_met_and_tight(monkeypatch, eps):
    """The documented bound |error| ≤ ε/(1 − ε) sup|y(t ≥ T_p)|: an undamped oscillator (whose response never
    decays, so the bound is reached) with a coarse ε."""
    import vedamp.response.history.frequency_domain as fd

    monkeypatch.setattr(fd, "WRAP_EPSILON", eps)
    m, w, a0 = 1.0, 2 * math.pi, 1.0
    # a step for 10.5 periods: it ends at x = −2 a0/ω², ẋ = 0, so the free vibration afterwards has amplitude
    # 2 a0/ω² (up to the last step's ramp): sup |y(t ≥ T_p)| = 2 a0/ω²
    rec = GroundMotion.from_array(np.full(1051, a0), 0.01)
    res = time_history(sdof_model(m, m * w**2), rec, oversample=16)
    exact = -(a0 / w**2) * (1 - np.cos(w * res.time))
    sup = 2 * a0 / w**2
    err = np.max(np.abs(res.displacement[:, 0] - exact))
    assert err <= eps / (1 - eps) * sup * 1.05
    assert err >= 0.05 * eps * sup  # and not far below it: the estimate is the error's size


def test_peak_sample_is_the_first_largest_magnitude():
    """refined_peak finds the largest |y| from the extremes (no |y| array): the index np.argmax(|y|) gives,
    the earlier sample when a maximum and a minimum tie in magnitude, the first NaN where there is one."""
    from vedamp.response.history.result import refined_peak

    rng = np.random.default_rng(3)
    for trial in range(300):
        y = rng.integers(-3, 4, size=(int(rng.integers(1, 9)), 6)).astype(float)  # small integers: many ties
        if trial % 5 == 0:
            y[int(rng.integers(0, y.shape[0])), 2] = np.nan
        for smooth in (False, True):
            peak, k, _ = refined_peak(y, smooth)
            assert np.array_equal(k, np.argmax(np.abs(y), axis=0))
            if not smooth:
                np.testing.assert_array_equal(peak, np.abs(y[k, np.arange(6)]))
    y = np.array([[1.0, -2.0], [-3.0, 2.0], [3.0, 0.5]])  # column 0: −3 before 3; column 1: −2 before 2
    assert refined_peak(y, False)[1].tolist() == [1, 0]


def test_tall_lightly_damped_frame_longer_than_the_record(chopra):
    """A 40-storey frame whose first period (7.1 s) is longer than the record (6 s), KsB dampers in the lowest
    two storeys only (the upper modes almost undamped), 20 s of free vibration after it: the regime where too
    little padding would wrap the free vibration back onto the window's start.  The FFT history against the
    exact state space over the whole window; Newmark at the record's step is the one that is off, and it
    converges to the exact response at second order as the step falls (its period error)."""
    n, dampers = 40, 2
    a = chopra.acceleration[:301]  # 6 s at 0.02 s
    rec = GroundMotion.from_array(a, chopra.dt)
    st = vedamp.shear_frame([5000.0] * n, [2.6e6] * n)
    mat = vedamp.Material("deltane", vedamp.WLF(C1, C2, T0))
    net = vedamp.make_model("KsB", **{**PAPER, "alpha": 1.0})
    model = vedamp.Model(st, (vedamp.DamperGroup(net, [(i, i + 1) for i in range(dampers)], mat),))
    first_period = 2 * math.pi / model.undamped_modes()[0][0]
    assert first_period > rec.duration
    extend = 20.0
    res = time_history(model, rec, 20.0, extend=extend)
    system = state_space(np.eye(n) * 5000.0, None, frame_K(2.6e6, n), np.ones(n),
                         [("series", i, i + 1, PAPER["k0"], PAPER["c0"] * shift(20.0), PAPER["b1"])
                          for i in range(dampers)])
    tail = np.zeros(int(round(extend / rec.dt)))
    R = res.info.oversampling
    t, y = simulate(system, np.concatenate([a, tail]), rec.dt, R)
    np.testing.assert_allclose(res.time, t, atol=1e-9)
    drift = np.diff(np.column_stack([np.zeros(len(t)), y[:, :n]]), axis=1)
    scale = np.abs(drift).max()
    assert np.max(np.abs(res.drift - drift)) < 1e-6 * scale  # measured 1e-8
    free = t > rec.duration + 10.0  # the free vibration long after the record: what a wrap-around would spoil
    assert np.max(np.abs(res.drift[free] - drift[free])) < 1e-6 * scale
    # Newmark (trapezoidal) at the record's step, a quarter and a sixteenth of it, on the record's samples
    exact = drift[::R]
    errors = []
    for substeps in (1, 4, 16):
        nm = time_history(model, rec, 20.0, method="newmark", substeps=substeps, extend=extend)
        errors.append(np.linalg.norm(nm.drift[::substeps] - exact) / np.linalg.norm(exact))
    assert errors[0] > 5e-2  # measured 11 %: the differences between FFT and Newmark are Newmark's
    assert 12 < errors[1] / errors[2] < 20  # second order (16 in the limit; 6 from dt to dt/4, ω dt near 1)
