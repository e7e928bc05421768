"""The book's figures: trajectories as the search decodes them, images legible, the torus."""

import warnings

import matplotlib.pyplot as plt
import numpy as np
import pytest

from qkinlib import cases, classical, search
from qkinlib import plotting as P


@pytest.fixture
def ax():
    fig, axis = plt.subplots()
    yield axis
    plt.close(fig)


def test_trajectories_and_slices_reproduce_the_costs_through_kinematics():
    case = cases.one_dof(5)
    result = search.threshold_descent(case, seed=4)
    path = P.Trajectory.from_descent(result, case.grid)
    # an independent path: decoded values -> analytic forward kinematics -> cost
    np.testing.assert_allclose(case.position_cost(path.values), path.cost, rtol=1e-12, atol=0)
    assert np.all(np.diff(path.cost) <= 0)  # the incumbent never gets worse
    assert path.queries[-1] == result.oracle_queries and path.cost[-1] == result.best.cost
    assert path.axis("l1")[-1] == pytest.approx(result.best.values["l1"])
    assert list(path.iterations) == list(range(1, len(result.history) + 1))
    with pytest.raises(ValueError, match="axes"):
        path.axis("theta2")
    run = classical.nelder_mead(case, seed=1, stop="never", n_starts=1)
    path = P.Trajectory.from_history(run.history, case.grid)
    np.testing.assert_allclose(case.position_cost(path.values), path.cost, rtol=1e-9, atol=1e-15)
    np.testing.assert_array_equal(path.axis("theta1"), run.history.axis(case, "theta1"))
    assert path.queries[-1] <= run.evaluations
    case = cases.two_dof(3)
    grid, idx = case.grid, P.slice_indices(case.grid, {"l1": 1.0, "l2": 0.8})
    values = grid.decode(idx)  # (8, 8, 4)
    t1, t2 = grid.axis("theta1").values, grid.axis("theta2").values
    np.testing.assert_array_equal(values[..., grid.column("theta1")], np.repeat(t1[:, None], 8, 1))
    np.testing.assert_array_equal(values[..., grid.column("theta2")], np.repeat(t2[None, :], 8, 0))
    for name, wanted in (("l1", 1.0), ("l2", 0.8)):
        got = np.unique(values[..., grid.column(name)])
        assert got.size == 1 and abs(got[0] - wanted) <= grid.axis(name).resolution / 2
    # the slice of the tabulated cost equals the cost evaluated at the decoded points
    expected = case.position_cost(values.reshape(-1, 4)).reshape(8, 8)
    np.testing.assert_allclose(case.cost.diagonal()[idx], expected)
    with pytest.raises(ValueError, match="missing"):
        P.slice_indices(grid, {"l1": 1.0})
    with pytest.raises(ValueError, match="different"):
        P.slice_indices(grid, {"l1": 1.0, "l2": 0.8}, axes=("theta1", "theta1"))


def test_convergence_and_trajectory_panels_hold_the_data(ax):
    cost = np.array([0.5, 0.1, 0.01, 0.001])
    curve = P.plot_convergence(ax, cost, label="descent", epsilon=0.02)
    np.testing.assert_array_equal(curve.get_ydata(), cost)
    np.testing.assert_array_equal(curve.get_xdata(), [1, 2, 3, 4])
    assert ax.get_yscale() == "log" and "m$^2$" in ax.get_ylabel() and ax.get_xlabel()
    dashed = [line for line in ax.get_lines() if line.get_linestyle() == "--"]
    assert len(dashed) == 1 and np.all(np.asarray(dashed[0].get_ydata()) == 0.02)
    short, long = P.plot_trajectories(ax, {"1": [3.0, 2.0], "2": [5, 4, 3, 2]}, ylabel="l [m]")
    np.testing.assert_array_equal(short.get_xdata(), [1, 2])  # different lengths share an axis
    np.testing.assert_array_equal(long.get_xdata(), [1, 2, 3, 4])
    series, ticks = {"a": [1.0, 2.0, 3.0], "b": [3.0, 2.0, 1.0]}, [10, 20, 30]
    lines = _lines(ax, series, ylabel="length [m]", iterations=ticks, references={"b": 1})
    assert [line.get_label() for line in lines] == ["a", "b"] and ax.get_ylabel() == "length [m]"
    np.testing.assert_array_equal(lines[0].get_xdata(), [10, 20, 30])
    ref = [line for line in ax.get_lines() if line.get_linestyle() == "--"][1:]
    assert len(ref) == 1 and ref[0].get_color() == lines[1].get_color()


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda ax: P.plot_convergence(ax, [1.0, 0.0]), "logarithmic"),
        (lambda ax: P.plot_convergence(ax, [1.0, 0.5], iterations=[1, 2, 3]), "iterations"),
        (lambda ax: _lines(ax, {"a": [1], "b": [1, 2]}, iterations=[1]), "iterations"),
        (lambda ax: _lines(ax, {"a": []}), "1-D"),
        (lambda ax: _lines(ax, {"a": [1, 2]}, ylabel=""), "ylabel"),
        (lambda ax: _lines(ax, {"a": [1, 2]}, references={"c": 0.0}), "no matching series"),
    ],
)
def test_bad_input_is_a_clear_value_error(ax, call, match):
    with pytest.raises(ValueError, match=match):
        call(ax)


def _lines(ax, series, ylabel="q", **kwargs):
    return P.plot_trajectories(ax, series, ylabel=ylabel, **kwargs)


def _figure(width=4.0, fontsize=11):
    fig, ax = plt.subplots(figsize=(width, 3))
    ax.plot([0, 1], [1, 0])
    ax.set_xlabel("x [m]", fontsize=fontsize)
    ax.tick_params(labelsize=fontsize)
    return fig


def test_style_figure_images_and_text_shrinking_beyond_the_page():
    narrow, wide = _figure(width=4.0), _figure(width=20.0)
    assert P.smallest_text_px(narrow) == pytest.approx(11 * 4 / 3)  # shown at natural size
    assert (cropped_px := wide.get_tightbbox().width * 96) > 2 * P.PAGE_WIDTH_PX
    assert P.smallest_text_px(wide) == pytest.approx(11 * 4 / 3 * P.PAGE_WIDTH_PX / cropped_px)
    plt.close(narrow)
    with pytest.warns(UserWarning, match="below"):
        P.figure_image(wide)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        P.figure_image(_figure(width=8.0, fontsize=10))  # 10 pt on an 8 in figure is legible
    assert P.MIN_TEXT_PX == 9.0
    svg = P.figure_image(fig := _figure())
    assert svg.data.startswith("<svg") and "</svg>" in svg.data
    assert not plt.fignum_exists(fig.number)
    assert P.figure_image(_figure(), format="png").data[:8] == b"\x89PNG\r\n\x1a\n"
    P.figure_image(kept := _figure(), close=False)
    assert plt.fignum_exists(kept.number)
    plt.close(kept)
    assert P.figure_image(_figure()).data == P.figure_image(_figure()).data  # the same SVG
    with plt.rc_context():
        P.apply_style()
        for key, value in P.STYLE.items():
            assert plt.rcParams[key] == value


def test_torus_map_surface_and_a_camera_that_sees_its_point_not_the_far_side(ax):
    values = np.zeros((4, 8))
    values[1, 6] = 1.0  # theta1 level 1 (90 deg), theta2 level 6 (270 deg)
    shown = P.plot_torus_map(ax, values, label="cost [m$^2$]").get_array()
    assert tuple(np.argwhere(shown == 1.0)[0]) == (6, 1)  # imshow: row = y, column = x
    assert ax.get_xlim() == (-45.0, 315.0) and ax.get_ylim() == (-22.5, 337.5)
    fig = plt.figure()
    ax, values = fig.add_subplot(projection="3d"), np.arange(64.0).reshape(8, 8)
    mappable = P.plot_torus_surface(ax, values, view=(20.0, 30.0), step=2)
    assert mappable.norm.vmin == 0.0 and mappable.norm.vmax == 63.0
    assert (ax.elev, ax.azim) == (20.0, 30.0)
    with pytest.raises(ValueError, match="shape"):
        P.plot_torus_surface(ax, values.ravel(), view=(0.0, 0.0))
    plt.close(fig)
    rng = np.random.default_rng(0)
    for t1, t2 in rng.uniform(0, 2 * np.pi, size=(20, 2)):
        fig = plt.figure()
        shown = P.plot_torus_points(
            fig.add_subplot(projection="3d"), [t1, t1 + np.pi], [t2, t2], view=P.torus_view(t1, t2)
        )
        np.testing.assert_allclose(shown.get_offsets()[0], P.torus_xyz(t1, t2, lift=0.05)[:2])
        plt.close(fig)
    assert np.isclose(np.linalg.norm(P.torus_xyz(0.0, np.pi / 2, lift=0.2)), np.hypot(2.0, 1.0))
