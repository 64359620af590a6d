"""Solvers for nonlinear eigenproblems in split form; nothing here knows about dampers."""

from .continuation import Branch, ContinuationOptions, continuation
from .split import SplitOperator, Term

__all__ = ["Branch", "ContinuationOptions", "SplitOperator", "Term", "continuation"]
