"""Rheological networks: springs, dashpots, springpots and inerters.

A network maps the relative displacement of its two terminals to the force it
transmits.  In the Laplace domain that map is a transfer function
``B(s) = N(s) / D(s)`` (force over displacement, N/m).  Elements:

==============  =============================  ====================
element         force                           B(s)
==============  =============================  ====================
Spring(k)       k Δq                            k
Dashpot(c)      c Δq̇                            c s
Springpot(c,α)  c D^α Δq   (Scott-Blair, eq. 1) c s^α
Inerter(b)      b Δq̈        (eq. 2)             b s²
==============  =============================  ====================

Networks combine in :class:`Parallel` (forces add: ``B = Σ B_i``) and in
:class:`Series` (displacements add: ``1/B = Σ 1/B_i``).  Every network keeps
its transfer function as a numerator ``N`` and a denominator ``D`` that are
entire on the principal sheet of ``s^α`` (branch cut on the negative real
axis), so series networks, whose ``B`` has poles, can be treated without
evaluating at a pole: a solver may use ``N`` and ``D`` separately (an internal
degree of freedom of the damper).  A parallel network of elements has ``D = 1``.

Temperature enters through a frequency shift of the viscoelastic elements
(springpots and dashpots): ``B_ve(s; T) = B_ve(a_T s; T0)``, which for a
springpot is ``c → a_T^α c`` (eq. 26).  Springs and inerters are not shifted.

The paper's six damper models are constructors at the end of this module:
:func:`V`, :func:`K`, :func:`VpB`, :func:`KpB`, :func:`VsB`, :func:`KsB`; so are
the fractional Zener model :func:`FZ` and the fractional Maxwell model
:func:`FM`.  :func:`parse_network` reads any network from a short text
(``"series(parallel(spring(4e5), springpot(4e4, 0.5)), inerter(3000))"``) and
:meth:`Network.to_text` writes it back.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import NamedTuple

import numpy as np
from numpy.polynomial import polynomial as npoly

from .errors import InputError

__all__ = [
    "Network",
    "Spring",
    "Dashpot",
    "Springpot",
    "Inerter",
    "Parallel",
    "Series",
    "Parts",
    "V",
    "K",
    "VpB",
    "KpB",
    "VsB",
    "KsB",
    "FZ",
    "FM",
    "MODELS",
    "NAMED_MODELS",
    "make_model",
    "parse_network",
]


class Parts(NamedTuple):
    """Numerator, denominator and their s-derivatives at some points.

    All four arrays share the shape of the evaluation points.
    """

    N: np.ndarray
    D: np.ndarray
    dN: np.ndarray
    dD: np.ndarray


def _check_param(name: str, value: float, *, positive: bool = False) -> float:
    try:
        value = float(value)
    except OverflowError:  # an integer beyond float range
        raise InputError(name, "is beyond the floating-point range (1.8e308)") from None
    except (TypeError, ValueError):
        raise InputError(name, f"must be a number, got {value!r}") from None
    if not math.isfinite(value):
        raise InputError(name, f"must be finite, got {value}")
    if positive and value <= 0:
        raise InputError(name, f"must be positive, got {value:g}")
    if value < 0:
        raise InputError(name, f"must not be negative, got {value:g}")
    return value


class Network:
    """A two-terminal rheological network with transfer function ``B(s)``.

    Subclasses implement :meth:`parts`, :meth:`shifted` and :meth:`polynomial`.
    """

    # -- evaluation -------------------------------------------------------
    def parts(self, s, shift=1.0) -> Parts:
        """Numerator ``N``, denominator ``D`` of ``B = N/D`` and their derivatives.

        Parameters
        ----------
        s : complex or array_like
            Laplace variable (1/s).  ``s^α`` is taken on the principal branch.
        shift : float or array_like
            Shift factor ``a_T`` (dimensionless) seen by the viscoelastic
            elements, broadcast against ``s``; 1 at the reference temperature.

        Returns
        -------
        Parts
            ``N`` (N/m times the units of ``D``), ``D``, ``dN/ds``, ``dD/ds``.
        """
        raise NotImplementedError

    def numerator(self, s, shift=1.0):
        """``(N, dN/ds)`` only — all a pole-free network (``D = 1``) needs."""
        p = self.parts(s, shift)
        return p.N, p.dN

    def __call__(self, s, shift=1.0):
        """Transfer function ``B(s)`` in N/m (force over relative displacement).

        At ``s = 0`` the static value (:meth:`static_stiffness`) is returned,
        the limit of ``N/D`` where both may vanish.
        """
        s = np.asarray(s, dtype=complex)
        with np.errstate(divide="ignore", invalid="ignore"):
            p = self.parts(s, shift)
            b = p.N / p.D
        return np.where(s == 0, self.static_stiffness(), b)

    def static_stiffness(self) -> float:
        """``B(0)``, N/m: the springs' stiffness that remains at zero frequency."""
        raise NotImplementedError

    def derivative(self, s, shift=1.0):
        """``dB/ds`` in N·s/m."""
        p = self.parts(s, shift)
        return (p.dN * p.D - p.N * p.dD) / p.D**2

    # -- harmonic behaviour (eqs. 18-22) --------------------------------
    def complex_modulus(self, omega, shift=1.0):
        """Complex modulus ``K(λ) = B(iλ) = K' + iK''`` in N/m.

        Parameters
        ----------
        omega : float or array_like
            Angular frequency λ of the harmonic excitation, rad/s.
        """
        return self(1j * np.asarray(omega, dtype=float), shift)

    def storage_modulus(self, omega, shift=1.0):
        """Storage modulus ``K'(λ)`` in N/m."""
        return np.real(self.complex_modulus(omega, shift))

    def loss_modulus(self, omega, shift=1.0):
        """Loss modulus ``K''(λ)`` in N/m."""
        return np.imag(self.complex_modulus(omega, shift))

    def loss_factor(self, omega, shift=1.0):
        """Loss factor ``η(λ) = K''/K'`` (dimensionless)."""
        k = self.complex_modulus(omega, shift)
        return np.imag(k) / np.real(k)

    # -- structure --------------------------------------------------------
    def shifted(self, shift: float) -> "Network":
        """The same network at a temperature whose shift factor is ``shift``.

        Viscoelastic elements are rescaled (springpot ``c → shift^α c``,
        dashpot ``c → shift·c``); springs and inerters are unchanged.
        """
        raise NotImplementedError

    @property
    def has_poles(self) -> bool:
        """True when ``D`` is not identically 1 (the network contains a series link)."""
        raise NotImplementedError

    def exponents(self) -> set[float]:
        """Powers of ``s`` carried by the elements (0, α, 1 or 2)."""
        raise NotImplementedError

    @property
    def is_real(self) -> bool:
        """True when every power of ``s`` is an integer, so ``B`` is real on the real axis."""
        return all(float(e).is_integer() for e in self.exponents())

    def polynomial(self, q: int):
        """Coefficients of ``N`` and ``D`` as polynomials in ``z = s^(1/q)``.

        Parameters
        ----------
        q : int
            Common denominator of the exponents: every ``α·q`` must be an
            integer.

        Returns
        -------
        (ndarray, ndarray)
            Coefficients of ``N(z)`` and ``D(z)``, lowest power first.
        """
        raise NotImplementedError

    def to_text(self) -> str:
        """The network in the text form :func:`parse_network` reads.

        ``parse_network(net.to_text()) == net`` (numbers are written with
        ``repr``, so they round-trip exactly).
        """
        raise NotImplementedError

    def common_denominator(self, max_denominator: int = 64) -> int:
        """Smallest ``q`` with every exponent ``p/q``; raises ValueError if none ≤ max_denominator."""
        q = 1
        for e in self.exponents():
            f = Fraction(e).limit_denominator(max_denominator)
            if abs(float(f) - e) > 1e-12:
                raise ValueError(f"exponent {e} is not rational with denominator <= {max_denominator}")
            q = q * f.denominator // math.gcd(q, f.denominator)
        return q

    # -- composition sugar ------------------------------------------------
    def __or__(self, other: "Network") -> "Parallel":
        """``a | b``: ``a`` and ``b`` side by side (:class:`Parallel`), like ``∥``."""
        return Parallel(self, other)

    def __add__(self, other: "Network") -> "Series":
        """``a + b``: ``a`` and ``b`` end to end (:class:`Series`): their displacements add."""
        return Series(self, other)


def _power_poly(coefficient: float, power: int):
    c = np.zeros(power + 1)
    c[power] = coefficient
    return c


def _as_int_power(alpha: float, q: int) -> int:
    p = alpha * q
    if abs(p - round(p)) > 1e-9:
        raise ValueError(f"alpha={alpha} times q={q} is not an integer")
    return int(round(p))


@dataclass(frozen=True)
class Spring(Network):
    """Linear spring, force ``k Δq``.

    Parameters
    ----------
    k : float
        Stiffness, N/m (≥ 0).
    """

    k: float

    def __post_init__(self):
        object.__setattr__(self, "k", _check_param("k0", self.k))

    def parts(self, s, shift=1.0):
        s = np.asarray(s, dtype=complex)
        n = np.broadcast_to(np.asarray(self.k, dtype=complex), np.broadcast_shapes(s.shape, np.shape(shift)))
        one = np.ones_like(n)
        zero = np.zeros_like(n)
        return Parts(n.copy(), one, zero, zero.copy())

    def numerator(self, s, shift=1.0):
        shape = np.broadcast_shapes(np.shape(s), np.shape(shift))
        return np.full(shape, self.k, dtype=complex), np.zeros(shape, dtype=complex)

    def shifted(self, shift):
        return self

    def static_stiffness(self):
        return self.k

    @property
    def has_poles(self):
        return False

    def exponents(self):
        return {0.0}

    def polynomial(self, q):
        return np.array([self.k]), np.array([1.0])

    def to_text(self):
        return f"spring({self.k!r})"


@dataclass(frozen=True)
class Springpot(Network):
    """Scott-Blair element, force ``c D^α Δq`` (eq. 1).

    Parameters
    ----------
    c : float
        Damping parameter, N·s^α/m (≥ 0).
    alpha : float
        Fractional order, 0 < α ≤ 1.
    """

    c: float
    alpha: float

    def __post_init__(self):
        object.__setattr__(self, "c", _check_param("c0", self.c))
        a = _check_param("alpha", self.alpha)
        if not 0.0 < a <= 1.0:
            raise InputError("alpha", f"must lie in (0, 1], got {a:g}")
        object.__setattr__(self, "alpha", a)

    def parts(self, s, shift=1.0):
        s = np.asarray(s, dtype=complex)
        cs = self.c * np.power(np.asarray(shift, dtype=float), self.alpha)
        if self.alpha == 1.0:
            n = cs * s
            dn = cs * np.ones_like(s)
        else:
            sa = np.power(s, self.alpha)  # principal branch
            n = cs * sa
            dn = self.alpha * n / s
        n, dn = np.broadcast_arrays(n, dn)
        one = np.ones(n.shape, dtype=complex)
        return Parts(np.array(n), one, np.array(dn), np.zeros_like(one))

    def numerator(self, s, shift=1.0):
        s = np.asarray(s, dtype=complex)
        cs = self.c * np.power(np.asarray(shift, dtype=float), self.alpha)
        if self.alpha == 1.0:
            n = cs * s
            return n, cs * np.ones_like(n)
        n = cs * np.power(s, self.alpha)
        return n, self.alpha * n / s

    def shifted(self, shift):
        return Springpot(self.c * float(shift) ** self.alpha, self.alpha)

    def static_stiffness(self):
        return 0.0

    @property
    def has_poles(self):
        return False

    def exponents(self):
        return {self.alpha}

    def polynomial(self, q):
        return _power_poly(self.c, _as_int_power(self.alpha, q)), np.array([1.0])

    def to_text(self):
        if self.alpha == 1.0:
            return f"dashpot({self.c!r})"
        return f"springpot({self.c!r}, {self.alpha!r})"


def Dashpot(c: float) -> Springpot:
    """Viscous dashpot, force ``c Δq̇``: a springpot of order 1.

    Parameters
    ----------
    c : float
        Damping coefficient, N·s/m (≥ 0).
    """
    return Springpot(c, 1.0)


@dataclass(frozen=True)
class Inerter(Network):
    """Inerter, force ``b Δq̈`` (eq. 2).

    Parameters
    ----------
    b : float
        Inertance (equivalent mass), kg (≥ 0).
    """

    b: float

    def __post_init__(self):
        object.__setattr__(self, "b", _check_param("b1", self.b))

    def parts(self, s, shift=1.0):
        s = np.asarray(s, dtype=complex)
        shape = np.broadcast_shapes(s.shape, np.shape(shift))
        s = np.broadcast_to(s, shape)
        one = np.ones(shape, dtype=complex)
        return Parts(self.b * s * s, one, 2.0 * self.b * s, np.zeros_like(one))

    def numerator(self, s, shift=1.0):
        s = np.broadcast_to(np.asarray(s, dtype=complex), np.broadcast_shapes(np.shape(s), np.shape(shift)))
        return self.b * s * s, 2.0 * self.b * s

    def shifted(self, shift):
        return self

    @property
    def has_poles(self):
        return False

    def exponents(self):
        return {2.0}

    def static_stiffness(self):
        return 0.0

    def polynomial(self, q):
        return _power_poly(self.b, 2 * q), np.array([1.0])

    def to_text(self):
        return f"inerter({self.b!r})"


class _Composite(Network):
    def __init__(self, *children: Network):
        if len(children) < 2:
            raise InputError("network", f"{type(self).__name__} needs at least two members")
        for c in children:
            if not isinstance(c, Network):
                raise TypeError(f"{type(self).__name__} members must be networks, got {c!r}")
        self.children = tuple(children)

    def __eq__(self, other):
        return type(self) is type(other) and self.children == other.children

    def __hash__(self):
        return hash((type(self).__name__, self.children))

    def __repr__(self):
        return f"{type(self).__name__}({', '.join(map(repr, self.children))})"

    def exponents(self):
        out: set[float] = set()
        for c in self.children:
            out |= c.exponents()
        return out

    def shifted(self, shift):
        return type(self)(*(c.shifted(shift) for c in self.children))

    def to_text(self):
        return f"{type(self).__name__.lower()}({', '.join(c.to_text() for c in self.children)})"

    def parts(self, s, shift=1.0):
        acc = self.children[0].parts(s, shift)
        for child in self.children[1:]:
            acc = self._combine(acc, child.parts(s, shift))
        return acc

    def polynomial(self, q):
        num, den = self.children[0].polynomial(q)
        for child in self.children[1:]:
            n2, d2 = child.polynomial(q)
            num, den = self._combine_poly(num, den, n2, d2)
        return num, den


class Parallel(_Composite):
    """Members side by side: forces add, ``B = Σ B_i``."""

    def static_stiffness(self):
        return sum(c.static_stiffness() for c in self.children)

    @staticmethod
    def _combine(a: Parts, b: Parts) -> Parts:
        return Parts(
            a.N * b.D + b.N * a.D,
            a.D * b.D,
            a.dN * b.D + a.N * b.dD + b.dN * a.D + b.N * a.dD,
            a.dD * b.D + a.D * b.dD,
        )

    @staticmethod
    def _combine_poly(n1, d1, n2, d2):
        return npoly.polyadd(npoly.polymul(n1, d2), npoly.polymul(n2, d1)), npoly.polymul(d1, d2)

    @property
    def has_poles(self):
        return any(c.has_poles for c in self.children)

    def numerator(self, s, shift=1.0):
        if self.has_poles:
            return super().numerator(s, shift)
        n, dn = self.children[0].numerator(s, shift)
        for child in self.children[1:]:
            n2, dn2 = child.numerator(s, shift)
            n, dn = n + n2, dn + dn2
        return n, dn


class Series(_Composite):
    """Members end to end: displacements add, ``1/B = Σ 1/B_i``."""

    def static_stiffness(self):
        values = [c.static_stiffness() for c in self.children]
        return 0.0 if any(v == 0 for v in values) else 1.0 / sum(1.0 / v for v in values)

    @staticmethod
    def _combine(a: Parts, b: Parts) -> Parts:
        return Parts(
            a.N * b.N,
            a.N * b.D + b.N * a.D,
            a.dN * b.N + a.N * b.dN,
            a.dN * b.D + a.N * b.dD + b.dN * a.D + b.N * a.dD,
        )

    @staticmethod
    def _combine_poly(n1, d1, n2, d2):
        return npoly.polymul(n1, n2), npoly.polyadd(npoly.polymul(n1, d2), npoly.polymul(n2, d1))

    @property
    def has_poles(self):
        return True


# -- the paper's six damper models -----------------------------------------


def V(c0: float, alpha: float = 1.0) -> Network:
    """Fractional viscous model V: a springpot, ``B = c0 s^α``."""
    return Springpot(c0, alpha)


def K(k0: float, c0: float, alpha: float = 1.0) -> Network:
    """Fractional Kelvin model K: spring ∥ springpot, ``B = k0 + c0 s^α`` (eq. 21)."""
    return Parallel(Spring(k0), Springpot(c0, alpha))


def VpB(c0: float, b1: float, alpha: float = 1.0) -> Network:
    """Springpot ∥ inerter, ``B = c0 s^α + b1 s²`` (eq. 5 with k0 = 0)."""
    return Parallel(Springpot(c0, alpha), Inerter(b1))


def KpB(k0: float, c0: float, b1: float, alpha: float = 1.0) -> Network:
    """Fractional Kelvin ∥ inerter, ``B = k0 + c0 s^α + b1 s²`` (eq. 5)."""
    return Parallel(Spring(k0), Springpot(c0, alpha), Inerter(b1))


def VsB(c0: float, b1: float, alpha: float = 1.0) -> Network:
    """Springpot in series with an inerter, ``B = b1 s² c0 s^α / (c0 s^α + b1 s²)``."""
    return Series(Springpot(c0, alpha), Inerter(b1))


def KsB(k0: float, c0: float, b1: float, alpha: float = 1.0) -> Network:
    """Fractional Kelvin in series with an inerter (eq. 6).

    ``B = b1 s² (k0 + c0 s^α) / (k0 + c0 s^α + b1 s²)``.
    """
    return Series(Parallel(Spring(k0), Springpot(c0, alpha)), Inerter(b1))


def FZ(G0: float, Ginf: float, alpha: float = 1.0, tau: float = 1.0) -> Network:
    """Fractional Zener model (fractional standard linear solid).

    ``B(s) = (G0 + G∞ (sτ)^α) / (1 + (sτ)^α)``: the relaxed modulus ``G0`` at
    low frequency, the unrelaxed modulus ``G∞`` at high frequency.  Built from
    elements as a spring ``G0`` in parallel with a fractional Maxwell arm (a
    spring ``G∞ − G0`` in series with a springpot ``(G∞ − G0) τ^α`` of order
    ``α``), so the temperature shift of the springpot, ``c → a_T^α c``, is
    ``τ → a_T τ``.

    The poles of ``B`` solve ``(sτ)^α = −1``: ``|arg s| = π/α``, off the
    principal sheet for α < 1; for α = 1 one real pole at ``s = −1/τ``.

    Parameters
    ----------
    G0 : float
        Relaxed (static) modulus, ≥ 0; N/m for a damper (Pa, or whatever the
        matrix it multiplies leaves, for a layer).
    Ginf : float
        Unrelaxed (high-frequency) modulus, > G0, same units.
    alpha : float
        Fractional order, 0 < α ≤ 1.
    tau : float
        Relaxation time at the reference temperature, s (> 0).
    """
    G0 = _check_param("G0", G0)
    Ginf = _check_param("Ginf", Ginf)
    alpha = _check_param("alpha", alpha)
    tau = _check_param("tau", tau, positive=True)
    if not 0.0 < alpha <= 1.0:
        raise InputError("alpha", f"must lie in (0, 1], got {alpha:g}")
    if Ginf <= G0:
        raise InputError("Ginf", f"must exceed G0 = {G0:g}, got {Ginf:g}")
    arm = Ginf - G0
    c = arm * tau**alpha
    if not math.isfinite(c) or (c == 0.0):
        raise InputError("tau", f"(Ginf - G0) tau^alpha = {c:g} is out of range")
    return Parallel(Spring(G0), Series(Spring(arm), Springpot(c, alpha)))


def FM(k0: float, c0: float, alpha: float = 1.0) -> Network:
    """Fractional Maxwell model: a spring in series with a springpot.

    ``B(s) = k0 c0 s^α / (k0 + c0 s^α)``; relaxation time
    ``τ = (c0 / k0)^(1/α)``.  Poles where ``c0 s^α = −k0``: off the principal
    sheet for α < 1, at ``s = −k0/c0`` for α = 1 (the classical Maxwell model).

    Parameters
    ----------
    k0 : float
        Spring stiffness, N/m (> 0).
    c0 : float
        Springpot parameter at the reference temperature, N·s^α/m (> 0).
    alpha : float
        Fractional order, 0 < α ≤ 1.
    """
    k0 = _check_param("k0", k0, positive=True)
    c0 = _check_param("c0", c0, positive=True)
    return Series(Spring(k0), Springpot(c0, alpha))


#: The paper's six models and the parameters each takes (all required but alpha).
MODELS: dict[str, tuple[str, ...]] = {
    "V": ("c0", "alpha"),
    "K": ("k0", "c0", "alpha"),
    "VpB": ("c0", "b1", "alpha"),
    "KpB": ("k0", "c0", "b1", "alpha"),
    "VsB": ("c0", "b1", "alpha"),
    "KsB": ("k0", "c0", "b1", "alpha"),
}

#: Every named model (the paper's six, fractional Zener, fractional Maxwell)
#: and its parameters.
NAMED_MODELS: dict[str, tuple[str, ...]] = {
    **MODELS,
    "FZ": ("G0", "Ginf", "alpha", "tau"),
    "FM": ("k0", "c0", "alpha"),
}

_CONSTRUCTORS = {"V": V, "K": K, "VpB": VpB, "KpB": KpB, "VsB": VsB, "KsB": KsB, "FZ": FZ, "FM": FM}


def make_model(name: str, **params: float) -> Network:
    """Build a named model from its parameters.

    Parameters
    ----------
    name : str
        One of the paper's models ``"V"``, ``"K"``, ``"VpB"``, ``"KpB"``,
        ``"VsB"``, ``"KsB"``, or ``"FZ"`` (fractional Zener), ``"FM"``
        (fractional Maxwell).
    **params : float
        ``k0`` (N/m), ``c0`` (N·s^α/m), ``b1`` (kg), ``alpha``; for FZ
        ``G0``, ``Ginf``, ``tau`` (s), ``alpha``: exactly the ones
        :data:`NAMED_MODELS` lists for the model (``alpha`` defaults to 1).

    Raises
    ------
    InputError
        Unknown model, missing or unexpected parameter, bad value.
    """
    if name not in NAMED_MODELS:
        raise InputError("model", f"unknown model {name!r}; expected one of {', '.join(NAMED_MODELS)}")
    wanted = NAMED_MODELS[name]
    params = dict(params)
    params.setdefault("alpha", 1.0)
    for key in params:
        if key not in wanted:
            raise InputError(key, f"is not a parameter of model {name} (it takes {', '.join(wanted)})")
    for key in wanted:
        if key not in params:
            raise InputError(key, f"is required by model {name}")
    network = _CONSTRUCTORS[name](**params)
    # remembered, so that a study varying one parameter rebuilds the model from exactly these numbers
    object.__setattr__(network, "named", (name, {key: float(params[key]) for key in wanted}))
    return network


# -- networks written as text ----------------------------------------------

#: Elements of the network text: name -> (constructor, parameter descriptions).
_ELEMENTS = {
    "spring": (Spring, ("stiffness k, N/m",)),
    "dashpot": (Dashpot, ("damping coefficient c, N·s/m",)),
    "springpot": (Springpot, ("damping parameter c, N·s^α/m", "order alpha")),
    "inerter": (Inerter, ("inertance b, kg",)),
}
_COMBINATORS = {"series": Series, "parallel": Parallel}
_MAX_DEPTH = 64


class _NetworkParser:
    """Recursive descent over the grammar::

        network  := element | combo
        element  := NAME "(" number ("," number)* ")"      NAME in spring, dashpot, springpot, inerter
        combo    := ("series" | "parallel") "(" network ("," network)+ ")"
        number   := decimal or scientific literal (1, 2.5, 4e5, 3.0E-2)
    """

    def __init__(self, text: str, field: str):
        import re

        self.text = text
        self.field = field
        self.pos = 0
        self._number_re = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
        self._name_re = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")

    def error(self, message, pos=None):
        pos = self.pos if pos is None else pos
        return InputError(self.field, f"at position {pos + 1}: {message}")

    def skip(self):
        while self.pos < len(self.text) and self.text[self.pos].isspace():
            self.pos += 1

    def describe(self):
        self.skip()
        if self.pos >= len(self.text):
            return "the end of the text"
        return repr(self.text[self.pos])

    def expect(self, char):
        self.skip()
        if self.pos < len(self.text) and self.text[self.pos] == char:
            self.pos += 1
            return
        raise self.error(f"expected {char!r}, found {self.describe()}")

    def peek(self, char):
        self.skip()
        return self.pos < len(self.text) and self.text[self.pos] == char

    def name(self):
        self.skip()
        m = self._name_re.match(self.text, self.pos)
        if not m:
            raise self.error(f"expected an element (spring, dashpot, springpot, inerter) or series/parallel, "
                             f"found {self.describe()}")
        self.pos = m.end()
        return m.group(0), m.start()

    def number(self):
        self.skip()
        m = self._number_re.match(self.text, self.pos)
        if not m:
            raise self.error(f"expected a number, found {self.describe()}")
        self.pos = m.end()
        value = float(m.group(0))
        if not math.isfinite(value):
            raise self.error(f"number {m.group(0)} is out of range", m.start())
        return value

    def network(self, depth=0):
        if depth > _MAX_DEPTH:
            raise self.error(f"networks nested deeper than {_MAX_DEPTH} levels are not supported")
        word, start = self.name()
        key = word.lower()
        if key in _COMBINATORS:
            self.expect("(")
            members = [self.network(depth + 1)]
            while self.peek(","):
                self.pos += 1
                members.append(self.network(depth + 1))
            self.expect(")")
            if len(members) < 2:
                raise self.error(f"{key} needs at least two members, got one", start)
            return _COMBINATORS[key](*members)
        if key not in _ELEMENTS:
            import difflib

            close = difflib.get_close_matches(key, [*_ELEMENTS, *_COMBINATORS], n=1)
            hint = f"; did you mean {close[0]!r}?" if close else (
                "; expected spring, dashpot, springpot, inerter, series or parallel")
            raise self.error(f"unknown element {word!r}{hint}", start)
        build, described = _ELEMENTS[key]
        self.expect("(")
        args = [self.number()]
        while self.peek(","):
            self.pos += 1
            args.append(self.number())
        self.expect(")")
        if len(args) != len(described):
            plural = "argument" if len(described) == 1 else "arguments"
            raise self.error(f"{key} takes {len(described)} {plural} ({', '.join(described)}), got {len(args)}",
                             start)
        try:
            return build(*args)
        except InputError as err:
            param = {"k0": "k", "c0": "c", "b1": "b"}.get(err.field, err.field)
            raise self.error(f"{key}: {param} {err.message}", start) from None

    def parse(self):
        if not self.text.strip():
            raise InputError(self.field, "is empty; write e.g. \"parallel(spring(4e5), springpot(4e4, 0.5))\"")
        net = self.network()
        self.skip()
        if self.pos < len(self.text):
            raise self.error(f"unexpected {self.describe()} after the end of the network")
        return net


def parse_network(text: str, field: str = "network") -> Network:
    """Read a rheological network from text.

    The text is an element or a combination of networks::

        spring(k)            k in N/m                 B = k
        dashpot(c)           c in N·s/m               B = c s
        springpot(c, alpha)  c in N·s^α/m, 0 < α ≤ 1  B = c s^α
        inerter(b)           b in kg                  B = b s²
        parallel(n1, n2, …)  forces add               B = Σ B_i
        series(n1, n2, …)    displacements add        1/B = Σ 1/B_i

    with at least two members in ``parallel`` and ``series``; names are
    case-insensitive, spaces are ignored.  The KsB model is
    ``series(parallel(spring(4e5), springpot(4e4, 0.5)), inerter(3000))``.
    No Python is evaluated: a small recursive-descent parser reads it.

    Parameters
    ----------
    text : str
    field : str
        Name of the field the text came from, for error messages.

    Returns
    -------
    Network

    Raises
    ------
    InputError
        Naming ``field`` and the 1-based character position of the mistake.
    """
    if not isinstance(text, str):
        raise InputError(field, f"must be a string such as \"series(spring(1e5), dashpot(2e3))\", got {text!r}")
    return _NetworkParser(text, field).parse()
