"""The point-solve kernel against dense solves of hand-assembled matrices, on each of its three paths."""

import numpy as np
import pytest
import scipy.sparse as sp

import vedamp
from vedamp.model.generators import shear_frame_model
from vedamp.nep.split import SplitOperator, Term, monomial
from vedamp.operators.assembly import point_operator
from vedamp.studies.demo import paper_model
from vedamp.operators.kernel import solve_operator, solve_points, solver_kind


def paper_frame_D(s, T):
    """eq. 13 of the paper's KsB frame written out: s²M + K + B(s) L with B of eq. 6 and the WLF shift."""
    n, m, k = 5, 5000.0, 2.6e6
    k0, c0, b1, T0, C1, C2 = 4e5, 4e4, 3000.0, 12.0, 6.71, 135.0
    aT = 10.0 ** (-C1 * (T - T0) / (C2 + T - T0))
    kel = k0 + c0 * aT * s
    B = b1 * s**2 * kel / (kel + b1 * s**2)
    L = np.diag(np.full(n, 2.0)) - np.diag(np.ones(n - 1), 1) - np.diag(np.ones(n - 1), -1)
    L[-1, -1] = 1.0
    return s**2 * m * np.eye(n) + (k + B) * L


@pytest.fixture(scope="module")
def paper():
    return paper_model("KsB")


@pytest.mark.parametrize("method", ["dense", "banded"])  # the paper's frame: dense LU by default
def test_dense_points_equal_hand_assembled_solves(paper, method, monkeypatch):
    import vedamp.operators.kernel as kernel

    if method == "banded":  # as the FRF design asks (tridiagonal_from=2)
        monkeypatch.setattr(kernel, "BANDED_DENSE_ABOVE", 2)
    s = 1j * np.linspace(0.5, 60.0, 37)
    temps = np.linspace(0.0, 40.0, 37)  # one temperature per point
    rhs = -5000.0 * np.ones(5)
    got = solve_points(paper, s, temps, rhs)
    want = np.array([np.linalg.solve(paper_frame_D(si, Ti), rhs) for si, Ti in zip(s, temps)])
    assert got.method == method and not got.singular.any()
    np.testing.assert_allclose(got.x, want, rtol=1e-12, atol=0)


def test_several_and_per_point_right_hand_sides(paper):
    s = 1j * np.linspace(1.0, 30.0, 9) - 0.3
    B = np.random.default_rng(1).normal(size=(9, 5, 3)) + 0j
    got = solve_points(paper, s, 20.0, B, per_point=True)
    want = np.array([np.linalg.solve(paper_frame_D(si, 20.0), Bi) for si, Bi in zip(s, B)])
    np.testing.assert_allclose(got.x, want, rtol=1e-12)
    shared = solve_points(paper, s, 20.0, B[0])
    np.testing.assert_allclose(shared.x, np.array([np.linalg.solve(paper_frame_D(si, 20.0), B[0]) for si in s]),
                               rtol=1e-12)


def test_banded_and_sparse_paths_agree_with_dense(monkeypatch):
    material = vedamp.Material("deltane350", vedamp.WLF(6.71, 135.0, 12.0))
    model = shear_frame_model(150, n_dampers=3, network=vedamp.KsB(4e5, 4e4, 3000.0, 0.5), material=material)
    assert model.sparse
    s = 1j * np.geomspace(0.5, 40.0, 11)
    rhs = -(model.structure.mass @ model.structure.ground_influence).astype(complex)
    op, p = point_operator(model, s, 20.0)
    dense_op = op.with_storage(sparse=False)
    want = solve_operator(dense_op, s, p, rhs)
    banded = solve_operator(op, s, p, rhs, dofs_first=True)
    assert solver_kind(op) == "banded" and banded.method == "banded"
    np.testing.assert_allclose(banded.x.T, want.x, rtol=1e-10, atol=1e-14 * np.abs(want.x).max())
    import vedamp.operators.kernel as kernel

    monkeypatch.setattr(kernel, "MAX_BAND", 1)  # too wide for the banded path: one sparse LU per point
    splu = solve_operator(op, s, p, rhs)
    assert splu.method == "sparse"
    np.testing.assert_allclose(splu.x, want.x, rtol=1e-10, atol=1e-14 * np.abs(want.x).max())


@pytest.mark.parametrize("sparse", [False, True])
def test_singular_points_are_flagged_one_way(sparse):
    # T(s) = diag(1, s): exactly singular at s = 0, regular elsewhere
    A0, A1 = np.diag([1.0, 0.0]), np.diag([0.0, 1.0])
    if sparse:
        A0, A1 = sp.csr_matrix(A0), sp.csr_matrix(A1)
    op = SplitOperator([Term(A0, monomial(0)), Term(A1, monomial(1))])
    s = np.array([2.0, 0.0, 1j])
    out = solve_operator(op, s, 0, np.array([1.0, 1.0]))
    np.testing.assert_array_equal(out.singular, [False, True, False])
    assert np.isnan(out.x[1]).all()
    np.testing.assert_allclose(out.x[[0, 2]], [[1.0, 0.5], [1.0, -1j]])
    assert out.first_singular(s) == 0.0


@pytest.mark.parametrize("n", [9, 41])
def test_tridiagonal_elimination_pivots_like_lapack(n):
    from vedamp.operators.kernel import tridiagonal_solve

    rng = np.random.default_rng(0)
    B = 200
    sub, sup = (rng.normal(size=(B, n - 1)) + 1j * rng.normal(size=(B, n - 1)) for _ in range(2))
    diag = 1e-3 * (rng.normal(size=(B, n)) + 1j * rng.normal(size=(B, n)))  # tiny pivots: rows must swap
    rhs = rng.normal(size=(B, n, 2)) + 0j
    x, ok = tridiagonal_solve(sub, diag, sup, rhs)
    A = np.zeros((B, n, n), dtype=complex)
    i = np.arange(n)
    A[:, i, i], A[:, i[1:], i[:-1]], A[:, i[:-1], i[1:]] = diag, sub, sup
    assert ok.all()
    np.testing.assert_allclose(x, np.linalg.solve(A, rhs), rtol=0, atol=1e-12 * np.abs(x).max())
    sub[3, 0] = diag[3, 0] = 0.0  # a zero first column: singular
    assert list(np.nonzero(~tridiagonal_solve(sub, diag, sup, rhs[:, :, 0])[1])[0]) == [3]


def test_tridiagonal_growth_check_sends_unstable_systems_to_pivoting(monkeypatch):
    """Without interchanges a tiny pivot makes |L||U| huge and the solution wrong: such systems are solved
    again by LAPACK's gtsv (counted), the benign ones (diagonally dominant) are not; both against a dense
    solve."""
    import scipy.linalg.lapack as lapack

    from vedamp.operators.kernel import TRIDIAGONAL_GROWTH, tridiagonal_solve

    rng = np.random.default_rng(1)
    B, n = 50, 30
    sub, sup = (rng.normal(size=(B, n - 1)) + 1j * rng.normal(size=(B, n - 1)) for _ in range(2))
    diag = 6.0 + rng.normal(size=(B, n)) + 1j * rng.normal(size=(B, n))  # dominant: no growth
    diag[7, 0] = 1e-12  # a tiny first pivot: l_1 = 1e12 (relative growth far above the bound)
    rhs = rng.normal(size=(B, n)) + 0j
    calls = []
    real = lapack.get_lapack_funcs

    def counting(name, *args, **kwargs):
        f = real(name, *args, **kwargs)
        return (lambda *a, **k: calls.append(1) or f(*a, **k)) if name == "gtsv" else f

    monkeypatch.setattr(lapack, "get_lapack_funcs", counting)
    x, ok = tridiagonal_solve(sub, diag, sup, rhs)  # the elimination (no direct path asked for)
    A = np.zeros((B, n, n), dtype=complex)
    i = np.arange(n)
    A[:, i, i], A[:, i[1:], i[:-1]], A[:, i[:-1], i[1:]] = diag, sub, sup
    assert ok.all() and len(calls) == 1 and TRIDIAGONAL_GROWTH < 1e12
    exact = np.linalg.solve(A, rhs[:, :, None])[:, :, 0]
    np.testing.assert_allclose(x, exact, rtol=0, atol=1e-12 * np.abs(exact).max())


@pytest.mark.parametrize("k", [1, 2])
def test_few_tridiagonal_systems_take_lapack_directly(monkeypatch, k):
    """Asked for, at most TRIDIAGONAL_DIRECT systems (and twice the order) are solved by one gtsv each
    (counted), also with tiny pivots and a singular one; against a dense solve."""
    import scipy.linalg.lapack as lapack

    from vedamp.operators.kernel import TRIDIAGONAL_DIRECT, tridiagonal_solve

    rng = np.random.default_rng(2)
    B, n = 12, 20
    assert B <= min(2 * n, TRIDIAGONAL_DIRECT)
    sub, sup = (rng.normal(size=(B, n - 1)) + 1j * rng.normal(size=(B, n - 1)) for _ in range(2))
    diag = 1e-3 * (rng.normal(size=(B, n)) + 1j * rng.normal(size=(B, n)))  # tiny pivots: rows must swap
    rhs = rng.normal(size=(B, n, k)) + 0j
    calls = []
    real = lapack.get_lapack_funcs

    def counting(name, *args, **kwargs):
        f = real(name, *args, **kwargs)
        return (lambda *a, **kw: calls.append(1) or f(*a, **kw)) if name == "gtsv" else f

    monkeypatch.setattr(lapack, "get_lapack_funcs", counting)
    A = np.zeros((B, n, n), dtype=complex)
    i = np.arange(n)
    A[:, i, i], A[:, i[1:], i[:-1]], A[:, i[:-1], i[1:]] = diag, sub, sup
    x, ok = tridiagonal_solve(sub, diag, sup, rhs if k > 1 else rhs[:, :, 0], direct=TRIDIAGONAL_DIRECT)
    assert ok.all() and len(calls) == B and x.shape == (rhs.shape if k > 1 else rhs.shape[:2])
    exact = np.linalg.solve(A, rhs)
    np.testing.assert_allclose(x.reshape(exact.shape), exact, rtol=0, atol=1e-12 * np.abs(exact).max())
    sub[3, 0] = diag[3, 0] = 0.0  # a zero first column: singular
    singular = tridiagonal_solve(sub, diag, sup, rhs[:, :, 0], direct=TRIDIAGONAL_DIRECT)[1]
    assert list(np.nonzero(~singular)[0]) == [3] and len(calls) == 2 * B


def test_banded_growth_scale_bounds_the_rows_of_the_assembled_matrix():
    """The banded path's growth scale is Σ_t |f_t| Σ_j |A_t[i, j]| (formed densely here), at least the row sums
    of |D(s)|."""
    from vedamp.operators.kernel import _Banded

    model = shear_frame_model(12, n_dampers=2, network=vedamp.KsB(4e5, 4e4, 3000.0, 0.5))
    s = 1j * np.linspace(0.5, 60.0, 7)
    op, p = point_operator(model, s, None)
    banded = _Banded.of(op, tridiagonal_from=2)
    coef = op.coefficient_values(s, p, by_term=True)
    dense = op.with_storage(sparse=False)
    want = sum(np.abs(coef[t])[None, :] * np.abs(np.asarray(term.matrix)).sum(axis=1)[:, None]
               for t, term in enumerate(dense.terms))
    np.testing.assert_allclose(banded.row_scale(coef), want, rtol=1e-13)
    rows = np.abs(dense.assembled(coef.T)).sum(axis=2).T  # (n, points)
    assert np.all(banded.row_scale(coef) >= rows * (1 - 1e-13))


def test_dense_tridiagonal_frames_take_the_banded_path(monkeypatch):
    import vedamp.operators.kernel as kernel

    n = 40
    model = vedamp.Model(vedamp.shear_frame(np.full(n, 5000.0), np.full(n, 2.6e6)),
                         [vedamp.DamperGroup(vedamp.KsB(4e5, 4e4, 3000.0, 0.5), [(0, 1), (1, 2)])])
    assert not model.sparse
    s = 1j * np.linspace(0.5, 80.0, 300)
    rhs = -5000.0 * np.ones(n)
    banded = solve_points(model, s, None, rhs)
    monkeypatch.setattr(kernel, "BANDED_DENSE_ABOVE", 10**9)
    dense = solve_points(model, s, None, rhs)
    assert (banded.method, dense.method) == ("banded", "dense")
    np.testing.assert_allclose(banded.x, dense.x, rtol=1e-10, atol=1e-13 * np.abs(dense.x).max())


@pytest.mark.parametrize("n, method", [(5, "dense"), (5, "banded"), (40, "banded")])
def test_an_undamped_resonance_is_singular_to_rounding(n, method, monkeypatch):
    import scipy.linalg

    import vedamp.operators.kernel as kernel

    if method == "banded":  # the tridiagonal elimination at 5 DOFs too, as the FRF design asks
        monkeypatch.setattr(kernel, "BANDED_DENSE_ABOVE", 2)

    m, k, k0 = 5000.0, 2.6e6, 4e5
    model = vedamp.Model(vedamp.shear_frame(np.full(n, m), np.full(n, k)),
                         [vedamp.DamperGroup(vedamp.Spring(k0), [(i, i + 1) for i in range(n)])])
    K = (k + k0) * (2 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1))
    K[-1, -1] = k + k0
    w1 = np.sqrt(scipy.linalg.eigh(K, m * np.eye(n), eigvals_only=True)[0])  # independent of the kernel
    out = solve_points(model, 1j * w1 * np.array([1.0, 1.1]), None, -m * np.ones(n), measure=True)
    assert out.method == method
    assert list(out.singular_to_rounding()) == [True, False]
    assert out.amplification[1] < 1e-10
