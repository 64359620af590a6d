"""The whole spectrum of a damped structure: structural modes, damper modes, overdamped roots.

Continuation from the undamped structure (:mod:`vedamp.modal`) finds the
``n`` structural modes.  A structure with series dampers (VsB, KsB …) has more
eigenvalues: every damper of a series network adds modes of its own (for KsB
near ``s = ±i√(k0/b1)`` when the springpot is soft, near ``−k0/c0`` and
``−c0/b1`` when it is stiff; for VsB with α = 1 one real relaxation root near
``−c0/b1``), and for integer orders some pairs are overdamped (two real
roots).  :func:`spectrum` finds *every* eigenvalue with ``Im s ≥ 0`` in a
region of the s-plane with Beyn's contour-integral method
(:mod:`vedamp.nep.contour`) on the pole-free augmented operator of
:meth:`vedamp.Model.operator`, refines each by Newton's method, certifies it by
its residual, checks the count against the argument principle, and classifies
it (``kind``):

``"structural"``
    the continuation of undamped mode ``mode`` (matched with
    :func:`vedamp.modes_at`, value and mode shape);
``"damper"``
    a mode of damper group ``damper`` (1-based): the group whose internal
    degrees of freedom carry most of the eigenvector (or, failing a clear
    share, the largest force ``|B(s)| |qᴴ E Eᵀ q|``); a viscoelastic layer's
    own modes are of this kind too, with origin ``"layer"``;
``"overdamped"``
    a real root (integer orders only), one entry per root, either of an
    overdamped structural mode (``mode`` set; both roots of its pair in
    ``real_roots``) or of a damper (``damper`` set).

Eigenvalues below the real axis are the conjugates of those above it (real
problems) and are not listed; for fractional orders the negative real axis is
the branch cut of ``s^α`` and the region stays above it.  The augmented
operator's spurious eigenvalue at ``s = 0`` (VsB, whose ``N`` and ``D`` share
``s^α``) is divided out first, and the poles that layers with a
pole-carrying network put into ``T(s)`` are taken out of the count.

:func:`track_spectrum` follows eigenvalues through a list of temperatures by
eigenvector similarity (MAC), not by sorting.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, replace, field

import numpy as np

from .errors import ConvergenceError, InputError
from .modal import ALL_MODES_LIMIT, modes_at
from .nep.contour import ContourOptions, ContourResult, Rectangle, contour_eigenvalues
from .nep.split import SplitOperator, Term
from .rheology import Inerter, Parallel, Series, Spring, Springpot
from .structure import as_dense

__all__ = [
    "STRUCTURAL",
    "DAMPER",
    "OVERDAMPED_KIND",
    "Eigenvalue",
    "Spectrum",
    "Track",
    "SpectrumSweep",
    "network_polynomials",
    "eigenvalue_bound",
    "default_region",
    "parse_region",
    "spectrum",
    "spectra_at",
    "link_spectra",
    "track_spectrum",
    "track_models",
]

STRUCTURAL = "structural"
DAMPER = "damper"
OVERDAMPED_KIND = "overdamped"

#: Relative margin of the default region beyond the eigenvalue bound.
REGION_GROWTH = 1.1
#: Right edge (and, for integer orders, bottom edge) of the default region, as a share of the bound.
REGION_MARGIN = 0.05
#: Bottom edge of the default region for fractional orders, as a share of the bound.
CUT_CLEARANCE = 1e-6


# -- generalised polynomials of a network ----------------------------------------------------------------
#
# N(s) and D(s) of every network are sums  Σ_j a_j s^(e_j)  with real exponents e_j ≥ 0 and
# coefficients a_j ≥ 0, kept as {exponent: coefficient} dictionaries, for any α (rational or not), in the
# networks' scaled form (Network.coefficients): a long chain multiplied out would overflow.


def _key(e: float) -> float:
    return round(float(e), 12)


def network_polynomials(network) -> tuple[dict, dict]:
    """``N(s)`` and ``D(s)`` of a network as ``{exponent: coefficient}``.

    Parameters
    ----------
    network : Network
        Built from :class:`Spring`, :class:`Springpot`, :class:`Inerter`,
        :class:`Parallel` and :class:`Series`.

    Returns
    -------
    (dict, dict)
        Numerator (N/m times the units of ``D``) and denominator, zero
        coefficients dropped, both divided by the network's scaling constant
        (:meth:`~vedamp.rheology.Network.coefficients`; only ratios of
        coefficients are meaningful).

    Raises
    ------
    TypeError
        For a network class it does not know.
    """
    if isinstance(network, (Spring, Springpot, Inerter, Parallel, Series)):
        return network.coefficients()
    raise TypeError(f"no polynomial form for network {network!r}")


def _common_power(num: dict, den: dict) -> float:
    """Largest ``e`` with ``s^e`` dividing both ``N`` and ``D`` (VsB: ``s^α``), 0 if none."""
    if not num or not den:
        return 0.0
    return max(0.0, min(min(num), min(den)))


# -- the augmented operator without the spurious eigenvalue at s = 0 ---------------------------------------


def _divided(fn, power):
    """``f(s) s^(-power)`` and its derivative, from ``fn(s, p) -> (f, f')``."""

    def out(s, p):
        f, df = fn(s, p)
        sp = np.power(s, -power)
        return f * sp, (df - power * f / s) * sp

    return out


#: Models (structural DOFs) up to this size keep dense n × n arrays for their damper terms and dense
#: checks of their matrices; larger sparse ones stay sparse throughout.
MAX_DENSE_SIZE = 2000

#: Largest operator (structural plus internal DOFs) solved by the dense contour path (one dense
#: inverse per node, batched); larger ones, dense or sparse, take its sparse path (one sparse LU per
#: node, memory proportional to the non-zeros).  Measured on shear and plane frames and the
#: sandwich beam: the dense path is faster below about 100 DOFs, the sparse path above (5x at
#: 168 DOFs, 13x at 405).
SPARSE_CONTOUR_ABOVE = 100


def _contour_operator(split):
    """The split operator in the form its contour path wants: dense up to
    :data:`SPARSE_CONTOUR_ABOVE`, sparse (``csr``) above, whatever form the model's matrices have."""
    sparse = getattr(split, "sparse", False)
    if sparse == (split.size > SPARSE_CONTOUR_ABOVE):
        return split
    if sparse:
        terms = [Term(as_dense(t.matrix), t.function, t.damping, t.name) for t in split.terms]
    else:
        import scipy.sparse as sp

        terms = [Term(sp.csr_matrix(t.matrix), t.function, t.damping, t.name) for t in split.terms]
    return SplitOperator(terms, n_problems=split.n_problems, real=split.real)


def _equilibrated(split, n):
    """For the sparse contour path: ``S T(s) S`` with ``S = diag(1/√|K_ii|)`` on the structural DOFs.

    Finite-element DOFs have different units (diag K spans ten decades in the
    sandwich beam); scaled, ``T(s)⁻¹V`` weighs them alike, which the
    quadrature's error test needs.  The eigenvalues do not change; an
    eigenvector ``ṽ`` of the scaled problem is ``v = S ṽ``.  Dense operators
    are returned as they are.

    Returns
    -------
    (SplitOperator, ndarray or None)
        The operator to use and ``S``'s diagonal (None when unscaled).
    """
    if not getattr(split, "sparse", False):
        return split, None
    import scipy.sparse as sp

    stiffness = next(t for t in split.terms if t.name == "stiffness")
    diag = np.abs(sp.csr_matrix(stiffness.matrix).diagonal())
    d = np.ones(split.size)
    d[:n] = 1.0 / np.sqrt(np.where(diag[:n] > 0, diag[:n], 1.0))
    S = sp.diags(d)
    terms = [Term(sp.csr_matrix(S @ t.matrix @ S), t.function, t.damping, t.name) for t in split.terms]
    return SplitOperator(terms, n_problems=split.n_problems, real=split.real), d


def _deflated(model, mop):
    """The model's split operator with the common factor ``s^e`` of a series group's ``N`` and ``D`` removed.

    For VsB, ``N = c0 b1 s^(2+α)`` and ``D = c0 s^α + b1 s²`` share ``s^α``, so
    the internal rows of the augmented operator vanish at ``s = 0``: a spurious
    eigenvalue (the branch point itself for α < 1), absent from the damped
    structure (``D(0) = K`` is positive definite).  Those rows hold only the
    group's numerator and denominator terms; dividing both by ``s^e`` scales
    the rows, which leaves every other eigenvalue and every right eigenvector
    unchanged.
    """
    split = _contour_operator(mop.split)
    internal_rows = {g: (row, m) for g, row, m in mop.internal}
    powers = {}
    for g, group in enumerate(model.dampers):
        if g in internal_rows:
            try:
                e = _common_power(*network_polynomials(group.network))
            except TypeError:
                e = 0.0
            if e > 0.0:
                powers[g] = e
    if not powers:
        return split
    terms = []
    for term in split.terms:
        new = term
        for g, e in powers.items():
            if term.name in (f"dampers[{g + 1}] numerator", f"dampers[{g + 1}] denominator"):
                row, m = internal_rows[g]
                if getattr(split, "sparse", False):
                    coo = term.matrix.tocoo()
                    rows = np.unique(coo.row[coo.data != 0])
                else:
                    rows = np.nonzero(np.any(term.matrix != 0, axis=1))[0]
                if len(rows) and (rows.min() < row or rows.max() >= row + m):  # pragma: no cover - layout guard
                    return split
                new = Term(term.matrix, _divided(term.function, e), term.damping, term.name)
        terms.append(new)
    return SplitOperator(terms, n_problems=split.n_problems, real=split.real)


# -- the default region ------------------------------------------------------------------------------------


def _first_below(f, lo: float, target: float) -> float:
    """Smallest ``R ≥ lo`` (to 1e-12 relative) with ``f(R) ≤ target``, for a decreasing ``f`` of ``R > 0``."""

    def g(R):
        try:
            return f(R)
        except (OverflowError, ZeroDivisionError):
            return math.inf

    if g(lo) <= target:
        return lo
    hi = max(lo, 1.0)
    while g(hi) > target:
        hi *= 2.0
        if hi > 1e300:  # pragma: no cover - f decreases to 0
            raise ConvergenceError("no eigenvalue bound found")
    low = max(lo, hi / 2.0)
    while low > lo and g(low) <= target:
        low /= 2.0
    low = max(low, lo)
    for _ in range(200):
        if hi - low <= 1e-12 * hi:
            break
        mid = 0.5 * (low + hi)
        if g(mid) > target:
            low = mid
        else:
            hi = mid
    return hi


@dataclass(frozen=True)
class _Owner:
    """A damper group or a layer: a term ``B(s) A`` of ``D(s)`` (``A = E Eᵀ`` for a group)."""

    kind: str           # "damper" or "layer"
    index: int          # 0-based within its kind
    row: int            # row of model.shift_factors
    network: object
    matrix: np.ndarray  # n x n; dense (a damper group's is sparse beyond MAX_DENSE_SIZE)


def _owners(model) -> list:
    if model.n > MAX_DENSE_SIZE:  # E Eᵀ sparse: no n × n arrays for large models
        import scipy.sparse as sps

        def outer(E):
            Es = sps.csr_matrix(E)
            return (Es @ Es.T).tocsr()
    else:
        outer = lambda E: E @ E.T
    out = [_Owner(DAMPER, g, g, grp.network, outer(grp.location(model.n)))
           for g, grp in enumerate(model.dampers)]
    G = len(model.dampers)
    for l, layer in enumerate(getattr(model, "layers", ())):
        out.append(_Owner("layer", l, G + l, layer.network, as_dense(layer.matrix)))
    return out


def _mass_symmetriser(model):
    """``L⁻¹`` of the Cholesky factor ``M = L Lᵀ`` (so ``L⁻¹ A L⁻ᵀ`` has the eigenvalues of ``M⁻¹A``)."""
    return np.linalg.inv(np.linalg.cholesky(as_dense(model.structure.mass)))


def _psd(lam) -> bool:
    return bool(lam.min() >= -1e-12 * max(float(np.max(np.abs(lam))), 1e-300))


def eigenvalue_bound(model, temperature=None) -> float:
    """A radius ``R`` (1/s) with ``|s| < R`` for every finite eigenvalue of the principal sheet.

    Derivation.  An eigenvector ``(q, y)`` of the augmented operator either
    has ``D_g(s) = 0`` for some series group ``g`` (a damper root), or
    ``q ≠ 0`` and ``D(s) q = 0`` with the reduced dynamic stiffness of eq. 13.

    * Damper roots: write ``D_g(s) = d s^e + Σ_j d_j s^(e_j)`` (``e`` the top
      exponent, the common factor ``s^e0`` of ``N_g`` and ``D_g`` removed).
      Where ``Σ_j |d_j/d| R^(e_j − e) ≤ 1/2`` (a decreasing function of ``R``,
      so this holds for every larger ``R``), ``|D_g(s)| ≥ d R^e / 2 > 0`` on
      ``|s| = R``: no root.  The largest such ``R`` over the groups (and the
      layers whose network has poles) is ``R_D``.
    * Structural equation: with ``qᴴMq = 1``, ``s² + s c_q + k_q +
      Σ_g ℓ_g,q B_g(s) = 0`` (layers ``B_l(s) A_l`` alike) where
      ``|c_q| ≤ c̄`` and ``k_q ≤ ω_n²`` (largest eigenvalues of ``M⁻¹C`` in
      magnitude and of ``M⁻¹K``) and ``|ℓ_g,q| ≤ ℓ̄_g``, the largest
      eigenvalue of ``M⁻¹ A_g`` in magnitude.  Each ``B_g = N_g/D_g`` is split
      as ``β_g s² + ρ_g(s)`` (``β_g ≥ 0``: its inerter-like part, which only
      adds mass when ``A_g`` is positive semi-definite: ``|s²(1 + Σ β_g ℓ_g,q)|
      ≥ |s|²``), and for ``|s| = R ≥ R_D``, ``|ρ_g| ≤ Σ_j |r_j| R^(e_j) / (d R^e/2)``.
      So an eigenvalue needs ``F(R) = c̄/R + ω_n²/R² + Σ_g ℓ̄_g |ρ_g|/R² ≥ 1``;
      every term of ``F`` decreases with ``R`` (``ρ_g`` grows slower than
      ``s²``), so none lies beyond the ``R`` where ``F = 1``.

    The bound is the larger of the two radii; it is rigorous (no guessed
    constants) and for the paper's frame within a factor of about 1.5 of the
    largest eigenvalue (the stiff springpot's root near ``−c0/b1`` at low
    temperature).

    Parameters
    ----------
    model : Model
    temperature : float, optional
        °C; the model's default if omitted.

    Returns
    -------
    float

    Raises
    ------
    InputError
        (field ``"region"``) for a network growing faster than ``s²``, an
        inerter-like term on a matrix that is not positive semi-definite, or
        a network of elements this module does not know: give a region.
    """
    T = model.resolve_temperature(temperature)
    st = model.structure
    Li = _mass_symmetriser(model)
    sym = lambda A: Li @ as_dense(A) @ Li.T
    k_max = float(np.max(np.linalg.eigvalsh(sym(st.stiffness))))
    c_abs = 0.0 if st.damping is None else float(np.max(np.abs(np.linalg.eigvalsh(sym(st.damping)))))
    shifts = model.shift_factors(None if T is None else [T])[:, 0]
    r_d = 0.0
    parts = []  # (ℓ̄, remainder {e: |r|}, d, e_top, factor)
    for owner in _owners(model):
        lam = np.linalg.eigvalsh(sym(owner.matrix))
        ell = float(np.max(np.abs(lam)))
        try:
            num, den = network_polynomials(owner.network.shifted(float(shifts[owner.row])))
        except TypeError as err:
            raise InputError("region", f"{err}; give a region") from None
        e0 = _common_power(num, den)
        num = {_key(e - e0): c for e, c in num.items()}
        den = {_key(e - e0): c for e, c in den.items()}
        if not num or ell == 0.0:
            continue
        e_top = max(den)
        d_top = den[e_top]
        lead = max(num) - e_top
        if lead > 2.0 + 1e-12:
            raise InputError("region", "cannot bound the eigenvalues of a network growing faster than s^2; "
                                       "give a region")
        rem = dict(num)
        if lead >= 2.0 - 1e-12:  # the inerter-like part β s²
            if not _psd(lam):
                raise InputError("region", f"cannot bound the eigenvalues: {owner.kind} {owner.index + 1} has an "
                                           "inertance on a matrix that is not positive semi-definite; give a region")
            beta = num[max(num)] / d_top
            for e, c in den.items():
                k = _key(e + 2.0)
                rem[k] = rem.get(k, 0.0) - beta * c
            rem.pop(max(num), None)
        others = {e: abs(c / d_top) for e, c in den.items() if e != e_top}
        if others:
            r_d = max(r_d, _first_below(lambda R: sum(c * R ** (e - e_top) for e, c in others.items()), 0.0, 0.5))
        parts.append((ell, {e: abs(c) for e, c in rem.items() if c != 0.0}, d_top, e_top, 0.5 if others else 1.0))

    def F(R):
        out = c_abs / R + k_max / R**2
        for ell, rem, d_top, e_top, fac in parts:
            out += ell * sum(c * R**e for e, c in rem.items()) / (fac * d_top * R**e_top) / R**2
        return out

    r_f = _first_below(F, r_d, 1.0)
    return float(max(r_d, r_f))


def default_region(model, temperature=None, operator_real: bool | None = None) -> Rectangle:
    """A rectangle holding every finite eigenvalue of the principal sheet with ``Im s ≥ 0``.

    With ``R`` from :func:`eigenvalue_bound`:

    * ``Re s`` from ``−1.1 R`` to ``+0.05 R``: the dampers are passive (every
      impedance ``B_g(s)/s`` is positive real), ``C`` and the layers' matrices
      positive semi-definite, so no eigenvalue has ``Re s > 0`` (divide the
      structural equation by ``s``: for ``Re s > 0`` every term has a positive
      real part); undamped modes lie on ``Re s = 0``, ``0.05 R`` inside the
      edge.  If ``C`` or a layer's matrix has a negative eigenvalue the right
      edge is ``+1.1 R``.
    * ``Im s`` up to ``1.1 R``.
    * Integer orders (a real problem): down to ``−0.05 R``, so that real
      eigenvalues are well inside; the conjugates in that strip are counted
      by the argument principle but not listed.
    * Fractional orders: from ``Im s = 10⁻⁶ R``: the contour must stay off the
      branch cut of ``s^α`` on the negative real axis.  Eigenvalues closer to
      the cut than that are out of scope (on the principal sheet they are
      rare: overdamped pairs of fractional models leave through the cut).

    Parameters
    ----------
    model : Model
    temperature : float, optional
        °C; the model's default if omitted.
    operator_real : bool, optional
        Whether every exponent is an integer; found from the networks if
        omitted.

    Returns
    -------
    Rectangle
        Edges in 1/s.
    """
    R = eigenvalue_bound(model, temperature)
    owners = _owners(model)
    real = all(o.network.is_real for o in owners) if operator_real is None else operator_real
    st = model.structure
    Li = _mass_symmetriser(model)
    psd = all(_psd(np.linalg.eigvalsh(Li @ o.matrix @ Li.T)) for o in owners if o.kind == "layer")
    if st.damping is not None:
        psd = psd and _psd(np.linalg.eigvalsh(Li @ as_dense(st.damping) @ Li.T))
    re1 = REGION_MARGIN * R if psd else REGION_GROWTH * R
    im0 = -REGION_MARGIN * R if real else CUT_CLEARANCE * R
    return Rectangle(-REGION_GROWTH * R, re1, im0, REGION_GROWTH * R)


def _pole_correction(model, op_temps):
    """``f'/f`` for the poles of the layers' terms, per problem (None if there are none).

    A layer whose network has poles enters the operator as ``B_l(s) A_l``;
    ``det T`` has a pole of order ``rank A_l`` at each zero of ``D_l`` (its
    common factor with ``N_l`` removed), so ``f = Π_l D_l^(rank A_l)``.
    """
    items = []
    for owner in _owners(model):
        if owner.kind != "layer" or not owner.network.has_poles:
            continue
        lam = np.linalg.eigvalsh(owner.matrix)
        rank = int(np.sum(np.abs(lam) > 1e-12 * max(float(np.max(np.abs(lam))), 1e-300)))
        try:
            e0 = _common_power(*network_polynomials(owner.network))
        except TypeError:
            e0 = 0.0
        items.append((owner, rank, e0))
    if not items:
        return None
    shifts = model.shift_factors(op_temps)

    def for_problem(p):
        def h(s):
            out = np.zeros(len(s), dtype=complex)
            for owner, rank, e0 in items:
                parts = owner.network.parts(s, shifts[owner.row, p])
                out += rank * (parts.dD / parts.D - e0 / s)
            return out
        return h

    return for_problem


def parse_region(text: str, option: str = "--region") -> Rectangle:
    """Parse ``RE0:RE1,IM0:IM1`` (a rectangle of the s-plane, 1/s).

    Parameters
    ----------
    text : str
        For example ``"-50:1,0:60"``: ``−50 ≤ Re s ≤ 1``, ``0 ≤ Im s ≤ 60``.
    option : str
        Field named in the error.

    Raises
    ------
    InputError
        Malformed text, non-finite numbers, or an empty rectangle.
    """
    parts = str(text).replace(" ", "").split(",")
    if len(parts) != 2 or any(p.count(":") != 1 for p in parts):
        raise InputError(option, f"expected RE0:RE1,IM0:IM1 (a rectangle in 1/s), got {text!r}")
    try:
        (a, b), (c, d) = ([float(x) for x in p.split(":")] for p in parts)
    except ValueError:
        raise InputError(option, f"edges must be numbers, got {text!r}") from None
    if not all(math.isfinite(v) for v in (a, b, c, d)):
        raise InputError(option, "edges must be finite")
    if not (a < b and c < d):
        raise InputError(option, f"needs RE0 < RE1 and IM0 < IM1, got {text!r}")
    return Rectangle(a, b, c, d)


# -- results -------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Eigenvalue:
    """One eigenvalue of the damped structure with its classification.

    Attributes
    ----------
    value : complex
        ``s``, 1/s.
    kind : str
        ``"structural"``, ``"damper"`` or ``"overdamped"`` (a real root).
    origin : str
        ``"structural"``, ``"damper"`` (a damper group) or ``"layer"`` (a
        viscoelastic layer, whose modes have kind ``"damper"`` too): what the
        eigenvalue belongs to (for ``"overdamped"`` entries, which of them).
    mode : int or None
        Structural origin: the undamped mode (1-based, ascending frequency)
        it is continued from.
    damper : int or None
        Damper origin: the damper group (1-based, as in the model file).
    damper_index : int or None
        Damper origin, series groups: the damper of the group (1-based, order
        of its placements) with the largest internal amplitude.
    share : float
        Damper origin: the share of ``|v|²`` in the internal degrees of
        freedom of group ``damper`` when that is at least one half; otherwise
        (and for layers) the owner's share of ``Σ |B(s)| |qᴴ A q|`` over the
        groups and layers (``A = E Eᵀ`` for a group).  Structural origin: the
        share of ``|v|²`` in all internal degrees of freedom.
    residual : float
        Relative residual ``‖T(s)v‖ / (Σ_k |f_k(s)| ‖A_k‖_F ‖v‖)`` of the
        augmented operator.
    certified : bool
        Relative residual at most the contour solver's ``residual_tol``
        (``1e-10`` by default): ``(s, v)`` is an exact eigenpair of an
        operator within that relative distance of ``T``.
    vector : ndarray of complex, shape (N,)
        Eigenvector of the augmented operator (unit 2-norm): ``n``
        structural displacements, then the scaled internal forces of the
        series dampers.
    n : int
        Number of structural degrees of freedom.
    real_roots : tuple of float
        Overdamped structural mode: both roots of its pair (1/s, smaller
        magnitude first).
    layer : int or None
        Origin ``"layer"``: the viscoelastic layer (1-based) it belongs to.
    """

    value: complex
    kind: str
    origin: str
    mode: int | None
    damper: int | None
    damper_index: int | None
    share: float
    residual: float
    certified: bool
    vector: np.ndarray = field(repr=False)
    n: int = 0
    real_roots: tuple = ()
    layer: int | None = None

    @property
    def omega(self) -> float:
        """``ω = |s|`` (eq. 11), rad/s."""
        return abs(self.value)

    @property
    def damping_ratio(self) -> float:
        """``γ = −Re s / |s|`` (eq. 11), dimensionless; 1 for a negative real root."""
        return -self.value.real / abs(self.value)

    @property
    def shape(self) -> np.ndarray:
        """Structural part of the eigenvector, largest entry 1, shape (n,)."""
        q = self.vector[:self.n]
        k = int(np.argmax(np.abs(q)))
        return q / q[k] if q[k] != 0 else q

    def to_dict(self) -> dict:
        """JSON-ready dictionary (an entry of ``vedamp modes --all --format json``)."""
        out = {
            "eigenvalue": [float(self.value.real), float(self.value.imag)],
            "kind": self.kind,
            "origin": self.origin,
            "omega": float(self.omega),
            "damping_ratio": float(self.damping_ratio),
            "residual": float(self.residual),
            "certified": bool(self.certified),
        }
        if self.mode is not None:
            out["mode"] = int(self.mode)
        if self.damper is not None:
            out["damper"] = int(self.damper)
            if self.damper_index is not None:
                out["damper_index"] = int(self.damper_index)
        if self.layer is not None:
            out["layer"] = int(self.layer)
        if self.real_roots:
            out["real_roots"] = [float(r) for r in self.real_roots]
        return out


@dataclass(frozen=True)
class Spectrum:
    """Every eigenvalue with ``Im s ≥ 0`` in a region, at one temperature.

    Attributes
    ----------
    temperature : float or None
        °C (None: every material at its reference temperature).
    region : Rectangle
        1/s.
    eigenvalues : tuple of Eigenvalue
        Structural origin first (by mode), then damper origin (by group, then
        ``Im s``; real roots of smaller magnitude first), then layers.
    argument_principle_count : int
        Eigenvalues inside the region's contour by the argument principle,
        including the conjugates below the real axis.
    contour_rank : int
        The same count from the singular values of the contour moments.
    below_axis : int
        Eigenvalues found inside the region with ``Im s < 0`` (conjugates of
        listed ones; not listed).  ``len(eigenvalues) + below_axis ==
        argument_principle_count``.
    notes : tuple of str
        Structural modes without an eigenvalue in the region (outside it, or
        lost through the branch cut).
    """

    temperature: float | None
    region: Rectangle
    eigenvalues: tuple
    argument_principle_count: int
    contour_rank: int
    below_axis: int
    notes: tuple = ()

    @property
    def count(self) -> int:
        """Number of listed eigenvalues."""
        return len(self.eigenvalues)

    @property
    def values(self) -> np.ndarray:
        """``s`` of every listed eigenvalue, 1/s."""
        return np.array([e.value for e in self.eigenvalues], dtype=complex)

    def of_kind(self, kind: str) -> tuple:
        """Entries of one kind (``"structural"``, ``"damper"``, ``"overdamped"``)."""
        return tuple(e for e in self.eigenvalues if e.kind == kind)

    def of_origin(self, origin: str) -> tuple:
        """Entries of one origin (``"structural"`` or ``"damper"``)."""
        return tuple(e for e in self.eigenvalues if e.origin == origin)

    def to_dict(self) -> dict:
        """JSON-ready dictionary (the output of ``vedamp modes --all --format json``)."""
        return {
            "temperature": self.temperature,
            "eigenvalues": [e.to_dict() for e in self.eigenvalues],
            "count": self.count,
            "argument_principle_count": int(self.argument_principle_count),
            "contour_rank": int(self.contour_rank),
            "below_axis": int(self.below_axis),
            "region": self.region.to_list(),
            "notes": list(self.notes),
        }

    def to_json(self, **kwargs) -> str:
        """The dictionary of :meth:`to_dict` as JSON text."""
        return json.dumps(self.to_dict(), **kwargs)

    def table(self) -> str:
        """A table for people."""
        temp = "reference temperature of each material" if self.temperature is None else f"{self.temperature:g} °C"
        r = self.region
        lines = [f"Temperature: {temp}",
                 f"Region: {r.re0:.6g} <= Re s <= {r.re1:.6g}, {r.im0:.6g} <= Im s <= {r.im1:.6g} (1/s)",
                 f"{'kind':>10}  {'of':>9}  {'Re s [1/s]':>13}  {'Im s [1/s]':>13}  {'omega [rad/s]':>13}  "
                 f"{'f [Hz]':>9}  {'damping ratio':>13}  {'residual':>9}"]
        for e in self.eigenvalues:
            who = f"mode {e.mode}" if e.origin == STRUCTURAL else f"damper {e.damper}"
            flag = "" if e.certified else "  (not certified)"
            lines.append(f"{e.kind:>10}  {who:>9}  {e.value.real:>13.6g}  {e.value.imag:>13.6g}  {e.omega:>13.6g}  "
                         f"{e.omega / (2 * math.pi):>9.4g}  {e.damping_ratio:>13.6g}  {e.residual:>9.1e}{flag}")
        lines.append(f"{self.count} eigenvalues with Im s >= 0; argument principle: {self.argument_principle_count} "
                     f"inside the region ({self.below_axis} conjugates below the real axis)")
        lines.extend(self.notes)
        return "\n".join(lines)

    def __str__(self):
        return self.table()


# -- classification ---------------------------------------------------------------------------------------


def _structural_targets(modal, n):
    """``(mode number, eigenvalue, structural shape, real roots)`` the continuation reached."""
    out, notes = [], []
    for m in modal.modes:
        if m.overdamped and m.real_roots:
            for r in m.real_roots:
                out.append((m.number, complex(r), m.vector, m.real_roots))
        elif m.overdamped:
            notes.append(f"mode {m.number}: {m.reason}")
        else:
            out.append((m.number, complex(m.eigenvalue), m.vector, ()))
    return out, notes


def _mac1(a, b) -> float:
    den = np.vdot(a, a).real * np.vdot(b, b).real
    return float(abs(np.vdot(a, b)) ** 2 / den) if den > 0 else 0.0


def _match_structural(values, vectors, targets, region, n, scale):
    """Index into ``values`` of each structural target (None outside the region); raises if one was missed.

    A target takes the nearest free contour eigenvalue within 10⁻⁶ (relative),
    among several the one whose structural shape is most like the
    continuation's (MAC); targets are served nearest first.
    """
    result = [None] * len(targets)
    if not len(targets):
        return result
    taken: set = set()
    nearest = [float(np.min(np.abs(values - t[1]))) if len(values) else math.inf for t in targets]
    for i in np.argsort(nearest):
        number, s, shape, _ = targets[i]
        dist = np.abs(values - s)
        tol = 1e-6 * max(abs(s), 1e-6 * scale)
        cands = [j for j in np.nonzero(dist <= tol)[0] if j not in taken]
        if not cands:
            if region.contains(np.array([s]), margin=-1e-9 * scale)[0]:
                near = values[int(np.argmin(dist))] if len(values) else None
                raise ConvergenceError(f"mode {number} at s = {s:.8g} (continuation) is missing from the contour "
                                       f"eigenvalues (nearest {near}); the classification is not reliable")
            continue
        j = max(cands, key=lambda j: (_mac1(vectors[j][:n], shape), -dist[j]))
        taken.add(j)
        result[i] = j
    return result


def _attribute(model, mop, s, v, temperature):
    """``(origin, index, damper_index, share)`` of a non-structural eigenvalue (0-based indices).

    A series group whose internal degrees of freedom carry at least half of
    ``|v|²`` owns it; otherwise the group or layer with the largest
    ``|B(s)| |qᴴ A q|`` (the force it carries) does.
    """
    n = mop.n
    total = float(np.vdot(v, v).real)
    shares = [(float(np.vdot(v[row:row + m], v[row:row + m]).real) / total, g, row, m)
              for g, row, m in mop.internal]
    if shares:
        share, g, row, m = max(shares)
        if share >= 0.5:
            return DAMPER, g, int(np.argmax(np.abs(v[row:row + m]))), share
    q = v[:n]
    shifts = model.shift_factors(None if temperature is None else [temperature])[:, 0]
    owners = _owners(model)
    with np.errstate(divide="ignore", invalid="ignore"):
        w = np.array([float(np.abs(o.network(np.array([s]), shifts[o.row])[0]) * abs(np.vdot(q, o.matrix @ q)))
                      for o in owners])
    w = np.where(np.isfinite(w), w, 0.0)
    if not len(w) or w.sum() == 0:
        return DAMPER, None, None, math.nan
    k = int(np.argmax(w))
    o = owners[k]
    index = None
    for g, row, m in mop.internal:
        if o.kind == DAMPER and g == o.index:
            index = int(np.argmax(np.abs(v[row:row + m])))
    return o.kind, o.index, index, float(w[k] / w.sum())


def _classify(model, mop, res: ContourResult, modal, region, temperature, real, partial=False):
    n = mop.n
    upper = res.eigenvalues.imag >= 0.0
    values, vectors = res.eigenvalues[upper], res.vectors[upper]
    resid, certified = res.residuals[upper], res.certified[upper]
    targets, notes = _structural_targets(modal, n)
    scale = region.radius
    owner = _match_structural(values, vectors, targets, region, n, scale)
    internal_total = lambda v: (1.0 - float(np.vdot(v[:n], v[:n]).real) / float(np.vdot(v, v).real))
    entries = []
    assigned = {j: i for i, j in enumerate(owner) if j is not None}
    for i, (number, s, shape, roots) in enumerate(targets):
        if owner[i] is None and not roots:
            notes.append(f"mode {number} (s = {s:.6g}) lies outside the region")
    for j in range(len(values)):
        s, v = complex(values[j]), vectors[j]
        is_real = real and s.imag == 0.0
        if j in assigned:
            number, _, _, roots = targets[assigned[j]]
            kind = OVERDAMPED_KIND if roots else STRUCTURAL
            entries.append(Eigenvalue(s, kind, STRUCTURAL, number, None, None, internal_total(v), float(resid[j]),
                                      bool(certified[j]), v, n, tuple(roots)))
        else:
            origin, index, idx, share = _attribute(model, mop, s, v, temperature)
            if partial and not (origin == DAMPER and share >= 0.5):
                # only the lowest modes were continued: a structural mode above them
                entries.append(Eigenvalue(s, OVERDAMPED_KIND if is_real else STRUCTURAL, STRUCTURAL, None, None,
                                          None, internal_total(v), float(resid[j]), bool(certified[j]), v, n, ()))
                continue
            kind = OVERDAMPED_KIND if is_real else DAMPER
            group = None if index is None or origin != DAMPER else index + 1
            layer = index + 1 if origin == "layer" else None
            entries.append(Eigenvalue(s, kind, origin, None, group, None if idx is None else idx + 1, share,
                                      float(resid[j]), bool(certified[j]), v, n, (), layer))
    rank = {STRUCTURAL: 0, DAMPER: 1, "layer": 2}
    entries.sort(key=lambda e: (rank[e.origin], e.mode or 0, e.damper or 0, e.layer or 0, e.value.imag,
                                -e.value.real))
    return entries, int(np.sum(~upper)), notes


# -- solvers ----------------------------------------------------------------------------------------------------


def _temperature_list(model, temperatures):
    temps = list(temperatures)
    if any(t is None for t in temps):
        if not all(t is None for t in temps):
            raise ValueError("temperatures must be all numbers or all None")
        return temps, None
    return temps, np.asarray(temps, dtype=float)


def _below_axis(region, real: bool):
    """For a real problem, a rectangle with ``IM0 = 0`` is moved down a little, so that real eigenvalues are inside."""
    if real and isinstance(region, Rectangle) and region.im0 == 0.0:
        return Rectangle(region.re0, region.re1, -REGION_MARGIN * (region.im1 - region.im0), region.im1)
    return region


#: With a region given, models larger than this continue only the undamped modes up to
#: twice the region's largest |s| (``lowest`` chosen automatically).
PARTIAL_ABOVE = 100


def _lowest_for(model, region) -> int:
    """How many undamped modes have ω ≤ 2 max|s| of the region (at least 1)."""
    corners = np.array([complex(region.re0, region.im0), complex(region.re0, region.im1),
                        complex(region.re1, region.im0), complex(region.re1, region.im1)])
    bound = 2.0 * np.max(np.abs(corners))
    if getattr(model.structure, "sparse", False) and model.n > MAX_DENSE_SIZE:
        # sparse: the lowest modes only (shift-invert Lanczos), doubling until past the bound
        count = min(8, model.n - 2)
        while True:
            omega0 = model.undamped_modes(count)[0]
            if omega0[-1] > bound or count >= model.n - 2:
                break
            count = min(2 * count, model.n - 2)
        return max(1, int(np.sum(omega0 <= bound)))
    omega0 = model.undamped_modes()[0]
    return max(1, int(np.sum(omega0 <= bound)))


def spectra_at(model, temperatures, region=None, options: ContourOptions | None = None,
               lowest: int | None = None) -> list[Spectrum]:
    """:func:`spectrum` at several temperatures (one operator and one continuation batch).

    Parameters
    ----------
    model : Model
    temperatures : sequence of float or None
        °C; ``[None]`` means every material at its reference temperature.
    region : Rectangle, optional
        The same region at every temperature; by default
        :func:`default_region` of each temperature (required above
        :data:`~vedamp.modal.ALL_MODES_LIMIT` DOFs).
    options : ContourOptions, optional
    lowest : int, optional
        Continue only the ``lowest`` lowest undamped modes to name the
        structural ones (all by default; with a region and more than
        :data:`PARTIAL_ABOVE` DOFs, those up to twice the region's largest
        ``|s|``).  Eigenvalues found above them that no series damper owns
        are reported as structural without a mode number.

    Returns
    -------
    list of Spectrum
    """
    if region is None and model.n > ALL_MODES_LIMIT:
        raise InputError("region", f"the model has {model.n} degrees of freedom: give the rectangle to search "
                                   "(RE0:RE1,IM0:IM1); its whole spectrum is out of reach")
    temps, op_temps = _temperature_list(model, temperatures)
    if lowest is None and region is not None and model.n > PARTIAL_ABOVE:
        lowest = _lowest_for(model, region)
    partial = lowest is not None and lowest < model.n
    modal = modes_at(model, temps, lowest=lowest)
    mop = model.operator(op_temps)
    split = _deflated(model, mop)
    split, unscale = _equilibrated(split, mop.n)
    correction = _pole_correction(model, op_temps)
    out = []
    for p, T in enumerate(temps):
        reg = region if region is not None else default_region(model, T, split.real)
        reg = _below_axis(reg, split.real)
        res = contour_eigenvalues(split, reg, p, options, None if correction is None else correction(p))
        if unscale is not None:
            res = replace(res, vectors=res.vectors * unscale[None, :])
        entries, below, notes = _classify(model, mop, res, modal[p], reg, T, split.real, partial)
        if len(entries) + below != res.argument.count:  # pragma: no cover - guarded by the contour's own checks
            raise ConvergenceError(f"{len(entries)} + {below} eigenvalues found but the argument principle "
                                   f"counts {res.argument.count}")
        out.append(Spectrum(None if T is None else float(T), reg, tuple(entries), res.argument.count, res.rank,
                            below, tuple(notes)))
    return out


def spectrum(model, temperature=None, region=None, options: ContourOptions | None = None,
             lowest: int | None = None) -> Spectrum:
    """Every eigenvalue with ``Im s ≥ 0`` in a region, classified.

    Parameters
    ----------
    model : Model
    temperature : float, optional
        °C; the model's default if omitted.
    region : Rectangle, optional
        A rectangle of the s-plane (1/s).  By default :func:`default_region`,
        which holds every finite eigenvalue of the principal sheet (for
        fractional orders: those at least ``10⁻⁶ R`` above the branch cut).
        For fractional orders the region must not meet the negative real
        axis.  For integer orders a rectangle with ``im0 = 0`` is taken to
        mean "including the real axis": its bottom edge is moved to
        ``−0.05 (im1 − im0)`` (the region reported is the one used).
    options : ContourOptions, optional
        Quadrature and tolerances of the contour solver.
    lowest : int, optional
        See :func:`spectra_at`.

    Returns
    -------
    Spectrum

    Raises
    ------
    InputError
        The region meets the branch cut of ``s^α`` (field ``"region"``).
    ConvergenceError
        The continuation failed, an eigenvalue sits on the region's edge, the
        contour's count disagrees with the argument principle, or a
        structural mode inside the region was not found.
    """
    return spectra_at(model, [model.resolve_temperature(temperature)], region, options, lowest)[0]


# -- tracking through a sweep ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Track:
    """One eigenvalue followed through a sweep.

    Attributes
    ----------
    origin : str
        ``"structural"`` or ``"damper"`` (of its first point).
    mode : int or None
        Structural origin: the mode number.
    damper : int or None
        Damper origin: the group (1-based) most of its points belong to.
    entries : ndarray of int, shape (P,)
        Index into ``spectra[k].eigenvalues`` at each point, −1 where absent.
    values : ndarray of complex, shape (P,)
        ``s`` (1/s), NaN where absent.
    mac : ndarray, shape (P,)
        MAC of the eigenvector with the one at the previous point (NaN at the
        first point of the track).
    """

    origin: str
    mode: int | None
    damper: int | None
    entries: np.ndarray
    values: np.ndarray
    mac: np.ndarray

    @property
    def present(self) -> np.ndarray:
        """Boolean mask of the points where the track exists."""
        return self.entries >= 0

    @property
    def omega(self) -> np.ndarray:
        """``|s|``, rad/s (NaN where absent)."""
        return np.abs(self.values)

    @property
    def damping_ratio(self) -> np.ndarray:
        """``−Re s / |s|`` (NaN where absent)."""
        with np.errstate(invalid="ignore"):
            return -self.values.real / np.abs(self.values)


@dataclass(frozen=True)
class SpectrumSweep:
    """Spectra along a sweep and the tracks linking them.

    Attributes
    ----------
    parameter : tuple
        The swept values, one per point (temperatures in °C for
        :func:`track_spectrum`).
    spectra : tuple of Spectrum
    tracks : tuple of Track
    name : str
        What was swept (``"temperature"``, or the name given to
        :func:`track_models`).
    """

    parameter: tuple
    spectra: tuple
    tracks: tuple
    name: str = "temperature"

    @property
    def temperatures(self) -> tuple:
        """The spectra's temperatures, °C."""
        return tuple(sp.temperature for sp in self.spectra)

    def of_origin(self, origin: str) -> tuple:
        """Tracks of one origin."""
        return tuple(t for t in self.tracks if t.origin == origin)


def _mac_matrix(A, B):
    num = np.abs(A.conj() @ B.T) ** 2
    den = np.outer(np.einsum("ij,ij->i", A.conj(), A).real, np.einsum("ij,ij->i", B.conj(), B).real)
    return num / np.maximum(den, 1e-300)


def _assign(cost):
    """Minimum-cost one-to-one assignment (rows to columns) of a small cost matrix."""
    from scipy.optimize import linear_sum_assignment

    return linear_sum_assignment(cost)


def link_spectra(spectra, origins=(DAMPER,), min_mac: float = 0.5) -> tuple:
    """Link the eigenvalues of consecutive spectra of a sweep into tracks, by eigenvector similarity.

    Neighbouring points are linked by a one-to-one assignment maximising the
    modal assurance criterion ``MAC(v, w) = |vᴴw|² / (|v|²|w|²)`` of the
    augmented eigenvectors (structural displacements and scaled damper
    forces), with ``|Δs|`` relative to the region as a small tie-breaker.
    Crossing and nearly coincident eigenvalues keep their identity because
    their eigenvectors differ, whatever their order by frequency.  A link
    needs ``MAC ≥ min_mac``; an eigenvalue without one starts a new track
    (for instance the second real root of a pair that has just met the real
    axis), and a track without one ends.

    Parameters
    ----------
    spectra : sequence of Spectrum
        In sweep order, of models with the same degrees of freedom (and
        internal ones), closely spaced for reliable links.
    origins : tuple of str
        Which eigenvalues to follow: ``("damper",)`` (default),
        ``("structural",)``, ``("layer",)`` or several.
    min_mac : float
        Smallest MAC accepted as a link.

    Returns
    -------
    tuple of Track
    """
    P = len(spectra)
    tracks: list[list] = []          # each: list of (point, entry, mac)
    open_ = {}                      # entry index at the previous point -> track id
    for k, sp in enumerate(spectra):
        idx = [i for i, e in enumerate(sp.eigenvalues) if e.origin in origins]
        new_open = {}
        prev = list(open_)
        if k > 0 and prev and idx:
            A = np.array([spectra[k - 1].eigenvalues[i].vector for i in prev])
            B = np.array([sp.eigenvalues[i].vector for i in idx])
            mac = _mac_matrix(A, B)
            sa = np.array([spectra[k - 1].eigenvalues[i].value for i in prev])
            sb = np.array([sp.eigenvalues[i].value for i in idx])
            dist = np.abs(sa[:, None] - sb[None, :]) / sp.region.radius
            rows, cols = _assign((1.0 - mac) + 1e-3 * dist)
            for r, c in zip(rows, cols):
                if mac[r, c] >= min_mac:
                    t = open_[prev[r]]
                    tracks[t].append((k, idx[c], float(mac[r, c])))
                    new_open[idx[c]] = t
        for i in idx:
            if i not in new_open:
                tracks.append([(k, i, math.nan)])
                new_open[i] = len(tracks) - 1
        open_ = new_open
    out = []
    for tr in tracks:
        entries = np.full(P, -1)
        values = np.full(P, complex(math.nan, math.nan))
        macs = np.full(P, math.nan)
        groups = []
        for k, i, m in tr:
            e = spectra[k].eigenvalues[i]
            entries[k], values[k], macs[k] = i, e.value, m
            if e.damper is not None:
                groups.append(e.damper)
        first = spectra[tr[0][0]].eigenvalues[tr[0][1]]
        damper = max(set(groups), key=groups.count) if groups else None
        out.append(Track(first.origin, first.mode, damper, entries, values, macs))
    return tuple(out)


def track_spectrum(model, temperatures, region=None, origins=(DAMPER,), min_mac: float = 0.5,
                   options: ContourOptions | None = None) -> SpectrumSweep:
    """Follow eigenvalues (damper modes by default) through a temperature sweep by MAC.

    :func:`spectra_at` gives the classified spectrum at every temperature
    (one operator, one continuation batch) and :func:`link_spectra` links
    them.

    Parameters
    ----------
    model : Model
    temperatures : sequence of float
        °C, in sweep order; closely spaced for reliable links.
    region : Rectangle, optional
        As for :func:`spectra_at` (by default each temperature's
        :func:`default_region`).
    origins : tuple of str
        Which eigenvalues to follow, see :func:`link_spectra`.
    min_mac : float
        Smallest MAC accepted as a link.
    options : ContourOptions, optional

    Returns
    -------
    SpectrumSweep
        ``parameter`` holds the temperatures.
    """
    spectra = spectra_at(model, temperatures, region, options)
    return SpectrumSweep(tuple(None if t is None else float(t) for t in temperatures), tuple(spectra),
                         link_spectra(spectra, origins, min_mac))


def track_models(models, parameter, name: str = "parameter", temperature=None, region=None,
                 origins=(DAMPER,), min_mac: float = 0.5, options: ContourOptions | None = None) -> SpectrumSweep:
    """Follow eigenvalues through a sweep over models (a parameter varied) by MAC.

    Parameters
    ----------
    models : sequence of Model
        One per point of the sweep, with the same degrees of freedom and
        damper layout (say, the paper's frame with ``b1`` from 1000 to
        6000 kg).
    parameter : sequence
        The swept values, one per model (for the record).
    name : str
        What is swept, for the record (``"b1"``).
    temperature : float, optional
        °C, for every model; each model's default if omitted.
    region, origins, min_mac, options
        As for :func:`track_spectrum`.

    Returns
    -------
    SpectrumSweep
    """
    models = list(models)
    parameter = tuple(parameter)
    if len(parameter) != len(models):
        raise ValueError(f"{len(models)} models but {len(parameter)} parameter values")
    spectra = [spectrum(m, temperature, region, options) for m in models]
    return SpectrumSweep(parameter, tuple(spectra), link_spectra(spectra, origins, min_mac), name)
