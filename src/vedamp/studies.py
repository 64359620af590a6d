"""Parameter studies: sweeps over temperature and any parameter of a model.

A sweep is a grid: the outer product of the varied parameters (in the order
given, the first varying slowest) with the temperatures (innermost).  Each
row holds the natural frequencies, damping ratios and the sum of drifts at one
point, exactly what :func:`vedamp.modes` gives there: mode ``i`` is the branch
continued from the ``i``-th undamped mode at every point, so a row never
depends on the rest of the grid.  Speed comes from batching all the
temperatures of a parameter point into one continuation, and from spreading
the points over a :class:`concurrent.futures.Executor` (local processes, or a
Dask cluster through ``distributed.Client.get_executor()``).

Parameters are named by their path in the model file (:mod:`vedamp.parameters`):
``dampers[1].b1``, ``structure.stiffnesses[3]``, ``materials.deltane350.wlf.C1``
…; the same paths vary a model read from a file and one built in Python.

A point the solver cannot do does not stop the study (``on_error="skip"``,
the default): its row has no values and its ``status`` says why.
"""

from __future__ import annotations

import copy
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import ConvergenceError, InputError
from .files import atomic_write  # noqa: F401 - part of this module's interface since it began
from .results import Result, csv_text, read_csv

__all__ = ["SweepResult", "sweep", "set_parameter", "result_columns", "parse_vary", "OK"]

#: Most rows (grid points) a sweep may have: its table alone would take about 100 bytes a row, its
#: solution about a millisecond a row.
MAX_ROWS = 2_000_000

#: The ``status`` of a row that was solved.
OK = "ok"
#: ``on_error`` choices of :func:`sweep`.
ON_ERROR = ("skip", "raise")


def result_columns(parameters, n: int) -> list[str]:
    """Column names of a sweep table.

    ``parameters`` (the varied names) come first, then ``temperature``,
    ``omega_1..n``, ``damping_ratio_1..n``, ``sum_of_drifts``.
    """
    return ([*parameters, "temperature"] + [f"omega_{i}" for i in range(1, n + 1)]
            + [f"damping_ratio_{i}" for i in range(1, n + 1)] + ["sum_of_drifts"])


@dataclass(frozen=True, repr=False)
class SweepResult(Result):
    """A sweep table: one row per grid point.

    Attributes
    ----------
    columns : tuple of str
        Varied parameters, ``temperature`` (°C), ``omega_1..n`` (rad/s),
        ``damping_ratio_1..n``, ``sum_of_drifts`` (s²).
    data : ndarray, shape (rows, columns)
        NaN in the rows of skipped points.
    parameters : tuple of str
        The varied parameters (the first columns).
    status : tuple of str
        Per row: ``"ok"``, or why the point was skipped.  The CSV form
        (:meth:`to_csv`) has it as a last column ``status`` when a point was
        skipped (a sweep's ``output`` file always has it).
    """

    columns: tuple
    data: np.ndarray
    parameters: tuple = ()
    status: tuple = field(default=())

    def __post_init__(self):
        if len(self.status) != len(self.data):
            object.__setattr__(self, "status", (OK,) * len(self.data))

    @property
    def n_modes(self) -> int:
        """Number of modes per row."""
        return sum(1 for c in self.columns if c.startswith("omega_"))

    @property
    def skipped(self) -> int:
        """Number of rows whose point was skipped."""
        return sum(1 for s in self.status if s != OK)

    def __len__(self):
        return len(self.data)

    def column(self, name: str) -> np.ndarray:
        """The values of one column."""
        try:
            return self.data[:, self.columns.index(name)]
        except ValueError:
            raise KeyError(f"no column {name!r}; columns are {', '.join(self.columns)}") from None

    # -- the Result interface
    def table_columns(self) -> list[str]:
        """:attr:`columns`, then ``status`` if a point was skipped."""
        return [*self.columns, "status"] if self.skipped else list(self.columns)

    def table_rows(self) -> list:
        """One row per grid point (its status last if a point was skipped)."""
        if not self.skipped:
            return list(self.data)
        return [[*row, status] for row, status in zip(self.data, self.status)]

    def summary(self) -> str:
        """``71 rows (b1 × temperature), 5 modes, 0 skipped``."""
        axes = " × ".join([*self.parameters, "temperature"])
        return f"{len(self)} rows ({axes}), {self.n_modes} modes, {self.skipped} skipped"

    def table(self, max_rows: int = 200) -> str:
        """A table for people (ω₁, γ₁, γ₂, S_m and the parameters; a skipped point's reason)."""
        show = [*self.parameters, "temperature", "omega_1", "damping_ratio_1"]
        if self.n_modes > 1:
            show.append("damping_ratio_2")
        show.append("sum_of_drifts")
        heads = {"temperature": "T [°C]", "omega_1": "omega_1 [rad/s]", "damping_ratio_1": "gamma_1",
                 "damping_ratio_2": "gamma_2", "sum_of_drifts": "S_m [s^2]"}
        widths = [max(12, len(heads.get(c, c))) for c in show]
        lines = ["  ".join(f"{heads.get(c, c):>{w}}" for c, w in zip(show, widths))]
        idx = [self.columns.index(c) for c in show]
        for row, status in list(zip(self.data, self.status))[:max_rows]:
            cells = "  ".join(f"{row[i]:>{w}.6g}" if np.isfinite(row[i]) else f"{'-':>{w}}"
                              for i, w in zip(idx, widths))
            lines.append(cells + ("" if status == OK else f"  skipped: {status}"))
        if len(self.data) > max_rows:
            lines.append(f"… {len(self.data) - max_rows} more rows (use --format csv)")
        return "\n".join(lines)

    def plot(self, path=None, x=None, title=None):
        """Plot ω₁, S_m, γ₁ and γ₂ against ``x``; see :func:`vedamp.plotting.plot_sweep`."""
        from .plotting import plot_sweep

        return plot_sweep(self, path=path, x=x, title=title)

    @classmethod
    def from_csv(cls, path, parameters=None) -> "SweepResult":
        """Read a table written by :meth:`to_csv` or a sweep's ``output``.

        ``parameters`` defaults to the columns before ``temperature``.
        """
        header, data, texts = read_csv(path, text_columns=("status", "fingerprint"))
        if "temperature" not in header:
            raise InputError(str(path), "is not a sweep table (no temperature column)")
        keep = [i for i, c in enumerate(header) if c not in ("status", "fingerprint")]
        columns = tuple(header[i] for i in keep)
        params = tuple(columns[:columns.index("temperature")]) if parameters is None else tuple(parameters)
        status = tuple(texts["status"]) if "status" in texts else ()
        return cls(columns, data[:, keep], params, status)


# -- the grid --------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Grid:
    """The points of a sweep: varied names (as given), their values, the models, the temperatures."""

    names: tuple
    paths: tuple
    points: list
    models: list
    temperatures: np.ndarray

    @property
    def rows(self) -> int:
        return len(self.points) * len(self.temperatures)

    def label(self, k: int) -> str:
        """``b1 = 3000`` for parameter point ``k`` (empty without varied parameters)."""
        return ", ".join(f"{n} = {v:g}" for n, v in zip(self.names, self.points[k]))


def _temperatures(model, temperatures) -> np.ndarray:
    if temperatures is None:
        if model.temperature is None:
            raise InputError("temperature", "give temperatures (the model sets no [analysis] temperature)")
        temperatures = [model.temperature]
    try:
        temps = np.atleast_1d(np.asarray(temperatures, dtype=float))
    except (TypeError, ValueError, OverflowError):
        raise InputError("temperature", "must be a list of numbers (°C)") from None
    if temps.ndim != 1 or not len(temps) or not np.all(np.isfinite(temps)):
        raise InputError("temperature", "must be a non-empty list of finite temperatures")
    return temps


def _grid(model, temperatures, vary) -> _Grid:
    """Check the temperatures and the varied parameters, and build a model per parameter point."""
    from .parameters import canonical_path, with_parameter

    temps = _temperatures(model, temperatures)
    names = tuple(vary)
    paths, axes = [], []
    for name in names:
        path = canonical_path(model, name)
        if path in paths:
            other = names[paths.index(path)]
            raise InputError(name, f"is the same parameter as {other!r}: vary it once")
        paths.append(path)
        try:
            values = np.atleast_1d(np.asarray(vary[name], dtype=float))
        except (TypeError, ValueError, OverflowError):
            raise InputError(name, "values must be numbers") from None
        if values.ndim != 1 or not len(values) or not np.all(np.isfinite(values)):
            raise InputError(name, "values must be a non-empty list of finite numbers")
        axes.append(values)
    rows = len(temps)
    for values in axes:
        rows *= len(values)
    if rows > MAX_ROWS:
        raise InputError("vary" if names else "temperature",
                         f"the grid has {rows} points; a sweep computes at most {MAX_ROWS}")
    points = ([tuple(p) for p in np.array(np.meshgrid(*axes, indexing="ij")).reshape(len(axes), -1).T]
              if axes else [()])
    models = []
    for point in points:
        m = model
        for path, value in zip(paths, point):
            m = with_parameter(m, path, value)
        m.shift_factors(temps)  # every temperature valid for every model before anything runs
        models.append(m)
    return _Grid(names, tuple(paths), points, models, temps)


def _tasks(grid: _Grid, done: np.ndarray, chunk_size) -> list:
    """``(point, rows)`` to compute: each point's missing rows, ``chunk_size`` temperatures at a time."""
    n_t = len(grid.temperatures)
    size = n_t if chunk_size is None else max(1, int(chunk_size))
    tasks = []
    for k in range(len(grid.points)):
        for a in range(0, n_t, size):
            rows = np.arange(k * n_t + a, k * n_t + min(a + size, n_t))
            todo = rows[~done[rows]]
            if len(todo):
                tasks.append((k, todo))
    return tasks


# -- solving ---------------------------------------------------------------------------------------------------


def _row(result) -> list:
    return [result.temperature, *result.omega, *result.damping_ratio, result.sum_of_drifts]


def _solve_chunk(model, temperatures, options=None, lowest=None, skip=False):
    """Rows ``temperature, omega_1..n, damping_ratio_1..n, sum_of_drifts`` and their statuses for one model.

    Module-level so that process pools and Dask workers can run it.  When the
    batch fails, each temperature is solved alone, so that one hard point
    costs only its own row (``skip``) or is named in the error.

    Returns
    -------
    (ndarray, list of str)
        Rows (NaN where skipped) and statuses.
    """
    from .modal import mode_count, modes, modes_at

    try:
        results = modes_at(model, list(temperatures), options, lowest)
        return np.array([_row(r) for r in results]), [OK] * len(results)
    except ConvergenceError:
        pass
    width = 2 + 2 * mode_count(model, lowest)
    rows, status = [], []
    for T in temperatures:
        try:
            rows.append(_row(modes(model, T, options, lowest)))
            status.append(OK)
        except ConvergenceError as err:
            if not skip:
                raise
            rows.append([T] + [math.nan] * (width - 1))
            status.append(f"solver did not converge: {err}")
    return np.array(rows, dtype=float), status


class _Table:
    """The sweep's rows as they are filled in, and the output file rewritten after each chunk."""

    def __init__(self, grid: _Grid, columns, output=None, fingerprint=""):
        n_keys = len(grid.names) + 1
        self.columns = columns
        self.data = np.full((grid.rows, len(columns)), np.nan)
        self.status = [""] * grid.rows
        self.done = np.zeros(grid.rows, dtype=bool)
        n_t = len(grid.temperatures)
        for k, point in enumerate(grid.points):
            self.data[k * n_t:(k + 1) * n_t, :len(grid.names)] = point
            self.data[k * n_t:(k + 1) * n_t, len(grid.names)] = grid.temperatures
        self.n_keys = n_keys
        self.output = output
        self.fingerprint = fingerprint

    def restore(self):
        """Mark the rows of ``output`` that belong to this sweep as done (resume); refuse another sweep's file."""
        header, rows, texts = read_csv(self.output, text_columns=("status", "fingerprint"))
        if tuple(c for c in header if c not in ("status", "fingerprint")) != tuple(self.columns):
            raise InputError("resume", f"{self.output} has columns {','.join(header)}, "
                                       f"not those of this sweep ({','.join(self.columns)})")
        prints = set(texts.get("fingerprint", []))
        if not prints:
            raise InputError("resume", f"{self.output} has no fingerprint column (it was not written by a sweep's "
                                       "output): cannot tell which model and grid its rows belong to")
        if prints != {self.fingerprint}:
            raise InputError("resume", f"{self.output} holds rows of another model or grid (fingerprint "
                                       f"{sorted(prints)[0]}, this sweep's {self.fingerprint}): give another "
                                       "--output or the same model and grid")
        keep = [i for i, c in enumerate(header) if c not in ("status", "fingerprint")]
        status = texts.get("status", [OK] * len(rows))
        index = {tuple(row[keep][:self.n_keys]): (row[keep], st) for row, st in zip(rows, status)}
        for i in range(len(self.data)):
            found = index.get(tuple(self.data[i, :self.n_keys]))
            if found is not None and found[1] == OK:
                self.data[i], self.status[i], self.done[i] = found[0], OK, True

    def fill(self, rows, values, status):
        self.data[rows, self.n_keys - 1:] = values
        for r, st in zip(rows, status):
            self.status[r] = st
        self.done[rows] = True
        if self.output is not None:
            self.write()

    def write(self):
        rows = np.nonzero(self.done)[0]
        lines = [[*self.data[r], self.status[r], self.fingerprint] for r in rows]
        atomic_write(self.output, csv_text([*self.columns, "status", "fingerprint"], lines))


def _run(tasks, solve, finish, executor):
    """Run ``solve(task)`` for every task, here or on ``executor``, handing each result to ``finish``."""
    if executor is None:
        for task in tasks:
            finish(task, solve(task))
        return
    from concurrent.futures import as_completed

    futures = {solve(task, executor): task for task in tasks}
    try:
        for fut in as_completed(futures):
            finish(futures[fut], fut.result())
    except BaseException:
        for fut in futures:
            fut.cancel()
        raise


def sweep(model, temperatures=None, vary=None, *, executor=None, chunk_size=None, progress=False,
          output=None, resume=False, options=None, lowest=None, on_error="skip") -> SweepResult:
    """Modal characteristics on a grid of temperatures and parameters.

    Parameters
    ----------
    model : Model
        Read from a model file or built in Python.
    temperatures : array_like of float, optional
        °C; the model's default temperature if omitted.
    vary : dict of str to array_like, optional
        Parameter path (see :mod:`vedamp.parameters`) to the values it takes.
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
        interrupted sweep keeps what was done.  Its last columns are
        ``status`` and ``fingerprint`` (of the model and the grid).
    resume : bool
        Reuse the rows of ``output`` that match the grid, computing only the
        rest; a file of another model or grid is refused.
    options : ContinuationOptions, optional
    lowest : int, optional
        Only the modes continued from the ``lowest`` lowest undamped modes
        (columns ``omega_1..lowest``; required above
        :data:`~vedamp.limits.ALL_MODES_LIMIT` DOFs).
    on_error : {"skip", "raise"}
        ``"skip"``: a point the solver cannot do gets a row without values
        and a ``status`` saying why (see :attr:`SweepResult.skipped`);
        ``"raise"``: the first such point raises :class:`ConvergenceError`.

    Returns
    -------
    SweepResult

    Raises
    ------
    InputError
        Bad parameter names or values (the field is the parameter's path, or
        ``temperature``), no temperature.
    ConvergenceError
        With ``on_error="raise"``: the continuation failed at some point
        (named in the message).
    """
    from .fingerprint import fingerprint, model_fingerprint
    from .modal import mode_count

    if on_error not in ON_ERROR:
        raise InputError("on_error", f"must be one of {', '.join(ON_ERROR)}, got {on_error!r}")
    grid = _grid(model, temperatures, dict(vary or {}))
    columns = tuple(result_columns(grid.names, mode_count(model, lowest)))
    stamp = fingerprint(model_fingerprint(model), grid.paths, np.array(grid.points, dtype=float).reshape(-1),
                        grid.temperatures, lowest)
    table = _Table(grid, columns, output, stamp)
    if resume and output is not None and Path(output).exists():
        table.restore()
    tasks = _tasks(grid, table.done, chunk_size)
    skip = on_error == "skip"
    bar = _progress_bar(progress, grid.rows, int(table.done.sum()))

    def temps_of(task):
        k, rows = task
        return grid.temperatures[rows - k * len(grid.temperatures)]

    def solve(task, executor=None):
        k, _ = task
        if executor is None:
            return _solve_chunk(grid.models[k], temps_of(task), options, lowest, skip)
        return executor.submit(_solve_chunk, grid.models[k], temps_of(task), options, lowest, skip)

    def finish(task, result):
        k, rows = task
        values, status = result
        table.fill(rows, values, status)
        if bar is not None:
            bar.update(len(rows))

    try:
        _run(tasks, solve, finish, executor)
    except ConvergenceError as err:
        k = next((k for k, rows in tasks if not table.done[rows].all()), None)
        where = grid.label(k) if k is not None else ""
        raise ConvergenceError(f"{where}: {err}" if where else str(err), err.mode, err.last) from None
    finally:
        if bar is not None:
            bar.close()
    return SweepResult(columns, table.data, grid.names, tuple(table.status))


def _progress_bar(progress: bool, total: int, initial: int):
    if not progress:
        return None
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, file=sys.stderr, unit="pt", leave=False)


# -- model-file documents and the command line -----------------------------------------------------------------

_DAMPER_KEYS = ("k0", "c0", "b1", "alpha")


def set_parameter(document: dict, name: str, value: float) -> dict:
    """A copy of a model-file document (the parsed TOML) with the field ``name`` set to ``value``.

    For editing documents; :func:`sweep` varies :class:`~vedamp.Model`
    objects instead (:func:`vedamp.parameters.with_parameter`).  A list
    addressed without an index (``structure.stiffnesses``) has every entry
    set; with a single damper group ``k0``, ``c0``, ``b1`` and ``alpha`` alone
    mean that group's.

    Raises
    ------
    InputError
        Naming ``name``: the path does not lead to a numeric field of the document.
    """
    import re

    doc = copy.deepcopy(document)
    path = name
    if name in _DAMPER_KEYS:
        dampers = doc.get("dampers", [])
        if len(dampers) != 1:
            raise InputError(name, f"is ambiguous with {len(dampers)} damper groups; write dampers[i].{name}")
        path = f"dampers[1].{name}"
    segments = path.split(".")
    node = doc
    for depth, segment in enumerate(segments):
        match = re.match(r"^([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+)\])?$", segment)
        if not match or not isinstance(node, dict):
            raise InputError(name, "is not a field of the model file")
        key, index = match.group(1), match.group(2)
        last = depth == len(segments) - 1
        if key not in node:
            if last and index is None:
                node[key] = float(value)  # an optional field (alpha, rayleigh …): the parser checks it
                return doc
            raise InputError(name, f"the model file has no {'.'.join(segments[:depth + 1])}")
        target = node[key]
        if index is not None:
            i = int(index)
            if not isinstance(target, list) or not 1 <= i <= len(target):
                raise InputError(name, f"index {i} is out of range 1..{len(target) if isinstance(target, list) else 0}")
            if not last:
                node = target[i - 1]
                continue
            if isinstance(target[i - 1], bool) or not isinstance(target[i - 1], (int, float)):
                raise InputError(name, "is not a number in the model file")
            target[i - 1] = float(value)
            return doc
        if not last:
            node = target
            continue
        if isinstance(target, list) and target and all(isinstance(v, (int, float)) for v in target):
            node[key] = [float(value)] * len(target)
        elif isinstance(target, (int, float)) and not isinstance(target, bool):
            node[key] = float(value)
        else:
            raise InputError(name, "is not a number in the model file")
        return doc
    raise InputError(name, "is not a field of the model file")  # pragma: no cover


def parse_vary(text: str):
    """Parse ``NAME=START:STOP:N`` (or ``NAME=v1,v2,…``, or one value) into ``(name, values)``.

    Raises
    ------
    InputError
        Naming ``vary`` (no ``=``, no name) or the parameter's name (bad values).
    """
    from .ranges import parse_values

    if "=" not in text:
        raise InputError("vary", f"expected NAME=START:STOP:N or NAME=v1,v2,..., got {text!r}")
    name, spec = text.split("=", 1)
    name = name.strip()
    if not name:
        raise InputError("vary", f"missing parameter name in {text!r}")
    return name, parse_values(spec, name)
