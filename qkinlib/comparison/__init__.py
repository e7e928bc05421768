"""Fair comparisons of Grover search and classical methods, on the same work."""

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
