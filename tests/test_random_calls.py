"""The spectral quadrature's call structure: blocks sized from a known width, and the tail's points evaluated
with each decade's integration — fewer calls of the integrand (each one a batch of point solves with a fixed
overhead), the same values, and the closed form."""

import math

import numpy as np

from vedamp.response.random.quadrature import integrate
from vedamp.response.random.tails import extend_to_tail


def _counted(fn):
    calls = []

    def wrapped(w):
        calls.append(len(w))
        return fn(w)

    return wrapped, calls


def _lorentz(w):
    """``[f, ω f, ω² f]`` with ``f = 1/(1 + ω²)²`` for two outputs (``f`` and ``2 f``): shape (W, 6)."""
    f = 1.0 / (1.0 + w * w) ** 2
    g = np.stack([f, 2.0 * f], axis=1)
    return np.concatenate([g, w[:, None] * g, (w * w)[:, None] * g], axis=1)


def test_known_width_is_one_call_per_round_with_the_same_values():
    edges = np.geomspace(1e-2, 50.0, 30)
    plain, calls_plain = _counted(_lorentz)
    sized, calls_sized = _counted(_lorentz)
    a = integrate(plain, edges, rtol=1e-10)
    b = integrate(sized, edges, rtol=1e-10, width=6)
    assert np.array_equal(a.value, b.value)
    assert calls_plain[0] == 15 and calls_sized[0] == 15 * (len(edges) - 1)  # without the width: one interval
    assert len(calls_sized) < len(calls_plain)


def test_tail_points_evaluated_with_the_integration_match_the_closed_form():
    # ∫_0^∞ ω^k/(1 + ω²)² dω = π/4, 1/2, π/4 (k = 0, 1, 2); λ2's tail decays like 1/ω: many decades
    top = 5.0
    base = integrate(_lorentz, np.concatenate([[0.0], np.geomspace(1e-3, top, 40)]), rtol=1e-12, width=6)
    results = {}
    for fused in (False, True):
        fn, calls = _counted(_lorentz)
        tail_fn, tail_calls = _counted(_lorentz)
        total, tail, diverge, end, _ = extend_to_tail(fn, tail_fn, top, 2, base.value.reshape(3, 2).copy(),
                                                      1e-9, 1e4, plain_beyond=fused)
        results[fused] = (total + tail, end, len(calls) + len(tail_calls))
        assert not diverge.any()
    (exact_off, end_off, n_off), (exact_on, end_on, n_on) = results[False], results[True]
    assert end_on == end_off > top
    np.testing.assert_allclose(exact_on, exact_off, rtol=1e-14, atol=0.0)
    closed = np.array([[math.pi / 4], [0.5], [math.pi / 4]]) * np.array([[1.0, 2.0]])
    np.testing.assert_allclose(exact_on, closed, rtol=1e-9)
    assert n_on < n_off  # the next decade's tail points come with the integration's first call


def test_banded_term_products_equal_the_dense_ones():
    from vedamp import DamperGroup, Model, shear_frame
    from vedamp.model.rheology import KsB
    from vedamp.operators.assembly import point_operator
    from vedamp.response.random.residues import _apply, _tridiagonal_bands

    n = 40
    st = shear_frame([5000.0] * n, [2.6e6 * (1 + 0.01 * i) for i in range(n)], rayleigh=(0.1, 1e-4))
    model = Model(st, [DamperGroup(KsB(k0=4e5, c0=4e4, b1=3000.0, alpha=0.6), [(0, 1), (2, 3), (5, 6)])])
    op, _ = point_operator(model, np.zeros(1, dtype=complex), None)
    bands = _tridiagonal_bands(op)
    assert bands is not None
    Q = np.random.default_rng(1).standard_normal((op.size, 7)) + 1j * np.random.default_rng(2).standard_normal((op.size, 7))
    dense = np.array([np.asarray(term.matrix) @ Q for term in op.terms])
    np.testing.assert_allclose(_apply(op, Q, bands), dense, rtol=0, atol=1e-12 * np.abs(dense).max())


def test_banded_products_of_unsymmetric_bands():
    from vedamp.response.random.residues import _apply

    rng = np.random.default_rng(3)
    n, t = 9, 2
    bands = rng.standard_normal((t, 3, n)) + 0j
    bands[:, 0, 0] = bands[:, 2, -1] = 0.0  # outside the matrix in LAPACK's storage
    dense = np.zeros((t, n, n))
    for k in range(t):
        dense[k] = (np.diag(bands[k, 1].real) + np.diag(bands[k, 0, 1:].real, 1)
                    + np.diag(bands[k, 2, :-1].real, -1))
    Q = rng.standard_normal((n, 4))
    np.testing.assert_allclose(_apply(None, Q, bands), dense @ Q, rtol=1e-14, atol=1e-14)


def test_solve_operator_takes_the_callers_coefficients(monkeypatch):
    """Given ``coefficients``, the kernel does not evaluate them again, and solves the same systems (against a
    dense solve of the assembled operator)."""
    from vedamp import DamperGroup, Model, shear_frame
    from vedamp.model.rheology import KsB
    from vedamp.operators.assembly import point_operator
    from vedamp.operators.kernel import solve_operator

    n = 30
    model = Model(shear_frame([5000.0] * n, [2.6e6] * n, rayleigh=(0.1, 1e-4)),
                  [DamperGroup(KsB(k0=4e5, c0=4e4, b1=3000.0, alpha=0.6), [(0, 1), (4, 5)])])
    s = 1j * np.linspace(1.0, 80.0, 9)
    op, p = point_operator(model, s, None)
    f, _ = op.coefficients(s, p)
    rhs = np.random.default_rng(4).standard_normal((len(s), op.size)) + 0j
    monkeypatch.setattr(type(op), "coefficients", lambda *a, **k: (_ for _ in ()).throw(AssertionError("called")))
    x = solve_operator(op, s, p, rhs, per_point=True, coefficients=f).x
    exact = np.array([np.linalg.solve(op.assembled(f[i:i + 1])[0], rhs[i]) for i in range(len(s))])
    np.testing.assert_allclose(x, exact, rtol=1e-10, atol=0.0)


def test_inverse_tail_matches_closed_forms():
    """∫_Ω^∞ ω^k f dω in t = Ω/ω: f = 1/(1 + ω²)² (rational: one rule) and f = ω⁻⁴(1 + ω^−½) (a fractional
    correction, t^½ at t = 0: bisected), against their antiderivatives; an f whose λ1, λ2 diverge is refused."""
    import pytest

    from vedamp.errors import ConvergenceError
    from vedamp.response.random.tails import inverse_tail, inverse_tail_points

    top = 5.0
    atan, q = math.atan(top), top / (2.0 * (1.0 + top * top))
    lorentz = np.array([[math.pi / 4 - q - atan / 2], [1.0 / (2.0 * (1.0 + top * top))], [math.pi / 4 - atan / 2 + q]])
    fn, calls = _counted(_lorentz)
    first = _lorentz(inverse_tail_points(top))
    tail, evaluations = inverse_tail(fn, top, 2, np.full(6, 1e-15), first=first)
    np.testing.assert_allclose(tail, lorentz * np.array([[1.0, 2.0]]), rtol=1e-12)

    def fractional(w):
        f = w ** -4.0 * (1.0 + w ** -0.5)
        return np.stack([f, w * f, w * w * f], axis=1)

    exact = np.array([[top ** (k - 3.0) / (3.0 - k) + top ** (k - 3.5) / (3.5 - k)] for k in range(3)])
    tail, evaluations = inverse_tail(fractional, top, 1, 1e-12 * exact.ravel())
    np.testing.assert_allclose(tail, exact, rtol=1e-11)
    assert evaluations > 15  # the t^½ term needs the bisection near t = 0

    def slow(w):  # f = 1/(1 + ω²): λ1 and λ2 diverge
        f = 1.0 / (1.0 + w * w)
        return np.stack([f, w * f, w * w * f], axis=1)

    with pytest.raises(ConvergenceError):
        inverse_tail(slow, top, 1, np.full(3, 1e-12))
