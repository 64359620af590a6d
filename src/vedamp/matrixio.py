"""Reading matrices from files: Matrix Market, NumPy and MATLAB.

=========  ==============================================  ==================
suffix     contents                                        kept as
=========  ==============================================  ==================
``.mtx``   Matrix Market, coordinate or array format       sparse, or dense
``.npy``   one NumPy array                                 dense
``.npz``   ``scipy.sparse.save_npz`` output, or a NumPy    sparse, or dense
           archive (``numpy.savez``) of arrays
``.mat``   MATLAB (v4 to v7.2, not v7.3/HDF5) variables    sparse or dense
=========  ==============================================  ==================

A file with several matrices (an ``.npz`` archive, a ``.mat`` file) needs the
``name`` of the one to read unless it holds exactly one.  Every failure is an
:class:`~vedamp.errors.InputError` naming the field the file was given for.
scipy is imported only here, when a file is read.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .errors import InputError

__all__ = ["SUFFIXES", "read_matrix"]

#: File suffixes :func:`read_matrix` understands.
SUFFIXES = (".mtx", ".npy", ".npz", ".mat")


def _first_line(err: Exception) -> str:
    text = str(err).strip().splitlines()
    return f"{type(err).__name__}: {text[0]}" if text else type(err).__name__


def _pick(variables: dict, name, field, path, what):
    if name is not None:
        if name not in variables:
            known = ", ".join(sorted(variables)) or "none"
            raise InputError(field, f"{path.name} has no {what} {name!r} (it has: {known})")
        return variables[name]
    if len(variables) != 1:
        known = ", ".join(sorted(variables)) or "none"
        raise InputError(field, f"{path.name} holds {len(variables)} {what}s ({known}): "
                                f"give the one to use, e.g. {{ file = \"{path.name}\", name = \"...\" }}")
    return next(iter(variables.values()))


def read_matrix(path, field: str, name: str | None = None):
    """Read one matrix from a file.

    Parameters
    ----------
    path : str or Path
        The file; its suffix selects the format (:data:`SUFFIXES`).
    field : str
        The model-file field it was given for (``"structure.mass"``), named
        in every error.
    name : str, optional
        Variable of a ``.mat`` file or array of an ``.npz`` archive.

    Returns
    -------
    ndarray or scipy.sparse matrix
        Not yet checked for shape or symmetry
        (:func:`vedamp.structure.check_matrix` does that).

    Raises
    ------
    InputError
        Missing or unreadable file, unsupported suffix, no such variable.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise InputError(field, f"unsupported matrix file {path.name!r}: expected a "
                                f"{', '.join(SUFFIXES[:-1])} or {SUFFIXES[-1]} file")
    if not path.exists():
        raise InputError(field, f"matrix file not found: {path}")
    if path.is_dir():
        raise InputError(field, f"{path} is a directory, not a matrix file")
    if name is not None and suffix in (".mtx", ".npy"):
        raise InputError(field, f"'name' selects a variable of a .mat or .npz file; {path.name} holds one matrix")
    try:
        if suffix == ".mtx":
            import scipy.io

            return scipy.io.mmread(path)
        if suffix == ".npy":
            return np.load(path, allow_pickle=False)
        if suffix == ".npz":
            with np.load(path, allow_pickle=False) as archive:
                files = set(archive.files)
            if {"format", "shape", "data"} <= files:  # written by scipy.sparse.save_npz
                import scipy.sparse

                if name is not None:
                    raise InputError(field, f"'name' is not used with a sparse .npz file ({path.name})")
                return scipy.sparse.load_npz(path)
            with np.load(path, allow_pickle=False) as archive:
                return np.asarray(_pick({k: archive[k] for k in archive.files}, name, field, path, "array"))
        import scipy.io

        try:
            data = scipy.io.loadmat(path)
        except NotImplementedError:
            raise InputError(field, f"{path.name} is a MATLAB v7.3 (HDF5) file; save it with -v7 "
                                    "or as Matrix Market") from None
        variables = {k: v for k, v in data.items() if not k.startswith("__")}
        value = _pick(variables, name, field, path, "variable")
        if not (hasattr(value, "tocsr") or (isinstance(value, np.ndarray) and value.dtype.kind in "biufc")):
            raise InputError(field, f"{path.name}: the variable is not a numeric matrix")
        return value
    except InputError:
        raise
    except Exception as err:  # a corrupt or foreign file is the user's mistake: one line, field named
        if "pickle" in str(err):  # numpy's word for "not an array file" (and pickles are never loaded)
            raise InputError(field, f"cannot read {path.name}: not a NumPy {suffix} file of numeric arrays") from None
        raise InputError(field, f"cannot read {path.name} as a {suffix} file ({_first_line(err)})") from None
