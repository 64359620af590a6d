"""A structure with damper groups and materials, and its operator ``D(s)``.

The dynamic stiffness of the damped structure (eq. 10, 13) is::

    D(s) = s² M + s C + K + Σ_g B_g(s; T) E_g E_gᵀ

where group ``g`` holds identical dampers (one network ``B_g``) whose location
vectors are the columns of ``E_g``, so that ``Σ_r L_r = E_g E_gᵀ``.

For eigenvalues, a group whose network has poles (a series link: VsB, KsB …)
gets internal degrees of freedom ``y = (N_g/D_g) E_gᵀ q``, one per damper,
giving a pole-free operator of size ``n + m``::

    [ s²M + sC + K     κ E_g        ] [q]
    [ −N_g(s) E_gᵀ     D_g(s) κ I   ] [ỹ] = 0

(rows of the second block scaled to order one).  Its eigenvalues are those of
``D(s)`` and, in addition, the damper's own modes; at homotopy parameter 0 its
structural eigenvectors are ``(φ_j, 0)``.

A viscoelastic *layer* (:class:`Layer`) adds ``B_l(s; T) A_l`` to ``D(s)``
with a given matrix ``A_l`` (the stiffness pattern of a distributed VE
material, dense or sparse) and any network ``B_l``.  ``A_l`` is not rank one,
so a layer gets no internal degrees of freedom: its term is ``B_l(s) A_l``
itself, ``N_l/D_l`` evaluated directly.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .errors import InputError
from .nep.split import SplitOperator, Term, monomial
from .rheology import Network, check_network
from .structure import Structure, as_dense, check_matrix, is_sparse, location_vector
from .temperature import Material

__all__ = ["DamperGroup", "Layer", "Model", "ModelOperator"]


@dataclass(frozen=True, eq=False)
class DamperGroup:
    """Identical dampers sharing one rheological network.

    Parameters
    ----------
    network : Network
        Transfer function ``B(s)`` of one damper at the reference temperature.
    placements : sequence of (int, int)
        Degrees of freedom each damper joins (1-based, 0 = ground).
    material : Material, optional
        Material of the viscoelastic elements; none means no temperature
        dependence.
    label : str
        Name shown in tables (the model name, say ``"KsB"``).
    """

    network: Network
    placements: tuple
    material: Material | None = None
    label: str = ""
    _locations: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self):
        if not isinstance(self.network, Network):
            raise TypeError(f"a damper group's network must be a Network, got {self.network!r}")
        if len(self.placements) == 0:
            raise InputError("dampers", "a damper group needs at least one placement")
        object.__setattr__(self, "placements", tuple(tuple(int(d) for d in pl) for pl in self.placements))

    def location(self, n: int) -> np.ndarray:
        """Location vectors as columns, shape (n, number of dampers); read-only."""
        cached = self._locations.get(n)
        if cached is None:
            cached = np.column_stack([location_vector(n, pl) for pl in self.placements])
            cached.setflags(write=False)
            self._locations[n] = cached
        return cached

    def shift_factor(self, temperature):
        """Shift factor ``a_T`` of the group's material (1 without one, or at ``None``)."""
        if self.material is None or temperature is None:
            return np.ones(np.shape(temperature)) if temperature is not None else 1.0
        return self.material.shift_factor(temperature)


@dataclass(frozen=True, eq=False)
class Layer:
    """A distributed viscoelastic material: the term ``B(s; T) A`` of ``D(s)``.

    Parameters
    ----------
    network : Network
        The material law ``B(s)`` at the reference temperature (for instance
        :func:`~vedamp.rheology.FZ` with a shear modulus in Pa).
    matrix : ndarray or scipy.sparse matrix, shape (n, n)
        The constant matrix ``A`` it multiplies (a stiffness pattern, so that
        ``B(s) A`` is in N/m); symmetric.  Kept sparse if given sparse.
    material : Material, optional
        For the temperature shift (as for damper groups); none means no
        temperature dependence.
    label : str
        Name shown in messages.

    Notes
    -----
    The layer's term is evaluated as ``B = N/D`` directly (no internal
    degrees of freedom), so the poles of ``B`` (zeros of ``D``) must lie off
    the principal sheet of ``s^α`` or far from the eigenvalues sought.  A
    fractional Zener or Maxwell law with α < 1 has none on the principal
    sheet (they sit at ``|arg s| = π/α > π``); with α = 1 its pole is real
    and negative (``s = −1/τ``); a network with an inerter in series has
    poles near the structural frequencies and belongs in a damper group.
    """

    network: Network
    matrix: object
    material: Material | None = None
    label: str = ""

    def __post_init__(self):
        if not isinstance(self.network, Network):
            raise TypeError(f"a layer's network must be a Network, got {self.network!r}")
        object.__setattr__(self, "matrix", check_matrix("layers.matrix", self.matrix))

    def shift_factor(self, temperature):
        """Shift factor ``a_T`` of the layer's material (1 without one, or at ``None``)."""
        if self.material is None or temperature is None:
            return np.ones(np.shape(temperature)) if temperature is not None else 1.0
        return self.material.shift_factor(temperature)


@dataclass(frozen=True)
class ModelOperator:
    """The eigenproblem of a model at a batch of temperatures.

    Attributes
    ----------
    split : SplitOperator
        The (augmented) operator, one problem per temperature.
    n : int
        Structural degrees of freedom; the first ``n`` components of an
        eigenvector of ``split``.
    internal : tuple of (int, int, int)
        ``(group index, first row, number of rows)`` of each block of internal
        damper degrees of freedom.
    """

    split: SplitOperator
    n: int
    internal: tuple


@dataclass(frozen=True, eq=False)
class Model:
    """A structure, its damper groups and layers, and a default analysis temperature.

    Parameters
    ----------
    structure : Structure
    dampers : sequence of DamperGroup
    temperature : float, optional
        Default analysis temperature, °C.  Without one every material is at
        its reference temperature.
    document : dict, optional
        The model-file document it was read from (kept so that studies can
        vary any of its fields by name); None for models built in code.
    layers : sequence of Layer
        Viscoelastic layers, terms ``B_l(s) A_l`` of ``D(s)``.

    Raises
    ------
    InputError
        A placement out of range, or a network that
        :func:`~vedamp.rheology.check_network` refuses (a nonzero value below
        1e-150, ``D ≡ 0``), named ``dampers[g].network`` / ``layers[l].network``.
    """

    structure: Structure
    dampers: tuple = ()
    temperature: float | None = None
    document: dict | None = field(default=None, repr=False, compare=False)
    layers: tuple = ()
    _undamped: list = field(default_factory=list, init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "dampers", tuple(self.dampers))
        object.__setattr__(self, "layers", tuple(self.layers))
        for g, group in enumerate(self.dampers):
            check_network(group.network, f"dampers[{g + 1}].network")
            for pl in group.placements:
                location_vector(self.n, pl, field=f"dampers[{g + 1}].between")
        for l, layer in enumerate(self.layers):
            if not isinstance(layer, Layer):
                raise TypeError(f"layers[{l + 1}] must be a Layer, got {layer!r}")
            check_network(layer.network, f"layers[{l + 1}].network")
            shape = layer.matrix.shape
            if shape != (self.n, self.n):
                raise InputError(f"layers[{l + 1}].matrix",
                                 f"must be {self.n}x{self.n} like the mass matrix, got {shape[0]}x{shape[1]}")

    @property
    def n(self) -> int:
        """Number of structural degrees of freedom."""
        return self.structure.n

    def with_temperature(self, temperature: float | None) -> "Model":
        """The same model with another default temperature."""
        return replace(self, temperature=temperature)

    def resolve_temperature(self, temperature=None):
        """``temperature`` if given, else the model's default (may be None)."""
        return self.temperature if temperature is None else temperature

    # -- undamped structure --------------------------------------------------
    @property
    def sparse(self) -> bool:
        """True when the structure or a layer holds sparse matrices (sparse solvers are used)."""
        return self.structure.sparse or any(is_sparse(layer.matrix) for layer in self.layers)

    def undamped_modes(self, count: int | None = None):
        """Undamped natural frequencies (rad/s, ascending) and mass-normalised mode shapes.

        Parameters
        ----------
        count : int, optional
            How many of the lowest modes; all ``n`` by default.  For sparse
            structures they come from a sparse shift-invert Lanczos solve
            (``scipy.sparse.linalg.eigsh`` about σ = 0, one sparse LU of K),
            never from a dense eigensolver, and ``count`` is required.

        Returns
        -------
        omega : ndarray, shape (count,)
        phi : ndarray, shape (n, count)
            ``φᵀ M φ = I``.
        """
        n = self.n
        count = n if count is None else int(count)
        if not 1 <= count <= n:
            raise InputError("--lowest", f"must lie in 1..{n}, got {count}")
        key = count if self.structure.sparse else n
        cached = next((c for k, c in self._undamped if k == key), None)
        if cached is None:
            if self.structure.sparse and count < n - 1:
                cached = _lowest_sparse(self.structure.stiffness, self.structure.mass, count)
            else:
                cached = _all_undamped(self.structure.stiffness, self.structure.mass)
            self._undamped.append((key, cached))
        omega, phi = cached
        return omega[:count], phi[:, :count]

    # -- transfer functions ----------------------------------------------------
    def shift_factors(self, temperatures) -> np.ndarray:
        """Shift factors ``a_T``, shape (groups + layers, temperatures).

        Rows: the damper groups in order, then the layers.
        """
        temps = np.atleast_1d(np.asarray(temperatures, dtype=float)) if temperatures is not None else None
        owners = self.dampers + self.layers
        if not owners:
            return np.ones((0, 1 if temps is None else len(temps)))
        rows = []
        for group in owners:
            if temps is None or group.material is None:
                rows.append(np.ones(1 if temps is None else len(temps)))
            else:
                try:
                    rows.append(np.atleast_1d(group.material.shift_factor(temps)))
                except InputError as err:
                    raise InputError("temperature", f"{err.message} (material {group.material.name!r})") from None
        return np.array(rows).reshape(len(owners), -1)

    def dynamic_stiffness(self, s, temperature=None) -> np.ndarray:
        """``D(s)`` of eq. 13 at points ``s`` (reduced: no internal DOFs), layers included.

        ``s²M + sC + K + Σ_g B_g(s) E_g E_gᵀ + Σ_l B_l(s) A_l``, dense (sparse
        matrices are densified with :func:`~vedamp.structure.as_dense`).

        Parameters
        ----------
        s : array_like of complex, shape (W,)
        temperature : float or array_like of shape (W,), optional
            °C, one for all points or one per point; the model's default if
            omitted.

        Returns
        -------
        ndarray, shape (W, n, n)
        """
        T = self.resolve_temperature(temperature)
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        st = self.structure
        D = (s**2)[:, None, None] * as_dense(st.mass) + as_dense(st.stiffness)[None, :, :]
        if st.damping is not None:
            D = D + s[:, None, None] * as_dense(st.damping)
        if T is None:
            shifts = np.ones((len(self.dampers) + len(self.layers), 1))
        else:
            shifts = self.shift_factors(np.broadcast_to(np.asarray(T, dtype=float), s.shape))
        for group, a in zip(self.dampers, shifts):
            E = group.location(self.n)
            D = D + group.network(s, a)[:, None, None] * (E @ E.T)
        for layer, a in zip(self.layers, shifts[len(self.dampers):]):
            D = D + layer.network(s, a)[:, None, None] * as_dense(layer.matrix)
        return D

    def dynamic_stiffness_sparse(self, s: complex, temperature=None):
        """``D(s)`` at one point as a sparse matrix (csc), for sparse models.

        Parameters
        ----------
        s : complex
        temperature : float, optional
            °C; the model's default if omitted.
        """
        import scipy.sparse as sp

        T = self.resolve_temperature(temperature)
        st = self.structure
        s = complex(s)
        D = sp.csc_matrix(st.mass) * s * s + sp.csc_matrix(st.stiffness)
        if st.damping is not None:
            D = D + sp.csc_matrix(st.damping) * s
        shifts = np.ones((len(self.dampers) + len(self.layers), 1)) if T is None else self.shift_factors([T])
        for group, a in zip(self.dampers, shifts):
            D = D + _outer(group.location(self.n), True) * complex(group.network(np.array([s]), a)[0])
        for layer, a in zip(self.layers, shifts[len(self.dampers):]):
            D = D + sp.csc_matrix(layer.matrix) * complex(layer.network(np.array([s]), a)[0])
        return D.tocsc()

    # -- eigenproblem ------------------------------------------------------------
    def operator(self, temperatures=None) -> ModelOperator:
        """The split operator of the eigenproblem at one or more temperatures.

        Parameters
        ----------
        temperatures : float or sequence of float, optional
            °C; problem ``p`` of the operator is ``temperatures[p]``.  The
            model's default temperature if omitted.

        Notes
        -----
        Terms: mass, stiffness (with the couplings of the internal DOFs),
        the series groups' numerator and denominator terms, inherent
        damping, the other groups' ``B_g(s) E_g E_gᵀ`` and each layer's
        ``B_l(s) A_l``; all but mass and stiffness are switched on by the
        homotopy.  The matrices are dense (:func:`~vedamp.structure.as_dense`).
        """
        if temperatures is None:
            temperatures = self.temperature
        temps = None if temperatures is None else np.atleast_1d(np.asarray(temperatures, dtype=float))
        shifts = self.shift_factors(temps)
        P = shifts.shape[1]
        st = self.structure
        n = self.n
        series = [g for g, grp in enumerate(self.dampers) if grp.network.has_poles]
        sizes = {g: len(self.dampers[g].placements) for g in series}
        N = n + sum(sizes.values())
        sparse = self.sparse

        def embed(A, row=0, col=0):
            """``A`` placed at (row, col) of an N×N matrix, sparse or dense like the model."""
            return _embed(A, N, row, col, sparse)

        omega_ref = float(self.undamped_modes(1)[0][0])
        terms = [Term(embed(st.mass), monomial(2), False, "mass")]
        stiff = [embed(st.stiffness)]
        internal = []
        row = n
        for g in series:
            group = self.dampers[g]
            E = group.location(n)
            m = sizes[g]
            ref = group.network.parts(np.array([1j * omega_ref]), shifts[g, :1])
            n_ref = abs(ref.N[0]) or 1.0
            d_ref = abs(ref.D[0]) or 1.0
            kappa = n_ref / d_ref
            stiff.append(embed(kappa * E, 0, row))
            numerator, denominator = _series_parts(group.network, shifts[g], 1.0 / n_ref, 1.0 / d_ref)
            terms.append(Term(embed(-E.T, row, 0), numerator, True, f"dampers[{g + 1}] numerator"))
            terms.append(Term(embed(np.eye(m), row, row), denominator, False, f"dampers[{g + 1}] denominator"))
            internal.append((g, row, m))
            row += m
        terms.insert(1, Term(sum(stiff[1:], stiff[0]), monomial(0), False, "stiffness"))
        if st.damping is not None:
            terms.append(Term(embed(st.damping), monomial(1), True, "damping"))
        for g, group in enumerate(self.dampers):
            if g in sizes:
                continue
            E = group.location(n)
            terms.append(Term(embed(_outer(E, sparse)), _numerator(group.network, shifts[g]), True,
                              f"dampers[{g + 1}]"))
        G = len(self.dampers)
        for l, layer in enumerate(self.layers):
            terms.append(Term(embed(layer.matrix), _layer_function(layer.network, shifts[G + l]), True,
                              f"layers[{l + 1}]"))
        real = all(item.network.is_real for item in self.dampers + self.layers)
        return ModelOperator(SplitOperator(terms, n_problems=P, real=real), n, tuple(internal))


def _outer(E, sparse):
    """``E Eᵀ`` (sparse for sparse models: E has two entries per column)."""
    if sparse:
        import scipy.sparse as sp

        Es = sp.csr_matrix(E)
        return (Es @ Es.T).tocsr()
    return E @ E.T


def _embed(A, N, row, col, sparse):
    """An N×N matrix holding ``A`` at offset (row, col)."""
    if sparse:
        import scipy.sparse as sp

        A = sp.coo_matrix(A)
        return sp.csr_matrix((A.data, (A.row + row, A.col + col)), shape=(N, N))
    A = as_dense(A)
    out = np.zeros((N, N), dtype=A.dtype if np.iscomplexobj(A) else float)
    out[row:row + A.shape[0], col:col + A.shape[1]] = A
    return out


def _all_undamped(K, M):
    """Every eigenpair of ``K φ = ω² M φ``, dense, through the Cholesky factor ``M = L Lᵀ``.

    numpy only, so that scipy stays off the command line's import path.
    """
    L = np.linalg.cholesky(as_dense(M))
    Linv = np.linalg.inv(L)
    lam, y = np.linalg.eigh(Linv @ as_dense(K) @ Linv.T)
    return np.sqrt(lam), Linv.T @ y


def _lowest_sparse(K, M, count):
    """The ``count`` lowest eigenpairs of ``K φ = ω² M φ`` by sparse shift-invert Lanczos.

    The starting vector is seeded, so that the same model gives the same
    numbers run after run (ARPACK's default is random).
    """
    import scipy.sparse.linalg as spla

    v0 = np.random.default_rng(0).standard_normal(K.shape[0])
    lam, phi = spla.eigsh(K.tocsc(), k=count, M=M.tocsc(), sigma=0.0, which="LM", v0=v0)
    order = np.argsort(lam)
    lam, phi = lam[order][:count], phi[:, order][:, :count]
    phi = phi / np.sqrt(np.einsum("ij,ij->j", phi, M @ phi))
    return np.sqrt(lam), phi


def _layer_function(network: Network, shifts: np.ndarray, scale: float = 1.0):
    """Scalar function ``scale * B(s) = scale * N(s)/D(s)`` of a layer and its derivative, per problem.

    Evaluated directly: at a pole of ``B`` (a zero of ``D``) it is infinite,
    see :class:`Layer`.
    """
    shifts = np.asarray(shifts, dtype=float)
    if not network.has_poles:
        def fn(s, p):
            n, dn = network.numerator(s, shifts[p])
            return scale * n, scale * dn
        return fn

    def fn(s, p):
        parts = network.parts(s, shifts[p])
        b = parts.N / parts.D
        return scale * b, scale * (parts.dN - b * parts.dD) / parts.D

    return fn


def _numerator(network: Network, shifts: np.ndarray):
    """Scalar function ``N(s)`` (= ``B(s)``) of a pole-free network, per problem."""
    shifts = np.asarray(shifts, dtype=float)

    def fn(s, p):
        return network.numerator(s, shifts[p])

    return fn


def _series_parts(network: Network, shifts: np.ndarray, n_scale: float, d_scale: float):
    """Scalar functions ``n_scale N(s)`` and ``d_scale D(s)`` of a series group, per problem.

    The two terms are evaluated at the same points one after the other; they
    share the last evaluation of the network (kept with references to its
    arguments, so the identity test is safe).
    """
    shifts = np.asarray(shifts, dtype=float)
    last = [None, None, None]  # s, p, Parts

    def parts(s, p):
        if last[0] is not s or last[1] is not p:
            last[:] = [s, p, network.parts(s, shifts[p])]
        return last[2]

    def numerator(s, p):
        q = parts(s, p)
        return n_scale * q.N, n_scale * q.dN

    def denominator(s, p):
        q = parts(s, p)
        return d_scale * q.D, d_scale * q.dD

    return numerator, denominator
