"""Command-line options of a ground-motion record used as a response (``sweep`` and ``design``).

Light (click only), so that ``vedamp.cli`` can decorate ``sweep`` with them at import time.
"""

from __future__ import annotations

import click

__all__ = ["record_options", "RECORD_DEFAULTS", "given_without_record", "read_record_option", "read_suite_option",
           "SUITE_HELP"]

#: The help of ``--suite`` (history, sweep, scale).
SUITE_HELP = ("A suite of records: a TOML file of [[records]] tables, each with path (relative to the file), and "
              "optionally units (g or m/s2), scale (> 0), dt (s), name.")

#: Each option's default: an option other than its default without ``--record`` is a mistake.
RECORD_DEFAULTS = {"--record-units": None, "--record-scale": 1.0, "--record-dt": None, "--record-extend": 0.0,
                   "--record-method": "fft"}


def record_options(purpose: str, several: bool = False):
    """The options ``--record --record-units --record-scale --record-dt --record-extend --record-method``
    (and, with ``several``, ``--suite``).

    Parameters
    ----------
    purpose : str
        What the record is for, ending the help of ``--record``.
    several : bool
        ``--record`` may be repeated (``record_path`` is then a tuple, empty without one), and ``--suite FILE``
        (``suite_path``) is offered.
    """
    def decorate(fn):
        record = (click.option("--record", "record_path", multiple=True, metavar="FILE",
                               help=f"Ground-motion record (PEER .AT2 or CSV; repeat for a suite): {purpose}")
                  if several else
                  click.option("--record", "record_path", default=None, metavar="FILE",
                               help=f"Ground-motion record (PEER .AT2 or CSV): {purpose}"))
        options = [
            record,
            *([click.option("--suite", "suite_path", default=None, metavar="FILE", help=SUITE_HELP)] if several else []),
            click.option("--record-units", "record_units", type=click.Choice(["g", "m/s2"]), default=None,
                         help="Units of the record's values (required where the file does not say)."),
            click.option("--record-scale", "record_scale", type=float, default=RECORD_DEFAULTS["--record-scale"],
                         show_default=True, help="Factor applied to the record."),
            click.option("--record-dt", "record_dt", type=float, default=None, metavar="DT",
                         help="Time step of a one-column record, s."),
            click.option("--record-extend", "record_extend", type=float,
                         default=RECORD_DEFAULTS["--record-extend"], show_default=True, metavar="SECONDS",
                         help="Seconds of quiet after the record over which peaks are taken."),
            click.option("--record-method", "record_method", type=click.Choice(["fft", "newmark"]),
                         default=RECORD_DEFAULTS["--record-method"], show_default=True,
                         help="Time-history method (see vedamp history --method)."),
        ]
        for option in reversed(options):
            fn = option(fn)
        return fn

    return decorate


def given_without_record(record_units, record_scale, record_dt, record_extend, record_method) -> str | None:
    """The first record option set to other than its default (they need ``--record``), or None."""
    values = {"--record-units": record_units, "--record-scale": record_scale, "--record-dt": record_dt,
              "--record-extend": record_extend, "--record-method": record_method}
    for option, value in values.items():
        if value != RECORD_DEFAULTS[option]:
            return option
    return None


def read_record_option(path, units, scale, dt):
    """The record of ``--record`` (:func:`vedamp.response.history.read_record`), its mistakes named by these options."""
    from ..errors import InputError
    from ..response.history import read_record

    try:
        return read_record(path, units=units, scale=scale, dt=dt)
    except InputError as err:
        field = {"units": "--record-units", "scale": "--record-scale", "dt": "--record-dt",
                 "record": "--record"}.get(err.field, err.field)  # else the file's name
        raise InputError(field, err.message) from None


def read_suite_option(path, option: str = "--suite"):
    """The :class:`~vedamp.io.suites.RecordSuite` of ``--suite FILE``; a mistake in the file as a whole named by the
    option, one in an entry by the entry and its field (``FILE: records[2].units``)."""
    from ..errors import InputError
    from ..io.suites import read_suite

    try:
        return read_suite(path)
    except InputError as err:
        if err.field == str(path):
            raise InputError(option, f"{path}: {err.message}") from None
        raise


def suite_of_options(paths, suite_path, units, scale, dt, unit_option="--record-units", scale_option="--record-scale",
                     dt_option="--record-dt", record_option="--record"):
    """The suite of ``--record A --record B …`` (each read with the same units, scale and step) or of ``--suite FILE``
    (whose entries give their own: those options are then a mistake)."""
    from ..errors import InputError
    from ..io.suites import suite_of_records

    if suite_path is not None:
        if paths:
            raise InputError("--suite", f"give the records with {record_option} or with --suite, not both")
        for option, value, default in ((unit_option, units, None), (scale_option, scale, 1.0), (dt_option, dt, None)):
            if value != default:
                raise InputError(option, "does not apply with --suite: give it for each record in the suite file")
        return read_suite_option(suite_path)
    try:
        return suite_of_records(list(paths), units=units, scale=scale, dt=dt)
    except InputError as err:
        field = {"units": unit_option, "scale": scale_option, "dt": dt_option, "record": record_option}.get(err.field,
                                                                                                       err.field)
        raise InputError(field, err.message) from None


def checked_suite(model_path, paths, suite_path, units, scale, dt, extend):
    """``(suite, extend)``: the suite of ``--record`` files or of ``--suite FILE`` (:func:`suite_of_options`),
    none of them the model file, every record long enough for ``--record-extend`` (s, checked)."""
    import os

    from ..errors import InputError
    from ..io.records import check_extend

    extend = check_extend(extend, "--record-extend")
    for path in (*paths, *([suite_path] if suite_path is not None else [])):
        if os.path.abspath(path) == os.path.abspath(model_path):
            raise InputError("--suite" if path == suite_path else "--record", "is the model file")
    suite = suite_of_options(paths, suite_path, units, scale, dt)
    for record in suite.records:
        try:
            record.steps_with(extend)
        except InputError as err:
            raise InputError("--record-extend", f"{record.name}: {err.message}") from None
    return suite, extend


def suite_columns(model_path, paths, suite_path, units, scale, dt, extend, method, random_columns):
    """The sweep response of several ``--record`` files or a ``--suite`` (with the ``--spectrum`` one before it):
    :class:`~vedamp.response.suite.SuiteColumns`."""
    from ..response.suite import SuiteColumns

    suite, extend = checked_suite(model_path, paths, suite_path, units, scale, dt, extend)
    columns = SuiteColumns(tuple(suite.records), method, extend)
    if random_columns is None:
        return columns
    from ..studies.sweeps import CombinedResponse

    return CombinedResponse((random_columns, columns))
