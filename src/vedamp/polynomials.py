"""Generalised polynomials of a rheological network: ``N(s)`` and ``D(s)`` as ``{exponent: coefficient}``.

``N(s)`` and ``D(s)`` of every network of :mod:`vedamp.rheology` are sums
``Σ_j a_j s^(e_j)`` with real exponents ``e_j ≥ 0`` and coefficients
``a_j ≥ 0`` (products and sums of element parameters), for any α (rational or
not).  The eigenvalue bound of :mod:`vedamp.spectrum` reads them, and
:mod:`vedamp.assembly` the common power of ``N`` and ``D``.
"""

from __future__ import annotations

from .rheology import Inerter, Parallel, Series, Spring, Springpot

__all__ = ["network_polynomials", "common_power", "exponent_key"]


def exponent_key(e: float) -> float:
    """An exponent rounded to 12 decimals, so that sums of exponents compare equal."""
    return round(float(e), 12)


def _padd(a: dict, b: dict) -> dict:
    out = dict(a)
    for e, c in b.items():
        out[e] = out.get(e, 0.0) + c
    return out


def _pmul(a: dict, b: dict) -> dict:
    out: dict = {}
    for e1, c1 in a.items():
        for e2, c2 in b.items():
            k = exponent_key(e1 + e2)
            out[k] = out.get(k, 0.0) + c1 * c2
    return out


def _prune(p: dict) -> dict:
    return {e: c for e, c in p.items() if c != 0.0}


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
        coefficients dropped.

    Raises
    ------
    TypeError
        For a network class it does not know.
    """
    if isinstance(network, Spring):
        return _prune({0.0: network.k}), {0.0: 1.0}
    if isinstance(network, Springpot):
        return _prune({exponent_key(network.alpha): network.c}), {0.0: 1.0}
    if isinstance(network, Inerter):
        return _prune({2.0: network.b}), {0.0: 1.0}
    if isinstance(network, (Parallel, Series)):
        num, den = network_polynomials(network.children[0])
        for child in network.children[1:]:
            n2, d2 = network_polynomials(child)
            if isinstance(network, Parallel):
                num, den = _padd(_pmul(num, d2), _pmul(n2, den)), _pmul(den, d2)
            else:
                num, den = _pmul(num, n2), _padd(_pmul(num, d2), _pmul(n2, den))
            num, den = _prune(num), _prune(den)
        return num, den
    raise TypeError(f"no polynomial form for network {network!r}")


def common_power(num: dict, den: dict) -> float:
    """Largest ``e`` with ``s^e`` dividing both ``N`` and ``D`` (VsB: ``s^α``), 0 if none."""
    if not num or not den:
        return 0.0
    return max(0.0, min(min(num), min(den)))
