"""Figures: one style, legible images, convergence panels, the torus, the dual-arm grasp."""

from __future__ import annotations

import io
import warnings
from collections.abc import Mapping
from dataclasses import dataclass

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
from IPython import get_ipython
from IPython.display import SVG, Image
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.text import Text
from mpl_toolkits.mplot3d import Axes3D

from .encoding import Grid
from .problem import CONTACT_ROUNDING, Case
from .validation import array, boolean, choice, frozen, instance, integer, real

__all__ = [
    "apply_style",
    "figure_image",
    "Trajectory",
    "plot_convergence",
    "plot_trajectories",
    "slice_indices",
    "plot_torus_map",
    "torus_view",
    "plot_torus_surface",
    "plot_torus_points",
    "plot_grasp",
]

SVG_HASH_SALT = "qkinlib"  # stable element ids: a rebuilt SVG differs only if the figure does
PNG_DPI = 150
PAGE_WIDTH_PX = 660  # CSS px of a full-width figure in a 1280 px window
MIN_TEXT_PX = 9.0  # the smallest text (CSS px) a figure may show at the page width
#: The matplotlib settings: text of at least 10 pt, legible up to 9 in wide.
STYLE = {"figure.dpi": 110, "savefig.dpi": PNG_DPI, "figure.titlesize": 12, "axes.grid": True}
STYLE |= dict.fromkeys(("font.size", "axes.titlesize", "axes.labelsize"), 11)
STYLE |= dict.fromkeys(("xtick.labelsize", "ytick.labelsize", "legend.fontsize"), 10)
STYLE |= {"grid.alpha": 0.3, "lines.linewidth": 1.5, "svg.hashsalt": SVG_HASH_SALT}
ITERATION_LABEL = "optimization iteration"
TORUS_RADII = (2.0, 0.8)  # drawing radii of the torus (no unit)
_SIDES = np.array([-1.0, 1.0])  # the two edges of a friction cone
_NON_INTERACTIVE = {"agg", "cairo", "pdf", "pgf", "ps", "svg", "template"}


def apply_style() -> None:
    """Set the book's ``STYLE``; in a Jupyter kernel on a non-interactive backend, figures inline.

    Examples
    --------
    >>> apply_style()
    """
    shell = get_ipython()
    if getattr(shell, "kernel", None) and matplotlib.get_backend().lower() in _NON_INTERACTIVE:
        shell.enable_matplotlib("inline")
    plt.rcParams.update(STYLE)


def smallest_text_px(fig, page_width_px: float = PAGE_WIDTH_PX) -> float:
    """Smallest text (CSS px) of ``fig`` cropped and shrunk to ``page_width_px``; inf if none."""
    fig = instance(fig, "fig", Figure, "a matplotlib Figure")
    fig.draw_without_rendering()
    width_px = fig.get_tightbbox().width * 96.0
    scale = min(1.0, real(page_width_px, "page_width_px", low=1.0) / width_px)
    shown = [t for t in fig.findobj(Text) if t.get_visible() and t.get_text().strip()]
    sizes = [t.get_fontsize() for t in shown if t.get_figure() is not None]
    return min(sizes) * 4.0 / 3.0 * scale if sizes else float("inf")


def figure_image(fig, *, format: str = "svg", close: bool = True):
    """The finished ``fig``, cropped, as SVG or 150 dpi PNG; warns of text below 9 px on the page.

    Examples
    --------
    >>> figure_image(plt.subplots(figsize=(3, 2))[0]).data.startswith("<svg")
    True
    """
    fig = instance(fig, "fig", Figure, "a matplotlib Figure")
    format = choice(format, "format", ("svg", "png"))
    close = boolean(close, "close")
    smallest = smallest_text_px(fig)
    if smallest < MIN_TEXT_PX:
        text = f"figure text would show at {smallest:.1f} px at the page width ({PAGE_WIDTH_PX} px)"
        text += f", below {MIN_TEXT_PX:g} px: use a narrower figure or larger fonts"
        warnings.warn(text, stacklevel=2)
    buffer = io.BytesIO()
    metadata = {"Date": None} if format == "svg" else {"Software": None}
    with plt.rc_context({"svg.hashsalt": SVG_HASH_SALT}):
        fig.savefig(buffer, format=format, bbox_inches="tight", metadata=metadata, dpi=PNG_DPI)
    if close:
        plt.close(fig)
    return SVG(buffer.getvalue()) if format == "svg" else Image(buffer.getvalue(), format="png")


@dataclass(frozen=True)
class Trajectory:
    """The incumbent of an optimizer (cost m^2, values, cumulative queries) per iteration.

    Examples
    --------
    >>> from qkinlib import cases, search
    >>> case = cases.one_dof(4)
    >>> path = Trajectory.from_descent(search.threshold_descent(case, seed=1), case.grid)
    >>> bool(np.all(np.diff(path.cost) <= 0)), path.names
    (True, ('l1', 'theta1'))
    """

    iterations: np.ndarray
    cost: np.ndarray
    values: np.ndarray
    names: tuple[str, ...]
    queries: np.ndarray

    def __len__(self) -> int:
        return len(self.cost)

    def axis(self, name: str) -> np.ndarray:
        """Values of axis ``name`` per iteration, shape ``(R,)``."""
        if name not in self.names:
            raise ValueError(f"name must be one of the axes {list(self.names)}, got {name!r}")
        return self.values[:, self.names.index(name)]

    @classmethod
    def from_descent(cls, result, grid) -> Trajectory:
        """From a threshold-descent result: one iteration per round (queries: oracle)."""
        rounds = result.history
        if not rounds:
            raise ValueError("result has an empty history: threshold descent ran no round")
        index = np.array([r.best_index for r in rounds], dtype=np.int64)
        costs = [r.best_cost for r in rounds]
        return cls._of(costs, grid.decode(index), grid, result.cumulative_queries)

    @classmethod
    def from_history(cls, history, grid) -> Trajectory:
        """From a classical method's ``History`` (queries: cost evaluations)."""
        if len(history) == 0:
            raise ValueError("history is empty: the method recorded no iteration")
        values = np.asarray(history.values, dtype=float)
        if values.shape[1:] != (len(grid.names),):
            raise ValueError(f"history.values {values.shape} is not (R, {len(grid.names)})")
        return cls._of(history.cost, values, grid, history.evaluations)

    @classmethod
    def _of(cls, cost, values, grid, queries) -> Trajectory:
        it = frozen(np.arange(1, len(cost) + 1), int)
        return cls(it, frozen(cost), frozen(values), tuple(grid.names), frozen(queries, int))


def _iterations(iterations, n: int, what: str) -> np.ndarray:
    if iterations is None:
        return np.arange(1, n + 1)
    x = np.asarray(iterations, dtype=float)
    if x.shape != (n,):
        raise ValueError(f"iterations must have shape ({n},) like {what}, got {x.shape}")
    return x


def plot_convergence(
    ax,
    cost,
    *,
    iterations=None,
    label: str | None = None,
    epsilon: float | None = None,
    ylabel: str = r"cost [m$^2$]",
    xlabel: str = ITERATION_LABEL,
    log: bool = True,
    **line,
):
    """Draw a cost curve ``(R,)`` (m^2) against iteration, ``epsilon`` dashed; returns the line.

    Examples
    --------
    >>> fig, ax = plt.subplots()
    >>> line = plot_convergence(ax, [0.5, 0.1, 0.01], epsilon=0.02)
    >>> line.get_xdata().tolist(), ax.get_yscale()
    ([1, 2, 3], 'log')
    """
    instance(ax, "ax", Axes, "matplotlib Axes")
    c, log = array(cost, "cost"), boolean(log, "log")
    label = label if label is None else instance(label, "label", str)
    epsilon = epsilon if epsilon is None else real(epsilon, "epsilon")
    if c.ndim != 1 or c.size == 0 or not np.all(np.isfinite(c)):
        raise ValueError(f"cost must be a non-empty finite 1-D array, got shape {c.shape}")
    if log and np.any(c <= 0):
        raise ValueError("cost must be > 0 on a logarithmic axis; pass log=False for zero costs")
    x = _iterations(iterations, c.size, "cost")
    (curve,) = ax.plot(x, c, label=label, **line)
    if epsilon is not None:
        if not (np.isfinite(epsilon) and (epsilon > 0 or not log)):
            raise ValueError(f"epsilon must be finite (> 0 on a log axis), got {epsilon!r}")
        ax.axhline(epsilon, color="k", lw=0.8, ls="--", label=r"threshold $\epsilon$")
    if log:
        ax.set_yscale("log")
    ax.set(xlabel=xlabel, ylabel=ylabel)
    return curve


def plot_trajectories(
    ax,
    series: Mapping[str, np.ndarray],
    *,
    ylabel: str,
    iterations=None,
    xlabel: str = ITERATION_LABEL,
    references: Mapping[str, float] | None = None,
):
    """Draw a line per ``series`` against iteration, ``references`` dashed; returns the lines.

    Examples
    --------
    >>> fig, ax = plt.subplots()
    >>> a, b = plot_trajectories(ax, {"a": [1.0, 1.2], "b": [0.5, 0.4, 0.45]}, ylabel="l [m]")
    >>> a.get_xdata().tolist(), b.get_xdata().tolist()
    ([1, 2], [1, 2, 3])
    """
    instance(ax, "ax", Axes, "matplotlib Axes")
    instance(series, "series", Mapping, "mapping of label -> values")
    if not series:
        raise ValueError("series must hold at least one label -> values entry")
    if not isinstance(ylabel, str) or not ylabel:
        raise ValueError("ylabel must be a non-empty string with the quantity and its unit")
    lines = {}
    for name, values in series.items():
        v = np.asarray(values, dtype=float)
        if v.ndim != 1 or v.size == 0:
            raise ValueError(f"series[{name!r}] must be a non-empty 1-D array, got shape {v.shape}")
        x = _iterations(iterations, v.size, f"series[{name!r}]")
        (lines[name],) = ax.plot(x, v, label=name)
    for name, value in (references or {}).items():
        if name not in lines:
            raise ValueError(f"references[{name!r}] has no matching series in {list(lines)}")
        ax.axhline(float(value), color=lines[name].get_color(), lw=0.8, ls="--")
    ax.set(xlabel=xlabel, ylabel=ylabel)
    return list(lines.values())


def slice_indices(grid, fixed, axes: tuple[str, str] = ("theta1", "theta2")) -> np.ndarray:
    """Flat indices ``(k0, k1)`` of the ``axes`` slice of ``grid``, other axes nearest ``fixed``.

    Examples
    --------
    >>> from qkinlib import cases
    >>> case = cases.two_dof(4)
    >>> case.cost.diagonal()[slice_indices(case.grid, {"l1": 1.0, "l2": 0.8})].shape
    (16, 16)
    """
    instance(grid, "grid", Grid, "qkinlib.encoding.Grid")
    instance(fixed, "fixed", Mapping, "mapping of axis name -> value")
    a0, a1 = (grid.axis(name) for name in axes)  # unknown names raise ValueError here
    if axes[0] == axes[1]:
        raise ValueError(f"axes must name two different axes, got {axes!r}")
    others = [n for n in grid.names if n not in axes]
    missing = [n for n in others if n not in fixed]
    if missing:
        raise ValueError(f"fixed must give a value for every other axis; missing {missing}")
    levels = np.zeros((a0.levels, a1.levels, len(grid.names)), dtype=np.int64)
    levels[..., grid.column(axes[0])] = np.arange(a0.levels)[:, None]
    levels[..., grid.column(axes[1])] = np.arange(a1.levels)[None, :]
    for name in others:
        value = real(fixed[name], f"fixed[{name!r}]")
        levels[..., grid.column(name)] = int(grid.axis(name).index(value, rounding="nearest"))
    return grid.join(levels)


def plot_torus_map(ax, values, *, label: str, names=(r"\theta_1", r"\theta_2"), **image):
    """Draw a map ``(k0, k1)`` over two joint angles as the torus cut open (deg), with a bar.

    Examples
    --------
    >>> fig, ax = plt.subplots()
    >>> im = plot_torus_map(ax, np.arange(12.0).reshape(3, 4), label="cost [m$^2$]")
    >>> im.get_array().shape, ax.get_xlim()
    ((4, 3), (np.float64(-60.0), np.float64(300.0)))
    """
    instance(ax, "ax", Axes, "matplotlib Axes")
    v, label = array(values, "values", nan=True), instance(label, "label", str)  # NaN: blank
    if v.ndim != 2:
        raise ValueError(f"values must have shape (k0, k1), got {v.shape}")
    d0, d1 = 360.0 / v.shape[0], 360.0 / v.shape[1]
    extent = (-d0 / 2, 360 - d0 / 2, -d1 / 2, 360 - d1 / 2)
    im = ax.imshow(v.T, origin="lower", extent=extent, aspect="equal", **image)
    ax.figure.colorbar(im, ax=ax, shrink=0.85, label=label)
    ax.set(xlabel=f"${names[0]}$ [deg]", ylabel=f"${names[1]}$ [deg]")
    ax.set(xticks=range(0, 361, 90), yticks=range(0, 361, 90))
    ax.set(xlim=extent[:2], ylim=extent[2:])
    ax.grid(False)
    return im


def torus_xyz(theta1, theta2, lift: float = 0.0, radii=TORUS_RADII) -> np.ndarray:
    """Points ``(3, ...)`` of the drawn torus at ``theta1`` (ring), ``theta2`` (tube), lifted."""
    t1, t2 = np.asarray(theta1, dtype=float), np.asarray(theta2, dtype=float)
    major, minor = radii
    r = minor + real(lift, "lift")
    ring = major + r * np.cos(t2)
    return np.array([ring * np.cos(t1), ring * np.sin(t1), r * np.sin(t2)])


def torus_view(theta1: float, theta2: float) -> tuple[float, float]:
    """The camera ``(elev, azim)`` (deg) looking at ``(theta1, theta2)`` (inside: via the hole).

    Examples
    --------
    >>> torus_view(np.pi / 2, 0.0)
    (0.0, 90.0)
    """
    t1, t2 = real(theta1, "theta1"), real(theta2, "theta2")
    elev = float(np.clip(np.degrees(np.arcsin(np.sin(t2))), -65.0, 65.0))
    if np.cos(t2) >= 0:
        return elev, float(np.degrees(t1))
    return (60.0 if elev >= 0 else -60.0), float(np.degrees(t1)) + 180.0


def _facing(theta1, theta2, view) -> np.ndarray:
    e, a = np.radians(view[0]), np.radians(view[1])
    camera = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    t1, t2 = np.asarray(theta1, dtype=float), np.asarray(theta2, dtype=float)
    normal = np.array([np.cos(t2) * np.cos(t1), np.cos(t2) * np.sin(t1), np.sin(t2)])
    return np.tensordot(camera, normal, axes=1) > 0.15


def plot_torus_surface(ax, values, *, view, norm=None, cmap="viridis", step: int = 1):
    """Draw the torus on 3-D ``ax`` from ``view``, coloured by ``(k0, k1)``; returns a mappable.

    Examples
    --------
    >>> ax = plt.figure().add_subplot(projection="3d")
    >>> bar = plot_torus_surface(ax, np.ones((8, 8)), view=(30.0, 0.0), step=2)
    >>> ax.elev, ax.azim
    (30.0, 0.0)
    """
    instance(ax, "ax", Axes3D, "3-D matplotlib Axes")
    v, view = array(values, "values"), tuple(array(view, "view", shape=(2,)).tolist())
    if v.ndim != 2:
        raise ValueError(f"values must have shape (k0, k1), got {v.shape}")
    step = integer(step, "step", low=1, high=min(v.shape))
    coarse = np.pad(v[::step, ::step], ((0, 1), (0, 1)), mode="wrap")  # closed surface
    t1, t2 = (np.linspace(0, 2 * np.pi, n) for n in coarse.shape)
    mappable = plt.cm.ScalarMappable(norm=norm or plt.Normalize(v.min(), v.max()), cmap=cmap)
    faces = mappable.to_rgba(coarse)
    flat = dict(rstride=1, cstride=1, linewidth=0, antialiased=False, shade=False, zorder=1)
    xyz = torus_xyz(*np.meshgrid(t1, t2, indexing="ij"))
    surface = ax.plot_surface(*xyz, facecolors=faces, **flat)
    surface.set_rasterized(True)
    loop = np.linspace(0, 2 * np.pi, 400)
    for a1, a2, style in ((loop, 0 * loop, "-"), (0 * loop, loop, "--")):
        xyz = torus_xyz(a1, a2, lift=0.01)
        xyz[:, ~_facing(a1, a2, view)] = np.nan
        ax.plot(*xyz, color="k", lw=0.8, ls=style, zorder=2)
    ax.view_init(elev=view[0], azim=view[1])
    ax.set_box_aspect((1, 1, 0.4), zoom=1.5)
    ax.set_axis_off()
    return mappable


def plot_torus_points(ax, theta1, theta2, *, view, lift: float = 0.05, **scatter):
    """Scatter the points ``(theta1, theta2)`` (rad, ``(n,)``) that a camera at ``view`` sees.

    Examples
    --------
    >>> ax = plt.figure().add_subplot(projection="3d")
    >>> dots = plot_torus_points(ax, [0.0, np.pi], [0.0, 0.0], view=(0.0, 0.0))
    >>> len(dots.get_offsets())  # the point at theta1 = pi is behind the hole
    1
    """
    instance(ax, "ax", Axes3D, "3-D matplotlib Axes")
    t1, t2 = np.atleast_1d(array(theta1, "theta1")), np.atleast_1d(array(theta2, "theta2"))
    view = tuple(array(view, "view", shape=(2,)).tolist())
    if t1.shape != t2.shape or t1.ndim != 1:
        raise ValueError(f"theta1 and theta2 must be 1-D of one length, got {t1.shape}, {t2.shape}")
    shown = _facing(t1, t2, view)
    scatter.setdefault("depthshade", False)
    return ax.scatter(*torus_xyz(t1[shown], t2[shown], lift=lift), **scatter)


def friction_cone_edges(tip, centre, friction: float, length: float = 0.06) -> np.ndarray:
    """The two edges ``(2, 2, 2)`` of the friction cone at contact ``tip`` (m), ``length`` long."""
    tip, centre = np.asarray(tip, dtype=float), np.asarray(centre, dtype=float)
    normal = (centre - tip) / np.linalg.norm(centre - tip)
    c, s = np.cos(np.arctan(friction) * _SIDES), np.sin(np.arctan(friction) * _SIDES)
    edges = np.stack([c * normal[0] - s * normal[1], s * normal[0] + c * normal[1]], axis=-1)
    return np.stack([np.broadcast_to(tip, (2, 2)), tip + length * edges], axis=1)


def plot_grasp(ax, case, values, *, cones: bool = True, label_prefix: str = ""):
    """Draw a dual-arm grasp at ``values`` (rad), a link inside circled; returns its contact.

    Examples
    --------
    >>> from qkinlib import cases
    >>> ax = Figure().subplots()
    >>> contact = plot_grasp(ax, cases.dual_arm(2), [np.pi / 2, 0.0, np.pi / 2, 0.0])
    >>> round(float(contact.depth[0]), 3), ax.get_xlabel()
    (-0.45, 'x [m]')
    """
    instance(ax, "ax", Axes, "matplotlib Axes")
    instance(case, "case", Case, "qkinlib.cases.Case")
    cones, label_prefix = boolean(cones, "cones"), instance(label_prefix, "label_prefix", str)
    z = array(values, "values").reshape(1, -1)
    if case.grasp_object is None:
        raise ValueError(f"case {case.name!r} has no grasped object to draw")
    (centre, radius), tips = case.grasp_object, case.end_effectors(z)[0]
    circle = np.linspace(0.0, 2.0 * np.pi, 300)
    ring = np.c_[centre[0] + radius * np.cos(circle), centre[1] + radius * np.sin(circle)]
    ax.fill(*ring.T, color="0.85", zorder=0)
    ax.plot(*ring.T, color="0.4", lw=1, label=f"{label_prefix}object")
    for i, arm in enumerate(case.arms):
        joints = arm.joints(case.grid, z)[0]
        ax.plot(*joints.T, "-o", color=f"C{i}", lw=3, ms=5, label=f"{label_prefix}arm {i + 1}")
        ax.plot(*arm.base, "s", color=f"C{i}", ms=10)
        if cones:
            for k, edge in enumerate(friction_cone_edges(tips[i], centre, case.friction)):
                first = (i, k) == (0, 0)
                ax.plot(*edge.T, color="k", lw=0.8, label="friction cone" if first else None)
    ax.plot(*case.targets.T, "x", color="k", ms=9, mew=2, label="ideal contacts")
    ax.plot(*tips.T, "--", color="k", lw=0.8, label="line between the contacts")
    contact = case.object_contact(z)
    if contact.depth[0] > CONTACT_ROUNDING:
        ax.plot(*contact.point[0], "o", mfc="none", mec="C3", ms=14, mew=2, label="enters")
    ax.set(aspect="equal", xlabel="x [m]", ylabel="y [m]")
    return contact
