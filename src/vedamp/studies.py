"""Parameter studies: sweeps over temperature and any field of a model file.

A sweep is a grid: the outer product of the varied parameters (in the order
given, the first varying slowest) with the temperatures (innermost).  Each
row holds the first natural frequencies, damping ratios and the sum of drifts
at one point, exactly what :func:`vedamp.modes` gives there: mode ``i`` is
the branch continued from the ``i``-th undamped mode at every point, so a row
never depends on the rest of the grid.  Speed comes from batching all the
temperatures of a parameter point into one continuation, and from spreading
the points over a :class:`concurrent.futures.Executor` (local processes, or
a Dask cluster through ``distributed.Client.get_executor()``).

Parameters are named by their path in the model file: ``dampers[1].b1``,
``dampers[2].alpha``, ``structure.stiffnesses[3]`` (storey 3),
``structure.stiffnesses`` (every storey), ``materials.deltane350.wlf.C1``;
with a single damper group, ``k0``, ``c0``, ``b1`` and ``alpha`` alone mean
that group's.  Indices are 1-based like the storeys.
"""

from __future__ import annotations

import copy
import csv
import io
import math
import os
import re
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import ConvergenceError, InputError
from .files import atomic_write  # moved to vedamp.files; studies.atomic_write stays importable

__all__ = ["SweepResult", "sweep", "set_parameter", "result_columns"]

_SEGMENT = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+)\])?$")
_DAMPER_KEYS = ("k0", "c0", "b1", "alpha")


def result_columns(parameters, n: int) -> list[str]:
    """Column names of a sweep table.

    ``parameters`` (the varied names) come first, then ``temperature``,
    ``omega_1..n``, ``damping_ratio_1..n``, ``sum_of_drifts``.
    """
    return ([*parameters, "temperature"] + [f"omega_{i}" for i in range(1, n + 1)]
            + [f"damping_ratio_{i}" for i in range(1, n + 1)] + ["sum_of_drifts"])


def _expand(name: str, document: dict) -> str:
    if name in _DAMPER_KEYS:
        dampers = document.get("dampers", [])
        if len(dampers) != 1:
            raise InputError("--vary", f"{name!r} is ambiguous with {len(dampers)} damper groups; "
                                       f"write dampers[i].{name}")
        return f"dampers[1].{name}"
    return name


def set_parameter(document: dict, name: str, value: float) -> dict:
    """A copy of a model-file document with the field ``name`` set to ``value``.

    Parameters
    ----------
    document : dict
        A parsed model file.
    name : str
        Path of the field (see the module docstring).  A list addressed
        without an index (``structure.stiffnesses``) has every entry set.
    value : float

    Raises
    ------
    InputError
        The path does not lead to a numeric field of the document.
    """
    doc = copy.deepcopy(document)
    path = _expand(name, doc)
    segments = path.split(".")
    node = doc
    for depth, segment in enumerate(segments):
        match = _SEGMENT.match(segment)
        if not match:
            raise InputError("--vary", f"cannot read parameter name {name!r}")
        key, index = match.group(1), match.group(2)
        last = depth == len(segments) - 1
        if not isinstance(node, dict):
            raise InputError("--vary", f"{name!r}: {'.'.join(segments[:depth])} has no fields")
        if key not in node:
            if last and index is None:
                node[key] = float(value)  # an optional field (alpha, rayleigh …): the parser checks it
                return doc
            raise InputError("--vary", f"{name!r}: the model file has no {'.'.join(segments[:depth + 1])}")
        if index is None:
            if last:
                if isinstance(node[key], list) and all(isinstance(v, (int, float)) for v in node[key]):
                    node[key] = [float(value)] * len(node[key])
                elif isinstance(node[key], (int, float)) and not isinstance(node[key], bool):
                    node[key] = float(value)
                else:
                    raise InputError("--vary", f"{name!r} is not a number in the model file")
                return doc
            node = node[key]
            continue
        seq = node[key]
        i = int(index)
        if not isinstance(seq, list) or not 1 <= i <= len(seq):
            size = len(seq) if isinstance(seq, list) else 0
            raise InputError("--vary", f"{name!r}: index {i} is out of range 1..{size}")
        if last:
            if not isinstance(seq[i - 1], (int, float)) or isinstance(seq[i - 1], bool):
                raise InputError("--vary", f"{name!r} is not a number in the model file")
            seq[i - 1] = float(value)
            return doc
        node = seq[i - 1]
    raise InputError("--vary", f"cannot read parameter name {name!r}")  # pragma: no cover


@dataclass(frozen=True)
class SweepResult:
    """A sweep table: one row per grid point.

    Attributes
    ----------
    columns : tuple of str
        Varied parameters, ``temperature`` (°C), ``omega_1..n`` (rad/s),
        ``damping_ratio_1..n``, ``sum_of_drifts`` (s²).
    data : ndarray, shape (rows, columns)
    parameters : tuple of str
        The varied parameters (the first columns).
    """

    columns: tuple
    data: np.ndarray
    parameters: tuple = ()

    @property
    def n_modes(self) -> int:
        """Number of modes per row."""
        return (len(self.columns) - len(self.parameters) - 2) // 2

    def __len__(self):
        return len(self.data)

    def column(self, name: str) -> np.ndarray:
        """The values of one column."""
        try:
            return self.data[:, self.columns.index(name)]
        except ValueError:
            raise KeyError(f"no column {name!r}; columns are {', '.join(self.columns)}") from None

    def to_pandas(self):
        """The table as a :class:`pandas.DataFrame` (needs pandas)."""
        import pandas as pd

        return pd.DataFrame(self.data, columns=list(self.columns))

    def to_csv(self, path=None) -> str:
        """CSV text with a header line; also written (atomically) to ``path`` if given."""
        text = _csv_text(self.columns, self.data)
        if path is not None:
            atomic_write(path, text)
        return text

    def table(self, max_rows: int = 200) -> str:
        """A table for people (ω₁, γ₁, γ₂, S_m and the parameters)."""
        show = [*self.parameters, "temperature", "omega_1", "damping_ratio_1"]
        if self.n_modes > 1:
            show.append("damping_ratio_2")
        show.append("sum_of_drifts")
        heads = {"temperature": "T [°C]", "omega_1": "omega_1 [rad/s]", "damping_ratio_1": "gamma_1",
                 "damping_ratio_2": "gamma_2", "sum_of_drifts": "S_m [s^2]"}
        widths = [max(12, len(heads.get(c, c))) for c in show]
        lines = ["  ".join(f"{heads.get(c, c):>{w}}" for c, w in zip(show, widths))]
        idx = [self.columns.index(c) for c in show]
        for row in self.data[:max_rows]:
            lines.append("  ".join(f"{row[i]:>{w}.6g}" for i, w in zip(idx, widths)))
        if len(self.data) > max_rows:
            lines.append(f"… {len(self.data) - max_rows} more rows (use --format csv)")
        return "\n".join(lines)

    def plot(self, path=None, x=None, title=None):
        """Plot ω₁, S_m, γ₁ and γ₂ against ``x``; see :func:`vedamp.plotting.plot_sweep`."""
        from .plotting import plot_sweep

        return plot_sweep(self, path=path, x=x, title=title)

    @classmethod
    def from_csv(cls, path, parameters=None) -> "SweepResult":
        """Read a table written by :meth:`to_csv`.

        ``parameters`` defaults to the columns before ``temperature``.
        """
        columns, rows = read_csv(path)
        if "temperature" not in columns:
            raise InputError(str(path), "is not a sweep table (no temperature column)")
        params = tuple(columns[:columns.index("temperature")]) if parameters is None else tuple(parameters)
        return cls(tuple(columns), rows, params)


def _csv_text(columns, data) -> str:
    buf = io.StringIO()
    buf.write(",".join(columns) + "\n")
    for row in data:
        buf.write(",".join(repr(float(v)) for v in row) + "\n")
    return buf.getvalue()


def read_csv(path):
    """Header and rows (float array) of a CSV table."""
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except FileNotFoundError:
        raise InputError(str(path), "no such file") from None
    if not rows:
        return [], np.zeros((0, 0))
    header = rows[0]
    try:
        data = np.array([[float(v) for v in r] for r in rows[1:] if r], dtype=float).reshape(-1, len(header))
    except ValueError:
        raise InputError(str(path), "has rows that are not numbers") from None
    return header, data


# -- running a sweep ------------------------------------------------------------------


def _solve_chunk(model, temperatures, options=None, lowest=None):
    """Rows ``temperature, omega_1..n, damping_ratio_1..n, sum_of_drifts`` for one model
    (``n`` = ``lowest`` if given).

    Module-level so that process pools and Dask workers can run it.
    """
    from .modal import modes, modes_at

    try:
        results = modes_at(model, list(temperatures), options, lowest)
    except ConvergenceError:
        # find the point that fails, so the message names it
        results = []
        for T in temperatures:
            results.append(modes(model, T, options, lowest))
    return np.array([[r.temperature, *r.omega, *r.damping_ratio, r.sum_of_drifts] for r in results])


def _point_name(names, values):
    return ", ".join(f"{n} = {v:g}" for n, v in zip(names, values))


def _chunks(count: int, size: int):
    return [(i, min(i + size, count)) for i in range(0, count, size)]


def sweep(model, temperatures=None, vary=None, *, executor=None, chunk_size=None, progress=False,
          output=None, resume=False, options=None, lowest=None) -> SweepResult:
    """Modal characteristics on a grid of temperatures and parameters.

    Parameters
    ----------
    model : Model
        Read from a model file (or with a ``document``) when ``vary`` is used.
    temperatures : array_like of float, optional
        °C; the model's default temperature if omitted.
    vary : dict of str to array_like, optional
        Parameter name (see the module docstring) to the values it takes.
    executor : concurrent.futures.Executor, optional
        Where to run the chunks (a ``ProcessPoolExecutor``, a Dask client's
        ``get_executor()`` …); in this process if omitted.
    chunk_size : int, optional
        Temperatures per task (all of a parameter point's by default; smaller
        chunks spread a pure temperature sweep over more workers).
    progress : bool
        Show a progress bar on stderr.
    output : str or Path, optional
        CSV file written after every finished chunk (atomically), so an
        interrupted sweep keeps what was done.
    resume : bool
        Reuse the rows of ``output`` that match the grid, computing only the
        rest.
    options : ContinuationOptions, optional
    lowest : int, optional
        Only the modes continued from the ``lowest`` lowest undamped modes
        (columns ``omega_1..lowest``; required for sparse models above
        :data:`~vedamp.modal.ALL_MODES_LIMIT` DOFs).

    Returns
    -------
    SweepResult

    Raises
    ------
    InputError
        Bad parameter names or values, no temperature.
    ConvergenceError
        The continuation failed at some point (named in the message).
    """
    vary = dict(vary or {})
    names = tuple(vary)
    if temperatures is None:
        if model.temperature is None:
            raise InputError("--temperature", "give temperatures (the model sets no [analysis] temperature)")
        temperatures = [model.temperature]
    temps = np.atleast_1d(np.asarray(temperatures, dtype=float))
    if temps.ndim != 1 or not len(temps) or not np.all(np.isfinite(temps)):
        raise InputError("--temperature", "must be a non-empty list of finite temperatures")
    axes = []
    for name in names:
        values = np.atleast_1d(np.asarray(vary[name], dtype=float))
        if values.ndim != 1 or not len(values) or not np.all(np.isfinite(values)):
            raise InputError("--vary", f"{name}: values must be a non-empty list of finite numbers")
        axes.append(values)
    if names and model.document is None:
        raise InputError("--vary", "varying parameters needs a model read from a model file")
    from .modelfile import parse_model

    grid = [tuple(p) for p in np.array(np.meshgrid(*axes, indexing="ij")).reshape(len(axes), -1).T] if axes else [()]
    models = []
    for point in grid:
        if not names:
            models.append(model)
            continue
        doc = model.document
        for name, value in zip(names, point):
            doc = set_parameter(doc, name, value)
        try:
            models.append(parse_model(doc))
        except InputError as err:
            raise InputError(f"--vary {_point_name(names, point)}", str(err)) from None
    # temperatures must be valid for every model before anything runs
    for m in models:
        m.shift_factors(temps)

    from .modal import mode_count

    columns = tuple(result_columns(names, mode_count(model, lowest)))
    n_rows = len(grid) * len(temps)
    data = np.full((n_rows, len(columns)), np.nan)
    done = np.zeros(n_rows, dtype=bool)
    for k, point in enumerate(grid):
        data[k * len(temps):(k + 1) * len(temps), :len(names)] = point
        data[k * len(temps):(k + 1) * len(temps), len(names)] = temps
    if resume and output is not None and Path(output).exists():
        _restore(output, columns, data, done, len(names) + 1)

    size = len(temps) if chunk_size is None else max(1, int(chunk_size))
    tasks = []
    for k in range(len(grid)):
        for a, b in _chunks(len(temps), size):
            rows = np.arange(k * len(temps) + a, k * len(temps) + b)
            todo = rows[~done[rows]]
            if len(todo):
                tasks.append((k, todo))

    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n_rows, initial=int(done.sum()), file=sys.stderr, unit="pt", leave=False)

    def finish(task, rows_out):
        k, todo = task
        data[todo, len(names):] = rows_out
        done[todo] = True
        if output is not None:
            atomic_write(output, _csv_text(columns, data[done]))
        if bar is not None:
            bar.update(len(todo))

    def run_task(task):
        k, todo = task
        return _solve_chunk(models[k], temps[todo - k * len(temps)], options, lowest)

    try:
        if executor is None:
            for task in tasks:
                try:
                    finish(task, run_task(task))
                except ConvergenceError as err:
                    raise ConvergenceError(f"{_point_name(names, grid[task[0]])}: {err}" if names else str(err),
                                           err.mode, err.last) from None
        else:
            futures = {executor.submit(_solve_chunk, models[k], temps[todo - k * len(temps)], options, lowest):
                       (k, todo) for k, todo in tasks}
            from concurrent.futures import as_completed

            try:
                for fut in as_completed(futures):
                    task = futures[fut]
                    try:
                        finish(task, fut.result())
                    except ConvergenceError as err:
                        raise ConvergenceError(
                            f"{_point_name(names, grid[task[0]])}: {err}" if names else str(err),
                            err.mode, err.last) from None
            except BaseException:
                for fut in futures:
                    fut.cancel()
                raise
    finally:
        if bar is not None:
            bar.close()
    return SweepResult(columns, data, names)


def _restore(output, columns, data, done, n_keys):
    """Mark the grid rows already present in ``output`` as done (resume)."""
    header, rows = read_csv(output)
    if tuple(header) != tuple(columns):
        raise InputError("--resume", f"{output} has columns {','.join(header)}, "
                                     f"not those of this sweep ({','.join(columns)})")
    index = {tuple(row[:n_keys]): row for row in rows}
    for i in range(len(data)):
        row = index.get(tuple(data[i, :n_keys]))
        if row is not None and np.all(np.isfinite(row)):
            data[i] = row
            done[i] = True


def parse_vary(text: str):
    """Parse ``NAME=START:STOP:N`` (or ``NAME=v1,v2,…``) into ``(name, values)``."""
    if "=" not in text:
        raise InputError("--vary", f"expected NAME=START:STOP:N, got {text!r}")
    name, spec = text.split("=", 1)
    name = name.strip()
    if not name:
        raise InputError("--vary", f"missing parameter name in {text!r}")
    if ":" in spec:
        from .ranges import parse_range

        start, stop, count = parse_range(spec, f"--vary {name}")
        return name, np.linspace(start, stop, count)
    try:
        values = [float(v) for v in spec.split(",")]
    except ValueError:
        raise InputError(f"--vary {name}", f"expected START:STOP:N or a list of numbers, got {spec!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise InputError(f"--vary {name}", "values must be finite")
    return name, np.array(values)
