"""Model files: TOML in SI units (see README.md for the format).

Every key is checked: an unknown or misspelled key, a value of the wrong type,
NaN or infinity, a storey out of range or a material that is not defined is an
:class:`~vedamp.errors.InputError` naming the field (``dampers[2].alpha``).
"""

from __future__ import annotations

import copy
import difflib
import math
import sys
import tomllib
from importlib import resources
from pathlib import Path

from .errors import InputError
from .model import DamperGroup, Model
from .rheology import MODELS, make_model
from .structure import Structure, shear_frame
from .temperature import WLF, Material

__all__ = ["load_model", "parse_model", "example_text", "EXAMPLE_NAME"]

EXAMPLE_NAME = "paper.toml"

_TOP = {"structure", "materials", "dampers", "analysis"}
_SHEAR = {"type", "masses", "stiffnesses", "rayleigh"}
_MATRICES = {"type", "mass", "stiffness", "damping"}
_MATERIAL = {"reference_temperature", "wlf"}
_WLF = {"C1", "C2"}
_DAMPER = {"model", "k0", "c0", "alpha", "b1", "material", "storeys", "between"}
_ANALYSIS = {"temperature"}
_MAX_LOG10 = math.log10(sys.float_info.max)  # a larger log10 a_T overflows


def example_text() -> str:
    """The paper's model file shipped with vedamp (what ``vedamp example`` prints)."""
    return resources.files("vedamp").joinpath("data", EXAMPLE_NAME).read_text(encoding="utf-8")


def _check_keys(table: dict, allowed: set, where: str):
    for key in table:
        if key not in allowed:
            close = difflib.get_close_matches(key, sorted(allowed), n=1)
            hint = f"; did you mean {close[0]!r}?" if close else f"; expected one of {', '.join(sorted(allowed))}"
            name = f"{where}.{key}" if where else key
            raise InputError(name, f"unknown key{hint}")


def _table(value, where):
    if not isinstance(value, dict):
        raise InputError(where, "must be a table")
    return value


def _number(value, where):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(where, f"must be a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise InputError(where, f"must be finite, got {value}")
    return value


def _number_list(value, where):
    if not isinstance(value, list):
        raise InputError(where, "must be a list of numbers")
    return [_number(v, f"{where}[{i + 1}]") for i, v in enumerate(value)]


def _matrix(value, where):
    if not isinstance(value, list) or not value or not all(isinstance(r, list) for r in value):
        raise InputError(where, "must be a matrix given as a list of rows")
    rows = [[_number(v, f"{where}[{i + 1}][{j + 1}]") for j, v in enumerate(r)] for i, r in enumerate(value)]
    if any(len(r) != len(rows) for r in rows):
        raise InputError(where, "must be square")
    return rows


def _structure(table) -> Structure:
    table = _table(table, "structure")
    kind = table.get("type")
    if kind is None:
        raise InputError("structure.type", "is required: \"shear_frame\" or \"matrices\"")
    if kind == "shear_frame":
        _check_keys(table, _SHEAR, "structure")
        for key in ("masses", "stiffnesses"):
            if key not in table:
                raise InputError(f"structure.{key}", "is required")
        masses = _number_list(table["masses"], "structure.masses")
        stiff = _number_list(table["stiffnesses"], "structure.stiffnesses")
        rayleigh = _number_list(table.get("rayleigh", [0.0, 0.0]), "structure.rayleigh")
        if len(rayleigh) != 2:
            raise InputError("structure.rayleigh", "must be two numbers [a0, a1]")
        return shear_frame(masses, stiff, rayleigh)
    if kind == "matrices":
        _check_keys(table, _MATRICES, "structure")
        for key in ("mass", "stiffness"):
            if key not in table:
                raise InputError(f"structure.{key}", "is required")
        M = _matrix(table["mass"], "structure.mass")
        K = _matrix(table["stiffness"], "structure.stiffness")
        C = _matrix(table["damping"], "structure.damping") if "damping" in table else None
        structure = Structure(M, K, C, kind="matrices")
        if structure.damping is not None:
            import numpy as np

            C = structure.damping
            if np.linalg.eigvalsh(C)[0] < -1e-10 * np.max(np.abs(C)):
                raise InputError("structure.damping", "must be positive semi-definite (no negative damping)")
        return structure
    raise InputError("structure.type", f"must be \"shear_frame\" or \"matrices\", got {kind!r}")


def _materials(table) -> dict:
    table = _table(table, "materials")
    out = {}
    for name, spec in table.items():
        where = f"materials.{name}"
        spec = _table(spec, where)
        _check_keys(spec, _MATERIAL, where)
        for key in ("reference_temperature", "wlf"):
            if key not in spec:
                raise InputError(f"{where}.{key}", "is required")
        t0 = _number(spec["reference_temperature"], f"{where}.reference_temperature")
        wlf = _table(spec["wlf"], f"{where}.wlf")
        _check_keys(wlf, _WLF, f"{where}.wlf")
        for key in ("C1", "C2"):
            if key not in wlf:
                raise InputError(f"{where}.wlf.{key}", "is required")
        c1 = _number(wlf["C1"], f"{where}.wlf.C1")
        c2 = _number(wlf["C2"], f"{where}.wlf.C2")
        try:
            law = WLF(c1, c2, t0)
        except InputError as err:
            raise InputError(f"{where}.wlf.{err.field}", err.message) from None
        out[name] = Material(name, law)
    return out


def _placements(spec, where, structure: Structure):
    has_storeys, has_between = "storeys" in spec, "between" in spec
    if has_storeys == has_between:
        raise InputError(where, "give exactly one of 'storeys' or 'between'")
    if has_storeys:
        storeys = spec["storeys"]
        if not isinstance(storeys, list) or not storeys:
            raise InputError(f"{where}.storeys", "must be a non-empty list of storey numbers")
        return [structure.storey(i, f"{where}.storeys") for i in storeys]
    between = spec["between"]
    if not isinstance(between, list) or not between:
        raise InputError(f"{where}.between", "must be a non-empty list of [i, j] DOF pairs")
    from .structure import location_vector

    pairs = []
    for pair in between:
        if not isinstance(pair, list) or len(pair) != 2:
            raise InputError(f"{where}.between", f"each entry must be a pair [i, j], got {pair!r}")
        location_vector(structure.n, tuple(pair), f"{where}.between")
        pairs.append(tuple(pair))
    return pairs


def _damper(spec, index, structure, materials) -> DamperGroup:
    where = f"dampers[{index}]"
    spec = _table(spec, where)
    _check_keys(spec, _DAMPER, where)
    name = spec.get("model")
    if name is None:
        raise InputError(f"{where}.model", f"is required: one of {', '.join(MODELS)}")
    if not isinstance(name, str) or name not in MODELS:
        close = difflib.get_close_matches(str(name), list(MODELS), n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise InputError(f"{where}.model", f"unknown model {name!r}; expected one of {', '.join(MODELS)}{hint}")
    params = {}
    for key in ("k0", "c0", "alpha", "b1"):
        if key in spec:
            params[key] = _number(spec[key], f"{where}.{key}")
    try:
        network = make_model(name, **params)
    except InputError as err:
        raise InputError(f"{where}.{err.field}", err.message) from None
    material = None
    if "material" in spec:
        mname = spec["material"]
        if not isinstance(mname, str):
            raise InputError(f"{where}.material", "must be the name of a material")
        if mname not in materials:
            known = ", ".join(materials) or "none"
            raise InputError(f"{where}.material", f"material {mname!r} is not defined under [materials] (defined: {known})")
        material = materials[mname]
    return DamperGroup(network, _placements(spec, where, structure), material, label=name)


def parse_model(data: dict, source: str = "model") -> Model:
    """Build a :class:`~vedamp.model.Model` from a parsed TOML document.

    Parameters
    ----------
    data : dict
        The document (as :func:`tomllib.loads` returns it).
    source : str
        Where it came from, for messages.
    """
    _check_keys(data, _TOP, "")
    if "structure" not in data:
        raise InputError("structure", "the [structure] table is required")
    structure = _structure(data["structure"])
    materials = _materials(data.get("materials", {}))
    dampers_spec = data.get("dampers", [])
    if not isinstance(dampers_spec, list):
        raise InputError("dampers", "must be an array of tables: write [[dampers]]")
    if not dampers_spec:
        raise InputError("dampers", "at least one damper group is required: add a [[dampers]] table")
    dampers = [_damper(spec, i + 1, structure, materials) for i, spec in enumerate(dampers_spec)]
    analysis = _table(data.get("analysis", {}), "analysis")
    _check_keys(analysis, _ANALYSIS, "analysis")
    temperature = None
    if "temperature" in analysis:
        temperature = _number(analysis["temperature"], "analysis.temperature")
        for group in dampers:
            if group.material is not None and temperature <= group.material.shift_law.asymptote:
                raise InputError("analysis.temperature",
                                 f"{temperature:g} °C is at or below the WLF asymptote T0 - C2 = "
                                 f"{group.material.shift_law.asymptote:g} °C of material {group.material.name!r}")
            if group.material is not None and group.material.shift_law.log10_shift(temperature) > _MAX_LOG10:
                raise InputError("analysis.temperature",
                                 f"{temperature:g} °C is too close to the WLF asymptote of material "
                                 f"{group.material.name!r}: the shift factor overflows")
    return Model(structure, tuple(dampers), temperature, document=copy.deepcopy(data))


def load_model(path) -> Model:
    """Read a model file.

    Parameters
    ----------
    path : str or Path
        A TOML model file.

    Raises
    ------
    InputError
        Missing or unreadable file, invalid TOML, or any invalid field.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(str(path), "no such file") from None
    except IsADirectoryError:
        raise InputError(str(path), "is a directory, not a model file") from None
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(str(path), f"cannot be read ({err.__class__.__name__})") from None
    return loads(text, str(path))


def loads(text: str, source: str = "model") -> Model:
    """Parse model-file text; see :func:`load_model`."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise InputError(source, f"is not valid TOML ({err})") from None
    return parse_model(data, source)
