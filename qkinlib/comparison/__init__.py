"""Fair comparisons of Grover search and classical methods, on the same work.

Every method on one shared target set (:func:`compare`), work per solve counted one
way (:func:`queries_per_solve`), the dual arm searched per arm
(:func:`separable_search`), scaling with the number of links (:func:`chain_scaling`),
sensitivity to targets and tolerances (:func:`search_spread`) and the device numbers
the book quotes (:func:`minimal_iteration`, :func:`emulated_spread`).
"""

from .device import emulated_spread, minimal_iteration
from .methods import compare
from .separable import separable_search
from .studies import chain_scaling, search_spread
from .work import queries_per_solve

__all__ = [
    "compare",
    "queries_per_solve",
    "separable_search",
    "chain_scaling",
    "search_spread",
    "minimal_iteration",
    "emulated_spread",
]
