"""The ``vedamp`` command line.

A thin layer over the library: it parses options, reads model files and
prints results.  A user's mistake ends with one line on stderr naming the
field and exit status 2; a solver that does not converge, one line and exit
status 1.
"""

from __future__ import annotations

import json
import sys

import click

from .errors import ConvergenceError, InputError
from .ranges import parse_range

EXIT_USER_ERROR = 2
EXIT_SOLVER_ERROR = 1


#: Library errors name model fields and arguments; the command line names its options instead.
OPTION_OF_FIELD = {"lowest": "--lowest", "temperature": "--temperature", "region": "--region", "omega": "--omega"}


def _user_message(err: InputError) -> str:
    """One printable line for a user's mistake, naming the option where the library named an argument."""
    text = str(err)
    option = OPTION_OF_FIELD.get(err.field)
    if option is not None:
        text = f"{option}: {err.message}"
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def _fail(message: str, status: int):
    click.echo(f"vedamp: error: {message}", err=True)
    sys.exit(status)


def _load(path):
    from .modelfile import load_model

    return load_model(path)


def _check_temperature(value, model=None):
    import math

    if value is not None and not math.isfinite(value):
        raise InputError("--temperature", "must be finite")
    if value is not None and model is not None:
        import numpy as np

        try:  # the model reports a temperature below a WLF asymptote as field "temperature"
            with np.errstate(over="ignore"):
                shifts = model.shift_factors([value])
        except InputError as err:
            raise InputError("--temperature", err.message) from None
        if not np.all(np.isfinite(shifts)):
            raise InputError("--temperature",
                             f"{value:g} °C is too close to the WLF asymptote: the shift factor overflows")
    return value


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="vedamp")
def cli():
    """Dynamics of structures with temperature-dependent fractional VE dampers and inerters.

    Start with `vedamp demo`, or `vedamp example > model.toml` and then
    `vedamp modes model.toml`.
    """


@cli.command()
@click.argument("model", metavar="MODEL")
@click.option("--temperature", "-T", type=float, default=None, help="Temperature in °C (default: the model's).")
@click.option("--format", "fmt", type=click.Choice(["table", "json"]), default="table", show_default=True)
@click.option("--all", "every", is_flag=True,
              help="Every eigenvalue with Im s >= 0 in the region: structural modes, damper modes and "
                   "overdamped real roots (contour integrals, each certified by its residual).")
@click.option("--region", default=None, metavar="RE0:RE1,IM0:IM1",
              help="With --all: a rectangle of the s-plane in 1/s (default: one holding every finite "
                   "eigenvalue; required above 500 degrees of freedom; for fractional orders it must "
                   "stay above the negative real axis).")
@click.option("--lowest", type=int, default=None, metavar="K",
              help="Only the K modes continued from the K lowest undamped modes (sparse shift-invert "
                   "for large models; required above 500 degrees of freedom).")
def modes(model, temperature, fmt, every, region, lowest):
    """Natural frequencies, damping ratios and sum of drifts of MODEL (a TOML file).

    With --all: every eigenvalue in a region, each classified as structural,
    damper or overdamped (a real root).
    """
    from .modal import modes as solve

    if region is not None and not every:
        raise InputError("--region", "needs --all")
    if every:
        from .spectrum import parse_region, spectrum

        rect = None if region is None else parse_region(region, "--region")
        m = _load(model)
        try:
            result = spectrum(m, _check_temperature(temperature, m), rect, lowest=lowest)
        except InputError as err:
            if err.field != "region":
                raise
            raise InputError("--region", err.message) from None
        click.echo(result.to_json(indent=2) if fmt == "json" else result.table())
        return
    m = _load(model)
    result = solve(m, _check_temperature(temperature, m), lowest=lowest)
    if fmt == "json":
        click.echo(result.to_json(indent=2))
    else:
        click.echo(result.table())


@cli.command()
@click.argument("model", metavar="MODEL")
@click.option("--temperature", "-T", type=float, default=None, help="Temperature in °C (default: the model's).")
@click.option("--omega", required=True, metavar="START:STOP:N",
              help="Excitation frequencies in rad/s: N points from START to STOP.")
@click.option("--format", "fmt", type=click.Choice(["table", "csv"]), default="table", show_default=True)
def frf(model, temperature, omega, fmt):
    """Frequency response of MODEL to unit harmonic ground acceleration.

    Displacements |H_i| (s^2), drifts |H_i - H_(i-1)| (or |H_j - H_i| of the
    structure's drift pairs) and their sum, per frequency.
    """
    import numpy as np

    from .response import frequency_response

    start, stop, count = parse_range(omega, "--omega")
    if start < 0 or stop < 0:
        raise InputError("--omega", "frequencies must not be negative")
    m = _load(model)
    try:
        res = frequency_response(m, np.linspace(start, stop, count), _check_temperature(temperature, m))
    except InputError as err:
        if err.field != "omega":
            raise
        raise InputError("--omega", err.message) from None
    if fmt == "csv":
        click.echo(res.to_csv(), nl=False)
        return
    n = m.n
    header = ["omega [rad/s]"] + [f"|H_{i}|" for i in range(1, n + 1)] + ["S_m [s^2]"]
    click.echo("  ".join(f"{h:>12}" for h in header))
    for w, H, sm in zip(res.omega, np.abs(res.displacement), res.sum_of_drifts):
        click.echo("  ".join(f"{v:>12.6g}" for v in [w, *H, sm]))


@cli.command()
@click.option("--name", default="paper", show_default=True, metavar="NAME",
              help="Example: paper, sandwich_beam_168 or sandwich_beam_840 (NLEVP, with matrix files).")
@click.option("--output", "-o", type=click.Path(file_okay=False), default=None,
              help="Write the model file and its data files into this folder instead of printing.")
def example(name, output):
    """Print the paper's model file (or another example), to start from."""
    from .modelfile import EXAMPLES, example_text, write_example

    if name not in EXAMPLES:
        raise InputError("--name", f"unknown example {name!r}; expected one of {', '.join(EXAMPLES)}")
    if output is not None:
        click.echo(str(write_example(name, output)))
    elif EXAMPLES[name][1]:
        raise InputError("--output", f"example {name} has matrix files: give --output DIR to write them")
    else:
        click.echo(example_text(name), nl=False)


@cli.command()
@click.option("--temperature", "-T", "temperatures", type=float, multiple=True,
              help="Temperatures in °C (repeatable; default 0, 12, 20, 30, 40).")
def demo(temperatures):
    """The paper's five-storey frame with each of the six damper models.

    Prints omega_1, the damping ratios of the first two modes and the sum of
    drifts S_m(omega_1) at a few temperatures.
    """
    from .demo import paper_model, run_demo

    if temperatures:
        model = paper_model()
        for t in temperatures:
            _check_temperature(t, model)
    click.echo(run_demo(list(temperatures) or None))


@cli.command()
@click.argument("model", metavar="MODEL")
@click.option("--temperature", "-T", "temperature", metavar="START:STOP:N", default=None,
              help="Temperatures in °C: N points from START to STOP (default: the model's temperature).")
@click.option("--vary", "vary", metavar="NAME=START:STOP:N", multiple=True,
              help="Also vary a model-file field, e.g. dampers[1].b1=1000:5000:5 or "
                   "structure.stiffnesses[1]=2e6:3e6:3 (repeatable; NAME=v1,v2,... also works).")
@click.option("--format", "fmt", type=click.Choice(["table", "csv"]), default="table", show_default=True)
@click.option("--output", "-o", type=click.Path(dir_okay=False), default=None,
              help="Write the CSV table to FILE (updated atomically as the sweep goes).")
@click.option("--resume", is_flag=True, help="Keep the rows already in --output and compute the rest.")
@click.option("--plot", "plot_path", type=click.Path(dir_okay=False), default=None,
              help="Save a figure of omega_1, S_m, gamma_1, gamma_2 (.png, .svg, .pdf).")
@click.option("--workers", type=int, default=1, show_default=True, help="Local worker processes.")
@click.option("--quiet", "-q", is_flag=True, help="No progress bar.")
@click.option("--lowest", type=int, default=None, metavar="K",
              help="Only the K modes continued from the K lowest undamped modes (columns omega_1..K; "
                   "required above 500 degrees of freedom).")
def sweep(model, temperature, vary, fmt, output, resume, plot_path, workers, quiet, lowest):
    """Sweep MODEL over temperatures and any model-file parameters.

    CSV columns: the varied parameters, temperature, omega_1..n,
    damping_ratio_1..n, sum_of_drifts (n = K with --lowest K).
    """
    import numpy as np

    from .studies import parse_vary, sweep as run_sweep

    if workers < 1:
        raise InputError("--workers", f"must be at least 1, got {workers}")
    if resume and output is None:
        raise InputError("--resume", "needs --output FILE")
    m = _load(model)
    temps = None
    if temperature is not None:
        start, stop, count = parse_range(temperature, "--temperature")
        temps = np.linspace(start, stop, count)
        for value in (start, stop):
            _check_temperature(value, m)
    axes = dict(parse_vary(v) for v in vary)
    progress = not quiet and sys.stderr.isatty()
    executor = None
    if workers > 1:
        from concurrent.futures import ProcessPoolExecutor

        executor = ProcessPoolExecutor(max_workers=workers)
    n_temps = 1 if temps is None else len(temps)
    n_points = int(np.prod([len(v) for v in axes.values()])) if axes else 1
    chunk = None
    if workers > 1 and n_points < 2 * workers:
        chunk = max(1, -(-n_temps // (4 * workers)))
    try:
        result = run_sweep(m, temps, axes, executor=executor, chunk_size=chunk, progress=progress,
                           output=output, resume=resume, lowest=lowest)
    except KeyboardInterrupt:
        where = f"; the rows done are in {output} (rerun with --resume)" if output else ""
        _fail(f"interrupted{where}", 130)
    finally:
        if executor is not None:
            executor.shutdown(cancel_futures=True)
    if plot_path is not None:
        from pathlib import Path

        result.plot(plot_path, title=f"vedamp sweep of {Path(model).name} (first two modes; "
                                     f"γ > 1: overdamped pair)")
    if output is not None:
        click.echo(f"wrote {len(result)} rows to {output}", err=True)
        return
    if fmt == "csv":
        click.echo(result.to_csv(), nl=False)
    else:
        click.echo(result.table())


@cli.command()
@click.option("--output", "-o", type=click.Path(file_okay=False), default="paper-figures", show_default=True,
              help="Folder for the figures (PNG, SVG) and their data (CSV).")
@click.option("--workers", type=int, default=1, show_default=True, help="Local worker processes.")
@click.option("--quiet", "-q", is_flag=True, help="No progress bars.")
def paper(output, workers, quiet):
    """The reference paper's studies: figures 4-7 and the damper placement."""
    from .paper import run_paper

    if workers < 1:
        raise InputError("--workers", f"must be at least 1, got {workers}")
    executor = None
    if workers > 1:
        from concurrent.futures import ProcessPoolExecutor

        executor = ProcessPoolExecutor(max_workers=workers)
    try:
        study = run_paper(output, executor=executor, progress=not quiet and sys.stderr.isatty())
    finally:
        if executor is not None:
            executor.shutdown(cancel_futures=True)
    for f in study.files:
        click.echo(str(f))


def main(argv=None):
    """Entry point of the ``vedamp`` script."""
    try:
        status = cli.main(args=argv, prog_name="vedamp", standalone_mode=False)
        if isinstance(status, int) and status:
            sys.exit(status)
    except click.exceptions.NoArgsIsHelpError as err:  # pragma: no cover - click >= 8.2
        click.echo(err.ctx.get_help())
        sys.exit(EXIT_USER_ERROR)
    except click.UsageError as err:
        prefix = ""
        if err.ctx is not None and err.ctx.command is not None and err.ctx.info_name != "vedamp":
            prefix = f"{err.ctx.info_name}: "
        _fail(prefix + " ".join(err.format_message().split()), EXIT_USER_ERROR)
    except click.exceptions.Abort:
        _fail("aborted", 130)
    except click.ClickException as err:
        _fail(" ".join(err.format_message().split()), err.exit_code or EXIT_USER_ERROR)
    except InputError as err:  # one line, even if a key in the file holds a newline
        _fail(_user_message(err), EXIT_USER_ERROR)
    except ConvergenceError as err:
        _fail(f"solver did not converge: {err}", EXIT_SOLVER_ERROR)
    except BrokenPipeError:  # pragma: no cover - e.g. `vedamp frf ... | head`
        sys.exit(0)


if __name__ == "__main__":  # pragma: no cover
    main()
