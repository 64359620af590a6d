"""Design over the service temperatures: objectives, design variables, optimisation, Pareto fronts.

- :mod:`vedamp.design.objectives` — the objective registry (``peak_drift_frf``, ``sum_of_drifts``,
  ``damping_ratio``, ``total_inertance``; :func:`register_objective` for more);
- :mod:`vedamp.design.variables` — design variables by model path, with bounds and scales; placements;
- :mod:`vedamp.design.optimise` — :func:`optimise`: differential evolution, then an epigraph polish;
- :mod:`vedamp.design.pareto` — :func:`pareto_front` by the ε-constraint method;
- :mod:`vedamp.design.result` — :class:`DesignResult`.
"""

from .objectives import OBJECTIVES, Objective, get_objective, register_objective
from .result import DesignResult, ParetoResult
from .variables import Variable, parse_variable
from .optimise import optimise
from .pareto import pareto_front

__all__ = ["OBJECTIVES", "Objective", "get_objective", "register_objective", "DesignResult", "ParetoResult",
           "Variable", "parse_variable", "optimise", "pareto_front"]
