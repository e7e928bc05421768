"""Classical baselines on the same problems as the quantum search, on one continuous box.

Every method takes a :class:`~qkinlib.problem.Case`, minimizes its own cost ``case.cost``
over the box of its grid (angles periodic, lengths bounded) or over the grid itself
(:func:`exhaustive`), and returns a :class:`ClassicalResult`: the answer in grid axis
order, its verified error, cost evaluations (one per configuration, comparable with
Grover oracle queries and with M), wall time and, for iterative methods, a history.
"""

from .box import ClassicalResult
from .global_methods import closed_form, convex_relaxation, exhaustive, exhaustive_estimate
from .local import bfgs, nelder_mead, pso

__all__ = [
    "ClassicalResult",
    "bfgs",
    "nelder_mead",
    "pso",
    "exhaustive",
    "exhaustive_estimate",
    "closed_form",
    "convex_relaxation",
]
