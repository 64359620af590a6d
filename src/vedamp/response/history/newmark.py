"""Time stepping: Newmark's average-acceleration method with fractional memory.

The equation of motion of a model relative to the ground, from rest, is::

    M q̈ + C q̇ + K q + Σ_r e_r F_r + Σ_l B_l(d/dt) A_l q = −M r a_g(t)

with ``F_r = B_r(d/dt) δ_r`` the force of damper ``r`` and ``δ_r = e_rᵀ q``
its deformation.  In the time domain every damper network is expanded into
its elements (:func:`expand_network`): a parallel link puts its members
between the same two nodes, a series link of ``m`` members adds ``m − 1``
massless internal nodes (the damper's internal degrees of freedom; an inerter
next to one gives it mass).  Springs go into ``K``, dashpots (springpots of
order 1) into ``C``, inerters into ``M``, and each springpot of order α < 1
adds a fractional term ``Lᵀ c D^α (L x)`` on the deformation of its element.
A pole-free layer ``B_l(s) = Σ_j a_j s^(e_j)`` adds ``a_j A_l`` to ``K``,
``C``, ``M`` (``e_j`` = 0, 1, 2) or a fractional term; a layer whose ``B_l``
has poles (a series link) is refused, naming ``layers[l]``.

The augmented system is integrated by Newmark's method with γ = 1/2,
β = 1/4 (average acceleration: unconditionally stable, second order, no
numerical damping).  ``D^α`` at ``t_{n+1}`` is the convolution quadrature of
:mod:`vedamp.response.history.memory` (trapezoidal generating function, second order,
the same rule as Newmark's velocity), ``h^(−α) (w_0 u_{n+1} + H_{n+1})``:
``w_0 h^(−α)`` joins the effective stiffness, the history sum ``H_{n+1}``
(the fast blocked-FFT sum) the load.  Without springpots of order below 1
no memory is involved: it is the classical Newmark method.  The effective
stiffness is factorised once (dense LU, or one sparse LU for sparse models).

An element far stiffer over one step than the structure (:data:`STIFF_RATIO`;
a glassy pad's springpot, ``a_T^α c0`` of 1e15 and more) is not a penalty in
the effective stiffness, where the structure's forces would be differences of
its huge terms and lost to rounding, but enters with its force as an unknown
(:class:`_StepOperator`, a mixed form with ``1/k_e`` in place of ``k_e``).
A small dense system (up to :data:`ONE_MATRIX_UP_TO` unknowns) steps with
one precomputed matrix, ``z_{k+1} = Φ z_k + γ a_g − Σ Ψ_t H_t`` for
``z = (x, ẋ, ẍ)``: the same method, a few products per step, and 32 steps
(the memory sums' leaf) as one product (:func:`_block_map`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ... import limits
from ...errors import ConvergenceError, InputError
from ...model.polynomials import exponent_key
from ...model.rheology import Inerter, Parallel, Series, Spring, Springpot
from .memory import MemorySum, cq_weights
from .raw import RawHistory

__all__ = ["Element", "expand_network", "TimeDomainSystem", "time_domain_system", "newmark_response",
           "adaptive_newmark_response"]


@dataclass(frozen=True)
class Element:
    """One element of an expanded network between two local nodes.

    Local nodes: 0 is the damper's first terminal (``i``), 1 its second
    (``j``), 2, 3, … internal nodes.  The element's deformation is
    ``u_b − u_a``.

    Attributes
    ----------
    kind : str
        ``"spring"`` (N/m), ``"dashpot"`` (N·s/m), ``"springpot"``
        (N·s^α/m) or ``"inerter"`` (kg).
    value : float
        Its parameter, in those units.
    alpha : float
        Order of a springpot (1 otherwise).
    a, b : int
        Local nodes it joins.
    """

    kind: str
    value: float
    alpha: float
    a: int
    b: int


def expand_network(network, a: int = 0, b: int = 1, next_node: int = 2) -> tuple[list, int]:
    """The elements of ``network`` between local nodes ``a`` and ``b``, with internal nodes from ``next_node``.

    Elements with a zero parameter are left out (they transmit nothing).

    Returns
    -------
    (list of Element, int)
        The elements and the next free node number.
    """
    if isinstance(network, Spring):
        return ([Element("spring", network.k, 1.0, a, b)] if network.k else []), next_node
    if isinstance(network, Springpot):
        if not network.c:
            return [], next_node
        kind = "dashpot" if network.alpha == 1.0 else "springpot"
        return [Element(kind, network.c, float(network.alpha), a, b)], next_node
    if isinstance(network, Inerter):
        return ([Element("inerter", network.b, 1.0, a, b)] if network.b else []), next_node
    if isinstance(network, Parallel):
        out = []
        for child in network.children:
            items, next_node = expand_network(child, a, b, next_node)
            out += items
        return out, next_node
    if isinstance(network, Series):
        kids = network.children
        nodes = [a] + list(range(next_node, next_node + len(kids) - 1)) + [b]
        next_node += len(kids) - 1
        out = []
        for k, child in enumerate(kids):
            items, next_node = expand_network(child, nodes[k], nodes[k + 1], next_node)
            out += items
        return out, next_node
    raise TypeError(f"no time-domain form for network {network!r}")


@dataclass
class TimeDomainSystem:
    """The augmented second-order system of a model at one temperature.

    ``M ẍ + C ẋ + K x + Σ_t G_t D^(α_t) (R_t x) = f(t)``, ``x = (q, internal)``.

    Attributes
    ----------
    n : int
        Structural DOFs (the first ``n`` of ``x``).
    size : int
        All DOFs.
    M, C, K : ndarray or scipy.sparse csr matrix, shape (size, size)
        kg, N·s/m, N/m (inerters in ``M``, dashpots in ``C``, springs in ``K``).
    load : ndarray, shape (size,)
        ``−M_s r`` (structural mass times influence, zero on internal DOFs):
        ``f(t) = load · a_g(t)``, N per m/s².
    fractional : list of (float, matrix, matrix)
        ``(α, G, R)`` per distinct order: ``R`` (m × size) maps ``x`` to the
        springpot (or layer) deformations, ``G`` (size × m) their
        ``D^α`` back to forces.
    deformation : matrix, shape (p, n)
        ``E^T``: damper deformations from ``q``.
    force : tuple of matrices
        ``(Fx, Fv, Fa, [S_t])``: the damper forces are
        ``Fx x + Fv ẋ + Fa ẍ + Σ_t S_t D^(α_t)(R_t x) + Σ_g S_g λ_g``.
    sparse : bool
    stiff : list of (str, float, ndarray, matrix, matrix)
        With a time step (:func:`time_domain_system`'s ``step``): the
        elements far stiffer over one step than the structure, left out of
        ``M``, ``C``, ``K`` and ``fractional``, one group per kind and order:
        ``(kind, α, values, R_g, S_g)``, ``R_g`` (m × size) their
        deformations, ``S_g`` (p × m) the sum of their forces ``λ_g`` (N)
        into the damper forces.  :func:`newmark_response` carries their forces
        as unknowns (a mixed form) instead of a penalty.
    elements : dict
        Every element of every damper, before any is set apart (for the self-heating stepper,
        :mod:`vedamp.response.history.heating`): ``"rows"`` (count × size, each element's deformation
        from ``x``), ``"kind"``, ``"value"`` (at the temperature's shift), ``"alpha"``, ``"owner"`` (its
        damper, 0-based over all placements), ``"at_j"`` (attached to the damper's terminal ``j``: its
        force is the damper's).
    """

    n: int
    size: int
    M: object
    C: object
    K: object
    load: np.ndarray
    fractional: list
    deformation: object
    force: tuple
    sparse: bool
    stiff: list = field(default_factory=list)
    elements: dict = field(default_factory=dict)


#: An element (spring, dashpot, springpot, inerter) whose stiffness over one Newmark step, ``k``, ``2c/h``,
#: ``2^α c h^(−α)``, ``4b/h²``, is more than this multiple of the structure's (the largest diagonal entry of
#: ``K + (2/h) C + (4/h²) M`` of the structure alone) enters the step through its force, as an unknown
#: beside the displacements, not as a penalty: a penalty ``k_e`` ≫ the rest loses the structure's forces,
#: differences of ``k_e``-sized terms, to rounding (a glassy pad in winter: ``a_T^α c0`` of 1e15 and more).
STIFF_RATIO = 1e4


def _step_stiffness(kind, value, alpha, h):
    """Stiffness over one step ``h`` (s) of elements of ``kind``, N/m."""
    if kind == "spring":
        return value
    if kind == "inerter":
        return value * (4.0 / h**2)
    return value * (2.0 / h) ** alpha  # dashpot (α = 1), springpot: 2^α h^−α c, the trapezoidal w_0


class _Dense:
    """Matrix construction with numpy arrays (small dense models: scipy stays off the import path)."""

    @staticmethod
    def triplets(vals, rows, cols, shape):
        out = np.zeros(shape)
        np.add.at(out, (np.asarray(rows, dtype=int), np.asarray(cols, dtype=int)), vals)
        return out

    @staticmethod
    def diag(v):
        return np.diag(v)

    @staticmethod
    def padded(A, size):
        A = np.asarray(A.toarray() if hasattr(A, "toarray") else A, dtype=float)
        out = np.zeros((size, size))
        out[: A.shape[0], : A.shape[1]] = A
        return out

    @staticmethod
    def final(A):
        return np.asarray(A)


class _Sparse:
    """Matrix construction with scipy.sparse (csr)."""

    def __init__(self):
        import scipy.sparse as sp

        self.sp = sp

    def triplets(self, vals, rows, cols, shape):
        return self.sp.csr_matrix((vals, (rows, cols)), shape=shape)

    def diag(self, v):
        return self.sp.diags(v)

    def padded(self, A, size):
        A = self.sp.coo_matrix(A)
        return self.sp.csr_matrix((A.data, (A.row, A.col)), shape=(size, size))

    def final(self, A):
        return self.sp.csr_matrix(A)


def time_domain_system(model, temperature=None, step=None) -> TimeDomainSystem:
    """Expand ``model`` into the augmented system :class:`TimeDomainSystem` at ``temperature`` (°C).

    Held sparse (csr) for sparse models, as numpy arrays otherwise.  With a
    time ``step`` (s), the elements stiffer over one step than
    :data:`STIFF_RATIO` times the structure are set apart
    (``TimeDomainSystem.stiff``); without, every element is in ``M``, ``C``,
    ``K`` or ``fractional``.

    Raises
    ------
    InputError
        ``layers[l].network`` when a layer's ``B`` has poles (a series link:
        not handled in the time domain).
    """
    sparse = bool(model.sparse)
    mk = _Sparse() if sparse else _Dense()
    st = model.structure
    n = model.n
    shifts = model.shift_factors(model.resolve_temperature(temperature))[:, 0]
    G = len(model.dampers)

    # element rows over x: local node 0 -> DOF i, 1 -> DOF j, k >= 2 -> an internal DOF
    rows, cols, vals = [], [], []
    info = []  # (kind, value, alpha, placement index, attached to terminal j)
    size = n
    placement = 0
    for g, group in enumerate(model.dampers):
        network = group.network.shifted(shifts[g]) if shifts[g] != 1.0 else group.network
        elements, nodes = expand_network(network)
        for pl in group.placements:
            i, j = int(pl[0]), int(pl[1])
            dof = {0: i - 1 if i else None, 1: j - 1 if j else None}
            for k in range(2, nodes):
                dof[k] = size + k - 2
            size += nodes - 2
            for el in elements:
                e = len(info)
                for node, sign in ((el.b, 1.0), (el.a, -1.0)):
                    if dof[node] is not None:
                        rows.append(e)
                        cols.append(dof[node])
                        vals.append(sign)
                info.append((el.kind, el.value, el.alpha, placement, el.b == 1))
            placement += 1
    p = placement
    count = len(info)
    L = mk.triplets(vals, rows, cols, (count, size))
    kinds = np.array([x[0] for x in info], dtype=object)
    value = np.array([x[1] for x in info], dtype=float)
    alpha = np.array([x[2] for x in info], dtype=float)
    owner = np.array([x[3] for x in info], dtype=int)
    at_j = np.array([x[4] for x in info], dtype=bool)
    stiff = []
    if step is not None and count:
        h = float(step)
        structural = mk.padded(st.stiffness, size) + (4.0 / h**2) * mk.padded(st.mass, size)
        if st.damping is not None:
            structural = structural + (2.0 / h) * mk.padded(st.damping, size)
        diag = structural.diagonal() if sparse else np.diag(structural)
        reference = float(np.max(np.abs(diag))) if len(diag) else 0.0
        if reference > 0:
            k_step = np.array([_step_stiffness(x[0], x[1], x[2], h) for x in info])
            hard = k_step > STIFF_RATIO * reference
            for kind in ("spring", "dashpot", "springpot", "inerter"):
                chosen = np.flatnonzero(hard & (kinds == kind))
                for a in sorted({exponent_key(x) for x in alpha[chosen]}):
                    sel = chosen[np.abs(alpha[chosen] - a) < 1e-12]
                    stiff.append((kind, float(alpha[sel[0]]), value[sel], L[sel],
                                  mk.triplets(at_j[sel].astype(float), owner[sel], np.arange(len(sel)),
                                              (p, len(sel)))))
            kinds = np.where(hard, "stiff", kinds).astype(object)

    def part(kind):
        sel = np.flatnonzero(kinds == kind)
        Ls = L[sel]
        return Ls.T @ mk.diag(value[sel]) @ Ls

    def selector(weights, sel):
        return mk.triplets(weights, owner[sel], np.arange(len(sel)), (p, len(sel)))

    M = mk.padded(st.mass, size) + part("inerter")
    C = (mk.padded(st.damping, size) if st.damping is not None else mk.padded(np.zeros((0, 0)), size)) + part("dashpot")
    K = mk.padded(st.stiffness, size) + part("spring")

    # damper forces: elements attached to terminal j (F = B(d/dt) δ, positive resisting δ > 0)
    def force_rows(kind):
        sel = np.flatnonzero((kinds == kind) & at_j)
        return selector(value[sel], sel) @ L[sel]

    Fx, Fv, Fa = force_rows("spring"), force_rows("dashpot"), force_rows("inerter")

    fractional, selectors = [], []
    pots = np.flatnonzero(kinds == "springpot")
    for a in sorted({exponent_key(x) for x in alpha[pots]}):
        sel = pots[np.abs(alpha[pots] - a) < 1e-12]
        R = L[sel]
        fractional.append([float(alpha[sel[0]]), R.T @ mk.diag(value[sel]), R])
        selectors.append(selector(value[sel] * at_j[sel], sel))

    for l, layer in enumerate(model.layers):
        row = G + l
        network = layer.network.shifted(shifts[row]) if shifts[row] != 1.0 else layer.network
        if network.has_poles:
            raise InputError(f"layers[{l + 1}].network",
                             f"{network.to_text()[:60]} has poles (a series link): the time-domain methods take "
                             f"only pole-free layer laws (springs, dashpots, springpots, inerters in parallel); "
                             f"use the frequency-domain method (--method fft), or make it a damper group")
        A = mk.padded(layer.matrix, size)
        num, _ = network.coefficients()
        for e, coef in num.items():
            if e == 0.0:
                K = K + coef * A
            elif e == 1.0:
                C = C + coef * A
            elif e == 2.0:
                M = M + coef * A
            else:
                support = np.flatnonzero(np.asarray(abs(A).sum(axis=1)).ravel())
                R = mk.triplets(np.ones(len(support)), np.arange(len(support)), support, (len(support), size))
                fractional.append([float(e), coef * A[:, support], R])
                selectors.append(mk.triplets([], [], [], (p, len(support))))

    load = np.zeros(size)
    load[:n] = -(st.mass @ st.ground_influence)
    E = np.column_stack([grp.location(n) for grp in model.dampers]) if model.dampers else np.zeros((n, 0))
    f = mk.final
    return TimeDomainSystem(
        n=n, size=size, M=f(M), C=f(C), K=f(K), load=load,
        fractional=[(a, f(Gt), f(Rt)) for a, Gt, Rt in fractional],
        deformation=f(E.T),
        force=(f(Fx), f(Fv), f(Fa), [f(S) for S in selectors]),
        sparse=sparse,
        stiff=[(kind, a, v, f(R), f(S)) for kind, a, v, R, S in stiff],
        elements={"rows": f(L), "kind": np.array([x[0] for x in info], dtype=object), "value": value,
                  "alpha": alpha, "owner": owner, "at_j": at_j},
    )


def step_solver(A, sparse: bool):
    """A solver ``b ↦ A⁻¹ b`` from one LU factorisation, for a time-stepping loop.

    Parameters
    ----------
    A : ndarray or scipy.sparse matrix, shape (n, n)
        The step matrix (real).
    sparse : bool
        SuperLU for a sparse ``A``; otherwise LAPACK's ``getrf``/``getrs`` directly (the solve runs once per
        step, so without scipy's wrappers' argument checks).

    Returns
    -------
    callable
        ``solve(b)`` for a right-hand side of shape ``(n,)`` or ``(n, k)``.

    Raises
    ------
    numpy.linalg.LinAlgError
        A dense ``A`` is exactly singular (a zero pivot); SuperLU's ``RuntimeError`` for a sparse one.
    """
    if sparse:
        import scipy.sparse.linalg as spla

        return spla.splu(A.tocsc()).solve
    from scipy.linalg import lapack

    lu, piv, info = lapack.dgetrf(np.asarray(A, dtype=float))
    if info != 0:
        raise np.linalg.LinAlgError(f"zero pivot {info}" if info > 0 else f"illegal argument {-info} to dgetrf")

    def solve(b):
        return lapack.dgetrs(lu, piv, b)[0]

    return solve


def _ground(ground_acceleration, dt, n_steps, substeps):
    try:
        ag = np.asarray(ground_acceleration, dtype=float)
    except (TypeError, ValueError):
        raise InputError("record", "the ground acceleration must be numbers") from None
    if ag.ndim not in (1, 2) or len(ag) == 0 or ag.size == 0:
        raise InputError("record", f"the ground acceleration must be a non-empty 1-D array (or, with a load "
                                   f"matrix, a 2-D array of steps by load columns), got shape {ag.shape}")
    if not np.all(np.isfinite(ag)):
        raise InputError("record", "the ground acceleration has a NaN or infinite sample")
    try:
        dt = float(dt)
    except (TypeError, ValueError):
        raise InputError("dt", f"must be a number, got {dt!r}") from None
    if not (np.isfinite(dt) and dt > 0):
        raise InputError("dt", f"must be a positive number of seconds, got {dt!r}")
    steps = len(ag) if n_steps is None else int(n_steps)
    if steps < 1:
        raise InputError("n_steps", f"must be at least 1, got {n_steps!r}")
    if int(substeps) != substeps or substeps < 1:
        raise InputError("substeps", f"must be a positive integer, got {substeps!r}")
    substeps = int(substeps)
    total = (steps - 1) * substeps + 1
    if total > limits.MAX_HISTORY_STEPS:
        raise InputError("substeps", f"{steps} samples × {substeps} substeps are {total:.3g} Newmark steps, more "
                                     f"than {limits.MAX_HISTORY_STEPS:.0e}: fewer substeps, or a shorter record")
    coarse = np.zeros((steps,) + ag.shape[1:])
    coarse[: min(steps, len(ag))] = ag[:steps]
    if substeps == 1:
        return coarse, dt
    # the record is piecewise linear between its samples
    fine = np.arange((steps - 1) * substeps + 1) / substeps
    if coarse.ndim == 1:
        return np.interp(fine, np.arange(steps), coarse), dt / substeps
    return (np.column_stack([np.interp(fine, np.arange(steps), c) for c in coarse.T]) if coarse.shape[1]
            else np.zeros((len(fine), 0))), dt / substeps


def newmark_response(model, ground_acceleration, dt, temperature=None, n_steps=None, *,
                     substeps: int = 1, fast_memory: bool = True, scheme: str = "trapezoidal",
                     load_matrix=None) -> RawHistory:
    """Response from rest to a ground acceleration by Newmark's average-acceleration method.

    Parameters
    ----------
    model : Model
        Any vedamp model (shear frame or matrices, any damper networks,
        pole-free layers).
    ground_acceleration : array_like, shape (N,)
        Samples ``a_g(t_k)``, m/s², at ``t_k = k dt`` from ``t = 0``.
    dt : float
        Sample spacing, s.
    temperature : float, optional
        °C; the model's default if omitted.  Springpots see ``c → a_T^α c``.
    n_steps : int, optional
        Number of sample instants ``t_k = k dt`` to cover (``N`` by default);
        beyond the record the ground is at rest (quiet extension), fewer
        truncates.
    substeps : int
        Newmark steps per sample interval (the record is taken as piecewise
        linear between samples); the output is at every step, spacing
        ``dt / substeps``: ``(n_steps − 1) · substeps + 1`` instants.  Under
        El Centro (dt = 0.01 s) the paper's frame has peak drifts within
        0.2 % of the continuous response with 1, 0.05 % with 2 and 0.015 %
        with 4 substeps (second order).
    fast_memory : bool
        The blocked-FFT history sum (default) or the direct ``O(N²)`` one
        (reference).
    scheme : {"trapezoidal", "grunwald"}
        Convolution quadrature of ``D^α`` (:mod:`vedamp.response.history.memory`).
    load_matrix : ndarray, shape (n, q), optional
        A general load ``f(t) = P g(t)`` on the structural DOFs (N per unit of ``g``;
        :meth:`vedamp.response.history.loads.Load.matrix`): ``ground_acceleration`` is then ``g``, shape
        (N, q), and the raw history's ground acceleration is zero (forces: the accelerations are the
        absolute ones).  Default: ``−M r`` and one column, the ground acceleration.

    Returns
    -------
    RawHistory
        ``method = "newmark"``.

    Raises
    ------
    InputError
        Bad record or step (``record``, ``dt``, ``n_steps``, ``substeps``), a
        layer with poles (``layers[l].network``), a node no element holds
        (``dampers``), more steps or memory than the limits.
    ConvergenceError
        A singular step matrix, or a non-finite response (never returned).
    """
    ag, h = _ground(ground_acceleration, dt, n_steps, substeps)
    sys = time_domain_system(model, temperature, step=h)
    ag, ground = _load_columns(sys, ag, load_matrix)
    N = len(ag)
    size, n = sys.size, sys.n
    p = sys.deformation.shape[0]
    m = sum(R.shape[0] for _, _, _, R, _ in sys.stiff)
    need = _memory_need(sys, N, fast_memory, len(model.structure.drift_pairs))
    if need > limits.MEMORY_BUDGET_BYTES:
        raise InputError("n_steps", f"{N} steps of this model need {need / 2**30:.1f} GiB for the histories and the "
                                    f"springpot memory, more than the budget of "
                                    f"{limits.MEMORY_BUDGET_BYTES / 2**30:.0f} GiB: shorten the record or the load, or take fewer substeps")
    op = _step_operator(sys, h, N, scheme, fast_memory)
    terms = op.terms
    one_matrix = not sys.sparse and size + m <= ONE_MATRIX_UP_TO and DENSE_STEP_BYTES > 0
    acc, mu0 = np.zeros(size), np.zeros(m)
    if np.any(ag[0] != 0.0):
        acc, mu0 = _initial_acceleration(sys, op, sys.load @ ag[0])
    if one_matrix:
        out_q, out_a, out_f = _dense_steps(sys, op, terms, ag, h, acc, mu0)
        return _checked(_raw(sys, ground, h, out_q, out_a, out_f))
    try:
        solve = step_solver(op.A, sys.sparse)
    except (RuntimeError, ValueError, np.linalg.LinAlgError) as err:
        raise _singular(err) from None

    c0 = 4.0 / h**2
    x, v = np.zeros(size), np.zeros(size)
    z = np.concatenate([x, v, acc])
    out_q = np.zeros((N, n))
    out_a = np.zeros((N, n))
    out_f = np.zeros((N, p))
    out_a[0] = acc[:n]
    if p:
        out_f[0] = op.Fz @ z + op.Fmu @ mu0
    hist = [mem.advance(np.zeros(R.shape[0])) for _, R, mem, _ in terms]  # H_1 from u_0 = 0
    load = op.load
    for k in range(1, N):
        rhs = op.Sz @ z + load @ ag[k]
        for (B, _, _, _), H in zip(terms, hist):
            rhs -= B @ H
        y = solve(rhs)
        x_new = y[:size]
        a_new = c0 * (x_new - x) - (4.0 / h) * v - acc
        v = v + 0.5 * h * (acc + a_new)
        x, acc = x_new, a_new
        z = np.concatenate([x, v, acc])
        out_q[k] = x[:n]
        out_a[k] = acc[:n]
        if p:
            f = op.Fz @ z + op.Fmu @ y[size:]
            for (_, _, _, Sf), H in zip(terms, hist):
                if Sf is not None:
                    f = f + Sf @ H
            out_f[k] = f
        for i, (_, R, mem, _) in enumerate(terms):
            hist[i] = mem.advance(R @ x)  # H_{k+1}
    return _checked(_raw(sys, ground, h, out_q, out_a, out_f))


def _load_columns(sys, g, load_matrix):
    """Set ``sys.load`` to the load matrix (size × q) and return ``(g as (N, q), the ground acceleration (N,))``.

    Without ``load_matrix``: ``−M r`` and the ground acceleration itself (one column).  With one (n × q, on the
    structural DOFs; zero on the internal ones): ``g`` the load's columns, and a zero ground acceleration.
    """
    if load_matrix is None:
        if g.ndim != 1:
            raise InputError("record", f"the ground acceleration must be a 1-D array, got shape {g.shape}")
        sys.load = np.asarray(sys.load, dtype=float).reshape(-1, 1)
        return g[:, None], g
    P = np.asarray(load_matrix, dtype=float)
    g = g.reshape(len(g), -1)
    if P.ndim != 2 or P.shape[0] != sys.n or P.shape[1] != g.shape[1]:
        raise InputError("load", f"the load matrix must be {sys.n} × {g.shape[1]} (DOFs × load columns), got "
                                 f"shape {P.shape}")
    full = np.zeros((sys.size, P.shape[1]))
    full[: sys.n] = P
    sys.load = full
    return g, np.zeros(len(g))


def _memory_need(sys, N: int, fast_memory: bool = True, drifts: int | None = None) -> int:
    """Bytes of ``N`` steps of ``sys``: the histories, the springpot memories and what the result derives.

    Per step: time, ground, displacements, accelerations, damper deformations and forces (the raw
    history), the stiff elements' forces, two (fast sum) or one (direct) rows of memory per springpot
    deformation, and the drifts (``drifts`` pairs, ``n`` by default), absolute accelerations and base
    shear that :class:`~vedamp.response.history.result.HistoryResult` computes from them.
    """
    n, p = sys.n, sys.deformation.shape[0]
    m = sum(R.shape[0] for _, _, _, R, _ in sys.stiff)
    width = (sum(Rt.shape[0] for _, _, Rt in sys.fractional)
             + sum(R.shape[0] for kind, _, _, R, _ in sys.stiff if kind == "springpot"))
    P = n if drifts is None else int(drifts)
    return 8 * N * (3 * n + 2 * p + P + m + (2 if fast_memory else 1) * width + 4)


def _fits(model, samples: int, dt: float, temperature, substeps: int, fast_memory: bool = True) -> bool:
    """Whether a run of ``samples`` samples with ``substeps`` stays within the memory budget."""
    N = (samples - 1) * substeps + 1
    if N > limits.MAX_HISTORY_STEPS:
        return False
    sys = time_domain_system(model, temperature, step=dt / substeps)
    return _memory_need(sys, N, fast_memory, len(model.structure.drift_pairs)) <= limits.MEMORY_BUDGET_BYTES


def _singular(err) -> ConvergenceError:
    return ConvergenceError(f"the matrix of the Newmark step is singular ({err}): a mechanism, or elements "
                            f"rigid over one step (more than {STIFF_RATIO:g} times the structure) in parallel or "
                            f"in a loop; the frequency-domain method (--method fft) does not step")


def _checked(raw: RawHistory) -> RawHistory:
    """``raw`` if it is finite; a :class:`ConvergenceError` naming the overflow otherwise (never a NaN result)."""
    for name in ("displacement", "acceleration", "damper_force"):
        if not np.all(np.isfinite(getattr(raw, name))):
            raise ConvergenceError(f"the Newmark response overflowed (non-finite {name.replace('_', ' ')}s): "
                                   f"use the frequency-domain method (--method fft)")
    return raw


@dataclass
class _StepOperator:
    """Newmark's step in the mixed form: one linear system in ``y = (x_{k+1}, μ_{k+1})``.

    ``A y = Sz z_k + load a_g(t_{k+1}) − Σ_t B_t H_t`` with ``z = (x, ẋ, ẍ)``.  ``A`` is::

        [ K_eff      σ Rᵀ          ]      K_eff = K + (2/h) C + (4/h²) M + Σ_t h^(−α_t) w_0 G_t R_t
        [ σ R    −σ² diag(1/k_e)   ]      (the soft elements: a penalty, as in the classical method)

    with ``R`` the deformations of the stiff elements (``TimeDomainSystem.stiff``),
    ``k_e`` their stiffness over the step (N/m), ``σ`` the largest diagonal entry of ``K_eff`` (N/m:
    the two blocks of rows and columns on one scale) and ``λ = σ μ`` their forces (N).  Row ``e`` of
    the second block is the element's law over the step, ``δ_{k+1} − λ/k_e = g_e``: ``g = 0`` (spring),
    ``δ_k + (h/2) δ̇_k`` (dashpot), ``δ_k + h δ̇_k + (h²/4) δ̈_k`` (inerter), ``−H/w_0`` (springpot, its
    memory).  Eliminating ``λ`` gives back the penalty form; kept, ``k_e`` appears only as ``1/k_e``
    and no force is a difference of ``k_e``-sized terms.

    Attributes
    ----------
    A : matrix, shape (s + m, s + m)
    Sz : matrix, shape (s + m, 3 s)
    load : ndarray, shape (s + m,)
        N per m/s².
    terms : list of (matrix, matrix, MemorySum, matrix or None)
        Memories: ``(B_t, R_t, its sum, Sf_t)``; ``H_t`` sums ``R_t x``, ``Sf_t H_t`` is its part of
        the damper forces (None for a stiff springpot: its force is in ``λ``).
    Fz, Fmu : matrix
        Damper forces ``Fz z + Fmu μ + Σ_t Sf_t H_t``, N.
    stiff_rows : list of (str, slice)
        Kind of each stiff group and its rows in the second block.
    sigma : float
        ``σ``, N/m.
    """

    A: object
    Sz: object
    load: np.ndarray
    terms: list
    Fz: object
    Fmu: object
    stiff_rows: list
    sigma: float = 1.0


def _stack(rows, sparse):
    if sparse:
        import scipy.sparse as sp

        return sp.csr_matrix(sp.bmat(rows))
    return np.block([[np.asarray(b.toarray() if hasattr(b, "toarray") else b, dtype=float) for b in row]
                     for row in rows])


def _diagonal(v, sparse):
    if sparse:
        import scipy.sparse as sp

        return sp.diags(v)
    return np.diag(v)


def _zeros(shape, sparse):
    if sparse:
        import scipy.sparse as sp

        return sp.csr_matrix(shape)
    return np.zeros(shape)


def _step_operator(sys, h, N, scheme, fast_memory) -> _StepOperator:
    """The matrices of :class:`_StepOperator` for ``sys`` at step ``h`` (s), ``N`` steps."""
    sparse = sys.sparse
    s = sys.size
    M, C, K = sys.M, sys.C, sys.K
    c0, c2 = 4.0 / h**2, 2.0 / h  # 1/(βh²), γ/(βh)
    Fx, Fv, Fa, sel = sys.force
    p = sys.deformation.shape[0]
    Keff = K + c2 * C + c0 * M
    soft = []
    Fxx = Fx
    for (a, Gt, Rt), S in zip(sys.fractional, sel):
        w = cq_weights(a, max(N, 2), scheme)
        scale = h**-a
        Keff = Keff + (scale * w[0]) * (Gt @ Rt)
        Fxx = Fxx + (scale * w[0]) * (S @ Rt)
        soft.append((scale * Gt, Rt, MemorySum(w, N, Rt.shape[0], fast=fast_memory), scale * S))
    diag = Keff.diagonal() if sparse else np.diag(Keff)
    held = diag > 0
    for _, _, _, R, _ in sys.stiff:
        held |= np.asarray(abs(R).sum(axis=0)).ravel() > 0
    if not np.all(held):
        k = int(np.flatnonzero(~held)[0])
        where = f"DOF {k + 1}" if k < sys.n else f"internal DOF {k - sys.n + 1} of a damper"
        raise InputError("dampers", f"the effective stiffness has no entry at {where}: a node no element holds")
    sigma = float(np.max(np.abs(diag))) if len(diag) else 1.0
    sigma = sigma if sigma > 0 else 1.0
    Sz = [c0 * M + c2 * C, (4.0 / h) * M + C, M]
    if not sys.stiff:
        Z = _stack([Sz], sparse)
        return _StepOperator(Keff, Z, sys.load.copy(), soft,
                             _stack([[Fxx, Fv, Fa]], sparse), _zeros((p, 0), sparse), [], sigma)
    m = sum(R.shape[0] for _, _, _, R, _ in sys.stiff)
    rows_R, rows_z, comp, stiff_terms, S_all, stiff_rows = [], [], [], [], [], []
    start = 0
    for kind, a, value, R, S in sys.stiff:
        width = R.shape[0]
        if kind == "springpot":
            w = cq_weights(a, max(N, 2), scheme)
            k_e = value * h**-a * w[0]
            E = np.zeros((m, width))
            E[start : start + width] = np.eye(width) * (sigma / w[0])
            B = np.vstack([np.zeros((s, width)), E])
            stiff_terms.append((_stack([[B]], sparse), R, MemorySum(w, N, width, fast=fast_memory), None))
        else:
            k_e = _step_stiffness(kind, value, a, h)
        factors = {"spring": (0.0, 0.0, 0.0), "dashpot": (1.0, h / 2, 0.0), "inerter": (1.0, h, h**2 / 4),
                   "springpot": (0.0, 0.0, 0.0)}[kind]
        rows_z.append([sigma * f * R for f in factors])
        rows_R.append(sigma * R)
        comp.append(sigma**2 / k_e)
        S_all.append(sigma * S)
        stiff_rows.append((kind, slice(start, start + width)))
        start += width
    Rall = _stack([[r] for r in rows_R], sparse)
    A = _stack([[Keff, Rall.T], [Rall, _diagonal(-np.concatenate(comp), sparse)]], sparse)
    Zc = [_stack([[r[c]] for r in rows_z], sparse) for c in range(3)]
    Z = _stack([Sz, Zc], sparse)
    terms = []
    for B, R, mk, Sf in soft:
        Bfull = _stack([[B], [_zeros((m, B.shape[1]), sparse)]], sparse)
        terms.append((Bfull, R, mk, Sf))
    terms += stiff_terms
    load = np.concatenate([sys.load, np.zeros((m,) + sys.load.shape[1:])])
    return _StepOperator(A, Z, load, terms, _stack([[Fxx, Fv, Fa]], sparse), _stack([S_all], sparse), stiff_rows,
                         sigma)


def _raw(sys, ag, h, out_q, out_a, out_f) -> RawHistory:
    time = np.arange(len(ag)) * h
    deformation = np.asarray(sys.deformation @ out_q.T).T
    return RawHistory(time=time, displacement=out_q, acceleration=out_a, ground_acceleration=ag,
                      damper_deformation=deformation, damper_force=out_f, method="newmark")


#: Most unknowns (DOFs and stiff elements) of a dense system that steps with one matrix (:func:`_dense_steps`).
ONE_MATRIX_UP_TO = 64

#: Buffer of the one-matrix path: the states (3 × DOFs × 8 bytes per step) of this many bytes of steps at a time.
DENSE_STEP_BYTES = 16 * 2**20


def _dense_steps(sys, op, terms, ag, h, acc0, mu0):
    """The Newmark recurrence of a small dense system as one matrix: ``z_{k+1} = Φ z_k + γ a_g − Σ Ψ_t H_t``.

    ``z = (x, ẋ, ẍ)``.  Newmark's step ``y = A⁻¹ (Sz z + load a_g − Σ B_t H_t)``, ``y = (x', μ')``
    (:class:`_StepOperator`), then ``ẍ' = c0 (x' − x) − (4/h) ẋ − ẍ`` and ``ẋ' = (2/h)(x' − x) − ẋ``, is
    linear in ``z``: ``z' = Az z + b x'``.  Algebraically the same method as the general loop (to rounding),
    with a few matrix products per step; the stiff elements' forces ``σ μ'`` follow from the stored states.

    Returns
    -------
    (ndarray, ndarray, ndarray)
        Displacements (N, n), accelerations (N, n), damper forces (N, p).
    """
    s, n, N = sys.size, sys.n, len(ag)
    c0, c2 = 4.0 / h**2, 2.0 / h
    I = np.eye(s)
    Z = np.zeros((s, s))
    Az = np.block([[Z, Z, Z], [-c2 * I, -I, Z], [-c0 * I, -(4.0 / h) * I, -I]])
    b = np.vstack([I, c2 * I, c0 * I])
    # A⁻¹ [Sz, load, B_t …]: one factorisation, all right-hand sides at once
    q = op.load.shape[1]
    blocks = [np.asarray(op.Sz), op.load] + [np.asarray(B) for B, _, _, _ in terms]
    try:
        solved = step_solver(np.asarray(op.A), False)(np.hstack(blocks))
    except np.linalg.LinAlgError as err:
        raise _singular(err) from None
    cuts = np.cumsum([B.shape[1] for B in blocks])[:-1]
    X = np.split(solved[:s], cuts, axis=1)
    U = np.split(solved[s:], cuts, axis=1)
    Phi = Az + b @ X[0]
    gamma = b @ X[1]  # (3s, q)
    psi = [b @ P for P in X[2:]]
    p = sys.deformation.shape[0]
    m = len(mu0)
    Fz = np.asarray(op.Fz)
    Fmu = np.asarray(op.Fmu)
    Sfs = [None if Sf is None else np.asarray(Sf) for _, _, _, Sf in terms]
    out_q, out_a, forces = np.zeros((N, n)), np.zeros((N, n)), np.zeros((N, p))
    out_a[0] = acc0[:n]
    z = np.zeros(3 * s)
    z[2 * s:] = acc0
    if p:
        forces[0] = Fz @ z + Fmu @ mu0
    hist = [mem.advance(np.zeros(R.shape[0])) for _, R, mem, _ in terms]
    pairs = list(zip(terms, psi))
    Rs = [np.asarray(R) for _, R, _, _ in terms]
    # blocks of B steps as one product each (the memory sums' leaf: their far parts are complete at its start)
    B = terms[0][2].base if terms else BLOCK_STEPS
    blockwise = N > B and all(mem.fast and mem.base == B for _, _, mem, _ in terms)
    if blockwise:
        T, Hm = _block_map(Phi, gamma, psi, Rs, [mem.weights for _, _, mem, _ in terms], s, B)
    # the steps in chunks: the states of one chunk are kept (for the forces), not those of the whole record
    chunk = int(max(B, min(N, DENSE_STEP_BYTES // (24 * s)) // B * B))
    states = np.zeros((chunk + 1, 3 * s))
    used = [np.zeros((chunk + 1, R.shape[0])) for _, R, _, _ in terms]  # H_t at each step
    k = 1
    while k < N:
        k0, k1 = k, min(N, (k // chunk + 1) * chunk)
        states[0] = z  # the state before the chunk
        r = 0
        while k < k1:
            if blockwise and k % B == 0:
                # a whole block, or the record's last steps (the map is causal: the inputs past the end,
                # zeros here, have zero coefficients, so a shorter record gives the same numbers)
                rows = min(B, k1 - k)
                fars = []
                for _, R, mem, _ in terms:
                    far = np.zeros((B, R.shape[0]))
                    part = mem.far()
                    far[: len(part)] = part
                    fars.append(far.ravel())
                drive = np.zeros((B, q))
                drive[: min(B, N - k)] = ag[k : k + B]
                drive = drive.ravel()
                inputs = np.concatenate([z, drive] + fars)
                Zb = (T @ inputs).reshape(B, 3 * s)
                states[r + 1 : r + 1 + rows] = Zb[:rows]
                for (_, _, mem, _), R, Hmi, Uk in zip(terms, Rs, Hm, used):
                    Uk[r + 1 : r + 1 + rows] = (Hmi @ inputs).reshape(B, -1)[:rows]
                    if rows == B:
                        mem.push_block(Zb[:, :s] @ R.T)
                z = Zb[rows - 1].copy()
                r, k = r + rows, k + rows
                if k < N:
                    hist = [mem.far()[0] for _, _, mem, _ in terms]  # H_k: no pair inside the new block yet
                continue
            z = Phi @ z
            z += gamma @ ag[k]
            r += 1
            for ((_, _, _, _), Ps), H, Uk in zip(pairs, hist, used):
                z -= Ps @ H
                Uk[r] = H
            for i, (_, R, mem, _) in enumerate(terms):  # z is complete: advance every memory
                hist[i] = mem.advance(Rs[i] @ z[:s])
            states[r] = z
            k += 1
        rows = k1 - k0
        block = states[1 : rows + 1]
        out_q[k0:k1] = block[:, :n]
        out_a[k0:k1] = block[:, 2 * s : 2 * s + n]
        if p:
            f = block @ Fz.T
            for Sf, Uk in zip(Sfs, used):
                if Sf is not None:
                    f += Uk[1 : rows + 1] @ Sf.T
            if m:
                mu = states[:rows] @ U[0].T + ag[k0:k1] @ U[1].T
                for Ut, Uk in zip(U[2:], used):
                    mu -= Uk[1 : rows + 1] @ Ut.T
                f += mu @ Fmu.T
            forces[k0:k1] = f
    return out_q, out_a, forces


#: Steps of one block of the one-matrix path without memory (with memory: the memory sums' leaf).
BLOCK_STEPS = 32


def _block_map(Phi, gamma, psi, Rs, weights, s, B):
    """``B`` steps of ``z_k = Φ z_{k−1} + γ a_g(t_k) − Σ_i Ψ_i H_{i,k}`` as one linear map.

    With ``H_{i,t+r} = far_{i,r} + Σ_{j<r} w_{i,r−j} R_i z_{t+j}`` (the pairs inside the block written out),
    the states ``z_t … z_{t+B−1}`` and the sums ``H_{i,t} …`` are linear in the inputs
    ``(z_{t−1}, a_g(t_t … t_{t+B−1}), far_1, far_2, …)`` (``a_g`` the load's ``q`` columns and ``far_i``
    flattened row by row; ``γ`` is 3s × q): the same method
    to rounding, one matrix product per block instead of ``B`` steps of small products.

    Returns
    -------
    (ndarray, list of ndarray)
        ``T``, shape (B · 3s, inputs): the states, row ``r · 3s + c``; and per memory ``Hm_i``,
        shape (B · width_i, inputs): the sums used at each step.
    """
    S3 = Phi.shape[0]
    gamma = np.asarray(gamma, dtype=float).reshape(S3, -1)
    q = gamma.shape[1]
    widths = [R.shape[0] for R in Rs]
    n_in = S3 + B * q + B * sum(widths)
    offsets = S3 + B * q + np.concatenate([[0], np.cumsum([B * w for w in widths])]).astype(int)[:-1]
    w_in = [np.concatenate([np.asarray(w[:B], dtype=float), np.zeros(max(0, B - len(w)))]) for w in weights]
    T = np.zeros((B, S3, n_in))
    Hm = [np.zeros((B, w, n_in)) for w in widths]
    Ru = [np.zeros((B, w, n_in)) for w in widths]  # u_{t+j} = R_i z_{t+j} as maps
    prev = np.zeros((S3, n_in))
    prev[:, :S3] = np.eye(S3)
    for r in range(B):
        Zr = Phi @ prev
        Zr[:, S3 + r * q : S3 + (r + 1) * q] += gamma
        for i, (Ps, width) in enumerate(zip(psi, widths)):
            H = np.zeros((width, n_in))
            H[:, offsets[i] + r * width : offsets[i] + (r + 1) * width] = np.eye(width)
            if r:
                H += np.tensordot(w_in[i][r:0:-1], Ru[i][:r], axes=(0, 0))  # Σ_{j<r} w_{r−j} u_{t+j}
            Hm[i][r] = H
            Zr -= Ps @ H
        for i, R in enumerate(Rs):
            Ru[i][r] = R @ Zr[:s]
        T[r] = Zr
        prev = Zr
    return T.reshape(B * S3, n_in), [H.reshape(B * w, n_in) for H, w in zip(Hm, widths)]


def _initial_acceleration(sys, op, f0):
    """``M a = f0`` on the DOFs that carry mass (the others' accelerations never enter: zero).

    Stiff inerters (``TimeDomainSystem.stiff``) take part in the mixed form, their forces as unknowns.

    Returns
    -------
    (ndarray, ndarray)
        ``a`` (m/s²) and the stiff elements' ``μ`` (their forces over ``op.sigma``).
    """
    M, sparse = sys.M, sys.sparse
    m = op.A.shape[0] - sys.size
    mu = np.zeros(m)
    inerters = [(R, value, rows) for (kind, _, value, R, _), (_, rows) in zip(sys.stiff, op.stiff_rows)
                if kind == "inerter"]
    diag = M.diagonal() if sparse else np.diag(M)
    live = diag != 0
    for R, _, _ in inerters:
        live |= np.asarray(abs(R).sum(axis=0)).ravel() > 0
    live = np.flatnonzero(live)
    a = np.zeros(len(f0))
    Ml = M[live][:, live] if sparse else M[np.ix_(live, live)]
    blocks = [R[:, live] for R, _, _ in inerters]
    scale = float(np.max(np.abs(diag))) if len(diag) and np.max(np.abs(diag)) > 0 else 1.0
    rhs = f0[live]
    if blocks:
        # M a + Rᵀ λ = f0, R a − λ/b = 0 (λ = b δ̈: the inerters' forces), with λ = scale ν
        Rl = scale * _stack([[B] for B in blocks], sparse)
        comp = np.concatenate([scale**2 / value for _, value, _ in inerters])
        Ml = _stack([[Ml, Rl.T], [Rl, _diagonal(-comp, sparse)]], sparse)
        rhs = np.concatenate([rhs, np.zeros(Rl.shape[0])])
    try:
        y = step_solver(Ml, sparse)(rhs)
    except (RuntimeError, np.linalg.LinAlgError):
        raise InputError("structure.mass", "is singular on the DOFs that carry mass: the initial acceleration "
                                           "under a nonzero first ground-acceleration sample is undefined") from None
    a[live] = y[: len(live)]
    start = len(live)
    for _, value, rows in inerters:  # λ = scale ν, in the step's scaling λ = σ μ
        width = rows.stop - rows.start
        mu[rows] = y[start : start + width] * scale / op.sigma
        start += width
    return a, mu


def _peak_groups(raw: RawHistory, structure) -> list:
    """Peak |displacement| per DOF, |drift| per drift pair of ``structure``, |damper deformation|, |damper force|.

    The drifts are the structure's own (:meth:`Structure.drifts_of`: its ``drifts`` pairs, consecutive DOFs
    by default), m.  One array per kind, for the error test of :func:`adaptive_newmark_response`.
    """
    q = raw.displacement
    return [np.abs(q).max(0), structure.drifts_of(q).max(0),
            np.abs(raw.damper_deformation).max(0), np.abs(raw.damper_force).max(0)]


def _richardson(coarse: list, fine: list, ratio: float = 2.0, floors=None) -> float:
    """Estimated relative error of the finer run's peaks, against the largest of each kind.

    Both runs are second order and the finer has ``ratio`` times the substeps: its error is about
    ``|fine − coarse| / (ratio² − 1)`` (Richardson; a third of the change for a doubling).  A peak is
    compared with the largest peak of its own kind (a node that hardly moves does not count alone), or
    with that kind's ``floors`` entry if larger (a kind that is rounding noise throughout: drifts of
    1e-21 m across rigid dampers).
    """
    worst = 0.0
    floors = [0.0] * len(fine) if floors is None else floors
    for a, b, floor in zip(coarse, fine, floors):
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
            return float("inf")
        if len(b):
            scale = max(float(np.max(np.abs(b))), floor, 1e-300)
            worst = max(worst, float(np.max(np.abs(b - a))) / scale / (ratio**2 - 1.0))
    return worst


#: Displacements below this fraction of ``max |a_g| dt²`` (m) are rounding to :func:`adaptive_newmark_response`.
LENGTH_FLOOR = 1e-10

#: Largest factor by which :func:`adaptive_newmark_response` multiplies the substeps from one run to the next.
MAX_JUMP = 8


def adaptive_newmark_response(model, ground_acceleration, dt, temperature=None, n_steps=None, *,
                              rtol: float = 1e-3, max_substeps: int = 64, **options):
    """:func:`newmark_response` with more substeps until the peaks are converged to ``rtol``.

    Runs 1 and 2 substeps per sample, then as many as the error law asks for.  Newmark and the
    convolution quadrature are second order, so the error of the finer of two runs with ``r`` times the
    substeps is about ``1/(r² − 1)`` of their difference (Richardson; sampling the output at the finer
    spacing is included in that difference).  It stops when that estimate, for every peak displacement,
    drift (the structure's drift pairs), damper deformation and damper force, is at most ``rtol / 2`` of
    the largest peak of its kind; otherwise the next run has the substeps that the estimate and the
    ``h²`` law predict for ``0.4 rtol`` (a power of two, at least twice and at most :data:`MAX_JUMP`
    times the last), so that the runs cost about 1 + 2 + the final one, not 1 + 2 + 4 + … + the final
    one.  Only the peaks of the earlier runs are kept.

    Parameters
    ----------
    rtol : float
        Relative accuracy wanted of the peaks of the continuous response
        (default 0.1 %).
    max_substeps : int
        Upper bound; reached, the last run is returned with its estimate.
        So is the last run when a finer one would exceed the memory budget
        (:data:`vedamp.limits.MEMORY_BUDGET_BYTES`).
    **options
        Passed on (``fast_memory``, ``scheme``, ``load_matrix``).

    Returns
    -------
    (RawHistory, int, float)
        The finest run (output every ``dt / substeps``), its substeps and
        the estimated relative error of its peaks.
    """
    current = newmark_response(model, ground_acceleration, dt, temperature, n_steps, substeps=1, **options)
    sub, estimate = 1, np.inf
    nxt = 2
    samples = len(current.time)
    # lengths below 1e-10 of what the largest ground acceleration moves a free mass in one sample are
    # rounding, not response (m): displacements, drifts and deformations are measured against at least that
    drive = float(np.max(np.abs(current.ground_acceleration)))
    if options.get("load_matrix") is not None:  # forces: the acceleration they give the floors' masses
        P = np.asarray(options["load_matrix"], dtype=float)
        g = np.asarray(ground_acceleration, dtype=float).reshape(len(ground_acceleration), -1)
        masses = np.abs(np.asarray(model.structure.mass.diagonal()))
        drive = float(np.max(np.abs(P), initial=0.0) * np.max(np.abs(g), initial=0.0)
                      / max(float(np.max(masses, initial=0.0)), 1e-300))
    length = LENGTH_FLOOR * drive * float(dt) ** 2
    floors = [length, length, length, 0.0]
    while sub < max_substeps:
        peaks, last = _peak_groups(current, model.structure), sub
        nxt = int(min(nxt, max_substeps))
        while nxt > last and not _fits(model, samples, dt, temperature, nxt, options.get("fast_memory", True)):
            nxt //= 2  # the most substeps the memory budget takes
        if nxt <= last:
            break  # no finer run fits: the last one, with its estimate
        sub = nxt
        current = None  # only the peaks of the coarser run are kept
        current = newmark_response(model, ground_acceleration, dt, temperature, n_steps, substeps=sub, **options)
        estimate = _richardson(peaks, _peak_groups(current, model.structure), sub / last, floors)
        if estimate <= rtol / 2:
            break
        if np.isfinite(estimate):
            wanted = sub * np.sqrt(estimate / (0.4 * rtol))
            nxt = 2 ** int(np.ceil(np.log2(min(max(wanted, 2 * sub), MAX_JUMP * sub))))
        else:
            nxt = 2 * sub
    return current, sub, estimate
