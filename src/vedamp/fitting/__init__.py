"""Material identification: fractional damper models and shift laws fitted to dynamic test data.

``read_data(path)`` reads a CSV of storage and loss moduli (pyvisco's layout:
a names row and a units row), ``fit(data, branches=2)`` fits a model family
jointly with a WLF (or free, or Arrhenius) shift law, and ``select(data)``
picks among K, FZ and 1–4 branches by BIC.  The :class:`FitResult` prints a
``[materials.NAME]`` block and a damper or layer block for a model file.
"""

from .data import ModulusData, parse_data, read_data
from .fit import fit
from .result import FitResult
from .select import SelectionResult, select

__all__ = ["ModulusData", "read_data", "parse_data", "fit", "FitResult", "select", "SelectionResult"]
