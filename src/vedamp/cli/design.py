"""``vedamp design``: the damper design that keeps an objective lowest over the service temperatures."""

from __future__ import annotations

import os
import sys
import time

import click

from .common import EXIT_SOLVER_ERROR, TEMPERATURE_HELP, check_temperatures, echo, echo_json, load_model_file, local_executor, parse_temperatures, plot_targets, protect_data_files
from .record_options import RECORD_DEFAULTS, SUITE_HELP, given_without_record
from .bounds_options import bounds_option, bounds_of
from .spectrum_options import spectrum_options
from ..errors import InputError

#: Objective names the help lists (the registry may hold more; see vedamp.design.objectives).
_OBJECTIVES_HELP = ("peak_drift_frf|sum_of_drifts|damping_ratio|rms_drift|peak_drift_history|"
                    "peak_acceleration_history|peak_damper_force_history")
#: The objectives that take ``--record``.
_RECORD_OBJECTIVES = ("peak_drift_history", "peak_acceleration_history", "peak_damper_force_history")


def _design_record_options(fn):
    """``--record FILE`` (repeatable: a suite) and the options applied to every record."""
    options = [
        click.option("--record", "record_paths", default=(), multiple=True, metavar="FILE",
                     help="Ground-motion record (PEER .AT2 or CSV), repeatable: the suite of the record objectives "
                          "(the mean of the records' peaks for 7 or more records, the largest for fewer, as ASCE 7), "
                          "and of the validation table's peak drifts and damper forces for any objective."),
        click.option("--suite", "suite_path", default=None, metavar="FILE",
                     help=SUITE_HELP + " Instead of repeated --record."),
        click.option("--record-units", "record_units", type=click.Choice(["g", "m/s2"]), default=None,
                     help="Units of the records' values (required where a file does not say)."),
        click.option("--record-scale", "record_scale", type=float, default=RECORD_DEFAULTS["--record-scale"],
                     show_default=True, help="Factor applied to every record."),
        click.option("--record-dt", "record_dt", type=float, default=None, metavar="DT",
                     help="Time step of one-column records, s."),
        click.option("--record-extend", "record_extend", type=float, default=RECORD_DEFAULTS["--record-extend"],
                     show_default=True, metavar="SECONDS",
                     help="Seconds of quiet after each record over which peaks are taken."),
        click.option("--record-method", "record_method", type=click.Choice(["fft", "newmark"]),
                     default=RECORD_DEFAULTS["--record-method"], show_default=True,
                     help="Time-history method of the record objectives (fft: the records' transforms once, "
                          "then per design H(s) at their frequencies; newmark: time integration, slow)."),
    ]
    for option in reversed(options):
        fn = option(fn)
    return fn


@click.command()
@click.argument("model", metavar="MODEL")
@click.option("--vary", "vary", metavar="PATH=LO:HI", multiple=True,
              help="A design variable and its bounds, e.g. dampers[1].k0=5e4:5e6, "
                   "dampers[1].network.inerter1.b=500:5000 (an element of a network) or dampers[1].area=1e-4:1e-3 "
                   "(the sweep's paths; repeatable; searched on a log scale when the bounds span a decade or more).")
@click.option("--temperature", "-T", "temperature", metavar="START:STOP:N", default=None,
              help=TEMPERATURE_HELP.replace("(default: the model's)", "(the service range; default: the model's)"))
@click.option("--objective", required=True, metavar=_OBJECTIVES_HELP,
              help="What to minimise at each temperature: peak_drift_frf (H-infinity norm of the storey drifts, "
                   "s^2), sum_of_drifts (S_m(omega_1), s^2), damping_ratio (-gamma_1), rms_drift (largest RMS "
                   "drift under --spectrum, m), peak_drift_history (largest peak drift under --record, m).")
@click.option("--aggregate", type=click.Choice(["worst", "mean"]), default="worst", show_default=True,
              help="Over the temperatures: the worst case (max) or the mean.")
@click.option("--placement", type=int, default=None, metavar="K",
              help="Also choose which K storeys get a damper (one damper group of a shear frame).")
@click.option("--pareto", "pareto", default=None, metavar="OBJ2",
              help="Also the Pareto front of the objective against OBJ2 (e.g. total_inertance, kg), by the "
                   "epsilon-constraint method.")
@click.option("--workers", type=int, default=1, show_default=True,
              help="Local worker processes evaluating the population (at most the cores).")
@click.option("--format", "fmt", type=click.Choice(["table", "json"]), default="table", show_default=True)
@click.option("--plot", "plot_path", default=None, metavar="FILE",
              help="Save a figure of the objective against temperature, initial and optimum design (with "
                   "--pareto: also FILE's stem + _pareto, the front) (.png, .svg, .pdf).")
@click.option("--seed", type=click.IntRange(0, 2**32 - 1), default=0, show_default=True, help="Seed of the differential evolution.")
@click.option("--quiet", "-q", is_flag=True, help="No warnings.")
@click.option("--output", "-o", "output", default=None, metavar="FILE",
              help="Write the result (the JSON of --format json) to FILE, also when the search is interrupted "
                   "(Ctrl-C, --max-time: the best design so far), and checkpoint the search in "
                   "FILE.checkpoint.json after every generation (for --resume).")
@click.option("--resume", is_flag=True,
              help="Continue the search checkpointed by an interrupted run with the same --output and arguments.")
@click.option("--max-time", "max_time", type=float, default=None, metavar="SECONDS",
              help="Stop after SECONDS of search with the best design so far (exit status 1).")
@click.option("--write-model", "write_model", default=None, metavar="FILE",
              help="Write the optimum as a model file (the input model with the varied values replaced).")
@click.option("--constraint", "constraint_texts", metavar="NAME<=LIMIT", multiple=True,
              help="A constraint over the temperatures (and records; with property bounds, at both bound models), "
                   "repeatable: damper_force<=N, stroke<=M, drift<=M, drift_ratio<=R (with structure.heights), "
                   "acceleration<=M/S2 (peaks under --record) "
                   "or total_inertance<=KG.")
@click.option("--progress/--no-progress", "progress", default=None,
              help="A progress bar on stderr (default: when stderr is a terminal).")
@spectrum_options(required=False)
@_design_record_options
@bounds_option
def design(model, vary, temperature, objective, aggregate, placement, pareto, workers, fmt, plot_path, seed, quiet,
           output, resume, max_time, write_model, constraint_texts, progress,
           spectrum, omega_g, zeta_g, S0, omega_f, zeta_f, duration, peak_factor,
           record_paths, record_units, record_scale, record_dt, record_extend, record_method, suite_path=None,
           bounds_path=None):
    """The design of MODEL's dampers minimising an objective over a range of temperatures.

    A global search (differential evolution) over the --vary bounds, then a
    local polish of the min-max problem in epigraph form; the initial design
    (the model's own values) is reported for comparison.  JSON:
    {"optimum": {PATH: value}, "objective": x, "by_temperature": [...],
    "initial": {"design": {...}, "objective": x}, "evaluations": n,
    "converged": true, "at_bound": [...], "validation": {...}}.  Every design
    ends with a validation table: the initial and the optimum design at each
    temperature, the objective and, under each --record given, the peak drift
    and the peak damper force.  With property bounds (the model's [bounds]
    or --bounds FILE) the objective is that of the upper- and lower-bound
    models, each at its own temperature (-T is then not given), and the
    search minimises their worst (JSON key "bounds"); each --constraint
    must hold at both bound models (its worst over them, per bound in
    "constraints"[i]["by_bound"] and "bounds"["cases"]), and --pareto's two
    objectives are both the worst over them (each point's "by_bound").
    """
    from ..design.objectives import get_objective
    from ..design.optimise import DESettings, SearchControl, SearchStopped, optimise
    from ..design.variables import parse_variable

    objective_name = objective
    record_path = record_paths[0] if record_paths else suite_path
    if max_time is not None and not (max_time > 0 and max_time < float("inf")):
        raise InputError("--max-time", f"must be a positive number of seconds, got {max_time:g}")
    if resume and output is None:
        raise InputError("--resume", "needs --output FILE (the run to continue checkpointed FILE.checkpoint.json)")
    _unused_response_options(objective_name, pareto, spectrum, omega_g, zeta_g, S0, omega_f, zeta_f, duration,
                             peak_factor, record_path, record_units, record_scale, record_dt, record_extend,
                             record_method)
    records, record_files = _records(model, record_paths, record_units, record_scale, record_dt, record_extend,
                                     suite_path)
    if bounds_path is not None:  # an input (never overwritten) whose bytes are in the checkpoint's fingerprint
        record_files = (*record_files, bounds_path)
    from ..design.constraints import parse_constraint

    constraints = [parse_constraint(text, records, record_extend) for text in constraint_texts]
    objective = _built(objective, "--objective", spectrum, omega_g, zeta_g, S0, omega_f, zeta_f, records,
                       record_extend, record_method)
    if pareto is not None:
        from ..design.pareto import pareto_objectives

        pareto = _built(pareto, "--pareto", spectrum, omega_g, zeta_g, S0, omega_f, zeta_f, records, record_extend,
                        record_method)
        try:  # before the search: the front of an objective against itself is no front
            pareto_objectives(objective, pareto)
        except InputError as err:
            raise InputError("--pareto", err.message) from None
    temps = parse_temperatures(temperature)
    pareto_plot = None
    if plot_path is not None and pareto is not None:
        root, ext = os.path.splitext(plot_path)
        pareto_plot = f"{root}_pareto{ext}"
    targets = plot_targets(plot_path, model)
    if pareto_plot is not None:
        plot_targets(pareto_plot, model)
    m = load_model_file(model)
    protect_data_files(m, None, plot_path, output, write_model)
    _check_outputs(model, record_files, plot_path, pareto_plot, output, write_model)
    bounds = bounds_of(m, bounds_path, model)
    if bounds is not None:
        from ..design.bounded import bound_temperatures, bounded_constraint, bounded_objective
        from ..design.objectives import get_objective as _objective

        if temps is not None:
            where = ("the model's analysis temperature" if bounds.temperature is None else
                     f"bounds.temperature = [{bounds.temperature[0]:g}, {bounds.temperature[1]:g}] °C: the upper "
                     f"bound at {bounds.temperature[0]:g}, the lower at {bounds.temperature[1]:g}")
            raise InputError("--temperature", f"is not combined with property bounds: the bounds give the "
                                              f"temperatures ({where}); change the [bounds] table's temperature")
        objective = bounded_objective(_objective(objective, "--objective"), bounds)
        if pareto is not None:  # the second objective too: the worst over the bound cases
            pareto = bounded_objective(_objective(pareto, "--pareto"), bounds)
        constraints = [bounded_constraint(c, bounds) for c in constraints]
        temps = bound_temperatures(m, bounds)
    temps = check_temperatures(temps, m) or [m.temperature]
    from ..limits import MAX_DESIGN_TEMPERATURES

    if len(temps) > MAX_DESIGN_TEMPERATURES:
        raise InputError("--temperature", f"{len(temps)} temperatures; a design takes at most {MAX_DESIGN_TEMPERATURES}")
    if placement is not None and placement < 1:
        raise InputError("--placement", f"must be at least 1, got {placement}")
    if placement is not None and pareto is not None:
        raise InputError("--pareto", "is not combined with --placement: fix the storeys in the model")
    if constraints and pareto is not None:
        raise InputError("--constraint", "is not combined with --pareto (the front is its own constraint)")
    variables = [parse_variable(m, text) for text in vary]
    if pareto is not None:  # before the long search: the second objective must apply to the model
        import numpy as np

        from ..design.optimise import Problem

        Problem(m, (), temps, get_objective(pareto), aggregate).values(np.zeros(0), strict=True)
    settings = DESettings(seed=seed)
    fingerprint = _fingerprint(model, vary, temps, objective_name, aggregate, placement,
                               getattr(pareto, "name", pareto), seed, record_files, record_units, record_scale,
                               record_dt, record_extend, record_method, spectrum, omega_g, zeta_g, S0, omega_f,
                               zeta_f, constraint_texts)
    checkpoint_path = None if output is None else output + ".checkpoint.json"
    state = _read_checkpoint(checkpoint_path, fingerprint) if resume else None
    show = sys.stderr.isatty() if progress is None else progress
    bar = _Progress(show)
    control = SearchControl(deadline=None if max_time is None else time.monotonic() + max_time,
                            progress=bar.update,
                            checkpoint=None if checkpoint_path is None else _checkpointer(checkpoint_path,
                                                                                          fingerprint),
                            resume=state)
    executor = local_executor(workers, quiet)
    result = front = None
    stopped = None
    try:
        try:
            result = optimise(m, variables, temps, objective, aggregate, placement=placement, executor=executor,
                              settings=settings, control=control, records=records or None,
                              record_extend=record_extend, constraints=constraints)
            if pareto is not None:
                from ..design.pareto import pareto_front

                front = pareto_front(m, variables, temps, objective, pareto, aggregate, executor=executor,
                                     settings=settings, control=control, first_optimum=result.optimum)
        except SearchStopped as err:
            stopped = err
            result = err.result if err.result is not None else result
            front = err.front
        except KeyboardInterrupt:  # outside a search stage (the validation table): what is finished
            stopped = SearchStopped("interrupted", result)
    except InputError as err:
        if err.field in ("vary", "aggregate", "pareto", "temperature", "placement", "constraint"):
            raise InputError(f"--{err.field}", err.message) from None
        raise
    finally:
        bar.close()
        if executor is not None:
            executor.shutdown(cancel_futures=True)
    if stopped is not None:
        _stopped(stopped, result, front, output, fmt, write_model, model)
    out = result.to_dict()
    if front is not None:
        out["pareto"] = front.to_dict()
        if bounds is not None:
            _front_by_bound(m, variables, out["pareto"], objective, pareto)
    bound_summary = None if bounds is None else _bounds_summary(m, bounds, result)
    if bound_summary is not None:
        out["bounds"] = bound_summary
    if output is not None:
        from ..io.files import atomic_write
        from ..results import strict_json

        atomic_write(output, strict_json(out, indent=2) + "\n", field="--output")
        if checkpoint_path is not None and os.path.exists(checkpoint_path):
            os.unlink(checkpoint_path)
    if write_model is not None:
        from ..design.model_file import write_design_model

        write_design_model(model, result, write_model)
    if fmt == "json":
        echo_json(out)
    else:
        echo(result.table())
        if bound_summary is not None:
            echo("")
            echo(_bounds_table(bound_summary))
        if front is not None:
            echo("")
            echo(front.table())
        if write_model is not None:
            echo(f"optimum written as a model file: {write_model}")
    if targets is not None:
        where = ("temperature" if bound_summary is None else "the property bounds' temperatures\n(" + ", ".join(
            f"{c['name']} λ = {c['factor']:.3g}" for c in bound_summary["cases"]) + ")")
        result.plot(plot_path, title=f"vedamp design of {os.path.basename(model)}: {objective_name} against {where}")
        if front is not None:
            front.plot(pareto_plot, title=None if bounds is None else
                       f"Pareto front: {front.first} against {front.second}\nat the property bounds (each the "
                       "worst of the upper- and lower-bound models)")
    if not result.converged:
        click.echo(f"vedamp: the search did not converge: {result.message}", err=True)
        sys.exit(EXIT_SOLVER_ERROR)


class _Progress:
    """A tqdm bar on stderr (one line, rewritten) of the search's generations; nothing when not shown."""

    def __init__(self, show: bool):
        self.show, self.bar, self.stage = bool(show), None, None

    def update(self, stage, generation, evaluations, best):
        if not self.show:
            return
        if self.bar is None or stage != self.stage:
            if self.bar is not None:
                self.bar.close()
            from tqdm import tqdm

            self.bar = tqdm(total=None, file=sys.stderr, unit="gen", leave=False, desc=f"design: {stage}",
                            dynamic_ncols=True, mininterval=0.0)
            self.stage = stage
        self.bar.set_postfix_str(f"best {best:.6g}, {evaluations} evaluations", refresh=False)
        self.bar.n = generation
        self.bar.refresh()

    def close(self):
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def _stopped(stopped, result, front, output, fmt, write_model, model_path):
    """Write the best design so far and end: exit 130 (SIGINT) or 1 (the time limit), one line."""
    from .common import fail
    from ..results import strict_json

    status = 130 if stopped.reason == "interrupted" else EXIT_SOLVER_ERROR
    what = "interrupted" if status == 130 else "time limit (--max-time) reached"
    if result is None:
        fail(f"{what} before any design was evaluated; nothing written", status)
    out = result.to_dict()
    out["stopped"] = stopped.reason
    if front is not None:
        out["pareto"] = front.to_dict()
    where = "stdout"
    try:
        if output is not None:
            from ..io.files import atomic_write

            atomic_write(output, strict_json(out, indent=2) + "\n", field="--output")
            where = output
        elif fmt == "json":
            echo_json(out)
        else:
            echo(result.table())
        if write_model is not None:
            from ..design.model_file import write_design_model

            write_design_model(model_path, result, write_model)
            where += f" and {write_model}"
    except KeyboardInterrupt:
        pass
    fail(f"{what}: the best design so far ({result.objective_name} {result.value:.6g}) written to {where}"
         + ("; rerun with --resume to continue" if output is not None else ""), status)


def _check_outputs(model_path, record_paths, plot_path, pareto_plot, output, write_model):
    """Refuse an output that is an input (the model file, a record) or another output."""
    from ..io.files import check_plot_path

    protect = (model_path, *record_paths)
    for path in (plot_path, pareto_plot):
        if path is not None and record_paths:
            check_plot_path(path, "--plot", protect=tuple(record_paths))
    seen = {}
    for option, path in (("--output", output), ("--write-model", write_model), ("--plot", plot_path)):
        if path is None:
            continue
        full = os.path.abspath(path)
        for src in protect:
            if os.path.abspath(src) == full:
                raise InputError(option, f"is an input file ({src}); write elsewhere")
        if full in seen:
            raise InputError(option, f"is the file of {seen[full]}")
        seen[full] = option
        if os.path.isdir(path):
            raise InputError(option, f"is a directory: {path}")
        parent = os.path.dirname(full)
        if not os.path.isdir(parent):
            raise InputError(option, f"its directory does not exist: {parent}")


def _fingerprint(*parts) -> str:
    """A digest of the model file's bytes and every argument shaping the search (a checkpoint's identity)."""
    import hashlib
    import json

    h = hashlib.sha256()
    with open(parts[0], "rb") as fh:
        h.update(fh.read())
    for path in parts[8]:
        try:
            with open(path, "rb") as fh:
                h.update(fh.read())
        except OSError:
            pass
    h.update(json.dumps([str(p) for p in parts[1:]]).encode())
    return h.hexdigest()


def _checkpointer(path, fingerprint):
    from ..io.files import atomic_write
    from ..results import strict_json

    def write(state):
        atomic_write(path, strict_json({"vedamp_design_checkpoint": 1, "fingerprint": fingerprint,
                                        "state": state}) + "\n", field="--output")

    return write


def _read_checkpoint(path, fingerprint):
    import json

    if not os.path.exists(path):
        raise InputError("--resume", f"no checkpoint {path} to continue (it is removed when a run completes)")
    try:
        with open(path, encoding="utf-8") as fh:
            doc = json.load(fh)
    except (OSError, ValueError) as err:
        raise InputError("--resume", f"{path} is no checkpoint of vedamp design: {err}") from None
    if not isinstance(doc, dict) or doc.get("vedamp_design_checkpoint") != 1:
        raise InputError("--resume", f"{path} is no checkpoint of vedamp design")
    if doc.get("fingerprint") != fingerprint:
        raise InputError("--resume", f"{path} was written by a run with another model file or other arguments")
    return doc.get("state") or {}


def _bounds_summary(model, bounds, result) -> dict:
    """The JSON ``"bounds"`` of a design: each case's objective (initial and optimum) and each constraint's
    value there, and the envelope (the worst over the cases and the case giving it)."""
    from ..model.bounds import bound_models
    from ..response.bounds import envelope_of

    cases = bound_models(model, bounds)
    names = [c.name for c in cases]
    rows = [{"name": c.name, "temperature": c.temperature, "factor": c.factor, "objective": float(v),
             "initial_objective": float(v0)}
            for c, v, v0 in zip(cases, result.by_temperature, result.initial_by_temperature)]
    for k, row in enumerate(rows):
        if result.constraints:
            row["constraints"] = [{"constraint": c["constraint"], "units": c["units"], "limit": c["limit"],
                                   "initial": c["by_bound"][k]["initial"], "optimum": c["by_bound"][k]["optimum"],
                                   "met": c["by_bound"][k]["met"]} for c in result.constraints]
    env = {}
    for key, values in (("objective", result.by_temperature), ("initial_objective", result.initial_by_temperature)):
        value, governs = envelope_of(names, [{key: float(v)} for v in values])[key]
        env[key] = {"value": value, "governs": governs}
    if result.constraints:
        env["constraints"] = {}
        for c in result.constraints:
            value, governs = envelope_of(names, [{"v": b["optimum"]} for b in c["by_bound"]])["v"]
            env["constraints"][c["constraint"]] = {"value": value, "governs": governs, "met": c["met"]}
    return {"bounds": bounds.to_dict(), "cases": rows, "envelope": env}


def _bounds_table(summary: dict) -> str:
    cons = summary["cases"][0].get("constraints", [])
    lines = ["Property bounds (the objective of each bound model; the search minimised their worst"
             + ("; each constraint held at both" if cons else "") + "):",
             f"{'bound':>8}  {'T [°C]':>8}  {'lambda':>8}  {'initial':>12}  {'optimum':>12}"
             + "".join(f"  {c['constraint'] + ' [' + c['units'] + ']':>26}" for c in cons)]
    for c in summary["cases"]:
        temp = "ref." if c["temperature"] is None else f"{c['temperature']:g}"
        lines.append(f"{c['name']:>8}  {temp:>8}  {c['factor']:>8.4g}  {c['initial_objective']:>12.6g}  "
                     f"{c['objective']:>12.6g}"
                     + "".join(f"  {format(k['optimum'], '.6g') + ('' if k['met'] else ' NOT MET'):>26}"
                               for k in c.get("constraints", [])))
    env = summary["envelope"]
    lines.append(f"{'envelope':>8}  {'':>8}  {'':>8}  {env['initial_objective']['value']:>12.6g}  "
                 f"{env['objective']['value']:>12.6g}"
                 + "".join(f"  {format(e['value'], '.6g') + ' (' + e['governs'] + ')':>26}"
                           for e in env.get("constraints", {}).values())
                 + f"  ({env['objective']['governs']} governs the optimum)")
    return "\n".join(lines)


def _front_by_bound(model, variables, front, first, second) -> None:
    """Each point of a Pareto front with bounds gains ``"by_bound": [{"name", "temperature", FIRST, SECOND}]``:
    both objectives at each bound case (their worst is the point's value)."""
    from ..design.variables import apply
    from ..model.bounds import bound_models

    for point in front["front"]:
        design = apply(model, variables, [point["design"][v.path] for v in variables])
        cases = bound_models(design, first.bounds)
        a = first.evaluate(design, [c.temperature for c in cases])
        b = second.evaluate(design, [c.temperature for c in cases])
        point["by_bound"] = [{"name": c.name, "temperature": c.temperature, front["objectives"][0]: float(x),
                              front["objectives"][1]: float(y)} for c, x, y in zip(cases, a, b)]


def _records(model_path, paths, units, scale, dt, extend, suite_path=None):
    """The records of ``--record`` (each checked like history's) or of ``--suite FILE`` (or none), and the files
    they were read from (inputs no output may overwrite)."""
    from .record_options import read_record_option
    from ..io.records import check_extend

    if suite_path is not None:
        from .record_options import checked_suite

        suite, _ = checked_suite(model_path, paths, suite_path, units, scale, dt, extend)
        return list(suite.records), (suite_path, *(str(e.path) for e in suite.entries))
    if not paths:
        return [], ()
    extend = check_extend(extend, "--record-extend")
    out = []
    for path in paths:
        if os.path.abspath(path) == os.path.abspath(model_path):
            raise InputError("--record", "is the model file")
        record = read_record_option(path, units, scale, dt)
        try:
            record.steps_with(extend)
        except InputError as err:
            raise InputError("--record-extend", err.message) from None
        out.append(record)
    return out, tuple(paths)


def _built(name, option, spectrum, omega_g, zeta_g, S0, omega_f, zeta_f, records, record_extend, record_method):
    """The objective of ``name``: looked up, or built with the spectrum or the records."""
    from ..design.objectives import OBJECTIVES, get_objective
    from ..design.response_objectives import RESPONSE_OBJECTIVES, response_objective

    if name not in RESPONSE_OBJECTIVES or name in OBJECTIVES:  # a registered one goes first
        return get_objective(name, option)
    if name == "rms_drift":
        if spectrum is None:
            return response_objective(name, field=option)  # says what it needs
        from .spectrum_options import spectrum_from_options

        return response_objective(name, spectrum=spectrum_from_options(spectrum, S0, omega_g, zeta_g, omega_f,
                                                                       zeta_f), field=option)
    return response_objective(name, records=records, method=record_method, extend=record_extend, field=option)


def _unused_response_options(objective, pareto, spectrum, omega_g, zeta_g, S0, omega_f, zeta_f, duration,
                             peak_factor, record_path, record_units, record_scale, record_dt, record_extend,
                             record_method):
    """Spectrum or record options given to no objective that uses them: one line naming the first."""
    names = {objective, getattr(pareto, "name", pareto)}
    if "rms_drift" not in names:
        given = [o for o, v in (("--spectrum", spectrum), ("--omega-g", omega_g), ("--zeta-g", zeta_g), ("--S0", S0),
                                ("--omega-f", omega_f), ("--zeta-f", zeta_f), ("--duration", duration),
                                ("--peak-factor", peak_factor)) if v is not None]
        if given:
            raise InputError(given[0], "is for the objective rms_drift")
    elif duration is not None or peak_factor is not None:
        raise InputError("--duration" if duration is not None else "--peak-factor",
                         "is not used by rms_drift (an RMS has no peak factor)")
    if record_path is None:
        option = given_without_record(record_units, record_scale, record_dt, record_extend, record_method)
        if option is not None:
            raise InputError(option, "needs --record FILE")
    elif record_method != "fft" and not names & set(_RECORD_OBJECTIVES):
        raise InputError("--record-method", f"is for the record objectives ({', '.join(_RECORD_OBJECTIVES)}); "
                                            "the validation table uses the frequency domain")
