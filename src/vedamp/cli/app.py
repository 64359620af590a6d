"""The ``vedamp`` command line.

A thin layer over the library: it parses options, reads model files and
prints results.  Exit status (also in ``vedamp --help``):

===  ===================================================================
0    success
1    the solver did not converge, or a sweep skipped points
2    a user's mistake: one line on stderr naming the option or model field
3    an internal or resource error (out of memory …): one line; ``--debug``
     shows the traceback
===  ===================================================================

Library errors name model fields and arguments (``temperature``,
``lowest``, ``dampers[1].b1``); this module maps them to its options
(``--temperature``, ``--lowest``, ``--vary dampers[1].b1``).
"""


from __future__ import annotations

import os
import sys

import click

from ..errors import ConvergenceError, InputError, VedampError
from .common import EXIT_INTERNAL_ERROR, EXIT_SOLVER_ERROR, EXIT_USER_ERROR, OutputClosed, fail, printable

#: Library errors name model fields and arguments; the command line names its options instead.
OPTION_OF_FIELD = {"lowest": "--lowest", "temperature": "--temperature", "region": "--region", "omega": "--omega",
                   "output": "--output", "plot": "--plot", "resume": "--resume", "vary": "--vary",
                   "workers": "--workers", "method": "--method", "on_error": "--on-error", "name": "--name",
                   "n_steps": "steps (the record's or load's duration / its step × --substeps)"}


def user_message(err: InputError) -> str:
    """One printable line for a user's mistake, naming the option where the library named an argument."""
    option = OPTION_OF_FIELD.get(err.field)
    return printable(f"{option}: {err.message}" if option is not None else str(err))


class _Commands(click.Group):
    """The command group: a command runs with numpy's floating-point warnings off (results are checked for
    non-finite values where they are made; no RuntimeWarning reaches the user).

    numpy is imported here, when a command runs, not when the group is made: ``vedamp --help`` needs no numpy.
    """

    def invoke(self, ctx):
        allocator_settings()
        import numpy as np

        with np.errstate(all="ignore"):
            return super().invoke(ctx)


@click.group(cls=_Commands, context_settings={"help_option_names": ["-h", "--help"]},
             epilog="Exit status: 0 success; 1 solver failure or skipped sweep points; 2 a mistake in the input "
                    "(one line naming the option or field); 3 an internal or resource error. "
                    "`vedamp --debug COMMAND ...` shows the traceback of an internal error.")
@click.version_option(package_name="vedamp")
@click.option("--debug", is_flag=True, help="Show the traceback of an internal error.")
def cli(debug):
    """Dynamics of structures with temperature-dependent fractional VE dampers and inerters.

    Start with `vedamp demo`, or `vedamp example > model.toml` and then
    `vedamp modes model.toml`.
    """


def internal_error(err: BaseException, debug: bool):
    if debug:
        import traceback

        traceback.print_exception(err)
    if isinstance(err, MemoryError) and str(err):  # raised with a hint that fits the analysis
        message = f"out of memory: {str(err).strip().splitlines()[0]}"
    elif isinstance(err, MemoryError):
        message = "out of memory (the problem is too large for this machine: try --lowest, fewer points, or a region)"
    else:
        first = (str(err).strip().splitlines() or [""])[0]
        message = f"internal error: {type(err).__name__}: {first}"
    fail(printable(message)[:400] + ("" if debug else " (rerun with --debug for the traceback)"),
          EXIT_INTERNAL_ERROR)


#: BLAS threads of a ``vedamp`` process.  Every analysis works on many small matrices (batches of n × n systems,
#: contour nodes, Newton steps), where OpenBLAS's threads wait for each other: on a busy 2-core machine the
#: 168-DOF sandwich beam's ``modes --all`` took 63 s with two threads and 16 s with one.  A user's
#: ``VEDAMP_BLAS_THREADS`` (or ``OPENBLAS_NUM_THREADS``, ``OMP_NUM_THREADS``, ``MKL_NUM_THREADS``) wins.
BLAS_THREADS = 1
_BLAS_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
#: Modules that load a BLAS: once one of them is imported, the variables come too late and threadpoolctl limits
#: the loaded libraries instead.
_BLAS_USERS = ("numpy", "scipy")


#: glibc's allocator in a ``vedamp`` process: blocks below ``MMAP_THRESHOLD`` bytes come from the heap, and up to
#: ``TRIM_THRESHOLD`` bytes freed at its top stay there.  The solvers allocate and free the same arrays of 0.1–10 MB
#: at every Newton step (a batch of bordered matrices, their products); by default glibc maps each afresh and
#: returns it on free, and the page faults of touching it again cost a 300-temperature sweep of the paper's frame
#: about 12 % of its CPU time (a few % at 71 temperatures; more wall time on a busy machine).  Arrays above the
#: threshold are mapped and returned as before.
MMAP_THRESHOLD = 16 * 2**20
TRIM_THRESHOLD = 64 * 2**20
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3  # mallopt's parameter numbers (malloc.h)


def allocator_settings() -> bool:
    """Set :data:`MMAP_THRESHOLD` and :data:`TRIM_THRESHOLD` (glibc only; a user's ``MALLOC_*`` variable wins).

    Returns
    -------
    bool
        Whether they were set.
    """
    if not sys.platform.startswith("linux") or any(k.startswith("MALLOC_") for k in os.environ):
        return False
    try:
        import ctypes

        libc = ctypes.CDLL(None)
        libc.gnu_get_libc_version  # glibc, not musl
        mapped = libc.mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD)  # 1 on success
        trimmed = libc.mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD)
        return bool(mapped and trimmed)
    except (OSError, AttributeError):  # pragma: no cover - another C library
        return False


def blas_threads():
    """A context that runs the command with :data:`BLAS_THREADS` BLAS threads (worker processes inherit them)."""
    from contextlib import nullcontext

    chosen = os.environ.get("VEDAMP_BLAS_THREADS")
    if chosen is None and any(v in os.environ for v in _BLAS_VARIABLES):
        return nullcontext()  # the user's own setting
    try:
        count = BLAS_THREADS if chosen is None else int(chosen)
    except ValueError:
        count = 0
    if count < 1:
        raise InputError("VEDAMP_BLAS_THREADS", f"must be a positive whole number of threads, got {chosen!r}")
    for variable in _BLAS_VARIABLES:
        os.environ.setdefault(variable, str(count))  # worker processes start with it
    if not any(name in sys.modules for name in _BLAS_USERS):
        # no BLAS loaded yet (the ``vedamp`` script): each library reads these variables when it loads
        return nullcontext()
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=count, user_api="blas")


def main(argv=None):
    """Entry point of the ``vedamp`` script."""
    import warnings

    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv or bool(os.environ.get("VEDAMP_DEBUG"))
    argv = [a for a in argv if a != "--debug"]
    try:
        with blas_threads(), warnings.catch_warnings():
            # results are checked for non-finite values where they are made; no RuntimeWarning reaches the user
            # (numpy's floating-point errors are off while a command runs: _Commands.invoke)
            warnings.simplefilter("ignore", RuntimeWarning)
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
        fail(prefix + " ".join(err.format_message().split()), EXIT_USER_ERROR)
    except click.exceptions.Abort:
        fail("aborted", 130)
    except click.ClickException as err:
        fail(" ".join(err.format_message().split()), err.exit_code or EXIT_USER_ERROR)
    except InputError as err:  # one line, even if a key in the file holds a newline
        fail(user_message(err), EXIT_USER_ERROR)
    except ConvergenceError as err:
        fail(printable(f"solver did not converge: {err}"), EXIT_SOLVER_ERROR)
    except VedampError as err:  # e.g. a missing optional library: the user can act on it
        fail(printable(str(err)), EXIT_USER_ERROR)
    except (BrokenPipeError, OutputClosed):  # e.g. `vedamp frf ... | head`: the reader has what it wanted
        try:
            sys.stdout = open(os.devnull, "w")  # nothing left to flush at exit
        except OSError:  # pragma: no cover
            pass
        sys.exit(0)
    except KeyboardInterrupt:
        fail("interrupted", 130)
    except (Exception, MemoryError, RecursionError) as err:
        internal_error(err, debug)
