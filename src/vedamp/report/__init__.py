"""A report of a model: one self-contained HTML page with its figures and data.

Modules
-------
build
    :func:`build_report`: the numbers (model summary, modes, curves against
    temperature, drift FRFs, time histories, design) as a :class:`ReportData`.
figures
    The figures, as SVG text (matplotlib).
render
    :func:`write_report`: the page (Jinja2 template ``templates/report.html.j2``),
    ``figures/*.svg`` and ``data/*`` into a folder.

Example
-------
>>> from vedamp.report import build_report, write_report   # doctest: +SKIP
>>> write_report(build_report(model, title="paper.toml"), "report")  # doctest: +SKIP
PosixPath('report/report.html')
"""

from .build import ReportData, build_report, chosen_temperatures, default_temperatures, read_design
from .render import write_report

__all__ = ["ReportData", "build_report", "write_report", "read_design", "default_temperatures",
           "chosen_temperatures"]
