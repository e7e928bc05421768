"""Local and swarm optimizers on the box: multi-start BFGS and Nelder-Mead, and PSO.

``stop``: ``"evaluation"`` (default) ends at the first evaluated configuration within
tolerance (like a Grover shot measuring a marked state, so the error is just below the
tolerance); ``"start"`` after the first start converging within it; ``"never"`` runs all.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping

import numpy as np
from scipy.optimize import minimize

from .. import budget
from ..cases import Case
from ..cost import PositionTerm
from ..kinematics import planar_fk, planar_jacobian
from ..validation import choice, generator, integer, real
from .box import ClassicalResult, _check_common, _Reached, _Tracker, box

STOP_RULES = ("evaluation", "start", "never")
_FD_STEP = 1e-6  # rad or m: central-difference step
_SECONDS_PER_CALL = 5e-5  # one objective call from scipy (s), for the time budget
INERTIA, ACCELERATION = 0.7298, 1.49618  # Clerc and Kennedy (2002) constriction constants


def _position_terms(case: Case):
    """The weighted position terms if they are the whole cost, else ``None``."""
    terms = [t for t in case.cost.terms if t.weight != 0.0]
    return terms if all(isinstance(t, PositionTerm) for t in terms) else None


def _analytic_gradient(case: Case, terms, z: np.ndarray) -> np.ndarray:
    """Gradient (``(n, d)``, m^2 per axis unit) of weighted ``sum_k ||p_k - t_k||^2``.

    ``d/dq_i = 2 (p - t) . J[:, i]``, ``d/dl_j = 2 (p - t) . (cos, sin)(q_1 + ... + q_j)``.
    """
    grad = np.zeros_like(z)
    for term in terms:
        for arm, target in zip(case.arms, term.targets):
            q, l = arm.joint_values(case.grid, z)
            r = planar_fk(q, l, base=arm.base) - target
            d_q = 2.0 * np.einsum("nk,nkj->nj", r, planar_jacobian(q, l))
            phi = np.cumsum(q, axis=-1)
            d_l = 2.0 * (r[:, :1] * np.cos(phi) + r[:, 1:] * np.sin(phi))
            for j, name in enumerate(arm.angles):
                grad[:, case.grid.column(name)] += term.weight * d_q[:, j]
            for j, length in enumerate(arm.lengths):
                if isinstance(length, str):
                    grad[:, case.grid.column(length)] += term.weight * d_l[:, j]
    return grad


def _central_gradient(tracker: _Tracker, space, x: np.ndarray) -> np.ndarray:
    """Central differences, ``2 d`` evaluations in one call; one-sided at a bound."""
    eye = np.eye(space.dim) * _FD_STEP
    plus, minus = x + eye, x - eye
    b = ~space.periodic
    plus[:, b] = np.minimum(plus[:, b], space.high[b])
    minus[:, b] = np.maximum(minus[:, b], space.low[b])
    f = tracker(np.concatenate([plus, minus]))
    return (f[: space.dim] - f[space.dim :]) / (np.diag(plus) - np.diag(minus))


def _multistart(name, run_one, calls, grad, case, n_starts, seed, x0, stop, tol, bounds, objective):
    case, tol, objective = _check_common(case, tol, objective)
    n_starts = integer(n_starts, "n_starts", low=1, high=100_000)
    stop = choice(stop, "stop", STOP_RULES)
    space = box(case, bounds)
    rng = generator(seed)
    budget.require_time(
        n_starts * calls * _SECONDS_PER_CALL, f"{name} with n_starts={n_starts} (at most)"
    )
    starts = space.sample(rng, n_starts)
    if x0 is not None:
        starts[0] = space.check_point(x0)
    tracker = _Tracker(objective, space, tol**2 if stop == "evaluation" else None)
    t0, ran = time.perf_counter(), 0
    for s in range(n_starts):
        tracker.start, ran = s, s + 1
        try:
            run_one(tracker, space, starts[s])
        except _Reached:
            tracker.snapshot()
            break
        if stop == "start" and tracker.best_cost <= tol**2:
            break
    grads = tracker.gradient_evaluations if grad else None
    return tracker.finish(name, case, tol, t0, gradient_evaluations=grads, starts=ran)


def bfgs(
    case: Case,
    *,
    n_starts: int = 10,
    seed: int | None = 0,
    x0=None,
    stop: str = "evaluation",
    gradient: str | None = None,
    max_iterations: int = 1000,
    tolerance: float | None = None,
    bounds: Mapping | None = None,
    objective: Callable | None = None,
) -> ClassicalResult:
    """Multi-start BFGS (L-BFGS-B when the box has bounded axes) on the case's cost.

    Parameters
    ----------
    case : Case
        The problem; its weighted cost ``case.cost`` is minimized.
    n_starts, seed, x0
        Starts uniform in the box from ``seed``; ``x0`` (``(d,)``) is the first.
    stop : {"evaluation", "start", "never"}
        See the module docstring; ``"never"`` gives the converged accuracy.
    gradient : {"analytic", "central"}, optional
        Default ``"analytic"`` when the cost is position terms only, else central
        differences (``2 d`` cost evaluations per gradient).
    max_iterations : int
        Iterations per start.
    tolerance, bounds
        Success tolerance (m, default the case's); narrowed axes ``{name: (low, high)}``.
    objective : callable, optional
        ``values (n, d) -> costs (n,)`` instead of ``case.cost``; NaN is a ``ValueError``.

    Returns
    -------
    ClassicalResult
        With its history. A run that could exceed the time budget is refused.

    Examples
    --------
    >>> from qkinlib import cases
    >>> r = bfgs(cases.two_dof(3), n_starts=2, seed=0)
    >>> r.success, bool(r.error <= r.tolerance), r.gradient_evaluations > 0
    (True, True, True)
    """
    terms = _position_terms(case) if objective is None and isinstance(case, Case) else None
    default = "analytic" if terms is not None else "central"
    gradient = choice(gradient or default, "gradient", ("analytic", "central"))
    if gradient == "analytic" and terms is None:
        raise ValueError(
            "gradient='analytic' needs the case's own cost made of position terms; "
            "use gradient='central'"
        )
    max_iterations = integer(max_iterations, "max_iterations", low=1, high=1 << 62)

    def run_one(tracker: _Tracker, space, start: np.ndarray) -> None:
        def fun(x):
            f = float(tracker(x)[0])
            z = space.wrap(x)
            tracker.gradient_evaluations += 1
            if gradient == "analytic":
                return f, _analytic_gradient(case, terms, z[None])[0]
            return f, _central_gradient(tracker, space, z)

        periodic = bool(np.all(space.periodic))
        options = {"maxiter": max_iterations, "gtol": 1e-10}
        if not periodic:
            options["ftol"] = 1e-15  # the default relative ftol stops long before 5 mm on m^2
        method, limits = ("BFGS", None) if periodic else ("L-BFGS-B", space.scipy_bounds())
        snap = tracker.snapshot
        minimize(fun, start, jac=True, method=method, callback=snap, bounds=limits, options=options)
        tracker.snapshot()

    common = (case, n_starts, seed, x0, stop, tolerance, bounds, objective)
    return _multistart("bfgs", run_one, 2 * max_iterations, True, *common)


def nelder_mead(
    case: Case,
    *,
    n_starts: int = 10,
    seed: int | None = 0,
    x0=None,
    stop: str = "evaluation",
    simplex_scale: float = 0.05,
    max_iterations: int = 2000,
    tolerance: float | None = None,
    bounds: Mapping | None = None,
    objective: Callable | None = None,
) -> ClassicalResult:
    """Multi-start Nelder-Mead on the case's cost (bounded variant on length axes).

    Parameters as :func:`bfgs` (the same ``stop`` rule: by default the first point
    within tolerance). The initial simplex spans ``simplex_scale`` (in ``(0, 0.5]``) of
    each axis range; convergence is a simplex within 1e-9 and costs within 1e-15 m^2,
    or ``max_iterations`` per start.

    Examples
    --------
    >>> from qkinlib import cases
    >>> r = nelder_mead(cases.two_dof(3), n_starts=2, seed=0)
    >>> r.success, r.gradient_evaluations, r.starts
    (True, None, 1)
    """
    simplex_scale = real(simplex_scale, "simplex_scale", low=0.0, high=0.5, low_open=True)
    max_iterations = integer(max_iterations, "max_iterations", low=1, high=1 << 62)

    def run_one(tracker: _Tracker, space, start: np.ndarray) -> None:
        step = simplex_scale * space.span
        simplex = np.tile(start, (space.dim + 1, 1))  # one vertex per axis, inwards at a bound
        inward = ~space.periodic & (start + step > space.high)
        simplex[1:] += np.diag(np.where(inward, -step, step))
        bounded = not np.all(space.periodic)
        options = {"maxiter": max_iterations, "xatol": 1e-9, "fatol": 1e-15}
        minimize(
            lambda x: float(tracker(x)[0]),
            start,
            method="Nelder-Mead",
            callback=tracker.snapshot,
            bounds=space.scipy_bounds() if bounded else None,
            options={**options, "initial_simplex": simplex},
        )
        tracker.snapshot()

    common = (case, n_starts, seed, x0, stop, tolerance, bounds, objective)
    return _multistart("nelder-mead", run_one, 2 * max_iterations, False, *common)


def pso(
    case: Case,
    *,
    swarm_size: int = 30,
    max_iterations: int = 300,
    inertia: float = INERTIA,
    cognitive: float = ACCELERATION,
    social: float = ACCELERATION,
    velocity_clamp: float = 0.2,
    seed: int | None = 0,
    stop: str = "evaluation",
    tolerance: float | None = None,
    bounds: Mapping | None = None,
    objective: Callable | None = None,
) -> ClassicalResult:
    """Global-best particle swarm (Kennedy and Eberhart 1995) on the case's cost.

    Constriction defaults (Clerc and Kennedy 2002); velocities clamped to ``velocity_clamp``
    of each axis span; angles wrap, a particle leaving a length bound stops on it.
    ``swarm_size`` evaluations per iteration (the initial swarm is iteration 0); ``stop``
    is ``"evaluation"`` or ``"never"``. Other parameters as :func:`bfgs`.

    Examples
    --------
    >>> from qkinlib import cases
    >>> r = pso(cases.two_dof(3), swarm_size=10, seed=0)
    >>> r.success, r.evaluations == 10 * len(r.history)
    (True, True)
    """
    case, tol, objective = _check_common(case, tolerance, objective)
    swarm_size = integer(swarm_size, "swarm_size", low=2, high=100_000)
    max_iterations = integer(max_iterations, "max_iterations", low=1, high=1 << 62)
    budget.require_time(
        max_iterations * (1 + swarm_size / 50) * _SECONDS_PER_CALL,
        f"pso with max_iterations={max_iterations} and swarm_size={swarm_size}",
    )
    inertia = real(inertia, "inertia", low=0.0, high=1.0, high_open=True)
    cognitive = real(cognitive, "cognitive", low=0.0, high=4.0)
    social = real(social, "social", low=0.0, high=4.0)
    velocity_clamp = real(velocity_clamp, "velocity_clamp", low=0.0, high=1.0, low_open=True)
    stop = choice(stop, "stop", ("evaluation", "never"))
    space = box(case, bounds)
    tracker = _Tracker(objective, space, tol**2 if stop == "evaluation" else None)
    rng = generator(seed)
    v_max, bounded = velocity_clamp * space.span, ~space.periodic
    t0 = time.perf_counter()
    x = space.sample(rng, swarm_size)
    v = rng.uniform(-v_max, v_max, size=x.shape)
    try:
        own_best, own_cost = x.copy(), tracker(x)
        tracker.snapshot()
        for _ in range(max_iterations):
            best = own_best[np.argmin(own_cost)]
            r1, r2 = rng.random((2, *x.shape))
            v = (
                inertia * v
                + cognitive * r1 * space.difference(own_best, x)
                + social * r2 * space.difference(best, x)
            )
            v = np.clip(v, -v_max, v_max)
            x = x + v
            v[bounded & ((x < space.low) | (x > space.high))] = 0.0
            x = space.wrap(x)
            c = tracker(x)
            better = c < own_cost
            own_best[better], own_cost[better] = x[better], c[better]
            tracker.snapshot()
    except _Reached:
        tracker.snapshot()
    return tracker.finish("pso", case, tol, t0)
